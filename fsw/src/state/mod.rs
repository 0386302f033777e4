//! State handling: sensor frame validation, the current state estimate, and its
//! propagation with the onboard dynamics model.
//!
//! - [`StateHandler::accept`] takes a decoded `Sensors` message and keeps it only when every
//!   rule holds (newer sequence and time, not from the future, finite, in physical ranges:
//!   see [`SensorReject`] and `docs/fdir.md`). A rejection is a value, counted per reason.
//! - The estimate keeps its measurement time, so its age at `now_us` is known; staleness
//!   beyond the configured number of control periods is a fault for the mode layer.
//! - [`propagate`] integrates the onboard 3-DoF model (gravity, Eq. 1 mass flow, drag of
//!   the onboard drag model with the onboard atmosphere [`crate::atmos`]) with fixed-step
//!   RK4, and the attitude with constant body rate: for guidance latency and dropouts.
//!
//! Quaternions follow the paper's Eq. 3: scalar-last, `q_bi` maps inertial coordinates into
//! body coordinates with `A(q) = (q4² - |q|²) I + 2 q qᵀ - 2 q4 [q×]` ([`dcm_bi`]).

mod handler;
mod propagate;
pub mod vec;

pub use handler::{Estimate, SensorLimits, SensorReject, StateHandler};
pub use propagate::{OnboardModel, propagate, propagate_attitude};
pub use vec::dcm_bi;
