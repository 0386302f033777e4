//! # rlv tools
//!
//! Builders of the data the flight software and the plant consume. The `tools` binary is a
//! thin command-line layer over this library.
//!
//! - [`aero`]: the aerodynamic database from a modified-Newtonian surface-panel method
//!   (the paper's S/HABP method), LaWGS geometry, plots (`tools aerodb`, `tools lawgs`,
//!   `tools aeroplot`).
//! - [`atmosphere`]: `tools atmosphere`, US76 at one altitude.
//! - [`gains`]: `tools gains`, the gain-scheduled pitch/yaw PID design with margins.
//! - [`socp`]: `tools socp`, CBF conic problems solved by the embedded solver and Clarabel.
//! - [`target_profile`]: `tools target-profile`, the instructions a flight target executes
//!   per function and per guidance call, from QEMU's execution log (`xtarget/profile.sh`).

pub mod aero;
pub mod atmosphere;
pub mod gains;
pub mod socp;
pub mod target_profile;
