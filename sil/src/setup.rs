//! The flight configuration the harness uploads, derived from the nominal vehicle.
//!
//! The flight software knows the vehicle only through its configuration. The harness fills
//! the vehicle data (masses, CG and inertia at full and dry mass, engine, TVC pivot and
//! limits, areas) from the *nominal* plant configuration, as a vehicle data book would; a
//! Monte-Carlo campaign disperses the plant afterwards, so the flight software keeps flying
//! with the nominal values, as it would in reality.

use fsw::cfg::{FlightConfig, ids};
use plant::PlantConfig;
use plant::mass::MassModel;

/// A configuration value the flight software refused while it was being set.
#[derive(Debug, thiserror::Error)]
#[error("flight configuration `{name}` (id {id}, index {index}) = {value}: {reason:?}")]
pub struct SetupError {
    /// Parameter name.
    pub name: &'static str,
    /// Parameter id.
    pub id: u16,
    /// Element index.
    pub index: u16,
    /// Value that was refused.
    pub value: f64,
    /// Why.
    pub reason: fsw::cfg::ConfigErrorKind,
}

/// Sets one value, naming the parameter on failure.
pub fn set(cfg: &mut FlightConfig, id: u16, index: u16, value: f64) -> Result<(), SetupError> {
    cfg.set(id, index, value).map_err(|e| SetupError {
        name: fsw::cfg::find(id).map_or("?", |(p, _)| p.name),
        id,
        index,
        value,
        reason: e.kind,
    })
}

/// `base` with every vehicle, engine and TVC value taken from the nominal plant `nominal`.
pub fn vehicle_config(
    nominal: &PlantConfig,
    base: &FlightConfig,
) -> Result<FlightConfig, SetupError> {
    let mut cfg = base.clone();
    let m = &nominal.mass;
    let e = &nominal.engine;
    let model = MassModel::new(m);
    let full = model.at(m.full_mass_kg);
    let dry = model.at(m.dry_mass_kg);
    set(&mut cfg, ids::DRY_MASS_KG, 0, m.dry_mass_kg)?;
    set(&mut cfg, ids::FULL_MASS_KG, 0, m.full_mass_kg)?;
    set(&mut cfg, ids::X_CG_FULL_M, 0, full.xcg_m)?;
    set(&mut cfg, ids::X_CG_DRY_M, 0, dry.xcg_m)?;
    for k in 0..3 {
        set(
            &mut cfg,
            ids::INERTIA_FULL_KGM2,
            k as u16,
            full.inertia_kgm2[(k, k)],
        )?;
        set(
            &mut cfg,
            ids::INERTIA_DRY_KGM2,
            k as u16,
            dry.inertia_kgm2[(k, k)],
        )?;
    }
    set(&mut cfg, ids::ISP_S, 0, e.isp_s)?;
    set(&mut cfg, ids::G0_MPS2, 0, e.g0_mps2)?;
    set(&mut cfg, ids::X_PVP_M, 0, e.pivot_x_m)?;
    set(&mut cfg, ids::NOZZLE_AREA_M2, 0, e.nozzle_exit_area_m2)?;
    set(&mut cfg, ids::THRUST_MIN_N, 0, e.thrust_min_n)?;
    set(&mut cfg, ids::THRUST_MAX_N, 0, e.thrust_max_n)?;
    set(&mut cfg, ids::THROTTLE_RATE_NPS, 0, e.throttle_rate_nps)?;
    set(
        &mut cfg,
        ids::GIMBAL_MAX_RAD,
        0,
        e.gimbal_limit_deg.to_radians(),
    )?;
    set(
        &mut cfg,
        ids::GIMBAL_RATE_RPS,
        0,
        e.gimbal_rate_dps.to_radians(),
    )?;
    Ok(cfg)
}

/// The Newtonian booster database shipped in `data/aero/`, built into the binary so the
/// default scenario flies from any working directory.
pub const BUILTIN_NEWTONIAN_DB: &str = include_str!("../../data/aero/booster_newtonian.csv");

/// The corrected ("reference") booster database shipped in `data/aero/`.
pub const BUILTIN_REFERENCE_DB: &str = include_str!("../../data/aero/booster_reference.csv");

/// Why a scenario could not become a flight.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioSetupError {
    /// A flight-software value was refused.
    #[error(transparent)]
    Config(#[from] SetupError),
    /// The aero database could not be loaded.
    #[error("aero database: {0}")]
    Database(#[from] plant::AeroDbError),
    /// `[fsw.params]` names no parameter, or gives a value of the wrong shape.
    #[error("fsw.params.{name}: {why}")]
    Param {
        /// The key.
        name: String,
        /// What is wrong.
        why: String,
    },
    /// The guidance settings are inconsistent.
    #[error("{0}: {1}")]
    Guidance(String, String),
}

/// A flight built from a scenario: the harness setup and the planner's build-time tuning.
pub struct ScenarioFlight {
    /// What the runner needs.
    pub setup: crate::flight::FlightSetup,
    /// The SCvx settings the planner starts with (the mission values are then uploaded over
    /// the bus and bound by `TrajectoryPlanner::configure`).
    pub guidance: fsw::guidance::GuidanceSettings,
}

/// Builds the flight of scenario `sc`.
///
/// `plant.aero.database_path` may name a CSV file (relative to the working directory) or
/// one of the databases built into the binary: `"builtin:newtonian"` (the default when the
/// plant needs a database and names none) or `"builtin:reference"`.
pub fn from_scenario(sc: &crate::scenario::Scenario) -> Result<ScenarioFlight, ScenarioSetupError> {
    use std::sync::Arc;
    let guidance = sc
        .guidance_settings()
        .map_err(|(k, m)| ScenarioSetupError::Guidance(k, m))?;
    let mut plant = sc.plant.clone();
    plant.initial.position_m = sc.initial.position_m;
    plant.initial.velocity_mps = sc.initial.velocity_mps;
    plant.initial.mass_kg = sc.initial.mass_kg;
    plant.mass.dry_mass_kg = sc.vehicle.dry_mass_kg;
    plant.engine.isp_s = sc.vehicle.isp_s;
    plant.engine.nozzle_exit_area_m2 = sc.vehicle.nozzle_area_m2;
    plant.engine.thrust_min_n = sc.vehicle.thrust_min_n;
    plant.engine.thrust_max_n = sc.vehicle.thrust_max_n;
    plant.aero.s_ref_m2 = sc.vehicle.s_ref_m2;
    let needs_db =
        plant.aero.mode == plant::AeroMode::Database || plant.aero.xcp == plant::XcpMode::Database;
    let builtin = |text: &str, name: &str| {
        plant::AeroDatabase::parse(text, std::path::Path::new(name)).map(Arc::new)
    };
    let database = match (&plant.aero.database_path, needs_db) {
        (_, false) => None,
        (None, true) => Some(builtin(BUILTIN_NEWTONIAN_DB, "builtin:newtonian")?),
        (Some(path), true) => match path.to_str() {
            Some("builtin:newtonian") => Some(builtin(BUILTIN_NEWTONIAN_DB, "builtin:newtonian")?),
            Some("builtin:reference") => Some(builtin(BUILTIN_REFERENCE_DB, "builtin:reference")?),
            _ => Some(Arc::new(plant::AeroDatabase::load(path)?)),
        },
    };

    let mut cfg = vehicle_config(&plant, &FlightConfig::defaults())?;
    let g = &guidance;
    set(&mut cfg, ids::GUIDANCE_NODES, 0, g.nodes as f64)?;
    let objective = match g.objective {
        fsw::guidance::Objective::MinTime => 0.0,
        fsw::guidance::Objective::MinFuel => 1.0,
    };
    set(&mut cfg, ids::GUIDANCE_OBJECTIVE, 0, objective)?;
    match g.c_aero {
        fsw::guidance::CAeroMode::Fixed(c) => {
            set(&mut cfg, ids::C_AERO_MODE, 0, 0.0)?;
            set(&mut cfg, ids::C_AERO_FIXED, 0, c)?;
        }
        fsw::guidance::CAeroMode::MachSwitched {
            supersonic,
            subsonic,
            ..
        } => {
            set(&mut cfg, ids::C_AERO_MODE, 0, 1.0)?;
            set(&mut cfg, ids::C_AERO_SUPERSONIC, 0, supersonic)?;
            set(&mut cfg, ids::C_AERO_SUBSONIC, 0, subsonic)?;
        }
        fsw::guidance::CAeroMode::Adapted => set(&mut cfg, ids::C_AERO_MODE, 0, 2.0)?,
    }
    // The configuration measures the glide-slope cone from the vertical.
    // With the cone disabled the planner ignores the value, which must still be valid: the
    // shallowest cone the planner accepts (elevation 0.01 rad).
    let glide_from_vertical = if g.glide_slope_enabled {
        core::f64::consts::FRAC_PI_2 - g.glide_slope_rad
    } else {
        core::f64::consts::FRAC_PI_2 - 0.01
    };
    set(&mut cfg, ids::GLIDE_SLOPE_RAD, 0, glide_from_vertical)?;
    set(&mut cfg, ids::POINTING_MAX_RAD, 0, g.pointing_max_rad)?;
    set(&mut cfg, ids::THRUST_DIR_RATE_RPS, 0, g.thrust_rate_max_rps)?;
    set(&mut cfg, ids::TF_MIN_S, 0, g.tf_min_s)?;
    set(&mut cfg, ids::TF_MAX_S, 0, g.tf_max_s)?;
    set(
        &mut cfg,
        ids::GUIDANCE_MAX_ITERATIONS,
        0,
        g.max_iterations as f64,
    )?;
    for k in 0..3 {
        set(&mut cfg, ids::TARGET_R_I_M, k as u16, g.target_r_i_m[k])?;
        set(&mut cfg, ids::TARGET_V_I_MPS, k as u16, g.target_v_i_mps[k])?;
    }
    set(&mut cfg, ids::REF_AREA_M2, 0, g.s_ref_m2)?;
    set(
        &mut cfg,
        ids::GUIDANCE_RATE_HZ,
        0,
        1.0 / sc.guidance.update_period_s,
    )?;
    set(
        &mut cfg,
        ids::GUIDANCE_LATENCY_S,
        0,
        sc.fsw.guidance_latency_s,
    )?;
    set(&mut cfg, ids::CONTROL_RATE_HZ, 0, sc.fsw.control_rate_hz)?;
    set(
        &mut cfg,
        ids::TRACKING_ENABLED,
        0,
        if sc.fsw.tracking { 1.0 } else { 0.0 },
    )?;
    for (name, value) in &sc.fsw.params {
        let bad = |why: String| ScenarioSetupError::Param {
            name: name.clone(),
            why,
        };
        let param = fsw::cfg::PARAMS
            .iter()
            .find(|p| p.name == name.as_str())
            .ok_or_else(|| bad("no such parameter (see docs/config.md)".into()))?;
        let values: Vec<f64> = match value {
            toml::Value::Float(f) => vec![*f],
            toml::Value::Integer(i) => vec![*i as f64],
            toml::Value::Boolean(b) => vec![if *b { 1.0 } else { 0.0 }],
            toml::Value::Array(a) => a
                .iter()
                .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                .collect::<Option<Vec<f64>>>()
                .ok_or_else(|| bad("array elements must be numbers".into()))?,
            _ => {
                return Err(bad(
                    "must be a number, a boolean or an array of numbers".into()
                ));
            }
        };
        if values.len() > usize::from(param.len) {
            return Err(bad(format!(
                "has {} elements, takes at most {}",
                values.len(),
                param.len
            )));
        }
        for (k, v) in values.iter().enumerate() {
            set(&mut cfg, param.id, k as u16, *v)?;
        }
    }

    let setup = crate::flight::FlightSetup {
        name: sc.name.clone(),
        plant,
        fsw: cfg,
        uplink: sc.link.uplink.clone(),
        downlink: sc.link.downlink.clone(),
        sim: sc.sim.clone(),
        criteria: sc.criteria.clone(),
        target_velocity_mps: sc.target.velocity_mps,
        dry_mass_kg: sc.vehicle.dry_mass_kg,
        database,
        forecast_error: crate::flight::ForecastError::default(),
    };
    Ok(ScenarioFlight { setup, guidance })
}
