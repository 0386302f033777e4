//! Measurement aid for the embedded solver's warm start: solves a sequence of CBF problems
//! (the SOCPs of one guidance call, `tools socp --dump-guidance DIR`, in order) each from
//! the cold start and, chained, each from the previous problem's warm-chained solution.
//! Prints per problem the iterations, the status, whether the hint was taken and the
//! relative objective difference, then the totals.
//! `cargo run --release -p tools --example warm_chain -- DIR/guidance_k50_0*.cbf`
#![allow(clippy::unwrap_used, clippy::expect_used)]
use fsw::solver::{ConicSolver, IpmSolver};

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    assert!(!files.is_empty(), "usage: warm_chain FILE.cbf...");
    let problems: Vec<_> = files
        .iter()
        .map(|f| tools::socp::cbf::parse(&std::fs::read_to_string(f).unwrap()).unwrap())
        .collect();
    let mut cold = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    cold.set_warm_start(false);
    let mut warm = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    let p0 = &problems[0];
    let (mut x, mut s, mut z) = (vec![0.0; p0.n], vec![0.0; p0.m], vec![0.0; p0.m]);
    let (mut total_cold, mut total_warm) = (0, 0);
    println!(
        "{:>3} {:>5} {:<12} {:>5} {:<12} {:>5} {:>10}",
        "#", "cold", "status", "warm", "status", "hint", "rel obj"
    );
    for (j, p) in problems.iter().enumerate() {
        let (mut xc, mut sc, mut zc) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        let ic = cold.solve(&p.view(), &mut xc, &mut sc, &mut zc).unwrap();
        let iw = warm.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
        total_cold += ic.iterations;
        total_warm += iw.iterations;
        let rel = (iw.objective - ic.objective).abs() / ic.objective.abs().max(1.0);
        println!(
            "{j:>3} {:>5} {:<12} {:>5} {:<12} {:>5} {rel:>10.1e}",
            ic.iterations,
            format!("{:?}", ic.status),
            iw.iterations,
            format!("{:?}", iw.status),
            warm.numerics().warm_started
        );
    }
    println!("total iterations: cold {total_cold}, warm-chained {total_warm}");
}
