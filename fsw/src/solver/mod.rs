//! Second-order cone programming for guidance.
//!
//! Every backend solves the same problem, written as in Clarabel's documentation:
//!
//! ```text
//! minimise    ½ xᵀ P x + cᵀ x
//! subject to  A x + s = b,   s ∈ K
//! K = {0}^z × ℝ₊^l × SOC(q₁) × … × SOC(q_k)
//! ```
//!
//! `A` is stored column-compressed ([`CscMatrix`]), `P` (optional) as its upper triangle in
//! the same layout, and `K` as a list of [`Cone`]s in row order. A backend implements
//! [`ConicSolver`]; the outcome of a solve is a [`SolveStatus`] value inside [`SolveInfo`],
//! never a panic. Malformed problems are refused with a [`ProblemError`] before any work.
//!
//! Backends:
//! - [`IpmSolver`] (always available, `no_std`, no heap): the flight solver, an
//!   interior-point method with all memory in fixed arrays; see [`ipm`].
//! - `clarabel` (feature `clarabel`, std): the Clarabel interior-point solver, used by the
//!   harness and as the reference in tests.

pub mod ipm;
mod problem;
pub use ipm::{IpmSolver, Numerics, Requirement};
pub use problem::{Cone, ConicProblem, CscMatrix, Matrix, ProblemError};

#[cfg(feature = "clarabel")]
mod clarabel_backend;
#[cfg(feature = "clarabel")]
pub use clarabel_backend::{
    ClarabelParametric, ClarabelSolver, clarabel_cones, clarabel_settings, clarabel_solution,
};

/// Outcome of one conic solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SolveStatus {
    /// Converged to the requested tolerances.
    Solved,
    /// Converged to the reduced (looser) tolerances only.
    AlmostSolved,
    /// A certificate of primal infeasibility was found.
    PrimalInfeasible,
    /// A certificate of dual infeasibility (unboundedness) was found.
    DualInfeasible,
    /// The iteration limit was reached first.
    MaxIterations,
    /// The solver could not make progress (factorisation failure, non-finite iterate).
    NumericalError,
}

impl SolveStatus {
    /// `true` for [`SolveStatus::Solved`] and [`SolveStatus::AlmostSolved`].
    pub const fn is_usable(self) -> bool {
        matches!(self, SolveStatus::Solved | SolveStatus::AlmostSolved)
    }
}

/// Stopping tolerances and limits, defined as Clarabel defines them so results compare.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Iteration cap.
    pub max_iter: u32,
    /// Absolute duality-gap tolerance.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance.
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility tolerance (relative to the data norms).
    pub tol_feas: f64,
    /// Infeasibility certificate tolerance (absolute).
    pub tol_infeas_abs: f64,
    /// Infeasibility certificate tolerance (relative).
    pub tol_infeas_rel: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            tol_infeas_abs: 1e-8,
            tol_infeas_rel: 1e-8,
        }
    }
}

/// What a solve reports besides the solution vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveInfo {
    /// Outcome.
    pub status: SolveStatus,
    /// Interior-point iterations taken.
    pub iterations: u32,
    /// Primal objective ½xᵀPx + cᵀx at the returned point.
    pub objective: f64,
    /// Primal residual ‖Ax + s − b‖∞ at the returned point.
    pub primal_residual: f64,
    /// Dual residual ‖Px + Aᵀz + c‖∞ at the returned point.
    pub dual_residual: f64,
}

/// A conic solver backend.
///
/// `x` (length `n`), `s` and `z` (length `m`) receive the primal solution, the slacks and
/// the dual variables. Their contents are meaningful only when the returned status
/// [`SolveStatus::is_usable`].
///
/// On entry they may hold a starting point, which a backend may use or ignore: the
/// embedded solver tries it ([`IpmSolver::set_warm_start`], on by default, taken only when
/// it is close to dual feasible), Clarabel ignores it. A caller that re-solves a problem
/// with the vectors of an earlier solve therefore starts from that solve's answer; one that
/// wants a solve independent of them passes a zero `z` (never taken) or switches the warm
/// start off.
pub trait ConicSolver {
    /// Solves `problem`. Returns `Err` only when the problem description itself is invalid
    /// (dimensions, cone sizes, non-finite data) or does not fit the backend's workspace.
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError>;
}
