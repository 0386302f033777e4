//! The embedded solver's warm start (`IpmSolver::set_warm_start`, docs/solver.md, "Warm
//! start").
//!
//! - The SOCPs of one nominal guidance call at K = 20, chained: the later ones are
//!   warm-started from the previous solution and solved in fewer iterations, with the
//!   objective and solution of their cold solve and of Clarabel; the others are the cold
//!   solve bit for bit.
//! - On solve 39 of the off-nominal flight `rlv-reference` at K = 20 (the fixture
//!   `tests/data/rlv_reference_k20_solve39.cbf`) with its cost moved by up to 1e-6: a hint whose dual residual on the problem is large (the fixture's solution with `z`
//!   tripled), a hint with a NaN, and any hint with the warm start switched off all
//!   start cold: bit for bit the cold solve.
#![allow(clippy::unwrap_used)]

use fsw::solver::{ConicSolver, IpmSolver, SolveInfo, SolveStatus};
use tools::socp::cbf::OwnedProblem;

type Solver = IpmSolver<{ 1 << 17 }, { 1 << 17 }>;

fn fixture() -> OwnedProblem {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/rlv_reference_k20_solve39.cbf");
    tools::socp::cbf::parse(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// A deterministic value in [−0.5, 0.5) for index `i` (Knuth's multiplicative hash).
fn noise(i: usize) -> f64 {
    let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
    h as f64 / (1u64 << 24) as f64 - 0.5
}

struct Run {
    info: SolveInfo,
    warm: bool,
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
}

/// Solves `p` from the hint `(x, s, z)` (copied).
fn solve_from(solver: &mut Solver, p: &OwnedProblem, hint: (&[f64], &[f64], &[f64])) -> Run {
    let (mut x, mut s, mut z) = (hint.0.to_vec(), hint.1.to_vec(), hint.2.to_vec());
    let info = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
    Run {
        info,
        warm: solver.numerics().warm_started,
        x,
        s,
        z,
    }
}

fn solve_cold(p: &OwnedProblem) -> Run {
    let mut solver = Box::new(Solver::new());
    solver.set_warm_start(false);
    let (x, s, z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    solve_from(&mut solver, p, (&x, &s, &z))
}

/// The fixture's solution `(x, s, z)`.
fn solution(p: &OwnedProblem) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut solver = Box::new(Solver::new());
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let info = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
    assert_eq!(info.status, SolveStatus::Solved);
    assert!(!solver.numerics().warm_started, "a zero hint is not taken");
    (x, s, z)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u - v).abs())
        .fold(0.0, f64::max)
}

/// The SOCPs of one nominal guidance call at K = 20 (Clarabel-driven, so the sequence does
/// not depend on the solver under test), solved in order: cold, and chained with each
/// problem warm-started from the previous one's warm-chained solution.
#[test]
fn later_subproblems_of_a_guidance_call_are_warm_started_and_solved_in_fewer_iterations() {
    let call = tools::socp::guidance::nominal_call(20).unwrap();
    assert!(call.problems.len() >= 5, "{} SOCPs", call.problems.len());
    let mut solver = Box::new(Solver::new());
    let p0 = &call.problems[0];
    let (mut x, mut s, mut z) = (vec![0.0; p0.n], vec![0.0; p0.m], vec![0.0; p0.m]);
    let (mut warm_count, mut it_cold, mut it_warm) = (0, 0, 0);
    for (k, (q, cla)) in call.problems.iter().zip(&call.infos).enumerate() {
        let cla = cla.as_ref().unwrap();
        let cold = solve_cold(q);
        let warm = solve_from(&mut solver, q, (&x, &s, &z));
        (x, s, z) = (warm.x.clone(), warm.s.clone(), warm.z.clone());
        assert_eq!(cla.status, SolveStatus::Solved);
        assert_eq!(
            cold.info.status,
            SolveStatus::Solved,
            "SOCP {k}: {:?}",
            cold.info
        );
        assert_eq!(
            warm.info.status,
            SolveStatus::Solved,
            "SOCP {k}: {:?}",
            warm.info
        );
        assert!(!cold.warm);
        assert!(!solver.numerics().warm_discarded, "SOCP {k}");
        assert!(
            rel(warm.info.objective, cold.info.objective) < 1e-6,
            "SOCP {k}"
        );
        assert!(rel(warm.info.objective, cla.objective) < 1e-6, "SOCP {k}");
        let scale = cold.x.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        assert!(
            max_diff(&warm.x, &cold.x) < 1e-5 * scale,
            "SOCP {k}: x off by {}",
            max_diff(&warm.x, &cold.x)
        );
        if warm.warm {
            warm_count += 1;
            assert!(
                warm.info.iterations < cold.info.iterations,
                "SOCP {k}: warm {} against cold {} iterations",
                warm.info.iterations,
                cold.info.iterations
            );
        } else {
            // A hint not taken is the cold start, bit for bit.
            assert_eq!(warm.info, cold.info, "SOCP {k}");
        }
        it_cold += cold.info.iterations;
        it_warm += warm.info.iterations;
    }
    println!(
        "{} SOCPs, {warm_count} warm-started: {it_warm} iterations against {it_cold} cold",
        call.problems.len()
    );
    // The first subproblem has no hint; the early ones' hints are rejected (the SCvx
    // iterates still move), the later ones taken.
    assert!(warm_count >= 2, "{warm_count} warm-started");
    assert!(warm_count < call.problems.len());
    assert!(it_warm < it_cold, "warm {it_warm} against cold {it_cold}");
}

#[test]
fn hints_that_carry_no_information_start_cold_bit_for_bit() {
    let p = fixture();
    // The fixture with its cost moved by up to 1e-6 (relative): its solution is a hint the
    // solver takes for it (the last case, with the warm start off, checks that).
    let mut q = p.clone();
    for (i, v) in q.c.iter_mut().enumerate() {
        *v += 1e-6 * v.abs().max(1.0) * noise(i);
    }
    let cold = solve_cold(&q);
    // The fixture's solution, and two hints made from it.
    let mut solver = Box::new(Solver::new());
    let (x, s, z) = solution(&p);
    // `z` tripled: `Aᵀz + c` becomes about `−2c`, a dual residual of order 1.
    let z3: Vec<f64> = z.iter().map(|v| 3.0 * v).collect();
    let far = solve_from(&mut solver, &q, (&x, &s, &z3));
    // One NaN.
    let mut s_nan = s.clone();
    s_nan[3] = f64::NAN;
    let nan = solve_from(&mut solver, &q, (&x, &s_nan, &z));
    // The solution itself, taken as shown below, with the warm start off.
    solver.set_warm_start(false);
    let off = solve_from(&mut solver, &q, (&x, &s, &z));
    solver.set_warm_start(true);
    let taken = solve_from(&mut solver, &q, (&x, &s, &z));
    assert!(taken.warm);
    assert_eq!(taken.info.status, SolveStatus::Solved);
    assert!(rel(taken.info.objective, cold.info.objective) < 1e-6);
    for r in [&far, &nan, &off] {
        assert!(!r.warm);
        assert_eq!(r.info, cold.info);
        assert!(
            r.x.iter()
                .zip(&cold.x)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "not the cold solve"
        );
    }
}
