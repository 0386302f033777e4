//! Debug aid: the embedded solver's progress iteration by iteration on one CBF problem. The
//! solver is deterministic, so the state after k iterations is the solve with `max_iter = k`:
//! this re-solves for k = 1, 2, ... and prints status, the objective, the complementarity
//! sᵀz and the residuals.
//! `cargo run --release -p tools --example ipm_trace -- FILE.cbf`
#![allow(clippy::unwrap_used, clippy::expect_used)]
use fsw::solver::{ConicSolver, SolveStatus};
use tools::socp::Embedded;

fn main() {
    let file = std::env::args().nth(1).expect("usage: ipm_trace FILE.cbf");
    let p = tools::socp::cbf::parse(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    println!(
        "{:>4} {:<16} {:>22} {:>10} {:>10} {:>10}",
        "k", "status", "objective", "s'z", "r_prim", "r_dual"
    );
    let mut solver = Box::new(Embedded::new());
    // Each solve must start where the first did, not from the previous one's answer.
    solver.set_warm_start(false);
    for k in 1..=200 {
        solver.settings.max_iter = k;
        let info = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
        let gap: f64 = s.iter().zip(&z).map(|(a, b)| a * b).sum();
        println!(
            "{k:>4} {:<16} {:>22.14e} {:>10.2e} {:>10.2e} {:>10.2e}",
            format!("{:?}", info.status),
            info.objective,
            gap,
            info.primal_residual,
            info.dual_residual
        );
        // Stopped before the limit: the solve's own end (a limit-stopped solve reports
        // `MaxIterations`, or `AlmostSolved` when it meets the reduced tolerances).
        if info.iterations < k || info.status == SolveStatus::Solved {
            break;
        }
    }
}
