//! The plant configuration: every parameter with a documented default, serde-(de)serialisable
//! so a scenario file can embed it (unknown keys are rejected), and validated by
//! [`PlantConfig::validate`], which names the offending field.

use serde::{Deserialize, Serialize};

use crate::aero::{AeroConfig, AeroMode, XcpMode};
use crate::dynamics::Gravity;
use crate::engine::EngineConfig;
use crate::environment::{EnvironmentConfig, Severity, WindProfile};
use crate::mass::MassConfig;
use crate::sensors::SensorConfig;

/// Initial state. Defaults: the paper's Tab. 4 (r0, v0, omega0 = 0, m0 = 12 000 kg), engine
/// off, and the attitude "engine first": body x opposite to v0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialState {
    /// Position (inertial), m. Default [25000, -20000, 0].
    pub position_m: [f64; 3],
    /// Velocity (inertial), m/s. Default [-850, 1200, 0].
    pub velocity_mps: [f64; 3],
    /// Mass, kg. Default 12 000.
    pub mass_kg: f64,
    /// Attitude `q_bi` scalar last; `None` (default) = body x opposite to the velocity.
    pub q_bi: Option<[f64; 4]>,
    /// Body rates, rad/s. Default 0.
    pub omega_b_rps: [f64; 3],
    /// Engine burning at t = 0. Default false.
    pub engine_on: bool,
    /// Delivered thrust at t = 0 if burning, N (clamped to the range). Default 0.
    pub thrust_n: f64,
    /// Gimbal angles at t = 0, rad. Default 0.
    pub gimbal_rad: [f64; 2],
}

impl Default for InitialState {
    fn default() -> Self {
        Self {
            position_m: [25_000.0, -20_000.0, 0.0],
            velocity_mps: [-850.0, 1_200.0, 0.0],
            mass_kg: 12_000.0,
            q_bi: None,
            omega_b_rps: [0.0; 3],
            engine_on: false,
            thrust_n: 0.0,
            gimbal_rad: [0.0; 2],
        }
    }
}

/// The complete plant configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// Integration step, s. Default 0.001 (1 kHz).
    pub step_s: f64,
    /// Altitude (of the CG, `r_x`) at which touchdown is declared, m. Default 0.
    pub touchdown_alt_m: f64,
    /// Gravity model. Default constant 9.81 m/s^2.
    pub gravity: Gravity,
    /// Mass properties.
    pub mass: MassConfig,
    /// Engine and TVC.
    pub engine: EngineConfig,
    /// Aerodynamics.
    pub aero: AeroConfig,
    /// Atmosphere, wind, gusts, turbulence.
    pub environment: EnvironmentConfig,
    /// Sensors.
    pub sensors: SensorConfig,
    /// Initial state.
    pub initial: InitialState,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            step_s: 0.001,
            touchdown_alt_m: 0.0,
            gravity: Gravity::default(),
            mass: MassConfig::default(),
            engine: EngineConfig::default(),
            aero: AeroConfig::default(),
            environment: EnvironmentConfig::default(),
            sensors: SensorConfig::default(),
            initial: InitialState::default(),
        }
    }
}

/// A configuration value that is out of range, with the dotted name of its field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("plant config `{field}`: {message}")]
pub struct PlantConfigError {
    /// Dotted field name, as in the scenario file (e.g. `engine.thrust_max_n`).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

struct Check(Vec<PlantConfigError>);

impl Check {
    fn fail(&mut self, field: &str, message: String) {
        self.0.push(PlantConfigError {
            field: field.to_string(),
            message,
        });
    }
    fn finite(&mut self, field: &str, x: f64) -> bool {
        if x.is_finite() {
            true
        } else {
            self.fail(field, format!("must be finite, got {x}"));
            false
        }
    }
    fn positive(&mut self, field: &str, x: f64) {
        if self.finite(field, x) && x <= 0.0 {
            self.fail(field, format!("must be > 0, got {x}"));
        }
    }
    fn non_negative(&mut self, field: &str, x: f64) {
        if self.finite(field, x) && x < 0.0 {
            self.fail(field, format!("must be >= 0, got {x}"));
        }
    }
    fn range(&mut self, field: &str, x: f64, lo: f64, hi: f64) {
        if self.finite(field, x) && !(lo..=hi).contains(&x) {
            self.fail(field, format!("must be within {lo}..={hi}, got {x}"));
        }
    }
    fn vec3(&mut self, field: &str, v: &[f64; 3]) {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *x);
        }
    }
}

impl PlantConfig {
    /// Check every field; the first problem found is returned (see [`Self::validate_all`]).
    pub fn validate(&self) -> Result<(), PlantConfigError> {
        match self.validate_all().into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Every problem found, in field order.
    pub fn validate_all(&self) -> Vec<PlantConfigError> {
        let mut c = Check(Vec::new());
        c.range("step_s", self.step_s, 1e-6, 0.1);
        c.finite("touchdown_alt_m", self.touchdown_alt_m);
        match self.gravity {
            Gravity::Constant { g_mps2 } => c.non_negative("gravity.g_mps2", g_mps2),
            Gravity::InverseSquare { mu_m3ps2, radius_m } => {
                c.positive("gravity.mu_m3ps2", mu_m3ps2);
                c.positive("gravity.radius_m", radius_m);
            }
        }

        let m = &self.mass;
        c.positive("mass.dry_mass_kg", m.dry_mass_kg);
        c.positive("mass.full_mass_kg", m.full_mass_kg);
        if m.full_mass_kg <= m.dry_mass_kg {
            c.fail(
                "mass.full_mass_kg",
                format!(
                    "must exceed dry_mass_kg ({}), got {}",
                    m.dry_mass_kg, m.full_mass_kg
                ),
            );
        }
        c.positive("mass.length_m", m.length_m);
        c.positive("mass.radius_m", m.radius_m);
        c.range("mass.engine_x_m", m.engine_x_m, 0.0, 0.5 * m.length_m);
        if !(m.dry_xcg_m > m.engine_x_m && m.dry_xcg_m < 0.5 * m.length_m) {
            c.fail(
                "mass.dry_xcg_m",
                format!(
                    "must lie between engine_x_m ({}) and length_m / 2 ({}), got {}",
                    m.engine_x_m,
                    0.5 * m.length_m,
                    m.dry_xcg_m
                ),
            );
        }
        c.range(
            "mass.tank_bottom_m",
            m.tank_bottom_m,
            m.dry_xcg_m,
            m.length_m,
        );
        if m.full_mass_kg > m.dry_mass_kg && m.tank_bottom_m.is_finite() {
            let prop = m.full_mass_kg - m.dry_mass_kg;
            let x_prop = (m.full_mass_kg * m.full_xcg_m - m.dry_mass_kg * m.dry_xcg_m) / prop;
            let top = m.tank_bottom_m + 2.0 * (x_prop - m.tank_bottom_m);
            if !(x_prop > m.tank_bottom_m && top <= m.length_m) {
                c.fail("mass.full_xcg_m", format!("implies a propellant column from {} m to {top:.3} m, outside tank_bottom_m..=length_m", m.tank_bottom_m));
            }
        }
        if let Some(j) = &m.inertia_override_kgm2 {
            let ok = j.iter().flatten().all(|x| x.is_finite())
                && (0..3).all(|r| (0..3).all(|k| j[r][k] == j[k][r]))
                && j[0][0] > 0.0
                && j[0][0] * j[1][1] - j[0][1] * j[1][0] > 0.0
                && nalgebra::Matrix3::from_fn(|r, k| j[r][k]).determinant() > 0.0;
            if !ok {
                c.fail(
                    "mass.inertia_override_kgm2",
                    "must be finite, symmetric and positive definite".into(),
                );
            }
        }

        let e = &self.engine;
        c.positive("engine.isp_s", e.isp_s);
        c.positive("engine.g0_mps2", e.g0_mps2);
        c.non_negative("engine.nozzle_exit_area_m2", e.nozzle_exit_area_m2);
        c.non_negative("engine.thrust_min_n", e.thrust_min_n);
        c.positive("engine.thrust_max_n", e.thrust_max_n);
        if e.thrust_max_n < e.thrust_min_n {
            c.fail(
                "engine.thrust_max_n",
                format!(
                    "must be >= thrust_min_n ({}), got {}",
                    e.thrust_min_n, e.thrust_max_n
                ),
            );
        }
        c.positive("engine.throttle_rate_nps", e.throttle_rate_nps);
        c.positive("engine.throttle_lag_s", e.throttle_lag_s);
        c.range("engine.gimbal_limit_deg", e.gimbal_limit_deg, 0.0, 45.0);
        c.positive("engine.gimbal_rate_dps", e.gimbal_rate_dps);
        c.positive("engine.gimbal_lag_s", e.gimbal_lag_s);
        c.range("engine.pivot_x_m", e.pivot_x_m, -m.length_m, m.length_m);
        c.range("engine.thrust_bias_rel", e.thrust_bias_rel, -0.5, 0.5);
        c.range("engine.misalign_y_deg", e.misalign_y_deg, -5.0, 5.0);
        c.range("engine.misalign_z_deg", e.misalign_z_deg, -5.0, 5.0);

        let a = &self.aero;
        c.non_negative("aero.cd", a.cd);
        c.finite("aero.cl", a.cl);
        c.positive("aero.s_ref_m2", a.s_ref_m2);
        c.range(
            "aero.xcp_fixed_m",
            a.xcp_fixed_m,
            -m.length_m,
            2.0 * m.length_m,
        );
        c.range("aero.cd_factor", a.cd_factor, 0.0, 10.0);
        c.range("aero.cl_factor", a.cl_factor, -10.0, 10.0);
        c.range("aero.xcp_factor", a.xcp_factor, 0.0, 10.0);
        if a.xcp == XcpMode::Database && a.mode == AeroMode::Off {
            c.fail("aero.xcp", "`database` needs aerodynamics on".into());
        }

        let env = &self.environment;
        match &env.wind {
            WindProfile::None => {}
            WindProfile::PowerLaw {
                ref_wind_mps,
                ref_alt_m,
                exponent,
                max_alt_m,
            } => {
                c.vec3("environment.wind.ref_wind_mps", ref_wind_mps);
                c.positive("environment.wind.ref_alt_m", *ref_alt_m);
                c.range("environment.wind.exponent", *exponent, 0.0, 2.0);
                c.positive("environment.wind.max_alt_m", *max_alt_m);
            }
            WindProfile::Table { points } => {
                if points.is_empty() {
                    c.fail("environment.wind.points", "needs at least one point".into());
                }
                for (i, p) in points.iter().enumerate() {
                    c.finite(&format!("environment.wind.points[{i}].alt_m"), p.alt_m);
                    c.vec3(
                        &format!("environment.wind.points[{i}].wind_mps"),
                        &p.wind_mps,
                    );
                    if i > 0 && (p.alt_m.is_nan() || p.alt_m <= points[i - 1].alt_m) {
                        c.fail(
                            &format!("environment.wind.points[{i}].alt_m"),
                            format!(
                                "must be strictly increasing, got {} after {}",
                                p.alt_m,
                                points[i - 1].alt_m
                            ),
                        );
                    }
                }
            }
        }
        for (i, g) in env.gusts.iter().enumerate() {
            c.vec3(
                &format!("environment.gusts[{i}].amplitude_mps"),
                &g.amplitude_mps,
            );
            c.finite(
                &format!("environment.gusts[{i}].start_alt_m"),
                g.start_alt_m,
            );
            c.positive(&format!("environment.gusts[{i}].length_m"), g.length_m);
            c.non_negative(&format!("environment.gusts[{i}].hold_m"), g.hold_m);
        }
        let t = &env.turbulence;
        if let Some(w) = t.w20_mps {
            c.range("environment.turbulence.w20_mps", w, 0.0, 100.0);
        }
        if t.severity == Severity::Custom {
            c.non_negative("environment.turbulence.sigma_mps", t.sigma_mps);
            c.positive("environment.turbulence.length_m", t.length_m);
        }
        c.positive(
            "environment.turbulence.min_airspeed_mps",
            t.min_airspeed_mps,
        );

        let s = &self.sensors;
        c.range("sensors.rate_hz", s.rate_hz, 1e-3, 1e6);
        for (name, v) in [
            ("sensors.position_noise_m", s.position_noise_m),
            ("sensors.velocity_noise_mps", s.velocity_noise_mps),
            ("sensors.attitude_noise_rad", s.attitude_noise_rad),
            ("sensors.rate_noise_rps", s.rate_noise_rps),
            ("sensors.pressure_noise_pa", s.pressure_noise_pa),
        ] {
            c.non_negative(name, v);
        }
        c.vec3("sensors.position_bias_m", &s.position_bias_m);
        c.vec3("sensors.velocity_bias_mps", &s.velocity_bias_mps);
        c.vec3("sensors.rate_bias_rps", &s.rate_bias_rps);
        c.finite("sensors.pressure_bias_pa", s.pressure_bias_pa);

        let i = &self.initial;
        c.vec3("initial.position_m", &i.position_m);
        c.vec3("initial.velocity_mps", &i.velocity_mps);
        c.vec3("initial.omega_b_rps", &i.omega_b_rps);
        if c.finite("initial.mass_kg", i.mass_kg)
            && !(i.mass_kg >= m.dry_mass_kg && i.mass_kg <= m.full_mass_kg)
        {
            c.fail(
                "initial.mass_kg",
                format!(
                    "must be within mass.dry_mass_kg..=mass.full_mass_kg ({}..={}), got {}",
                    m.dry_mass_kg, m.full_mass_kg, i.mass_kg
                ),
            );
        }
        match i.q_bi {
            Some(q) => {
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !(n.is_finite() && (n - 1.0).abs() < 1e-6) {
                    c.fail(
                        "initial.q_bi",
                        format!("must be a unit quaternion (norm {n})"),
                    );
                }
            }
            None => {
                let v = i.velocity_mps;
                if v.iter().all(|x| *x == 0.0) {
                    c.fail("initial.q_bi", "required when initial.velocity_mps is zero (the default points body x against the velocity)".into());
                }
            }
        }
        c.non_negative("initial.thrust_n", i.thrust_n);
        c.finite("initial.gimbal_rad[0]", i.gimbal_rad[0]);
        c.finite("initial.gimbal_rad[1]", i.gimbal_rad[1]);
        c.0
    }
}
