//! Powered-descent guidance by successive convexification (SCvx), after Szmuk et al.
//!
//! From the current state (mass, position, velocity) the planner computes a fuel-optimal
//! (or time-optimal) free-final-time 3-DoF trajectory to the target with the paper's
//! spherical drag model, thrust bounds, pointing, glide-slope, dry-mass and thrust-rate
//! constraints, as a sequence of second-order cone programs solved through any
//! [`crate::solver::ConicSolver`]. The result is a [`crate::traj::Trajectory`] that control
//! interpolates. Everything lives in fixed buffers inside [`Scvx`] (no heap, no std).
//!
//! Use:
//!
//! ```ignore
//! let mut planner = Scvx::new(GuidanceSettings::paper_default());   // large: box it or use a static
//! let report = planner.plan(&state, &mut solver, &mut trajectory);  // TrajectoryPlanner
//! if !report.converged { /* keep flying the previous trajectory */ }
//! ```
//!
//! Modules, bottom-up:
//! - [`crate::atmos`] (shared with state propagation and control): the onboard US76
//!   atmosphere (independent of the plant's) with derivatives.
//! - [`model`]: dynamics, Jacobians, drag-coefficient models and nondimensional scaling.
//! - [`discretize`]: exact first-order-hold discretisation by RK4 of the sensitivities.
//! - [`socp`]: the fixed-pattern conic problem storage.
//! - [`scvx`]: the SCvx algorithm and the [`crate::traj::TrajectoryPlanner`] implementation.
//! - [`check`]: constraint-violation measurement and re-integration of a plan.
//! - [`settings`]: the `Copy` settings struct with `validate()`.
//!
//! The formulation, parameter choices and measured results are documented in
//! `docs/guidance.md`.

// Matrix and vector code follows the printed formulation with index loops.
#![allow(clippy::needless_range_loop)]

pub mod bind;
pub mod check;
pub mod discretize;
pub mod model;
pub mod scvx;
pub mod settings;
pub mod socp;

#[cfg(all(test, feature = "clarabel"))]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::approx_constant,
    clippy::field_reassign_with_default
)]
mod tests;

pub use check::{Violations, reintegrate, violations};
pub use model::DragModel;
pub use scvx::{CallStats, GuidanceStatus, IterationRecord, Scvx};
pub use settings::{CAeroMode, CdTable, GuidanceSettings, Objective, SettingsError, WindTable};
