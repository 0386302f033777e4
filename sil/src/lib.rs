//! # rlv software-in-the-loop harness (`sil`)
//!
//! Wires the flight software (`fsw`) to the truth model (`plant`) through the bus only, and
//! runs flights, Monte-Carlo campaigns and reports. The `sil` binary is a thin command-line
//! layer over this library so that `tests/` can drive everything in-process.
//!
//! - [`link`]: the byte-pipe link model (bit rate, latency, seeded faults).
//! - [`budget_cmd`]: `sil budget`, memory (gated) and timing (reported) budgets.
//! - [`busdecode`]: `sil bus decode`, captured byte streams back into frames.
//! - [`busreplay`]: `sil bus replay`, a recorded bus trace fed to a fresh flight software,
//!   which must emit the recorded downlink byte for byte.
//! - [`cases_cmd`]: `sil cases`, the paper's cases side by side.
//! - [`fly_cmd`]: `sil fly`, a scenario flown with its outputs.
//! - [`ground`]: the harness end of the bus (configuration upload, commands, sensors).
//! - [`flight`]: one closed-loop flight through the bus, its records and summary.
//! - [`scenario`]: scenario files (TOML, defaults, range checks, `--set`).
//! - [`guide`]: `sil guide`, one open-loop guidance solve.
//! - [`setup`]: the flight configuration derived from the nominal vehicle.
//! - [`report`]: a flight's output files (summary, telemetry CSV, figures) and comparisons.
//! - [`mc`]: Monte-Carlo campaigns (`sil mc`): dispersions, parallel runner, shards, reports.
//! - [`perturb`]: the numerical-sensitivity probe (SOCP costs perturbed far below tolerance).

pub mod budget_cmd;
pub mod busdecode;
pub mod busreplay;
pub mod cases_cmd;
pub mod flight;
pub mod fly_cmd;
pub mod ground;
pub mod guide;
pub mod link;
pub mod mc;
pub mod perturb;
pub mod report;
pub mod scenario;
pub mod setup;
