//! Debug aid: does a solve depend on what the solver solved before? Solves the synthetic
//! powered-descent LP (K = 50, seed 1) fresh and after the QP variant (K = 30, seed 2).
#![allow(clippy::unwrap_used)]
use fsw::solver::{ConicSolver, IpmSolver};
use tools::socp::problems;
fn main() {
    let lp = problems::powered_descent(50, 1);
    let qp = problems::powered_descent_qp(30, 2);
    let mut a = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 18 }>::new());
    let mut b = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 18 }>::new());
    // `x`, `s`, `z` hold the first solve's answer when `b` solves the LP: cold starts only.
    b.set_warm_start(false);
    let (mut x, mut s, mut z) = (vec![0.0; lp.n], vec![0.0; lp.m], vec![0.0; lp.m]);
    let fresh = a.solve(&lp.view(), &mut x, &mut s, &mut z).unwrap();
    let (mut x2, mut s2, mut z2) = (vec![0.0; qp.n], vec![0.0; qp.m], vec![0.0; qp.m]);
    b.solve(&qp.view(), &mut x2, &mut s2, &mut z2).unwrap();
    let after = b.solve(&lp.view(), &mut x, &mut s, &mut z).unwrap();
    println!("fresh {fresh:?}\nafter {after:?}");
}
