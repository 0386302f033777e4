//! The embedded solver against Clarabel on the real guidance SOCPs: every SOCP of one nominal
//! guidance call (built-in default scenario, K = 30 and K = 50), same tolerances (1e-8).
//!
//! - Both solvers must report `Solved` on every SOCP.
//! - Objectives must agree to 1e-6 relative (`|a − b| / max(1, |a|, |b|)`).
//! - The embedded solution must be feasible (`‖Ax + s − b‖∞ ≤ 1e-7`) and must lie on
//!   Clarabel's optimal face (its objective within 1e-6 relative, as above).
//! - Solutions must agree to 1e-5 (scaled by `max(1, ‖x‖∞)`) wherever the optimum is unique.
//!   Uniqueness is decided independently of both answers under test: the optimal face
//!   `{x feasible : cᵀx ≤ c* + 1e-9·max(1, |c*|)}` is probed with Clarabel (tolerances 1e-10)
//!   by minimising and maximising two seeded random directions `dᵀx` over it. When every
//!   width `max dᵀx − min dᵀx` is below 1e-6·‖d‖₁·max(1, ‖x‖∞), the optimum is taken as unique.
//!   The test prints how many SOCPs were compared and fails if none of a call's were.
#![allow(clippy::unwrap_used)]

use fsw::solver::{ClarabelSolver, Cone, ConicSolver, IpmSolver, SolveStatus, SolverSettings};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tools::socp::cbf::OwnedProblem;
use tools::socp::guidance;

type Emb = IpmSolver<{ 1 << 18 }, { 1 << 18 }>;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / 1f64.max(a.abs()).max(b.abs())
}

fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `problem` with the extra row `cᵀx + s = bound`, `s ≥ 0`, and cost `sign · d`.
fn face_problem(p: &OwnedProblem, bound: f64, d: &[f64], sign: f64) -> OwnedProblem {
    let mut trip = Vec::with_capacity(p.rowval.len() + p.n);
    for j in 0..p.n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            trip.push((p.rowval[k], j, p.nzval[k]));
        }
        if p.c[j] != 0.0 {
            trip.push((p.m, j, p.c[j]));
        }
    }
    let mut b = p.b.clone();
    b.push(bound);
    let mut cones = p.cones.clone();
    cones.push(Cone::Nonnegative(1));
    OwnedProblem::from_triplets(
        p.n,
        p.m + 1,
        trip,
        d.iter().map(|v| sign * v).collect(),
        b,
        cones,
    )
}

fn clarabel(p: &OwnedProblem, tol: f64) -> (SolveStatus, f64, Vec<f64>) {
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let set = SolverSettings {
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        tol_feas: tol,
        ..SolverSettings::default()
    };
    let info = ClarabelSolver::new(set)
        .solve(&p.view(), &mut x, &mut s, &mut z)
        .unwrap();
    (info.status, info.objective, x)
}

/// Whether the optimum of `p` (objective `obj`, a solution scale `scale`) is unique, by the
/// face-width probe described in the module docs.
fn unique_optimum(p: &OwnedProblem, obj: f64, scale: f64, rng: &mut ChaCha8Rng) -> bool {
    assert!(p.p.is_none(), "guidance SOCPs have a linear objective");
    let bound = obj + 1e-9 * obj.abs().max(1.0);
    for _ in 0..2 {
        let d: Vec<f64> = (0..p.n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let dn: f64 = d.iter().map(|v| v.abs()).sum();
        let (s1, lo, _) = clarabel(&face_problem(p, bound, &d, 1.0), 1e-10);
        let (s2, hi, _) = clarabel(&face_problem(p, bound, &d, -1.0), 1e-10);
        if !(s1.is_usable() && s2.is_usable()) {
            return false;
        }
        let width = -hi - lo;
        if !(width < 1e-6 * dn * scale) {
            return false;
        }
    }
    true
}

fn check_call(nodes: usize) {
    let call = guidance::nominal_call(nodes).unwrap();
    assert!(!call.problems.is_empty());
    let mut solver = Box::new(Emb::new());
    let mut rng = ChaCha8Rng::seed_from_u64(nodes as u64);
    let mut compared = 0usize;
    for (i, p) in call.problems.iter().enumerate() {
        let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        let e = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
        let (cs, cobj, cx) = clarabel(p, 1e-8);
        assert_eq!(e.status, SolveStatus::Solved, "K = {nodes}, SOCP {i}: embedded");
        assert_eq!(cs, SolveStatus::Solved, "K = {nodes}, SOCP {i}: Clarabel");
        let d_obj = rel(e.objective, cobj);
        assert!(
            d_obj < 1e-6,
            "K = {nodes}, SOCP {i}: objectives {} vs {cobj} (rel {d_obj:.2e})",
            e.objective
        );
        assert!(
            e.primal_residual < 1e-7,
            "K = {nodes}, SOCP {i}: primal residual {:.2e}",
            e.primal_residual
        );
        let scale = norm_inf(&cx).max(1.0);
        let dx = x
            .iter()
            .zip(&cx)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        let unique = unique_optimum(p, cobj, scale, &mut rng);
        if unique {
            compared += 1;
            assert!(dx < 1e-5, "K = {nodes}, SOCP {i}: solutions differ by {dx:.2e}");
        }
        println!(
            "K = {nodes}, SOCP {i:2}: it {} / -, rel obj {d_obj:.2e}, unique {unique}, |dx| {dx:.2e}",
            e.iterations
        );
    }
    println!(
        "K = {nodes}: {} SOCPs, {compared} with a unique optimum compared",
        call.problems.len()
    );
    assert!(compared > 0, "K = {nodes}: no SOCP had a unique optimum");
}

#[test]
fn nominal_guidance_call_k30_matches_clarabel() {
    check_call(30);
}

#[test]
fn nominal_guidance_call_k50_matches_clarabel() {
    check_call(50);
}
