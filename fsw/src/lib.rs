//! # rlv flight software (`fsw`)
//!
//! The on-board software of the rlv reusable booster: everything that would fly. It is
//! `#![no_std]`, uses no allocator, forbids `unsafe`, never panics on flight data and is
//! deterministic: the same inputs give bit-identical outputs on the host and on embedded
//! targets (`thumbv7em-none-eabihf`, `riscv32imac-unknown-none-elf`), because all float math
//! goes through `libm` (nalgebra with `libm-force`).
//!
//! The software talks to the outside world only through bytes on the avionics bus. The
//! harness (`sil`) or real avionics feed received bytes in and drain downlink bytes out.
//!
//! ## Layers (one folder per layer, top-down)
//!
//! - [`bus`]: the interface control document in code: message catalogue, the
//!   `COBS(postcard(message) ++ CRC-32C) 0x00` framing, a streaming decoder that never panics,
//!   and link statistics.
//! - [`solver`]: the conic problem description shared by every SOCP backend, and the
//!   [`solver::ConicSolver`] trait.
//! - [`guidance`]: SCvx powered-descent guidance (drag model, exact
//!   discretisation, fixed-pattern SOCP assembly) implementing [`traj::TrajectoryPlanner`].
//! - [`atmos`]: the one onboard atmosphere (US76 with altitude derivatives) for guidance,
//!   state propagation and control.
//! - [`traj`]: the guidance-to-control contract (trajectory table, planner trait).
//! - [`config`]: every capacity and rate as a named `const`.
//! - [`cfg`](mod@cfg): the flight configuration (parameter table, defaults, validation, hashing,
//!   chunked upload over the bus).
//! - [`state`]: sensor frame validation, the state estimate, onboard propagation.
//! - [`mode`]: the flight mode machine and FDIR (faults, guards).
//! - [`control`]: gain-scheduled PID attitude control and TVC commands.
//! - [`exec`]: the fixed-rate executive (rate groups, execution times, cycle slips).
//! - [`FlightSoftware`] (module [`fsw`]): the object that ties them together, with its two
//!   entry points `receive(bytes)` and `step(now_us, cycles)` and the downlink queue.
//! - [`replay`]: bus traces (a flight's inputs and outputs, step by step) and the replay that
//!   checks a build, on the host or on a target, emits the same bytes.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod atmos;
pub mod bus;
pub mod cfg;
pub mod config;
pub mod control;
pub mod exec;
pub mod fsw;
pub mod guidance;
pub mod mode;
pub mod replay;
pub mod solver;
pub mod state;
pub mod traj;

pub use fsw::FlightSoftware;
