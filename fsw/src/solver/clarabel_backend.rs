//! [`ConicSolver`] backed by Clarabel (std, heap). Harness and test-oracle use only.

use std::vec::Vec;

use clarabel::algebra as ca;
use clarabel::solver as cs;
use clarabel::solver::IPSolver;

use super::{
    Cone, ConicProblem, ConicSolver, ProblemError, SolveInfo, SolveStatus, SolverSettings,
};

/// Clarabel with the project's tolerances; a fresh Clarabel solver per call.
///
/// Presolve and zero-dropping are disabled so that the problem Clarabel sees has exactly the
/// rows and sparsity the caller wrote (the research notes' pitfall with parametric updates).
#[derive(Clone, Debug, Default)]
pub struct ClarabelSolver {
    /// Tolerances and limits.
    pub settings: SolverSettings,
}

impl ClarabelSolver {
    /// A backend with the given settings.
    pub fn new(settings: SolverSettings) -> Self {
        Self { settings }
    }
}

fn to_csc(m: &super::CscMatrix<'_>) -> ca::CscMatrix<f64> {
    ca::CscMatrix::new(
        m.m,
        m.n,
        m.colptr.to_vec(),
        m.rowval.to_vec(),
        m.nzval.to_vec(),
    )
}

/// The cone list in Clarabel's types.
pub fn clarabel_cones(cones: &[Cone]) -> Vec<cs::SupportedConeT<f64>> {
    cones
        .iter()
        .map(|c| match *c {
            Cone::Zero(d) => cs::ZeroConeT(d),
            Cone::Nonnegative(d) => cs::NonnegativeConeT(d),
            Cone::SecondOrder(d) => cs::SecondOrderConeT(d),
        })
        .collect()
}

/// Clarabel settings with the project's tolerances; presolve and zero-dropping off so the
/// problem keeps exactly the caller's rows and sparsity (needed for parametric updates).
pub fn clarabel_settings(st: &SolverSettings) -> Result<cs::DefaultSettings<f64>, ProblemError> {
    cs::DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(st.max_iter)
        .tol_gap_abs(st.tol_gap_abs)
        .tol_gap_rel(st.tol_gap_rel)
        .tol_feas(st.tol_feas)
        .tol_infeas_abs(st.tol_infeas_abs)
        .tol_infeas_rel(st.tol_infeas_rel)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_threads(1)
        .build()
        .map_err(|_| ProblemError::Backend)
}

fn map_status(status: cs::SolverStatus) -> SolveStatus {
    use cs::SolverStatus as S;
    match status {
        S::Solved => SolveStatus::Solved,
        S::AlmostSolved => SolveStatus::AlmostSolved,
        S::PrimalInfeasible | S::AlmostPrimalInfeasible => SolveStatus::PrimalInfeasible,
        S::DualInfeasible | S::AlmostDualInfeasible => SolveStatus::DualInfeasible,
        S::MaxIterations | S::MaxTime => SolveStatus::MaxIterations,
        _ => SolveStatus::NumericalError,
    }
}

/// A new Clarabel solver for `problem` (validated by the caller).
fn clarabel_new(
    problem: &ConicProblem<'_>,
    settings: &SolverSettings,
) -> Result<cs::DefaultSolver<f64>, ProblemError> {
    let n = problem.n();
    let p = match &problem.p {
        Some(p) => to_csc(p),
        None => ca::CscMatrix::zeros((n, n)),
    };
    let a = to_csc(&problem.a);
    let cones = clarabel_cones(problem.cones);
    let settings = clarabel_settings(settings)?;
    cs::DefaultSolver::new(&p, problem.c, &a, problem.b, &cones, settings)
        .map_err(|_| ProblemError::Backend)
}

/// Refuses output slices whose lengths are not the problem's.
fn check_outputs(
    problem: &ConicProblem<'_>,
    x: &[f64],
    s: &[f64],
    z: &[f64],
) -> Result<(), ProblemError> {
    let (m, n) = (problem.m(), problem.n());
    if x.len() != n || s.len() != m || z.len() != m {
        return Err(ProblemError::OutputLength);
    }
    Ok(())
}

impl ConicSolver for ClarabelSolver {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        problem.validate()?;
        check_outputs(problem, x, s, z)?;
        let mut solver = clarabel_new(problem, &self.settings)?;
        solver.solve();
        Ok(clarabel_solution(&solver.solution, x, s, z))
    }
}

/// Clarabel used as a parametric solver: the first problem of a sparsity pattern is set up
/// (`DefaultSolver::new`: equilibration, ordering, symbolic factorisation); every later
/// problem with the same pattern (`A`, `P`, cones) only overwrites the data
/// (`update_data`) before solving, as Clarabel's documentation recommends for a sequence of
/// problems such as the SOCPs of one guidance call. The equilibration is then the first
/// problem's, so results may differ from [`ClarabelSolver`]'s in the last digits.
///
/// Harness and measurement use only (the `sil budget` solver comparison); the test oracle
/// stays [`ClarabelSolver`].
#[derive(Default)]
pub struct ClarabelParametric {
    /// Tolerances and limits.
    pub settings: SolverSettings,
    solver: Option<cs::DefaultSolver<f64>>,
    pattern: Pattern,
}

/// What must match for Clarabel to take a data update: sizes, the patterns of `A` and `P`,
/// the cones.
#[derive(Default)]
struct Pattern {
    n: usize,
    m: usize,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    p: Option<(Vec<usize>, Vec<usize>)>,
    cones: Vec<Cone>,
}

impl Pattern {
    fn of(problem: &ConicProblem<'_>) -> Self {
        Self {
            n: problem.n(),
            m: problem.m(),
            a_colptr: problem.a.colptr.to_vec(),
            a_rowval: problem.a.rowval.to_vec(),
            p: problem
                .p
                .as_ref()
                .map(|p| (p.colptr.to_vec(), p.rowval.to_vec())),
            cones: problem.cones.to_vec(),
        }
    }

    /// Whether `problem` has this pattern (compared in place, nothing copied).
    fn matches(&self, problem: &ConicProblem<'_>) -> bool {
        let p = problem.p.as_ref().map(|p| (p.colptr, p.rowval));
        let kept = self.p.as_ref().map(|(c, r)| (c.as_slice(), r.as_slice()));
        self.n == problem.n()
            && self.m == problem.m()
            && self.a_colptr == problem.a.colptr
            && self.a_rowval == problem.a.rowval
            && p == kept
            && self.cones == problem.cones
    }
}

impl ClarabelParametric {
    /// A backend with the given settings.
    pub fn new(settings: SolverSettings) -> Self {
        Self {
            settings,
            ..Self::default()
        }
    }

    /// Makes the solver ready for `problem`: a data update when its pattern is the last
    /// problem's, else a new setup. Returns `true` when it set up.
    pub fn setup(&mut self, problem: &ConicProblem<'_>) -> Result<bool, ProblemError> {
        problem.validate()?;
        let same = self.pattern.matches(problem);
        if let Some(solver) = self.solver.as_mut().filter(|_| same) {
            let q = problem.c.to_vec();
            let b = problem.b.to_vec();
            let a = problem.a.nzval.to_vec();
            // An empty vector leaves `P` as it is (none, or the pattern's only entries).
            let p = problem.p.as_ref().map_or(Vec::new(), |p| p.nzval.to_vec());
            solver
                .update_data(&p, &q, &a, &b)
                .map_err(|_| ProblemError::Backend)?;
            return Ok(false);
        }
        self.solver = Some(clarabel_new(problem, &self.settings)?);
        self.pattern = Pattern::of(problem);
        Ok(true)
    }
}

impl ConicSolver for ClarabelParametric {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        self.setup(problem)?;
        check_outputs(problem, x, s, z)?;
        let solver = self.solver.as_mut().ok_or(ProblemError::Backend)?;
        solver.solve();
        Ok(clarabel_solution(&solver.solution, x, s, z))
    }
}

/// Copies a Clarabel solution into `x`, `s`, `z` (lengths already checked) and reports it.
pub fn clarabel_solution(
    sol: &cs::DefaultSolution<f64>,
    x: &mut [f64],
    s: &mut [f64],
    z: &mut [f64],
) -> SolveInfo {
    x.copy_from_slice(&sol.x);
    s.copy_from_slice(&sol.s);
    z.copy_from_slice(&sol.z);
    SolveInfo {
        status: map_status(sol.status),
        iterations: sol.iterations,
        objective: sol.obj_val,
        primal_residual: sol.r_prim,
        dual_residual: sol.r_dual,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::CscMatrix;

    /// min x + y  s.t.  ‖(x, y)‖ ≤ 1 via SOC: s = [1; -x; -y]... optimum at x = y = -1/√2.
    #[test]
    fn small_socp_matches_analytic_optimum() {
        // Rows: s0 = 1 (b = 1, no x), s1 = -x... written as A x + s = b with A = [0 0; 1 0; 0 1].
        let colptr = [0usize, 1, 2];
        let rowval = [1usize, 2];
        let nzval = [1.0, 1.0];
        let a = CscMatrix {
            m: 3,
            n: 2,
            colptr: &colptr,
            rowval: &rowval,
            nzval: &nzval,
        };
        let c = [1.0, 1.0];
        let b = [1.0, 0.0, 0.0];
        let problem = ConicProblem {
            p: None,
            c: &c,
            a,
            b: &b,
            cones: &[Cone::SecondOrder(3)],
        };
        let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
        let info = ClarabelSolver::default()
            .solve(&problem, &mut x, &mut s, &mut z)
            .unwrap();
        assert_eq!(info.status, SolveStatus::Solved);
        let expect = -core::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (x[0] - expect).abs() < 1e-7 && (x[1] - expect).abs() < 1e-7,
            "{x:?}"
        );
        assert!((info.objective + core::f64::consts::SQRT_2).abs() < 1e-7);
    }

    /// min x + y  s.t.  ‖(αx, αy)‖ ≤ r: optimum x = y = −r/(α√2), objective −r√2/α. A new
    /// `(α, r)` with the same pattern is a data update; a new cone list is a new setup.
    #[test]
    fn parametric_updates_data_and_sets_up_again_on_a_new_pattern() {
        // min x + y with rows 1 and 2 holding a·x and a·y (row 0 has no entry).
        fn problem<'a>(a: &'a [f64; 2], b: &'a [f64; 3], cones: &'a [Cone]) -> ConicProblem<'a> {
            ConicProblem {
                p: None,
                c: &[1.0, 1.0],
                a: CscMatrix {
                    m: 3,
                    n: 2,
                    colptr: &[0, 1, 2],
                    rowval: &[1, 2],
                    nzval: a,
                },
                b,
                cones,
            }
        }
        let mut solver = ClarabelParametric::default();
        for (alpha, r, fresh) in [(1.0, 1.0, true), (0.5, 2.0, false), (4.0, 3.0, false)] {
            let (nzval, b) = ([alpha, alpha], [r, 0.0, 0.0]);
            let problem = problem(&nzval, &b, &[Cone::SecondOrder(3)]);
            assert_eq!(solver.setup(&problem).unwrap(), fresh, "α = {alpha}");
            let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
            let info = solver.solve(&problem, &mut x, &mut s, &mut z).unwrap();
            assert_eq!(info.status, SolveStatus::Solved);
            let expect = -r * core::f64::consts::SQRT_2 / alpha;
            assert!(
                (info.objective - expect).abs() < 1e-7 * expect.abs(),
                "α = {alpha}"
            );
            assert!((x[0] - expect / 2.0).abs() < 1e-7 * expect.abs(), "{x:?}");
        }
        // The same rows as one zero cone and two orthant rows: another pattern, a new setup.
        // x ≥ −1, y ≥ −2 (rows 1 and 2: −x + s₁ = 1, −y + s₂ = 2; row 0 reads 0 = 0).
        let (nzval, b) = ([-1.0, -1.0], [0.0, 1.0, 2.0]);
        let problem = problem(&nzval, &b, &[Cone::Zero(1), Cone::Nonnegative(2)]);
        assert!(solver.setup(&problem).unwrap());
        let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
        let info = solver.solve(&problem, &mut x, &mut s, &mut z).unwrap();
        assert_eq!(info.status, SolveStatus::Solved);
        assert!((info.objective + 3.0).abs() < 1e-7, "{}", info.objective);
    }
}
