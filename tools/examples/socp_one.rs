//! Debug aid: solves one generated problem with both backends at default tolerances and with
//! Clarabel at 1e-12, and prints how far each default-tolerance solution is from the tight one.
//! `cargo run -p tools --example socp_one -- KIND SEED` (KIND 0 LP, 1 SOCP, 2 QP, 7 unbounded,
//! 8 infeasible, 9 powered descent with K = SEED, 10 its QP variant), or
//! `... --example socp_one -- FILE.cbf` (e.g. a `tools socp --dump-guidance` file).
#![allow(clippy::unwrap_used)]
use fsw::solver::{ClarabelSolver, ConicSolver, IpmSolver, SolverSettings};
use tools::socp::problems;
fn main() {
    let a: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let (kind, seed) = (
        a.first().copied().unwrap_or(0),
        a.get(1).copied().unwrap_or(0),
    );
    let file = std::env::args().nth(1).filter(|s| s.ends_with(".cbf"));
    let p = match kind {
        _ if file.is_some() => {
            tools::socp::cbf::parse(&std::fs::read_to_string(file.unwrap()).unwrap()).unwrap()
        }
        7 => problems::unbounded(seed),
        8 => problems::infeasible(seed),
        9 => problems::powered_descent(seed as usize, a.get(2).copied().unwrap_or(1)),
        10 => problems::powered_descent_qp(seed as usize, a.get(2).copied().unwrap_or(1)),
        k => problems::random_kkt(1000 * k + seed, k as u32).problem,
    };
    let mut e = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    if let Some(t) = std::env::var("EMB_TOL")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        e.settings.tol_gap_abs = t;
        e.settings.tol_gap_rel = t;
        e.settings.tol_feas = t;
    }
    let (mut xe, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let ie = e.solve(&p.view(), &mut xe, &mut s, &mut z);
    let mut xc = vec![0.0; p.n];
    let ic =
        ClarabelSolver::new(SolverSettings::default()).solve(&p.view(), &mut xc, &mut s, &mut z);
    let tight = SolverSettings {
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..SolverSettings::default()
    };
    let mut xt = vec![0.0; p.n];
    let it = ClarabelSolver::new(tight).solve(&p.view(), &mut xt, &mut s, &mut z);
    let d = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    println!(
        "embedded {ie:?}\nclarabel {ic:?}\ntight    {it:?}\n{:?}",
        e.requirement()
    );
    println!(
        "|x_emb - x_tight| = {:e}, |x_cla - x_tight| = {:e}",
        d(&xe, &xt),
        d(&xc, &xt)
    );
}
