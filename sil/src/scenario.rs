//! Scenario files (TOML): the flight's initial state, target, vehicle and guidance settings.
//!
//! Every key has a default (the paper's nominal case, Tab. 4 and Tab. 5, with this project's
//! engine from `docs/guidance.md`), unknown keys are errors, and every value is range-checked.
//! Errors name the file, the key and its line. The schema is documented in
//! `docs/scenario.md`; this is its first version (initial state, target, vehicle, `sim.seed`
//! and `[guidance]`), which the flight harness extends.
//!
//! ```toml
//! name = "paper-nominal"
//! [initial]
//! position_m = [25000.0, -20000.0, 0.0]
//! velocity_mps = [-850.0, 1200.0, 0.0]
//! mass_kg = 12000.0
//! [target]
//! position_m = [0.0, 0.0, 0.0]
//! velocity_mps = [-5.0, 0.0, 0.0]
//! [vehicle]
//! dry_mass_kg = 2750.0
//! [guidance]
//! c_aero = "mach_switched"
//! ```
//!
//! `--set key=value` overrides use the same dotted names (`--set initial.mass_kg=11500`).

use std::fmt;
use std::path::Path;

use fsw::guidance::{CAeroMode, CdTable, GuidanceSettings, Objective, WindTable};
use fsw::traj::PlannerState;
use serde::Deserialize;

/// A validated scenario.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Scenario name (used in summaries).
    pub name: String,
    /// Initial state.
    pub initial: Initial,
    /// Landing target.
    pub target: Target,
    /// Vehicle and engine.
    pub vehicle: Vehicle,
    /// Simulation settings of the flight harness (`sim.seed` seeds every random stream).
    pub sim: crate::flight::SimConfig,
    /// Guidance settings.
    pub guidance: Guidance,
    /// The truth model (`[plant]`; its `initial` state comes from `[initial]`).
    pub plant: plant::PlantConfig,
    /// The two bus directions (`[link.uplink]`, `[link.downlink]`).
    pub link: LinkPair,
    /// Flight-software settings uploaded over the bus (`[fsw]`).
    pub fsw: FswSettings,
    /// Landing success envelope (`[criteria]`).
    pub criteria: crate::flight::SuccessCriteria,
    /// Monte-Carlo dispersion ranges (`[dispersions]`), used when this scenario is the base of
    /// `sil mc --scenario FILE`; ignored by `sil fly`. See `docs/montecarlo.md`.
    pub dispersions: crate::mc::disperse::DispersionConfig,
}

/// `[link]`: the uplink and downlink models.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct LinkPair {
    /// Ground to vehicle.
    pub uplink: crate::link::LinkConfig,
    /// Vehicle to ground.
    pub downlink: crate::link::LinkConfig,
}

/// `[fsw]`: flight-software configuration beyond guidance, uploaded over the bus.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FswSettings {
    /// Translational tracking loop (off in the paper's open-loop tracking mode).
    pub tracking: bool,
    /// Control rate group, Hz (50 or 100).
    pub control_rate_hz: f64,
    /// Guidance latency: a solve started at t is applied at t + latency, s.
    pub guidance_latency_s: f64,
    /// Any other configuration parameter by its name in `docs/config.md`
    /// (e.g. `"limits.stale_periods" = 5`, or `"control.kp_pitch" = [..]` per slot).
    pub params: std::collections::BTreeMap<String, toml::Value>,
}

impl Default for FswSettings {
    fn default() -> Self {
        Self {
            tracking: true,
            control_rate_hz: 50.0,
            guidance_latency_s: 0.5,
            params: std::collections::BTreeMap::new(),
        }
    }
}

/// `[initial]`: state at the start (inertial frame I: x up, y east, z north; origin at the pad).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Position, m.
    pub position_m: [f64; 3],
    /// Velocity, m/s.
    pub velocity_mps: [f64; 3],
    /// Mass, kg.
    pub mass_kg: f64,
}

/// `[target]`: landing conditions.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Target {
    /// Position, m.
    pub position_m: [f64; 3],
    /// Velocity, m/s.
    pub velocity_mps: [f64; 3],
}

/// `[vehicle]`: mass and engine data guidance uses.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Vehicle {
    /// Dry mass, kg.
    pub dry_mass_kg: f64,
    /// Vacuum specific impulse, s.
    pub isp_s: f64,
    /// Nozzle exit area, m^2.
    pub nozzle_area_m2: f64,
    /// Drag reference area, m^2.
    pub s_ref_m2: f64,
    /// Smallest delivered thrust, N.
    pub thrust_min_n: f64,
    /// Largest delivered thrust, N.
    pub thrust_max_n: f64,
}

/// `[guidance]`: SCvx settings (see `docs/guidance.md`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Guidance {
    /// Conic solver of the flight software: `"embedded"` (the default, the solver that flies)
    /// or `"clarabel"` (the reference backend). `sil fly --solver` overrides it.
    pub solver: crate::fly_cmd::SolverChoice,
    /// Node count K.
    pub nodes: usize,
    /// `"min_fuel"` or `"min_time"`.
    pub objective: String,
    /// `"fixed"`, `"mach_switched"` or `"adapted"`.
    pub c_aero: String,
    /// `c_a,x` of the fixed mode.
    pub c_aero_fixed: f64,
    /// `c_a,x` above Mach 1 (Mach-switched mode).
    pub c_aero_supersonic: f64,
    /// `c_a,x` below Mach 1 (Mach-switched mode).
    pub c_aero_subsonic: f64,
    /// Half-width of the smoothed Mach switch.
    pub mach_switch_width: f64,
    /// Mach points of the adapted-mode `C_D(M)` table (alpha = 180 deg).
    pub cd_table_mach: Vec<f64>,
    /// `C_D` values of the adapted-mode table.
    pub cd_table_cd: Vec<f64>,
    /// Thrust pointing limit from vertical, deg.
    pub pointing_max_deg: f64,
    /// Enables the glide-slope cone.
    pub glide_slope_enabled: bool,
    /// Smallest elevation seen from the target, deg.
    pub glide_slope_deg: f64,
    /// Enables the thrust-direction rate limit.
    pub thrust_rate_limit_enabled: bool,
    /// Thrust-direction rate limit, deg/s.
    pub thrust_rate_max_dps: f64,
    /// Enables the thrust-vector slew limit.
    pub thrust_slew_limit_enabled: bool,
    /// Thrust-vector slew limit, N/s.
    pub thrust_slew_max_nps: f64,
    /// Final thrust vector vertical.
    pub terminal_vertical_thrust: bool,
    /// Aerodynamic cone: thrust within `aero_cone_deg_kpa / q[kPa]` deg of the
    /// anti-airspeed direction (see `docs/guidance.md`).
    pub aero_cone_enabled: bool,
    /// Angle times dynamic pressure of the aerodynamic cone, deg kPa.
    pub aero_cone_deg_kpa: f64,
    /// Smallest aerodynamic-cone angle, deg.
    pub aero_cone_min_deg: f64,
    /// Largest aerodynamic-cone angle, deg.
    pub aero_cone_max_deg: f64,
    /// Gives guidance the scenario's mean wind profile (`plant.environment.wind`) as its
    /// forecast, sampled into the onboard table; false: guidance assumes still air.
    pub wind_forecast: bool,
    /// Fraction of the maximum thrust kept out of the plan for the tracking loop.
    pub thrust_margin: f64,
    /// Enables the approach funnel (horizontal speed bound growing with height).
    pub funnel_enabled: bool,
    /// Horizontal speed allowed at the target height, m/s.
    pub funnel_speed_mps: f64,
    /// Growth of the allowed horizontal speed with height, 1/s.
    pub funnel_rate_hz: f64,
    /// Time-of-flight bounds and cold-start guess, s.
    pub tf_min_s: f64,
    /// Upper time-of-flight bound, s.
    pub tf_max_s: f64,
    /// Cold-start time of flight, s.
    pub tf_guess_s: f64,
    /// SCvx iteration cap.
    pub max_iterations: usize,
    /// RK4 substeps per interval.
    pub substeps: usize,
    /// Virtual-control penalty weight.
    pub w_virtual_control: f64,
    /// Quadratic step-penalty weight.
    pub w_trust: f64,
    /// Initial trust radius.
    pub trust_radius0: f64,
    /// Step tolerance.
    pub step_tol: f64,
    /// Dynamics-defect tolerance.
    pub vc_tol: f64,
    /// Objective-change tolerance.
    pub objective_tol: f64,
    /// Guidance update period in flight, s (the paper: 10 s).
    pub update_period_s: f64,
    /// Height of the landing gate above the target, m: the plan ends there with the target
    /// velocity and the terminal law flies the last metres at that sink rate (0: the plan
    /// ends on the pad, as in the paper).
    pub gate_alt_m: f64,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "paper-nominal".into(),
            initial: Initial::default(),
            target: Target::default(),
            vehicle: Vehicle::default(),
            sim: crate::flight::SimConfig::default(),
            guidance: Guidance::default(),
            plant: {
                let mut p = plant::PlantConfig::default();
                p.aero.mode = plant::AeroMode::Database;
                p
            },
            link: LinkPair::default(),
            fsw: FswSettings::default(),
            criteria: crate::flight::SuccessCriteria::default(),
            dispersions: crate::mc::disperse::DispersionConfig::default(),
        }
    }
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            position_m: [25_000.0, -20_000.0, 0.0],
            velocity_mps: [-850.0, 1_200.0, 0.0],
            mass_kg: 12_000.0,
        }
    }
}

impl Default for Target {
    fn default() -> Self {
        Self {
            position_m: [0.0; 3],
            velocity_mps: [-5.0, 0.0, 0.0],
        }
    }
}

impl Default for Vehicle {
    fn default() -> Self {
        let g = GuidanceSettings::paper_default();
        Self {
            dry_mass_kg: g.dry_mass_kg,
            isp_s: g.isp_s,
            nozzle_area_m2: g.nozzle_area_m2,
            s_ref_m2: g.s_ref_m2,
            thrust_min_n: g.thrust_min_n,
            thrust_max_n: g.thrust_max_n,
        }
    }
}

impl Default for Guidance {
    fn default() -> Self {
        let g = GuidanceSettings::paper_default();
        Self {
            solver: crate::fly_cmd::SolverChoice::default(),
            nodes: g.nodes,
            objective: "min_fuel".into(),
            // The guidance's drag model follows the onboard C_D(M) table at alpha = 180 deg
            // (the paper's "adapted" mode, our default): the table below is this project's
            // Newtonian database, scaled to S = 7.14 m^2, the default plant's database.
            c_aero: "adapted".into(),
            c_aero_fixed: 0.82,
            c_aero_supersonic: 2.0,
            c_aero_subsonic: 1.7,
            mach_switch_width: 0.1,
            cd_table_mach: vec![0.8, 1.0, 1.2, 1.6, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0],
            cd_table_cd: vec![
                1.1568, 1.2608, 1.3801, 1.5472, 1.6381, 1.7003, 1.7353, 1.7569, 1.7710, 1.7808,
                1.7878,
            ],
            // The 6-DoF flight needs the thrust near the airflow at high dynamic pressure
            // (docs/guidance.md, aerodynamic cone): the cone replaces the 45 deg pointing
            // limit of the 3-DoF studies, which stays as a loose 80 deg bound.
            pointing_max_deg: 80.0,
            glide_slope_enabled: g.glide_slope_enabled,
            glide_slope_deg: g.glide_slope_rad.to_degrees(),
            thrust_rate_limit_enabled: g.thrust_rate_limit_enabled,
            thrust_rate_max_dps: g.thrust_rate_max_rps.to_degrees(),
            thrust_slew_limit_enabled: g.thrust_slew_limit_enabled,
            thrust_slew_max_nps: g.thrust_slew_max_nps,
            // The plan ends upright, so the attitude loop does not have to rotate the vehicle
            // in the last seconds.
            terminal_vertical_thrust: true,
            aero_cone_enabled: true,
            // 85 deg kPa (8.5 deg at 10 kPa) rather than the paper set-up's 100: at 100 the
            // plans of high-drag vehicles (C_D +10-20 %) ask for 9-10 deg off the airflow at
            // 10 kPa on the 25 kN idle thrust, which the 10 deg gimbal cannot trim; the
            // gimbal saturates for 30 s and the landing burn starts 150 m off the pad.
            // Aero campaign (100 runs, seed 1): 93 % success at 100, 97 % at 75, 99 % at
            // 85 and at 90 (docs/montecarlo.md).
            aero_cone_deg_kpa: 85.0,
            aero_cone_min_deg: g.aero_cone_min_deg,
            aero_cone_max_deg: g.aero_cone_max_deg,
            wind_forecast: true,
            thrust_margin: 0.1,
            funnel_enabled: true,
            funnel_speed_mps: g.funnel_speed_mps,
            funnel_rate_hz: g.funnel_rate_hz,
            // Re-plans continue down to the terminal altitude, where the plan has only a few
            // seconds left: a 10 s floor makes them infeasible there.
            tf_min_s: 3.0,
            tf_max_s: g.tf_max_s,
            tf_guess_s: g.tf_guess_s,
            max_iterations: g.max_iterations,
            substeps: g.substeps,
            w_virtual_control: g.w_virtual_control,
            w_trust: g.w_trust,
            trust_radius0: g.trust_radius0,
            step_tol: g.step_tol,
            vc_tol: g.vc_tol,
            objective_tol: g.objective_tol,
            update_period_s: 10.0,
            gate_alt_m: 10.0,
        }
    }
}

/// The onboard wind forecast of a mean wind profile (`None` when a table has more points
/// than the onboard table holds): a power law sampled at altitudes that
/// follow its curvature (the ground, the reference altitude, then doubling up to the top
/// of the law), a table taken as it is.
pub fn wind_forecast(profile: &plant::environment::WindProfile) -> Option<WindTable> {
    use plant::environment::WindProfile;
    let horizontal = |h: f64| {
        let w = profile.at(h);
        [w[1], w[2]]
    };
    match profile {
        WindProfile::None => Some(WindTable::still_air()),
        WindProfile::PowerLaw {
            ref_alt_m,
            max_alt_m,
            ..
        } => {
            let mut alts = vec![0.0];
            let mut h = ref_alt_m.min(*max_alt_m);
            while h < *max_alt_m && alts.len() < 11 {
                alts.push(h);
                h *= 2.5;
            }
            alts.push(*max_alt_m);
            let points: Vec<(f64, [f64; 2])> = alts.iter().map(|&h| (h, horizontal(h))).collect();
            WindTable::from_points(&points)
        }
        WindProfile::Table { points } => {
            let pts: Vec<(f64, [f64; 2])> = points
                .iter()
                .map(|p| (p.alt_m, [p.wind_mps[1], p.wind_mps[2]]))
                .collect();
            WindTable::from_points(&pts)
        }
    }
}

/// `true` when the document sets `plant.aero.mode`.
fn aero_mode_given(doc: &toml::Table) -> bool {
    doc.get("plant")
        .and_then(|p| p.get("aero"))
        .and_then(|a| a.get("mode"))
        .is_some()
}

/// A refused scenario: where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// File name (or `<built-in>` / `<--set>`).
    pub source: String,
    /// Dotted key, when known.
    pub key: Option<String>,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(key) = &self.key {
            write!(f, ": `{key}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// 1-based line where `dotted` (e.g. `initial.mass_kg`) is assigned in `text`: either as
/// `mass_kg = ...` under `[initial]` or as `initial.mass_kg = ...` in an enclosing table.
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    let mut table = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(rest) = line.strip_prefix('[') {
            if let Some(end) = rest.find(']') {
                table = rest[..end].trim().trim_matches('[').trim().to_string();
            }
            continue;
        }
        let Some(eq) = line.find('=') else { continue };
        let key: String = line[..eq]
            .split('.')
            .map(|p| p.trim().trim_matches('"'))
            .collect::<Vec<_>>()
            .join(".");
        let full = if table.is_empty() {
            key
        } else {
            format!("{table}.{key}")
        };
        if full == dotted {
            return Some(i + 1);
        }
    }
    None
}

/// 1-based line of byte offset `pos`.
fn line_at(text: &str, pos: usize) -> usize {
    let end = pos.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn range_error(source: &str, text: &str, key: &str, message: String) -> ScenarioError {
    ScenarioError {
        source: source.to_string(),
        key: Some(key.to_string()),
        line: line_of_key(text, key),
        message,
    }
}

fn check_finite_vec(v: &[f64; 3], key: &str, bound: f64) -> Result<(), (String, String)> {
    if v.iter().all(|x| x.is_finite() && x.abs() <= bound) {
        Ok(())
    } else {
        Err((
            key.to_string(),
            format!("every component must be finite and within +-{bound}, got {v:?}"),
        ))
    }
}

fn check_range(v: f64, key: &str, lo: f64, hi: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((key.to_string(), format!("must be in [{lo}, {hi}], got {v}")))
    }
}

impl Scenario {
    /// The built-in default scenario.
    pub fn builtin() -> Self {
        Self::default()
    }

    /// Parses and validates `text` (`source` names it in errors), then applies `--set`
    /// overrides (`key=value`, value in TOML syntax).
    pub fn parse(text: &str, source: &str, overrides: &[String]) -> Result<Self, ScenarioError> {
        let err = |key: Option<String>, line: Option<usize>, message: String| ScenarioError {
            source: source.to_string(),
            key,
            line,
            message,
        };
        let mut scenario: Scenario = if overrides.is_empty() {
            toml::from_str(text).map_err(|e| {
                let line = e.span().map(|s| line_at(text, s.start));
                err(None, line, e.message().to_string())
            })?
        } else {
            let mut doc: toml::Table = toml::from_str(text).map_err(|e| {
                let line = e.span().map(|s| line_at(text, s.start));
                err(None, line, e.message().to_string())
            })?;
            for o in overrides {
                apply_override(&mut doc, o)?;
            }
            let mode_given = aero_mode_given(&doc);
            let mut sc = Scenario::deserialize(doc.clone())
                .map_err(|e| override_error(text, source, overrides, e))?;
            if !mode_given {
                sc.plant.aero.mode = plant::AeroMode::Database;
            }
            sc
        };
        if overrides.is_empty() {
            // A `[plant]` table is filled from the plant's own defaults, whose aerodynamic
            // mode is `constant`; the scenario's default is the database, whether or not a
            // `[plant]` table is present.
            let doc: toml::Table = toml::from_str(text).unwrap_or_default();
            if !aero_mode_given(&doc) {
                scenario.plant.aero.mode = plant::AeroMode::Database;
            }
        }
        scenario
            .validate()
            .map_err(|(key, message)| range_error(source, text, &key, message))?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ScenarioError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            source: source.clone(),
            key: None,
            line: None,
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, &source, overrides)
    }

    /// Range checks; the error is `(dotted key, message)`.
    pub fn validate(&self) -> Result<(), (String, String)> {
        if self.name.trim().is_empty() || self.name.len() > 128 {
            return Err(("name".into(), "must be 1 to 128 characters".into()));
        }
        let i = &self.initial;
        check_finite_vec(&i.position_m, "initial.position_m", 1e6)?;
        check_finite_vec(&i.velocity_mps, "initial.velocity_mps", 1e4)?;
        check_range(i.position_m[0], "initial.position_m", 1.0, 1e6)?;
        check_range(i.mass_kg, "initial.mass_kg", 1.0, 1e7)?;
        check_finite_vec(&self.target.position_m, "target.position_m", 1e6)?;
        check_finite_vec(&self.target.velocity_mps, "target.velocity_mps", 1e3)?;
        let v = &self.vehicle;
        check_range(v.dry_mass_kg, "vehicle.dry_mass_kg", 1.0, 1e7)?;
        if v.dry_mass_kg >= i.mass_kg {
            return Err((
                "vehicle.dry_mass_kg".into(),
                format!("must be below initial.mass_kg ({})", i.mass_kg),
            ));
        }
        check_range(v.isp_s, "vehicle.isp_s", 1.0, 1000.0)?;
        check_range(v.nozzle_area_m2, "vehicle.nozzle_area_m2", 0.0, 100.0)?;
        check_range(v.s_ref_m2, "vehicle.s_ref_m2", 0.0, 1000.0)?;
        check_range(v.thrust_min_n, "vehicle.thrust_min_n", 1.0, 1e8)?;
        check_range(v.thrust_max_n, "vehicle.thrust_max_n", v.thrust_min_n, 1e8)?;
        let g = &self.guidance;
        if !["min_fuel", "min_time"].contains(&g.objective.as_str()) {
            return Err((
                "guidance.objective".into(),
                format!(
                    "must be \"min_fuel\" or \"min_time\", got {:?}",
                    g.objective
                ),
            ));
        }
        if !["fixed", "mach_switched", "adapted"].contains(&g.c_aero.as_str()) {
            return Err((
                "guidance.c_aero".into(),
                format!(
                    "must be \"fixed\", \"mach_switched\" or \"adapted\", got {:?}",
                    g.c_aero
                ),
            ));
        }
        if g.cd_table_mach.len() != g.cd_table_cd.len() {
            return Err((
                "guidance.cd_table_cd".into(),
                "must have as many entries as guidance.cd_table_mach".into(),
            ));
        }
        check_range(g.update_period_s, "guidance.update_period_s", 0.1, 1000.0)?;
        check_range(g.gate_alt_m, "guidance.gate_alt_m", 0.0, 1000.0)?;
        // Everything else is checked by the flight software's own validation, mapped back
        // to the scenario key.
        let settings = self.guidance_settings()?;
        settings
            .validate()
            .map_err(|e| (scenario_key(e.field).to_string(), e.reason.to_string()))?;
        self.dispersions
            .check()
            .map_err(|(key, m)| (format!("dispersions.{key}"), m))?;
        Ok(())
    }

    /// The initial state for the planner (t = 0).
    pub fn initial_state(&self) -> PlannerState {
        PlannerState {
            t_s: 0.0,
            r_i_m: self.initial.position_m,
            v_i_mps: self.initial.velocity_mps,
            mass_kg: self.initial.mass_kg,
        }
    }

    /// The flight software's guidance settings for this scenario.
    pub fn guidance_settings(&self) -> Result<GuidanceSettings, (String, String)> {
        let g = &self.guidance;
        let v = &self.vehicle;
        let mut s = GuidanceSettings::paper_default();
        s.nodes = g.nodes;
        s.objective = if g.objective == "min_time" {
            Objective::MinTime
        } else {
            Objective::MinFuel
        };
        let points: Vec<(f64, f64)> = g
            .cd_table_mach
            .iter()
            .copied()
            .zip(g.cd_table_cd.iter().copied())
            .collect();
        s.cd_table = CdTable::from_points(&points).ok_or_else(|| {
            (
                "guidance.cd_table_mach".to_string(),
                "at most 16 points".to_string(),
            )
        })?;
        s.c_aero = match g.c_aero.as_str() {
            "mach_switched" => CAeroMode::MachSwitched {
                supersonic: g.c_aero_supersonic,
                subsonic: g.c_aero_subsonic,
                width: g.mach_switch_width,
            },
            "adapted" => CAeroMode::Adapted,
            _ => CAeroMode::Fixed(g.c_aero_fixed),
        };
        s.thrust_min_n = v.thrust_min_n;
        s.thrust_max_n = v.thrust_max_n;
        s.isp_s = v.isp_s;
        s.nozzle_area_m2 = v.nozzle_area_m2;
        s.s_ref_m2 = v.s_ref_m2;
        s.dry_mass_kg = v.dry_mass_kg;
        s.pointing_max_rad = g.pointing_max_deg.to_radians();
        s.glide_slope_enabled = g.glide_slope_enabled;
        s.glide_slope_rad = g.glide_slope_deg.to_radians();
        s.thrust_rate_limit_enabled = g.thrust_rate_limit_enabled;
        s.thrust_rate_max_rps = g.thrust_rate_max_dps.to_radians();
        s.thrust_slew_limit_enabled = g.thrust_slew_limit_enabled;
        s.thrust_slew_max_nps = g.thrust_slew_max_nps;
        s.terminal_vertical_thrust = g.terminal_vertical_thrust;
        s.aero_cone_enabled = g.aero_cone_enabled;
        s.aero_cone_deg_kpa = g.aero_cone_deg_kpa;
        s.aero_cone_min_deg = g.aero_cone_min_deg;
        s.aero_cone_max_deg = g.aero_cone_max_deg;
        s.thrust_margin = g.thrust_margin;
        if g.wind_forecast {
            s.wind = wind_forecast(&self.plant.environment.wind).ok_or_else(|| {
                (
                    "plant.environment.wind".to_string(),
                    "the forecast table holds at most 12 points".to_string(),
                )
            })?;
        }
        s.funnel_enabled = g.funnel_enabled;
        s.funnel_speed_mps = g.funnel_speed_mps;
        s.funnel_rate_hz = g.funnel_rate_hz;
        s.tf_min_s = g.tf_min_s;
        s.tf_max_s = g.tf_max_s;
        s.tf_guess_s = g.tf_guess_s;
        s.target_r_i_m = [
            self.target.position_m[0] + g.gate_alt_m,
            self.target.position_m[1],
            self.target.position_m[2],
        ];
        s.target_v_i_mps = self.target.velocity_mps;
        s.max_iterations = g.max_iterations;
        s.substeps = g.substeps;
        s.w_virtual_control = g.w_virtual_control;
        s.w_trust = g.w_trust;
        s.trust_radius0 = g.trust_radius0;
        s.step_tol = g.step_tol;
        s.vc_tol = g.vc_tol;
        s.objective_tol = g.objective_tol;
        Ok(s)
    }
}

/// Scenario key of a `GuidanceSettings` field.
fn scenario_key(field: &str) -> &str {
    match field {
        "nodes" => "guidance.nodes",
        "c_aero" => "guidance.c_aero_fixed",
        "c_aero.width" => "guidance.mach_switch_width",
        "cd_table" | "cd_table.mach" => "guidance.cd_table_mach",
        "cd_table.cd" => "guidance.cd_table_cd",
        "thrust_min_n" => "vehicle.thrust_min_n",
        "thrust_max_n" => "vehicle.thrust_max_n",
        "isp_s" => "vehicle.isp_s",
        "nozzle_area_m2" => "vehicle.nozzle_area_m2",
        "s_ref_m2" => "vehicle.s_ref_m2",
        "dry_mass_kg" => "vehicle.dry_mass_kg",
        "pointing_max_rad" => "guidance.pointing_max_deg",
        "glide_slope_rad" => "guidance.glide_slope_deg",
        "thrust_rate_max_rps" => "guidance.thrust_rate_max_dps",
        "thrust_slew_max_nps" => "guidance.thrust_slew_max_nps",
        "aero_cone_deg_kpa" => "guidance.aero_cone_deg_kpa",
        "aero_cone_min_deg" => "guidance.aero_cone_min_deg",
        "aero_cone_max_deg" => "guidance.aero_cone_max_deg",
        "thrust_margin" => "guidance.thrust_margin",
        "funnel_speed_mps" => "guidance.funnel_speed_mps",
        "funnel_rate_hz" => "guidance.funnel_rate_hz",
        "tf_min_s" => "guidance.tf_min_s",
        "tf_max_s" => "guidance.tf_max_s",
        "tf_guess_s" => "guidance.tf_guess_s",
        "target" => "target.position_m",
        "w_virtual_control" => "guidance.w_virtual_control",
        "w_trust" => "guidance.w_trust",
        "trust_radius0" => "guidance.trust_radius0",
        "step_tol" => "guidance.step_tol",
        "vc_tol" => "guidance.vc_tol",
        "objective_tol" => "guidance.objective_tol",
        "max_iterations" => "guidance.max_iterations",
        "substeps" => "guidance.substeps",
        _ => "guidance",
    }
}

/// Applies one `key=value` override to a parsed document.
/// The error of a scenario whose `--set` overrides did not deserialize, naming the first
/// override after which the document no longer deserializes (its key and the item), or
/// the scenario text's own line when the text alone does not.
fn override_error(
    text: &str,
    source: &str,
    overrides: &[String],
    merged: toml::de::Error,
) -> ScenarioError {
    if let Err(e) = toml::from_str::<Scenario>(text) {
        return ScenarioError {
            source: source.to_string(),
            key: None,
            line: e.span().map(|s| line_at(text, s.start)),
            message: e.message().to_string(),
        };
    }
    let mut doc: toml::Table = toml::from_str(text).unwrap_or_default();
    for item in overrides {
        if apply_override(&mut doc, item).is_err() {
            break;
        }
        if let Err(e) = Scenario::deserialize(doc.clone()) {
            return ScenarioError {
                source: format!("{source} with --set {item}"),
                key: item.split_once('=').map(|(k, _)| k.trim().to_string()),
                line: None,
                message: e.message().to_string(),
            };
        }
    }
    ScenarioError {
        source: format!("{source} with --set"),
        key: None,
        line: None,
        message: merged.message().to_string(),
    }
}

fn apply_override(doc: &mut toml::Table, item: &str) -> Result<(), ScenarioError> {
    let bad = |message: String| ScenarioError {
        source: "--set".into(),
        key: Some(item.to_string()),
        line: None,
        message,
    };
    let (key, value) = item
        .split_once('=')
        .ok_or_else(|| bad("expected key=value".into()))?;
    let key = key.trim();
    let parsed: toml::Table = toml::from_str(&format!("v = {}", value.trim()))
        .or_else(|_| toml::from_str(&format!("v = {:?}", value.trim())))
        .map_err(|e| bad(format!("bad value: {}", e.message())))?;
    let value = parsed
        .get("v")
        .cloned()
        .ok_or_else(|| bad("bad value".into()))?;
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad("empty key segment".into()));
    }
    let mut table = doc;
    for p in &parts[..parts.len() - 1] {
        let entry = table
            .entry((*p).to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = entry
            .as_table_mut()
            .ok_or_else(|| bad(format!("`{p}` is not a table")))?;
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_is_the_builtin_scenario() {
        let s = Scenario::parse("", "x.toml", &[]).unwrap();
        assert_eq!(s, Scenario::builtin());
        assert_eq!(s.initial.position_m, [25_000.0, -20_000.0, 0.0]);
        let mut expect = GuidanceSettings::paper_default();
        expect.pointing_max_rad = 80f64.to_radians();
        expect.aero_cone_enabled = true;
        expect.aero_cone_deg_kpa = 85.0;
        expect.c_aero = fsw::guidance::CAeroMode::Adapted;
        // The drag table is the built-in Newtonian database's C_D(M) at alpha = 180 deg,
        // rescaled from the database's reference area to the vehicle's (within 1e-4).
        let db = plant::AeroDatabase::parse(
            crate::setup::BUILTIN_NEWTONIAN_DB,
            std::path::Path::new("builtin:newtonian"),
        )
        .unwrap();
        let g = &s.guidance;
        assert_eq!(g.cd_table_mach.len(), 11);
        for (&mach, &cd) in g.cd_table_mach.iter().zip(&g.cd_table_cd) {
            let (c, _) = db.lookup(db.xcg_grid()[0], mach, 180.0);
            let scaled = c.cd * db.s_ref_m2 / expect.s_ref_m2;
            assert!(
                (scaled - cd).abs() <= 1e-4,
                "M {mach}: {cd} vs database {scaled}"
            );
        }
        expect.cd_table = s.guidance_settings().unwrap().cd_table;
        expect.terminal_vertical_thrust = true;
        expect.thrust_margin = 0.1;
        expect.funnel_enabled = true;
        expect.tf_min_s = 3.0;
        // The 10 m landing gate above the pad.
        expect.target_r_i_m = [10.0, 0.0, 0.0];
        assert_eq!(s.guidance_settings().unwrap(), expect);
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let text = "name = \"a\"\n[initial]\nmass_kg = 11000.0\nmas_kg = 1.0\n";
        let e = Scenario::parse(text, "f.toml", &[]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("f.toml:4") && msg.contains("mas_kg"), "{msg}");
    }

    #[test]
    fn a_plant_table_keeps_the_database_default() {
        let s =
            Scenario::parse("[plant.environment.turbulence]\nenabled = true\n", "f", &[]).unwrap();
        assert_eq!(s.plant.aero.mode, plant::AeroMode::Database);
        let s = Scenario::parse(
            "",
            "f",
            &["plant.environment.turbulence.enabled=true".into()],
        )
        .unwrap();
        assert_eq!(s.plant.aero.mode, plant::AeroMode::Database);
        let s = Scenario::parse("[plant.aero]\nmode = \"constant\"\n", "f", &[]).unwrap();
        assert_eq!(s.plant.aero.mode, plant::AeroMode::Constant);
    }

    #[test]
    fn wrong_type_is_named_with_its_line() {
        let e =
            Scenario::parse("[vehicle]\n\ndry_mass_kg = \"heavy\"\n", "f.toml", &[]).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }

    #[test]
    fn range_errors_name_key_and_line() {
        let text = "[initial]\nmass_kg = 12000.0\n[vehicle]\ndry_mass_kg = 13000.0\n";
        let e = Scenario::parse(text, "f.toml", &[]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("vehicle.dry_mass_kg"));
        assert_eq!(e.line, Some(4));
        let e = Scenario::parse("guidance.nodes = 100\n", "f.toml", &[]).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.line),
            (Some("guidance.nodes"), Some(1)),
            "{e}"
        );
        let e = Scenario::parse("[guidance]\nc_aero = \"magic\"\n", "f.toml", &[]).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.line),
            (Some("guidance.c_aero"), Some(2)),
            "{e}"
        );
        let e = Scenario::parse("[initial]\nposition_m = [1.0, nan, 0.0]\n", "f.toml", &[])
            .unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.line),
            (Some("initial.position_m"), Some(2)),
            "{e}"
        );
    }

    #[test]
    fn solver_key_defaults_to_embedded_and_refuses_unknown_names() {
        use crate::fly_cmd::SolverChoice;
        let d = Scenario::parse("", "f.toml", &[]).unwrap();
        assert_eq!(d.guidance.solver, SolverChoice::Embedded);
        let c = Scenario::parse("[guidance]\nsolver = \"clarabel\"\n", "f.toml", &[]).unwrap();
        assert_eq!(c.guidance.solver, SolverChoice::Clarabel);
        let o = Scenario::parse("", "f.toml", &["guidance.solver=clarabel".into()]).unwrap();
        assert_eq!(o.guidance.solver, SolverChoice::Clarabel);
        let e = Scenario::parse("[guidance]\nsolver = \"cvxgen\"\n", "f.toml", &[]).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.to_string().contains("embedded"), "{e}");
    }

    #[test]
    fn documented_example_parses() {
        let doc = include_str!("../../docs/scenario.md");
        let start = doc.find("```toml\n").unwrap() + 8;
        let end = start + doc[start..].find("```").unwrap();
        let s = Scenario::parse(&doc[start..end], "docs/scenario.md", &[]).unwrap();
        assert_eq!(s.name, "actual-aero");
        assert_eq!(s.sim.seed, 7);
        assert!(matches!(
            s.guidance_settings().unwrap().c_aero,
            CAeroMode::MachSwitched {
                supersonic: 2.0,
                subsonic: 1.7,
                ..
            }
        ));
    }

    #[test]
    fn overrides_use_dotted_names() {
        let s = Scenario::parse(
            "",
            "f.toml",
            &[
                "initial.mass_kg=11500".into(),
                "guidance.c_aero=adapted".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.initial.mass_kg, 11_500.0);
        assert_eq!(s.guidance.c_aero, "adapted");
        assert!(Scenario::parse("", "f.toml", &["initial.mas_kg=1".into()]).is_err());
        assert!(Scenario::parse("", "f.toml", &["novalue".into()]).is_err());
    }

    #[test]
    fn a_bad_override_is_named_among_good_ones() {
        let good = "initial.mass_kg=11500".to_string();
        for (bad, message) in [
            ("guidance.nodes=abc", "invalid type"),
            ("initial.mas_kg=1", "unknown field `mas_kg`"),
        ] {
            let e = Scenario::parse("", "f.toml", &[good.clone(), bad.into(), good.clone()])
                .unwrap_err();
            let key = bad.split_once('=').unwrap().0;
            assert_eq!(e.key.as_deref(), Some(key), "{e}");
            assert_eq!(e.source, format!("f.toml with --set {bad}"), "{e}");
            assert!(e.message.contains(message), "{e}");
        }
        // An error in the text itself keeps its line, overrides or not.
        let e = Scenario::parse("\n[sim]\nseed = \"x\"\n", "f.toml", &[good]).unwrap_err();
        assert_eq!((e.source.as_str(), e.line), ("f.toml", Some(3)), "{e}");
    }
}
