//! The base setups a campaign disperses: a scenario (the built-in default scenario of
//! `sil fly`, or a scenario file) in one of two guidance-and-control modes.
//!
//! - `default`: this project's design: SCvx guidance with the aerodynamic cone, translational
//!   tracking loop on; with the built-in scenario, the Newtonian database as the truth with
//!   `x_CP` fixed at 6.9 m.
//! - `paper`: the same scenario with the paper's control choices: no translational tracking
//!   loop ("paper mode") and guidance every 10 s (the `--set` overrides
//!   [`PAPER_OVERRIDES`], applied before the user's own `--set`).
//!
//! A scenario file is parsed exactly as `sil fly --scenario FILE --set KEY=VALUE` parses it
//! ([`crate::scenario::Scenario::load`]); its `[dispersions]` table gives the campaign's
//! dispersion ranges. [`with_database`] switches the plant to another aero database with
//! `C_D`, `C_L` and `x_CP` all interpolated (the paper's campaigns interpolate all three).

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use fsw::guidance::GuidanceSettings;

use super::disperse::DispersionConfig;
use crate::flight::FlightSetup;
use crate::scenario::Scenario;

/// The `--set` overrides of the `paper` mode.
pub const PAPER_OVERRIDES: [&str; 2] = ["fsw.tracking=false", "guidance.update_period_s=10"];

/// A base ready to disperse: the flight setup, the planner's build-time settings and the
/// scenario's dispersion ranges.
#[derive(Clone, Debug)]
pub struct Base {
    /// The undispersed flight.
    pub setup: FlightSetup,
    /// SCvx settings the planner is built with (from the scenario's `[guidance]`).
    pub guidance: GuidanceSettings,
    /// The scenario's `[dispersions]` table (defaults when it has none).
    pub dispersions: DispersionConfig,
    /// `guidance.wind_forecast`: each run's planner gets that run's (dispersed) mean wind
    /// profile as its forecast, a perfect sounding; gusts and turbulence stay unknown.
    pub wind_forecast: bool,
    /// The flight software's conic solver in every run.
    pub solver: crate::fly_cmd::SolverChoice,
}

/// Builds the base in `mode` (`default` or `paper`) from the scenario file `scenario` (the
/// built-in default scenario when `None`) with the `--set` overrides `sets`.
pub fn build(mode: &str, scenario: Option<&Path>, sets: &[String]) -> anyhow::Result<Base> {
    let mut all: Vec<String> = match mode {
        "default" => Vec::new(),
        "paper" => PAPER_OVERRIDES.iter().map(|s| (*s).to_string()).collect(),
        other => anyhow::bail!("unknown base setup `{other}`: expected `default` or `paper`"),
    };
    all.extend(sets.iter().cloned());
    let sc = match scenario {
        Some(path) => Scenario::load(path, &all)?,
        None => Scenario::parse("", "built-in default scenario", &all)?,
    };
    let flight = crate::setup::from_scenario(&sc)?;
    let mut setup = flight.setup;
    if scenario.is_none() {
        setup.name = mode.into();
    }
    Ok(Base {
        setup,
        guidance: flight.guidance,
        dispersions: sc.dispersions,
        wind_forecast: sc.guidance.wind_forecast,
        solver: sc.guidance.solver,
    })
}

/// This project's design: the built-in default scenario of `sil fly` (see the module doc).
pub fn default_setup() -> anyhow::Result<FlightSetup> {
    Ok(build("default", None, &[])?.setup)
}

/// The paper's guidance and control choices: the built-in scenario with the translational
/// tracking loop off and guidance every 10 s (see the module doc).
pub fn paper_setup() -> anyhow::Result<FlightSetup> {
    Ok(build("paper", None, &[])?.setup)
}

/// The built-in base named `name` (`default` or `paper`).
pub fn by_name(name: &str) -> anyhow::Result<FlightSetup> {
    Ok(build(name, None, &[])?.setup)
}

/// Switches the plant of `setup` to the aero database at `path` (`C_D`, `C_L` and `x_CP`
/// interpolated), loaded once and shared by every run.
pub fn with_database(mut setup: FlightSetup, path: &Path) -> anyhow::Result<FlightSetup> {
    let db = plant::AeroDatabase::load(path)
        .with_context(|| format!("loading the aero database {}", path.display()))?;
    setup.plant.aero.mode = plant::AeroMode::Database;
    setup.plant.aero.xcp = plant::XcpMode::Database;
    setup.plant.aero.database_path = None;
    setup.database = Some(Arc::new(db));
    Ok(setup)
}
