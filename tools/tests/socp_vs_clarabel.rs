//! The embedded solver against Clarabel and against known optima, same tolerances (1e-8).
//!
//! - 600 seeded random feasible problems (200 LPs, 200 SOCPs, 200 QPs with SOCs) whose optimum
//!   is known from the KKT construction: Clarabel must report `Solved`, the embedded solver
//!   `Solved` (`AlmostSolved` on at most 2 of the 600), objectives must agree with each other and with the constructed optimum to 1e-6 relative, and where the
//!   optimum is unique (QPs) the embedded solution must be within 1e-5 of x* (scaled by
//!   max(1, ‖x*‖∞)) or within twice Clarabel's distance to it (see `x_ok`).
//!   LPs and SOCPs: the solutions must satisfy the constraints and reach the optimum; they
//!   are compared to Clarabel's to 1e-5 where Clarabel's and the constructed x* coincide.
//! - 40 infeasible and 40 unbounded instances: the right status from both.
//! - The synthetic powered-descent family at K = 10, 30, 50: objectives to 1e-6; with a
//!   control-effort term (unique minimiser) solutions to 1e-5 of Clarabel run to 1e-12, or
//!   within twice the distance of Clarabel's default-tolerance solution (`x_ok`).
#![allow(clippy::unwrap_used)]

use fsw::solver::{
    ClarabelSolver, ConicSolver, IpmSolver, Requirement, SolveStatus, SolverSettings,
};
use tools::socp::cbf::OwnedProblem;
use tools::socp::problems;

type Small = IpmSolver<32768, 65536>;

/// Solution agreement (scaled by `max(1, ‖x_ref‖∞)`). The 1e-8 stopping tolerances do not
/// imply 1e-5 in `x` on every problem: at default tolerances Clarabel's own solution is up to
/// 3.4e-5 from its 1e-12 one on the powered-descent QPs. The embedded solution must be
/// within 1e-5 of the reference, or as accurate as Clarabel at the same tolerances: within
/// twice Clarabel's own distance to it (plus 1e-6), that distance taken at the duality gap
/// `sᵀz` the embedded solve stopped at. Where the minimiser is weakly determined the distance
/// to it scales as the square root of the gap (the objective's error is quadratic in the
/// distance): on the four powered-descent QPs the distance over `√(sᵀz)` at the returned
/// point is 0.023–0.033 for Clarabel and 0.017–0.044 for the embedded solver, at most 1.72×
/// Clarabel's (docs/solver.md, part 27). Both solvers stop at the first iterate inside the
/// tolerances, so their gaps differ by up to one iteration's reduction; a solution stopped
/// at a 4× larger gap is allowed twice the distance (√4), no more. Measured worst case:
/// powered-descent QP K = 50 seed 2, embedded 3.2e-5 at `sᵀz` = 6.0e-7, Clarabel 1.25e-5 at
/// 1.5e-7 (2.6× the distance, against the allowed 2·√4.1 = 4.0).
fn x_ok(emb: &Sol, cla: &Sol, reference: &[f64], scale: f64) -> bool {
    let d_e = max_diff(&emb.x, reference);
    let at_gap = if cla.gap > 0.0 && emb.gap > cla.gap {
        (emb.gap / cla.gap).sqrt()
    } else {
        1.0
    };
    d_e < 1e-5 * scale || d_e <= 2.0 * max_diff(&cla.x, reference) * at_gap + 1e-6 * scale
}

#[derive(Debug)]
struct Sol {
    status: SolveStatus,
    objective: f64,
    x: Vec<f64>,
    iterations: u32,
    /// The duality gap `sᵀz` of the returned point.
    gap: f64,
}

impl Sol {
    fn of(info: &fsw::solver::SolveInfo, x: Vec<f64>, s: &[f64], z: &[f64]) -> Self {
        Sol {
            status: info.status,
            objective: info.objective,
            x,
            iterations: info.iterations,
            gap: s.iter().zip(z).map(|(a, b)| a * b).sum(),
        }
    }
}

fn embedded(solver: &mut impl ConicSolver, p: &OwnedProblem) -> Sol {
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let info = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
    Sol::of(&info, x, &s, &z)
}

/// Both solvers `Solved`, the embedded objective (with its status) within 1e-6 relative of
/// Clarabel's; `tag` names the problem in the messages.
fn assert_solved_like_clarabel(tag: &str, status: SolveStatus, objective: f64, c: &Sol) {
    assert_eq!(
        c.status,
        SolveStatus::Solved,
        "{tag}: Clarabel {:?}",
        c.status
    );
    assert_eq!(status, SolveStatus::Solved, "{tag}: embedded {status:?}");
    assert!(
        rel(objective, c.objective) < 1e-6,
        "{tag}: {objective} vs {}",
        c.objective
    );
}

fn clarabel(p: &OwnedProblem) -> Sol {
    embedded(&mut ClarabelSolver::new(SolverSettings::default()), p)
}

fn clarabel_tight(p: &OwnedProblem) -> Sol {
    let tight = SolverSettings {
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..SolverSettings::default()
    };
    let t = embedded(&mut ClarabelSolver::new(tight), p);
    assert!(t.status.is_usable());
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / 1f64.max(a.abs()).max(b.abs())
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The undo rule (docs/solver.md, "Stopping") leaves a step alone that makes one residual
/// more than 100× worse while the other improves. On this QP with second-order cones (n = 15,
/// m = 23, unique optimum) one watched step does that: computed on a factorisation with
/// dynamically regularised or rescued pivots from an iterate meeting the reduced
/// tolerances. Kept, the solve ends `Solved` after 10 iterations; undone, as the rule did
/// before issue 9 part 10 narrowed it, it ended `AlmostSolved` after 8 (measured in part 27
/// with the old rule restored). [`Numerics::mixed_steps_kept`] shows that the case is still
/// exercised: the problem of the earlier version of this test (`random_kkt(1112, 1)`) had
/// stopped showing it by part 26, and the test had kept passing without probing the rule.
///
/// [`Numerics::mixed_steps_kept`]: fsw::solver::Numerics::mixed_steps_kept
#[test]
fn a_step_that_improves_one_residual_is_not_undone() {
    let mut solver = Box::new(Small::new());
    let g = problems::random_kkt(44886, 2);
    assert!(g.unique);
    let e = embedded(&mut *solver, &g.problem);
    let numerics = solver.numerics();
    assert!(numerics.mixed_steps_kept >= 1, "{numerics:?}");
    assert_eq!(numerics.steps_undone, 0, "{numerics:?}");
    assert_eq!(e.status, SolveStatus::Solved, "{numerics:?}");
    assert!(rel(e.objective, g.objective) < 1e-6);
    let scale = norm_inf(&g.x_opt).max(1.0);
    assert!(
        max_diff(&e.x, &g.x_opt) < 1e-5 * scale,
        "x off by {}",
        max_diff(&e.x, &g.x_opt)
    );
}

/// The retry after an undone step (docs/solver.md, "Performance", part 21). Solve 39 of the
/// off-nominal flight `rlv-reference` at K = 20 (`tests/flights.rs`), written by
/// `flight_socp_dump` from the issue 9 part 21 build without the retry: near the optimum its
/// factorisations have pivots rescued by the cone blocks' closed form, the constant part's
/// solve keeps the static regularisation's residual (about 3e-6), and the 17th step makes
/// the primal residual 440× worse and is undone. Without the retry the solve ended there,
/// `AlmostSolved` after 17 iterations; with it (the static regularisation divided by 100)
/// the solve goes on and ends `Solved`, as Clarabel does, with the same objective and solution.
/// Solve 39 of the off-nominal flight `rlv-reference` at K = 20, kept as a fixture.
fn solve39() -> OwnedProblem {
    fixture("rlv_reference_k20_solve39.cbf")
}

/// A CBF fixture of `tests/data`.
fn fixture(name: &str) -> OwnedProblem {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    tools::socp::cbf::parse(&text).unwrap()
}

#[test]
fn an_undone_step_is_retried_with_a_smaller_static_regularisation() {
    let p = solve39();
    let mut solver = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    let e = embedded(&mut *solver, &p);
    let c = clarabel(&p);
    let tight = clarabel_tight(&p);
    assert_solved_like_clarabel("solve 39", e.status, e.objective, &c);
    assert!(e.iterations > 17, "{} iterations", e.iterations);
    let scale = norm_inf(&tight.x).max(1.0);
    assert!(
        x_ok(&e, &c, &tight.x, scale),
        "x off by {}",
        max_diff(&e.x, &tight.x)
    );
}

/// Late iterations of hard flight solves (docs/solver.md, "Performance", parts 26 and 27):
/// three SOCPs of the 350-flight sweep, written by `flight_socp_dump`:
/// - `rlv-reference`, K = 40, thrust rate limit off, solve 62: `NumericalError` with five or
///   seven equilibration passes and the two-column refinement skip near the optimum (the
///   primal residual grows from 2e-8 to 1.9e-2 over the last four iterations);
/// - `paper-actual`, K = 50, glide slope off, solve 41: `AlmostSolved` with five passes and
///   that skip;
/// - `paper-actual`, K = 40, terminal vertical thrust off, solve 55: `AlmostSolved` after 26
///   iterations (primal residual 1.4e-8) with ten passes and that skip, the build before part
///   27; `Solved` after 20 since the constant column is refined near the optimum.
///
/// All must end `Solved` with Clarabel's objective, from the cold start.
#[test]
fn hard_flight_solves_near_the_optimum_end_solved_like_clarabel() {
    let mut solver = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    solver.set_warm_start(false);
    for name in [
        "rlv_reference_k40_no_rate_limit_solve62.cbf",
        "paper_actual_k50_no_glide_slope_solve41.cbf",
        "paper_actual_k40_no_vertical_thrust_solve55.cbf",
    ] {
        let p = fixture(name);
        let e = embedded(&mut *solver, &p);
        assert_solved_like_clarabel(name, e.status, e.objective, &clarabel(&p));
    }
}

/// The cone blocks' closed form at work inside the solver (docs/solver.md, "Robustness",
/// part 11, and "Performance", part 23), read from [`IpmSolver::numerics`]. On solve 39 of
/// the off-nominal flight (the fixture above) the late factorisations factor cone rows in
/// closed form and rescue pivots that elimination loses. With the closed form switched
/// off, no row takes it, and elimination's lost pivots are regularised instead. Both
/// solves end `Solved` with Clarabel's objective. This guards the path from the setup's
/// bitset through each factorisation's to the factor: an empty bitset, or one the
/// factorisation never receives, leaves `closed_form_rows` at 0.
#[test]
fn the_cone_blocks_closed_form_is_taken_near_the_optimum_and_can_be_switched_off() {
    let p = solve39();
    let c = clarabel(&p);
    let mut solver = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    // Both solves from the cold start (the second reuses the first's vectors).
    solver.set_warm_start(false);
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    assert_eq!(solver.numerics(), fsw::solver::Numerics::default());
    let on = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
    let with = solver.numerics();
    solver.set_cone_closed_form(false);
    let off = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
    let without = solver.numerics();
    for e in [on, off] {
        assert_eq!(e.status, SolveStatus::Solved, "{e:?}");
        assert!(rel(e.objective, c.objective) < 1e-6, "{e:?}");
    }
    // At least one factorisation per iteration, and more rows in closed form than one
    // iteration's worth of rescues.
    assert!(with.factorisations > on.iterations, "{with:?}");
    assert!(with.closed_form_rows > 100, "{with:?}");
    assert!(with.rescued_pivots > 0, "{with:?}");
    assert!(with.rescued_pivots < with.closed_form_rows, "{with:?}");
    assert_eq!(without.closed_form_rows, 0, "{without:?}");
    assert_eq!(without.rescued_pivots, 0, "{without:?}");
    assert!(
        without.regularised_pivots > with.regularised_pivots,
        "{without:?}"
    );
}

#[test]
fn random_feasible_problems_match_clarabel_and_known_optimum() {
    let mut solver = Box::new(Small::new());
    let (mut iters_e, mut iters_c, mut compared_x) = (0u64, 0u64, 0usize);
    let mut faults: Vec<String> = Vec::new();
    let mut almost: Vec<String> = Vec::new();
    for kind in 0..3u32 {
        for seed in 0..200u64 {
            let g = problems::random_kkt(1000 * u64::from(kind) + seed, kind);
            let p = &g.problem;
            let e = embedded(&mut *solver, p);
            let c = clarabel(p);
            let tag = format!("kind {kind} seed {seed} (n = {}, m = {})", p.n, p.m);
            assert_eq!(
                c.status,
                SolveStatus::Solved,
                "{tag}: clarabel {:?}",
                c.status
            );
            let scale = norm_inf(&g.x_opt).max(1.0);
            let mut fault = None;
            if e.status == SolveStatus::AlmostSolved {
                almost.push(tag.clone());
            }
            if !e.status.is_usable() {
                fault = Some(format!("{tag}: embedded {:?}", e.status));
            } else if rel(e.objective, c.objective) >= 1e-6 {
                fault = Some(format!("{tag}: {} vs {}", e.objective, c.objective));
            } else if rel(e.objective, g.objective) >= 1e-6 {
                fault = Some(format!("{tag}: {} vs known {}", e.objective, g.objective));
            } else if g.unique || max_diff(&c.x, &g.x_opt) < 1e-5 * scale {
                // Unique optimum (or Clarabel found the constructed one): compare solutions.
                compared_x += 1;
                let reference = if g.unique { &g.x_opt } else { &c.x };
                if !x_ok(&e, &c, reference, scale) {
                    fault = Some(format!(
                        "{tag}: x differs by {} from the reference (Clarabel: {})",
                        max_diff(&e.x, reference),
                        max_diff(&c.x, reference)
                    ));
                }
            }
            if let Some(f) = fault {
                faults.push(f);
            }
            iters_e += u64::from(e.iterations);
            iters_c += u64::from(c.iterations);
        }
    }
    assert!(
        faults.is_empty(),
        "{} faults:\n{}",
        faults.len(),
        faults.join("\n")
    );
    // Most instances have a unique optimum by construction; make sure the check is not vacuous.
    assert!(compared_x > 450, "only {compared_x} solutions compared");
    // `AlmostSolved` (reduced tolerances after a stall) still has to match the objective and
    // the solution above; it is tolerated on at most 2 of the 600 (measured: 0, with and
    // without part 11's closed-form cone blocks; the part 10 ordering without its narrowed
    // undo rule gave 1, kind 1 seed 112, and so does part 19's unrefined corrector, whose
    // rounding decides that knife-edge end the other way: docs/solver.md, part 19).
    assert!(almost.len() <= 2, "AlmostSolved: {almost:?}");
    println!(
        "iterations: embedded {iters_e}, clarabel {iters_c} over 600 problems; {compared_x} solutions compared; embedded AlmostSolved: {almost:?}"
    );
}

#[test]
fn infeasible_and_unbounded_are_detected() {
    let mut solver = Box::new(Small::new());
    for seed in 0..40u64 {
        let p = problems::infeasible(seed);
        let e = embedded(&mut *solver, &p);
        let c = clarabel(&p);
        assert_eq!(
            c.status,
            SolveStatus::PrimalInfeasible,
            "seed {seed}: clarabel"
        );
        assert_eq!(
            e.status,
            SolveStatus::PrimalInfeasible,
            "seed {seed}: embedded"
        );
        let p = problems::unbounded(seed);
        let e = embedded(&mut *solver, &p);
        let c = clarabel(&p);
        assert_eq!(
            c.status,
            SolveStatus::DualInfeasible,
            "seed {seed}: clarabel"
        );
        assert_eq!(
            e.status,
            SolveStatus::DualInfeasible,
            "seed {seed}: embedded"
        );
    }
}

#[test]
fn powered_descent_family_matches_clarabel() {
    let mut solver = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    for k in [10usize, 30, 50] {
        for seed in 1..=2u64 {
            // LP-objective SOCP: the optimum value is unique, the minimiser need not be.
            let p = problems::powered_descent(k, seed);
            let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
            let info = solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
            let tag = format!("K = {k}");
            assert_solved_like_clarabel(&tag, info.status, info.objective, &clarabel(&p));
            assert!(
                info.primal_residual < 1e-7,
                "K = {k}: r_prim {}",
                info.primal_residual
            );
            // With the control-effort term the minimiser is unique: compare solutions.
            let p = problems::powered_descent_qp(k, seed);
            let info = embedded(&mut *solver, &p);
            let c = clarabel(&p);
            assert_solved_like_clarabel(&format!("QP {tag}"), info.status, info.objective, &c);
            // At 1e-8 tolerances the minimiser of this family is only determined to ~1e-5
            // (Clarabel's own default-tolerance solution is up to 3.4e-5 away from its 1e-12
            // one), so solutions are compared against Clarabel run to 1e-12.
            let t = clarabel_tight(&p);
            let d = max_diff(&info.x, &t.x);
            assert!(
                x_ok(&info, &c, &t.x, norm_inf(&t.x).max(1.0)),
                "QP K = {k}: x differs by {d} at gap {:.3e} (Clarabel at 1e-8: {} at gap {:.3e})",
                info.gap,
                max_diff(&c.x, &t.x),
                c.gap
            );
            assert!(rel(info.objective, t.objective) < 1e-7, "QP K = {k}");
        }
    }
}

/// The supernodal factor (`fsw::solver::ipm::Amalgamation`; the guidance SOCPs use the scalar
/// one by the default rule, so it is forced here) on the seeded random problems and the
/// powered-descent family: the same statuses and objectives as the known optimum and as the
/// scalar factor.
#[test]
fn supernodal_factor_solves_the_random_and_powered_descent_problems() {
    use fsw::solver::ipm::Amalgamation;
    let forced = Amalgamation {
        min_flop_width: 0.0,
        ..Amalgamation::DEFAULT
    };
    let mut sn = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    let mut sc = Box::new(IpmSolver::<{ 1 << 17 }, { 1 << 17 }>::new());
    let mut faults: Vec<String> = Vec::new();
    let mut widths = (0usize, 0usize);
    let mut run = |p: &OwnedProblem, known: Option<f64>, tag: String| {
        let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        sn.set_amalgamation(forced);
        let e = sn.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
        assert!(sn.requirement().supernodal, "{tag}");
        widths.0 += sn.supernode_widths().sum::<usize>();
        widths.1 += sn.requirement().supernodes;
        let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        let r = sc.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
        let want = known.unwrap_or(r.objective);
        if e.status != SolveStatus::Solved || r.status != SolveStatus::Solved {
            faults.push(format!("{tag}: {:?} (scalar {:?})", e.status, r.status));
        } else if rel(e.objective, want) >= 1e-6 || rel(e.objective, r.objective) >= 1e-6 {
            faults.push(format!(
                "{tag}: {} vs {want} (scalar {})",
                e.objective, r.objective
            ));
        }
    };
    for kind in 0..3u32 {
        for seed in 0..100u64 {
            let g = problems::random_kkt(1000 * u64::from(kind) + seed, kind);
            run(
                &g.problem,
                Some(g.objective),
                format!("kind {kind} seed {seed}"),
            );
        }
    }
    for k in [10usize, 30] {
        run(
            &problems::powered_descent(k, 1),
            None,
            format!("PD K = {k}"),
        );
        run(
            &problems::powered_descent_qp(k, 1),
            None,
            format!("PD QP K = {k}"),
        );
    }
    assert!(
        faults.is_empty(),
        "{} faults:\n{}",
        faults.len(),
        faults.join("\n")
    );
    println!(
        "supernodal: {} columns in {} supernodes over the 304 problems",
        widths.0, widths.1
    );
}

/// SOCPs with dense blocks: the default rule picks the supernodal factor by itself, and the
/// result matches Clarabel and the scalar factor.
#[test]
fn dense_block_socps_take_the_supernodal_factor_and_match_clarabel() {
    for (seed, n, cones, q) in [
        (1u64, 60usize, 8usize, 20usize),
        (2, 40, 4, 30),
        (3, 80, 6, 12),
    ] {
        let p = problems::dense_socp(seed, n, cones, q);
        let tag = format!("seed {seed}, n = {n}, {cones} × SOC({q})");
        let both = solved_by_both_factors(&p);
        let [(true, sn, f_sn), (false, _, f_scalar)] = both.as_slice() else {
            panic!("{tag}: {both:?}");
        };
        assert!(
            sn.sn_flop_width >= 16 && sn.max_supernode >= n / 2,
            "{tag}: {sn:?}"
        );
        assert!(rel(*f_sn, *f_scalar) < 1e-6, "{tag}");
    }
}

/// Solves `p` with the supernodal factor and with the scalar one (the default rule, then a
/// rule that takes no supernodes), asserts that each ends `Solved` like Clarabel (objective
/// to 1e-6, primal residual below 1e-7) and returns, per factor, whether it is the
/// supernodal one, the solver's sizes and the objective, for the caller's own checks.
fn solved_by_both_factors(p: &OwnedProblem) -> Vec<(bool, Requirement, f64)> {
    use fsw::solver::ipm::Amalgamation;
    let c = clarabel(p);
    assert_eq!(c.status, SolveStatus::Solved);
    let scalar_only = Amalgamation {
        min_flop_width: f64::INFINITY,
        ..Amalgamation::DEFAULT
    };
    [(Amalgamation::DEFAULT, true), (scalar_only, false)]
        .into_iter()
        .map(|(rule, supernodal)| {
            let mut e = Box::new(IpmSolver::<{ 1 << 19 }, { 1 << 19 }>::new());
            e.set_amalgamation(rule);
            let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
            let i = e.solve(&p.view(), &mut x, &mut s, &mut z).unwrap();
            let req = e.requirement();
            let tag = format!("supernodal {supernodal}: {req:?}");
            assert_eq!(req.supernodal, supernodal, "{tag}");
            assert_eq!(i.status, SolveStatus::Solved, "{tag}");
            assert!(
                rel(i.objective, c.objective) < 1e-6,
                "{tag}: {} vs {}",
                i.objective,
                c.objective
            );
            assert!(i.primal_residual < 1e-7, "{tag}");
            println!(
                "nnz_kkt {}, nnz_l {}, supernodal {supernodal}: {} iterations, objective {} (Clarabel {})",
                req.nnz_kkt, req.nnz_l, i.iterations, i.objective, c.objective
            );
            (supernodal, req, i.objective)
        })
        .collect()
}

/// More stored KKT entries than 16 bits count (the solver's row indices and ordering are
/// 16-bit, its KKT pattern 32-bit and its value maps 32-bit for such a problem, so only
/// `n + m` is limited): a dense-block SOCP with about 70 000 entries in `A` is solved by
/// both factors, and matches Clarabel.
#[test]
fn a_problem_with_more_kkt_entries_than_sixteen_bits_count_is_solved_by_both_factors() {
    use fsw::solver::ipm::MAX_SIZE;
    let p = problems::dense_socp(4, 240, 8, 60);
    for (supernodal, req, _) in solved_by_both_factors(&p) {
        let tag = format!("supernodal {supernodal}: {req:?}");
        assert!(req.nnz_kkt > MAX_SIZE && p.n + p.m < MAX_SIZE, "{tag}");
        assert!(!req.narrow_maps, "{tag}");
    }
}

/// The value maps (where each KKT value goes) are 16-bit when every position fits. The
/// scalar factor's positions reach `nnz(L) + n + m`, known only after the symbolic
/// factorisation: this dense-block SOCP has 52 526 KKT entries (the maps start 16-bit) but
/// 128 633 entries in `L`, so the setup runs again with 32-bit maps, and the problem is solved
/// like Clarabel. The supernodal factor's positions point into the KKT values, so its maps
/// stay 16-bit on the same problem.
#[test]
fn a_factor_too_large_for_sixteen_bit_value_maps_is_set_up_again_with_wide_maps() {
    use fsw::solver::ipm::maps_fit_u16;
    let p = problems::dense_socp(4, 240, 8, 40);
    let dim = p.n + p.m;
    for (supernodal, req, _) in solved_by_both_factors(&p) {
        let tag = format!("supernodal {supernodal}: {req:?}");
        assert!(req.nnz_kkt <= usize::from(u16::MAX), "{tag}");
        if supernodal {
            assert!(req.narrow_maps, "{tag}");
        } else {
            assert!(req.nnz_l + dim > usize::from(u16::MAX), "{tag}");
            assert!(!req.narrow_maps, "{tag}");
        }
        assert_eq!(
            req.narrow_maps,
            maps_fit_u16(dim, req.nnz_kkt, req.nnz_l, supernodal),
            "{tag}"
        );
    }
}
