//! Dispersions: which parameters of a [`FlightSetup`] a campaign varies, their distributions
//! and bounds, and how one run's draws are made.
//!
//! Every dispersed quantity is drawn **uniformly** in a closed range `[lo, hi]` (the paper's
//! "dispersion up to 20 %" is read as uniform in +-20 %). The ranges live in
//! [`DispersionConfig`] (serde, every field defaulted, unknown keys rejected) so a scenario
//! file can override them; the defaults are documented field by field and in
//! `docs/montecarlo.md`.
//!
//! Each dispersion group draws from its own random stream, seeded from the run seed and the
//! group's name only, so enabling `wind` does not change the `aero` draws of the same run,
//! and no draw depends on the job count or the shard.
//!
//! Relative ranges (`*_rel`) multiply the base value by `1 + x`; absolute ranges replace or
//! add as stated. A draw that makes the configuration invalid is not clamped silently: the
//! flight's validation refuses it and the run is recorded as a harness error with the
//! offending field (the defaults never do that).

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::flight::FlightSetup;
use plant::environment::{Gust, Severity, WindProfile};

use super::splitmix64;

/// One dispersion group (a `--disperse` list item).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// `C_D` and `C_L` factors (the paper's first campaign).
    Aero,
    /// `x_CP` factor (the paper's second campaign).
    Cp,
    /// Mean wind profile: speed (or scale) and direction.
    Wind,
    /// One discrete 1-cosine gust: amplitude, direction, altitude.
    Gust,
    /// Dryden turbulence intensity.
    Turbulence,
    /// Initial and dry mass.
    Mass,
    /// Specific impulse, maximum thrust, gimbal lag, thrust bias, thrust-line misalignment.
    Engine,
    /// Sensor noise levels and biases.
    Sensors,
    /// Bit-error rate and frame drops of both links.
    Bus,
    /// Initial position, velocity, attitude and body rates.
    Initial,
}

impl Group {
    /// Every group, in the fixed column order.
    pub const ALL: [Group; 10] = [
        Group::Aero,
        Group::Cp,
        Group::Wind,
        Group::Gust,
        Group::Turbulence,
        Group::Mass,
        Group::Engine,
        Group::Sensors,
        Group::Bus,
        Group::Initial,
    ];

    /// The list name.
    pub fn name(self) -> &'static str {
        match self {
            Group::Aero => "aero",
            Group::Cp => "cp",
            Group::Wind => "wind",
            Group::Gust => "gust",
            Group::Turbulence => "turbulence",
            Group::Mass => "mass",
            Group::Engine => "engine",
            Group::Sensors => "sensors",
            Group::Bus => "bus",
            Group::Initial => "initial",
        }
    }

    /// The CSV columns this group writes, in order.
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            Group::Aero => &["d_cd_factor", "d_cl_factor"],
            Group::Cp => &["d_xcp_factor"],
            Group::Wind => &[
                "d_wind_scale",
                "d_wind_dir_deg",
                "d_forecast_scale",
                "d_forecast_dir_deg",
            ],
            Group::Gust => &["d_gust_mps", "d_gust_dir_deg", "d_gust_alt_m"],
            Group::Turbulence => &["d_turb_sigma_mps"],
            Group::Mass => &["d_initial_mass_kg", "d_dry_mass_kg"],
            Group::Engine => &[
                "d_isp_s",
                "d_thrust_max_n",
                "d_gimbal_lag_s",
                "d_thrust_bias_rel",
                "d_misalign_y_deg",
                "d_misalign_z_deg",
            ],
            Group::Sensors => &[
                "d_pos_noise_m",
                "d_vel_noise_mps",
                "d_att_noise_rad",
                "d_rate_noise_rps",
                "d_pos_bias_x_m",
                "d_pos_bias_y_m",
                "d_pos_bias_z_m",
                "d_vel_bias_x_mps",
                "d_vel_bias_y_mps",
                "d_vel_bias_z_mps",
                "d_rate_bias_x_rps",
                "d_rate_bias_y_rps",
                "d_rate_bias_z_rps",
            ],
            Group::Bus => &["d_up_ber", "d_up_drop", "d_down_ber", "d_down_drop"],
            Group::Initial => &[
                "d_r0_x_m",
                "d_r0_y_m",
                "d_r0_z_m",
                "d_v0_x_mps",
                "d_v0_y_mps",
                "d_v0_z_mps",
                "d_att_err_deg",
                "d_w0_x_dps",
                "d_w0_y_dps",
                "d_w0_z_dps",
            ],
        }
    }
}

/// Parses a `--disperse` list: comma-separated group names, `all`, or `none`; duplicates are
/// merged and the result is in the fixed [`Group::ALL`] order.
pub fn parse_list(list: &str) -> Result<Vec<Group>, String> {
    let mut out = Vec::new();
    for (i, item) in list.split(',').map(str::trim).enumerate() {
        match item {
            "" if list.trim().is_empty() => {}
            "none" => {}
            "all" => out.extend(Group::ALL),
            name => match Group::ALL.iter().find(|g| g.name() == name) {
                Some(g) => out.push(*g),
                None => {
                    return Err(format!(
                        "--disperse item {} `{name}` is not a dispersion; expected one of {}, all, none",
                        i + 1,
                        Group::ALL.map(Group::name).join(", ")
                    ));
                }
            },
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// A closed range `[lo, hi]` for a uniform draw.
pub type Range = [f64; 2];

/// Ranges of every dispersion (uniform in `[lo, hi]`). Defaults in the field docs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DispersionConfig {
    /// `aero`: relative change of `C_D` (`cd_factor = 1 + x`). Default [-0.2, 0.2] (paper).
    pub cd_rel: Range,
    /// `aero`: relative change of `C_L`. Default [-0.2, 0.2] (paper).
    pub cl_rel: Range,
    /// `cp`: relative change of `x_CP`. Default [-0.1, 0.1] (paper).
    pub xcp_rel: Range,
    /// `wind`, base without a wind profile: speed at 10 m of a 1/7 power-law profile held
    /// constant above 10 km, m/s. Default [0, 10] (up to about 27 m/s at 10 km).
    pub wind_speed_mps: Range,
    /// `wind`, base with a profile: scale of the base profile. Default [0.5, 1.5].
    pub wind_scale: Range,
    /// `wind`: direction the air moves to, deg from inertial y (east) towards z (north);
    /// rotates a base profile about the vertical. Default [0, 360].
    pub wind_dir_deg: Range,
    /// `wind`: relative error of the onboard wind forecast's speed (the planner's forecast is
    /// the run's mean profile scaled by `1 + x` and turned by `forecast_dir_deg`).
    /// Default [-0.2, 0.2].
    pub forecast_scale_rel: Range,
    /// `wind`: direction error of the onboard wind forecast, deg. Default [-15, 15].
    pub forecast_dir_deg: Range,
    /// `gust`: horizontal 1-cosine gust amplitude, m/s. Default [0, 15].
    pub gust_mps: Range,
    /// `gust`: gust direction, deg from y towards z. Default [0, 360].
    pub gust_dir_deg: Range,
    /// `gust`: altitude where the gust starts, m. Default [500, 10 000].
    pub gust_alt_m: Range,
    /// `gust`: build-up length (fixed), m. Default 200; hold 0, ramps down.
    pub gust_length_m: f64,
    /// `turbulence`: Dryden RMS intensity (custom severity, every axis), m/s. Default [0, 3].
    pub turb_sigma_mps: Range,
    /// `turbulence`: Dryden scale length (fixed), m. Default 533.4 (1750 ft).
    pub turb_length_m: f64,
    /// `mass`: relative change of the initial mass. Default [-0.02, 0] (a booster cannot
    /// carry more than its full load, so only less propellant).
    pub initial_mass_rel: Range,
    /// `mass`: relative change of the dry mass (the flight software keeps its nominal value).
    /// Default [-0.02, 0.02].
    pub dry_mass_rel: Range,
    /// `engine`: relative change of the specific impulse. Default [-0.01, 0.01].
    pub isp_rel: Range,
    /// `engine`: relative change of the maximum thrust. Default [-0.03, 0.03].
    pub thrust_max_rel: Range,
    /// `engine`: relative change of the gimbal lag time constant. Default [-0.2, 0.5].
    pub gimbal_lag_rel: Range,
    /// `engine`: thrust bias added to `engine.thrust_bias_rel` (delivered = throttle-set x
    /// (1 + bias)). Default [-0.02, 0.02].
    pub thrust_bias_rel: Range,
    /// `engine`: thrust-line misalignment added to `engine.misalign_y_deg` and (drawn
    /// separately) `engine.misalign_z_deg`, deg. Default [-0.25, 0.25].
    pub misalign_deg: Range,
    /// `sensors`: position noise 1 sigma, m. Default [0, 2].
    pub pos_noise_m: Range,
    /// `sensors`: velocity noise 1 sigma, m/s. Default [0, 0.2].
    pub vel_noise_mps: Range,
    /// `sensors`: attitude noise 1 sigma, rad. Default [0, 1e-3].
    pub att_noise_rad: Range,
    /// `sensors`: rate noise 1 sigma, rad/s. Default [0, 1e-3].
    pub rate_noise_rps: Range,
    /// `sensors`: position bias per axis, m. Default [-2, 2].
    pub pos_bias_m: Range,
    /// `sensors`: velocity bias per axis, m/s. Default [-0.2, 0.2].
    pub vel_bias_mps: Range,
    /// `sensors`: rate bias per axis, rad/s. Default [-5e-4, 5e-4].
    pub rate_bias_rps: Range,
    /// `bus`: bit-error rate of each link. Default [0, 1e-6].
    pub ber: Range,
    /// `bus`: frame drop probability of each link. Default [0, 0.01].
    pub drop_prob: Range,
    /// `initial`: offset of the initial position per axis, m. Default [-500, 500].
    pub r0_m: Range,
    /// `initial`: offset of the initial velocity per axis, m/s. Default [-20, 20].
    pub v0_mps: Range,
    /// `initial`: attitude error angle about a uniformly random axis, deg. Default [0, 2].
    pub att_err_deg: Range,
    /// `initial`: initial body rate per axis, deg/s. Default [-0.5, 0.5].
    pub w0_dps: Range,
}

impl Default for DispersionConfig {
    fn default() -> Self {
        Self {
            cd_rel: [-0.2, 0.2],
            cl_rel: [-0.2, 0.2],
            xcp_rel: [-0.1, 0.1],
            wind_speed_mps: [0.0, 10.0],
            wind_scale: [0.5, 1.5],
            wind_dir_deg: [0.0, 360.0],
            forecast_scale_rel: [-0.2, 0.2],
            forecast_dir_deg: [-15.0, 15.0],
            gust_mps: [0.0, 15.0],
            gust_dir_deg: [0.0, 360.0],
            gust_alt_m: [500.0, 10_000.0],
            gust_length_m: 200.0,
            turb_sigma_mps: [0.0, 3.0],
            turb_length_m: 533.4,
            initial_mass_rel: [-0.02, 0.0],
            dry_mass_rel: [-0.02, 0.02],
            isp_rel: [-0.01, 0.01],
            thrust_max_rel: [-0.03, 0.03],
            gimbal_lag_rel: [-0.2, 0.5],
            thrust_bias_rel: [-0.02, 0.02],
            misalign_deg: [-0.25, 0.25],
            pos_noise_m: [0.0, 2.0],
            vel_noise_mps: [0.0, 0.2],
            att_noise_rad: [0.0, 1e-3],
            rate_noise_rps: [0.0, 1e-3],
            pos_bias_m: [-2.0, 2.0],
            vel_bias_mps: [-0.2, 0.2],
            rate_bias_rps: [-5e-4, 5e-4],
            ber: [0.0, 1e-6],
            drop_prob: [0.0, 0.01],
            r0_m: [-500.0, 500.0],
            v0_mps: [-20.0, 20.0],
            att_err_deg: [0.0, 2.0],
            w0_dps: [-0.5, 0.5],
        }
    }
}

/// Physically valid bounds of each range (both ends must lie inside): relative changes keep
/// the dispersed quantity positive, speeds, noise levels and lengths are non-negative,
/// probabilities are in [0, 1]; the engine errors stay inside the plant's limits.
const LIMITS: [(&str, f64, f64); 32] = [
    ("cd_rel", -0.99, 10.0),
    ("cl_rel", -1.0, 10.0),
    ("xcp_rel", -0.99, 1.0),
    ("wind_speed_mps", 0.0, 200.0),
    ("wind_scale", 0.0, 20.0),
    ("wind_dir_deg", -720.0, 720.0),
    ("forecast_scale_rel", -1.0, 10.0),
    ("forecast_dir_deg", -180.0, 180.0),
    ("gust_mps", 0.0, 200.0),
    ("gust_dir_deg", -720.0, 720.0),
    ("gust_alt_m", 0.0, 1e5),
    ("turb_sigma_mps", 0.0, 50.0),
    ("initial_mass_rel", -0.99, 1.0),
    ("dry_mass_rel", -0.99, 1.0),
    ("isp_rel", -0.99, 1.0),
    ("thrust_max_rel", -0.99, 1.0),
    ("gimbal_lag_rel", -0.99, 100.0),
    ("thrust_bias_rel", -0.5, 0.5),
    ("misalign_deg", -5.0, 5.0),
    ("pos_noise_m", 0.0, 1e4),
    ("vel_noise_mps", 0.0, 1e3),
    ("att_noise_rad", 0.0, 1.0),
    ("rate_noise_rps", 0.0, 1.0),
    ("pos_bias_m", -1e4, 1e4),
    ("vel_bias_mps", -1e3, 1e3),
    ("rate_bias_rps", -1.0, 1.0),
    ("ber", 0.0, 1.0),
    ("drop_prob", 0.0, 1.0),
    ("r0_m", -1e5, 1e5),
    ("v0_mps", -1e3, 1e3),
    ("att_err_deg", 0.0, 180.0),
    ("w0_dps", -360.0, 360.0),
];

impl DispersionConfig {
    fn ranges(&self) -> [Range; 32] {
        [
            self.cd_rel,
            self.cl_rel,
            self.xcp_rel,
            self.wind_speed_mps,
            self.wind_scale,
            self.wind_dir_deg,
            self.forecast_scale_rel,
            self.forecast_dir_deg,
            self.gust_mps,
            self.gust_dir_deg,
            self.gust_alt_m,
            self.turb_sigma_mps,
            self.initial_mass_rel,
            self.dry_mass_rel,
            self.isp_rel,
            self.thrust_max_rel,
            self.gimbal_lag_rel,
            self.thrust_bias_rel,
            self.misalign_deg,
            self.pos_noise_m,
            self.vel_noise_mps,
            self.att_noise_rad,
            self.rate_noise_rps,
            self.pos_bias_m,
            self.vel_bias_mps,
            self.rate_bias_rps,
            self.ber,
            self.drop_prob,
            self.r0_m,
            self.v0_mps,
            self.att_err_deg,
            self.w0_dps,
        ]
    }

    /// Checks every range: finite, `lo <= hi`, and both ends physically valid (see the
    /// limits in the field docs and `docs/montecarlo.md`). The error is `(key, message)`.
    pub fn check(&self) -> Result<(), (String, String)> {
        for ((name, min, max), [lo, hi]) in LIMITS.iter().zip(self.ranges()) {
            let fail = |m: String| Err(((*name).to_string(), m));
            if !(lo.is_finite() && hi.is_finite()) {
                return fail(format!("bounds must be finite, got [{lo}, {hi}]"));
            }
            if lo > hi {
                return fail(format!("lower bound {lo} exceeds upper bound {hi}"));
            }
            if lo < *min || hi > *max {
                return fail(format!(
                    "range [{lo}, {hi}] leaves the physically valid interval [{min}, {max}]"
                ));
            }
        }
        for (name, x) in [
            ("gust_length_m", self.gust_length_m),
            ("turb_length_m", self.turb_length_m),
        ] {
            if !(x.is_finite() && x > 0.0 && x <= 1e5) {
                return Err((
                    name.to_string(),
                    format!("must be a positive length (at most 1e5 m), got {x}"),
                ));
            }
        }
        Ok(())
    }

    /// [`Self::check`] with the key in the message: `dispersion `key`: ...`.
    pub fn validate(&self) -> Result<(), String> {
        self.check()
            .map_err(|(key, m)| format!("dispersion `{key}`: {m}"))
    }
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: Range) -> f64 {
    // Always one draw per value, so the stream stays aligned whatever the ranges.
    let u = rng.random::<f64>();
    if hi > lo { lo + (hi - lo) * u } else { lo }
}

/// A stream of one group in one run.
fn stream(run_seed: u64, group: Group) -> ChaCha8Rng {
    let mut tag = 0xD15E_u64;
    for b in group.name().bytes() {
        tag = splitmix64(tag ^ u64::from(b));
    }
    ChaCha8Rng::seed_from_u64(splitmix64(run_seed ^ tag))
}

fn horizontal(speed: f64, dir_deg: f64) -> [f64; 3] {
    let a = dir_deg.to_radians();
    [0.0, speed * a.cos(), speed * a.sin()]
}

/// Applies the draws of `groups` for the run seeded `run_seed` to `setup` (a copy of the base)
/// and returns the drawn values in column order (see [`Group::columns`]).
pub fn apply(
    setup: &mut FlightSetup,
    groups: &[Group],
    cfg: &DispersionConfig,
    run_seed: u64,
) -> Vec<f64> {
    let mut values = Vec::new();
    for &g in groups {
        let mut r = stream(run_seed, g);
        let p = &mut setup.plant;
        match g {
            Group::Aero => {
                let cd = 1.0 + uniform(&mut r, cfg.cd_rel);
                let cl = 1.0 + uniform(&mut r, cfg.cl_rel);
                p.aero.cd_factor *= cd;
                p.aero.cl_factor *= cl;
                values.extend([p.aero.cd_factor, p.aero.cl_factor]);
            }
            Group::Cp => {
                p.aero.xcp_factor *= 1.0 + uniform(&mut r, cfg.xcp_rel);
                values.push(p.aero.xcp_factor);
            }
            Group::Wind => {
                let dir = uniform(&mut r, cfg.wind_dir_deg);
                let env = &mut p.environment;
                let scale = match &env.wind {
                    WindProfile::None => {
                        let speed = uniform(&mut r, cfg.wind_speed_mps);
                        env.wind = WindProfile::PowerLaw {
                            ref_wind_mps: horizontal(speed, dir),
                            ref_alt_m: 10.0,
                            exponent: 1.0 / 7.0,
                            max_alt_m: 10_000.0,
                        };
                        speed
                    }
                    WindProfile::PowerLaw { .. } | WindProfile::Table { .. } => {
                        let scale = uniform(&mut r, cfg.wind_scale);
                        env.wind = env.wind.rotated(dir, scale);
                        scale
                    }
                };
                // The forecast error comes last in the stream, so the truth draws above are
                // those of campaigns without it.
                let fc_scale = 1.0 + uniform(&mut r, cfg.forecast_scale_rel);
                let fc_dir = uniform(&mut r, cfg.forecast_dir_deg);
                setup.forecast_error = crate::flight::ForecastError {
                    scale: fc_scale,
                    dir_deg: fc_dir,
                };
                values.extend([scale, dir, fc_scale, fc_dir]);
            }
            Group::Gust => {
                let amp = uniform(&mut r, cfg.gust_mps);
                let dir = uniform(&mut r, cfg.gust_dir_deg);
                let alt = uniform(&mut r, cfg.gust_alt_m);
                p.environment.gusts.push(Gust {
                    amplitude_mps: horizontal(amp, dir),
                    start_alt_m: alt,
                    length_m: cfg.gust_length_m,
                    hold_m: 0.0,
                    ramp_down: true,
                });
                values.extend([amp, dir, alt]);
            }
            Group::Turbulence => {
                let sigma = uniform(&mut r, cfg.turb_sigma_mps);
                let t = &mut p.environment.turbulence;
                t.enabled = true;
                t.severity = Severity::Custom;
                t.sigma_mps = sigma;
                t.length_m = cfg.turb_length_m;
                values.push(sigma);
            }
            Group::Mass => {
                let m0 = p.initial.mass_kg * (1.0 + uniform(&mut r, cfg.initial_mass_rel));
                let dry = p.mass.dry_mass_kg * (1.0 + uniform(&mut r, cfg.dry_mass_rel));
                p.initial.mass_kg = m0;
                p.mass.dry_mass_kg = dry;
                setup.dry_mass_kg = dry;
                values.extend([m0, dry]);
            }
            Group::Engine => {
                let e = &mut p.engine;
                e.isp_s *= 1.0 + uniform(&mut r, cfg.isp_rel);
                e.thrust_max_n *= 1.0 + uniform(&mut r, cfg.thrust_max_rel);
                e.gimbal_lag_s *= 1.0 + uniform(&mut r, cfg.gimbal_lag_rel);
                // Drawn after the older engine values, so their draws are unchanged.
                e.thrust_bias_rel += uniform(&mut r, cfg.thrust_bias_rel);
                e.misalign_y_deg += uniform(&mut r, cfg.misalign_deg);
                e.misalign_z_deg += uniform(&mut r, cfg.misalign_deg);
                values.extend([
                    e.isp_s,
                    e.thrust_max_n,
                    e.gimbal_lag_s,
                    e.thrust_bias_rel,
                    e.misalign_y_deg,
                    e.misalign_z_deg,
                ]);
            }
            Group::Sensors => {
                let s = &mut p.sensors;
                s.position_noise_m = uniform(&mut r, cfg.pos_noise_m);
                s.velocity_noise_mps = uniform(&mut r, cfg.vel_noise_mps);
                s.attitude_noise_rad = uniform(&mut r, cfg.att_noise_rad);
                s.rate_noise_rps = uniform(&mut r, cfg.rate_noise_rps);
                values.extend([
                    s.position_noise_m,
                    s.velocity_noise_mps,
                    s.attitude_noise_rad,
                    s.rate_noise_rps,
                ]);
                for (v, range) in [
                    (&mut s.position_bias_m, cfg.pos_bias_m),
                    (&mut s.velocity_bias_mps, cfg.vel_bias_mps),
                    (&mut s.rate_bias_rps, cfg.rate_bias_rps),
                ] {
                    for x in v.iter_mut() {
                        let b = uniform(&mut r, range);
                        *x += b;
                        values.push(*x);
                    }
                }
            }
            Group::Bus => {
                for link in [&mut setup.uplink, &mut setup.downlink] {
                    link.ber = uniform(&mut r, cfg.ber);
                    link.drop_prob = uniform(&mut r, cfg.drop_prob);
                    values.extend([link.ber, link.drop_prob]);
                }
            }
            Group::Initial => {
                let i = &mut p.initial;
                let dr: [f64; 3] = std::array::from_fn(|_| uniform(&mut r, cfg.r0_m));
                let dv: [f64; 3] = std::array::from_fn(|_| uniform(&mut r, cfg.v0_mps));
                let angle_deg = uniform(&mut r, cfg.att_err_deg);
                // Uniform axis on the sphere.
                let z = 2.0 * r.random::<f64>() - 1.0;
                let phi = std::f64::consts::TAU * r.random::<f64>();
                let rho = (1.0 - z * z).max(0.0).sqrt();
                let axis = Vector3::new(rho * phi.cos(), rho * phi.sin(), z);
                let w: [f64; 3] = std::array::from_fn(|_| uniform(&mut r, cfg.w0_dps));
                for k in 0..3 {
                    i.position_m[k] += dr[k];
                    i.velocity_mps[k] += dv[k];
                    i.omega_b_rps[k] += w[k].to_radians();
                }
                let q_nom = match i.q_bi {
                    Some(q) => Some(nalgebra::Vector4::from(q)),
                    None => plant::attitude::from_body_x_axis(&-Vector3::from(i.velocity_mps)),
                };
                if let Some(q_nom) = q_nom {
                    let dq =
                        plant::attitude::from_rotation_vector(&(axis * angle_deg.to_radians()));
                    let q = plant::attitude::compose(&dq, &q_nom);
                    let q = q / q.norm();
                    i.q_bi = Some([q[0], q[1], q[2], q[3]]);
                }
                values.extend(dr);
                values.extend(dv);
                values.push(angle_deg);
                values.extend(w);
            }
        }
    }
    values
}

/// The CSV columns of `groups`, in order.
pub fn columns(groups: &[Group]) -> Vec<&'static str> {
    groups
        .iter()
        .flat_map(|g| g.columns().iter().copied())
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    /// `LIMITS` and `ranges()` are aligned by position: each limit's name is the serde key of
    /// the range it checks, and every range field is covered.
    #[test]
    fn every_range_is_checked_under_its_own_name() {
        let default = serde_json::to_value(DispersionConfig::default()).unwrap();
        let ranges = default
            .as_object()
            .unwrap()
            .iter()
            .filter(|(_, v)| v.is_array())
            .count();
        assert_eq!(ranges, LIMITS.len());
        for (name, _, max) in LIMITS {
            let mut v = default.clone();
            v[name] = serde_json::json!([max, max * 2.0 + 1.0]);
            let cfg: DispersionConfig = serde_json::from_value(v).unwrap();
            assert_eq!(cfg.check().unwrap_err().0, name);
        }
        assert!(DispersionConfig::default().check().is_ok());
    }
}
