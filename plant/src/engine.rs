//! Engine and thrust-vector control (TVC): throttle and gimbal actuator dynamics, thrust force
//! and moment (paper Eq. 4) and mass flow (paper Eq. 1).
//!
//! Actuator states are part of the integrated state, so they evolve continuously inside a step:
//! - gimbal angle `delta` (for each of `beta_y`, `beta_z`): the command is clamped to
//!   `+-gimbal_limit`, then `delta_dot = clamp((delta_cmd - delta) / tau_g, -rate, +rate)`: a
//!   first-order lag with a rate limit (the angle never leaves the limit);
//! - delivered thrust `T` while the engine is on: the command is clamped to
//!   `[thrust_min, thrust_max]`, then `T_dot = clamp((T_cmd - T) / tau_T, -rate, +rate)`.
//!   At ignition `T` starts at `thrust_min`; at shutdown it drops to zero at once.
//!
//! `T` is the thrust the throttle delivers on a nominal engine. A real engine's off-nominal
//! behaviour is two fixed errors, both zero by default (Monte-Carlo dispersions):
//! - **thrust bias** `b` (`thrust_bias_rel`): the engine delivers `(1 + b) T`, at the nominal
//!   `Isp` (so the propellant flow scales with it);
//! - **thrust-line misalignment** `(e_y, e_z)` (`misalign_y_deg`, `misalign_z_deg`): the thrust
//!   line through the pivot is rotated by `e_y` about body y and `e_z` about body z from where
//!   the gimbal angles put it, i.e. the thrust direction is the Eq. (4) direction of
//!   `(b_y + e_y, b_z + e_z)`. It is a mechanical offset, so the gimbal limit does not clamp it.
//!
//! Eq. (1) gives the mass flow `m_dot = -((1 + b) T + A_nozzle p_amb) / (Isp g0)` while the
//! engine burns (the second term is the back-pressure loss), and zero when it is off or out of
//! propellant. Thrust in body axes (Eq. 4, with the errors):
//! `F = (1 + b) T [cos a_y cos a_z, cos a_y sin a_z, -sin a_y]`, `a = b + e`, and its moment
//! about the CG `M = (x_PVP - x_CG) e_x x F`: the force acts at the pivot, so a misalignment
//! with zero gimbal angles gives the side force `(1 + b) T (-sin e_y)` along z and
//! `(1 + b) T cos e_y sin e_z` along y, and the torque `arm x` that force.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Engine and TVC configuration. Defaults are the project's choices (ARCHITECTURE.md §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EngineConfig {
    /// Vacuum specific impulse, s. Default 282 (paper Tab. 5).
    pub isp_s: f64,
    /// Standard gravity for the mass flow, m/s^2. Default 9.81 (paper Tab. 5).
    pub g0_mps2: f64,
    /// Nozzle exit area for the back-pressure term, m^2. Default 3.1416 (paper Tab. 5).
    pub nozzle_exit_area_m2: f64,
    /// Include the back-pressure term of Eq. (1). Default true.
    pub back_pressure: bool,
    /// Minimum delivered thrust while burning, N. Default 30 kN.
    pub thrust_min_n: f64,
    /// Maximum delivered thrust, N. Default 100 kN.
    pub thrust_max_n: f64,
    /// Throttle rate limit, N/s. Default 100 kN/s (full range in 0.7 s).
    pub throttle_rate_nps: f64,
    /// Throttle first-order lag time constant, s. Default 0.05.
    pub throttle_lag_s: f64,
    /// Gimbal angle limit (each axis), deg. Default 10.
    pub gimbal_limit_deg: f64,
    /// Gimbal rate limit, deg/s. Default 20.
    pub gimbal_rate_dps: f64,
    /// Gimbal first-order lag time constant, s. Default 0.05.
    pub gimbal_lag_s: f64,
    /// TVC pivot position from the base, m. Default 0.96 (paper Tab. 5).
    pub pivot_x_m: f64,
    /// Thrust bias: the engine delivers `(1 + thrust_bias_rel)` times the thrust its throttle
    /// is set to (at the nominal Isp). Must be within -0.5..=0.5. Default 0.
    pub thrust_bias_rel: f64,
    /// Thrust-line misalignment about body y (added to the gimbal angle `beta_T,y` in the
    /// thrust direction, not clamped), deg. Must be within +-5. Default 0.
    pub misalign_y_deg: f64,
    /// Thrust-line misalignment about body z (added to `beta_T,z`), deg. Must be within +-5.
    /// Default 0.
    pub misalign_z_deg: f64,
}

// 3.1416 m^2 is the paper's nozzle exit area (Tab. 5), not an approximation of pi.
#[allow(clippy::approx_constant)]
impl Default for EngineConfig {
    fn default() -> Self {
        Self {
            isp_s: 282.0,
            g0_mps2: 9.81,
            nozzle_exit_area_m2: 3.1416,
            back_pressure: true,
            thrust_min_n: 30_000.0,
            thrust_max_n: 100_000.0,
            throttle_rate_nps: 100_000.0,
            throttle_lag_s: 0.05,
            gimbal_limit_deg: 10.0,
            gimbal_rate_dps: 20.0,
            gimbal_lag_s: 0.05,
            pivot_x_m: 0.96,
            thrust_bias_rel: 0.0,
            misalign_y_deg: 0.0,
            misalign_z_deg: 0.0,
        }
    }
}

/// Actuator commands, held between control updates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ActuatorCommand {
    /// Engine on.
    pub engine_on: bool,
    /// Commanded delivered thrust, N (clamped to the engine's range).
    pub thrust_n: f64,
    /// Commanded gimbal angle about body y (`beta_T,y`), rad.
    pub gimbal_y_rad: f64,
    /// Commanded gimbal angle about body z (`beta_T,z`), rad.
    pub gimbal_z_rad: f64,
}

/// Precomputed engine parameters in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Engine {
    /// `Isp g0`, m/s.
    pub exhaust_velocity_mps: f64,
    /// Back-pressure area (0 if disabled), m^2.
    pub back_pressure_area_m2: f64,
    /// Thrust range, N.
    pub thrust_min_n: f64,
    /// Thrust range, N.
    pub thrust_max_n: f64,
    /// Throttle rate limit, N/s.
    pub throttle_rate_nps: f64,
    /// Throttle lag, s.
    pub throttle_lag_s: f64,
    /// Gimbal limit, rad.
    pub gimbal_limit_rad: f64,
    /// Gimbal rate limit, rad/s.
    pub gimbal_rate_rps: f64,
    /// Gimbal lag, s.
    pub gimbal_lag_s: f64,
    /// Pivot position, m.
    pub pivot_x_m: f64,
    /// `1 / throttle_lag_s`, 1/s.
    pub throttle_bandwidth_hz: f64,
    /// `1 / gimbal_lag_s`, 1/s.
    pub gimbal_bandwidth_hz: f64,
    /// `1 + thrust_bias_rel`: delivered over throttle-set thrust.
    pub thrust_scale: f64,
    /// Thrust-line misalignment about body y, rad.
    pub misalign_y_rad: f64,
    /// Thrust-line misalignment about body z, rad.
    pub misalign_z_rad: f64,
}

impl Engine {
    /// From a configuration.
    pub fn new(c: &EngineConfig) -> Self {
        Self {
            exhaust_velocity_mps: c.isp_s * c.g0_mps2,
            back_pressure_area_m2: if c.back_pressure {
                c.nozzle_exit_area_m2
            } else {
                0.0
            },
            thrust_min_n: c.thrust_min_n,
            thrust_max_n: c.thrust_max_n,
            throttle_rate_nps: c.throttle_rate_nps,
            throttle_lag_s: c.throttle_lag_s,
            gimbal_limit_rad: c.gimbal_limit_deg.to_radians(),
            gimbal_rate_rps: c.gimbal_rate_dps.to_radians(),
            gimbal_lag_s: c.gimbal_lag_s,
            pivot_x_m: c.pivot_x_m,
            throttle_bandwidth_hz: 1.0 / c.throttle_lag_s,
            gimbal_bandwidth_hz: 1.0 / c.gimbal_lag_s,
            thrust_scale: 1.0 + c.thrust_bias_rel,
            misalign_y_rad: c.misalign_y_deg.to_radians(),
            misalign_z_rad: c.misalign_z_deg.to_radians(),
        }
    }

    /// Commanded thrust clamped to the range (NaN commands map to the minimum).
    pub fn clamp_thrust(&self, t_n: f64) -> f64 {
        if t_n.is_nan() {
            self.thrust_min_n
        } else {
            t_n.clamp(self.thrust_min_n, self.thrust_max_n)
        }
    }

    /// Commanded gimbal angle clamped to the limit (NaN maps to 0).
    pub fn clamp_gimbal(&self, d_rad: f64) -> f64 {
        if d_rad.is_nan() {
            0.0
        } else {
            d_rad.clamp(-self.gimbal_limit_rad, self.gimbal_limit_rad)
        }
    }

    /// Thrust rate for state `t_n` towards the (clamped) command.
    pub fn thrust_rate(&self, t_n: f64, cmd_n: f64) -> f64 {
        ((cmd_n - t_n) * self.throttle_bandwidth_hz)
            .clamp(-self.throttle_rate_nps, self.throttle_rate_nps)
    }

    /// Gimbal rate for state `d_rad` towards the (clamped) command.
    pub fn gimbal_rate(&self, d_rad: f64, cmd_rad: f64) -> f64 {
        ((cmd_rad - d_rad) * self.gimbal_bandwidth_hz)
            .clamp(-self.gimbal_rate_rps, self.gimbal_rate_rps)
    }

    /// Mass flow (negative while burning) for the throttle-set thrust `thrust_n`, kg/s: the
    /// delivered thrust `(1 + bias) thrust_n` at the nominal Isp, plus the back-pressure term.
    pub fn mass_rate(&self, burning: bool, thrust_n: f64, p_amb_pa: f64) -> f64 {
        if burning {
            -(self.thrust_scale * thrust_n + self.back_pressure_area_m2 * p_amb_pa)
                / self.exhaust_velocity_mps
        } else {
            0.0
        }
    }

    /// Delivered thrust force in body axes for the throttle-set thrust `thrust_n` and the
    /// gimbal angles: Eq. (4) with the thrust bias and the thrust-line misalignment, N.
    pub fn delivered_force_b(
        &self,
        thrust_n: f64,
        gimbal_y_rad: f64,
        gimbal_z_rad: f64,
    ) -> Vector3<f64> {
        Self::force_b(
            self.thrust_scale * thrust_n,
            gimbal_y_rad + self.misalign_y_rad,
            gimbal_z_rad + self.misalign_z_rad,
        )
    }

    /// Thrust force in body axes of an ideal engine (Eq. 4), N.
    pub fn force_b(thrust_n: f64, gimbal_y_rad: f64, gimbal_z_rad: f64) -> Vector3<f64> {
        let (sy, cy) = small_sin_cos(gimbal_y_rad);
        let (sz, cz) = small_sin_cos(gimbal_z_rad);
        thrust_n * Vector3::new(cy * cz, cy * sz, -sy)
    }

    /// Thrust moment about the CG in body axes (Eq. 4), N m.
    pub fn moment_b(&self, force_b_n: &Vector3<f64>, xcg_m: f64) -> Vector3<f64> {
        let arm = self.pivot_x_m - xcg_m;
        Vector3::new(0.0, -arm * force_b_n[2], arm * force_b_n[1])
    }
}

/// `sin` and `cos` by their Taylor series for gimbal-sized angles (`|x| <= 0.8 rad`, where the
/// truncation after the `x^17` / `x^18` terms is below 1e-18 relative: the result agrees with
/// the library functions to an ulp), the library functions otherwise. Several times faster
/// than `sin_cos`, and it is evaluated in every integrator stage.
#[inline]
pub fn small_sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > 0.8 {
        return x.sin_cos();
    }
    // Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!, k = 1..=9, folded at compile time.
    const S: [f64; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    const C: [f64; 9] = [
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 6_402_373_705_728_000.0,
    ];
    let x2 = x * x;
    let mut ps = S[7];
    for k in (0..7).rev() {
        ps = ps * x2 + S[k];
    }
    let mut pc = C[8];
    for k in (0..8).rev() {
        pc = pc * x2 + C[k];
    }
    (x + x * x2 * ps, 1.0 + x2 * pc)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn small_sin_cos_matches_the_library_to_an_ulp() {
        for k in -1000..=1000 {
            let x = 0.8 * f64::from(k) / 1000.0;
            let (s, c) = small_sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.sin().abs().max(1e-300),
                "{x}"
            );
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "{x}");
        }
        assert_eq!(small_sin_cos(2.0), 2f64.sin_cos());
        assert!(small_sin_cos(f64::NAN).0.is_nan());
    }

    fn engine(bias: f64, ey_deg: f64, ez_deg: f64) -> Engine {
        Engine::new(&EngineConfig {
            thrust_bias_rel: bias,
            misalign_y_deg: ey_deg,
            misalign_z_deg: ez_deg,
            ..EngineConfig::default()
        })
    }

    #[test]
    fn thrust_bias_scales_force_and_mass_flow_exactly() {
        let ideal = engine(0.0, 0.0, 0.0);
        for bias in [-0.02, 0.013, 0.02] {
            let e = engine(bias, 0.0, 0.0);
            for t in [30_000.0, 61_234.5, 100_000.0] {
                let f = e.delivered_force_b(t, 0.0, 0.0);
                assert_eq!(f, Vector3::new((1.0 + bias) * t, 0.0, 0.0));
                // With gimbal angles the direction is unchanged, only the magnitude scales.
                let f = e.delivered_force_b(t, 0.03, -0.05);
                let f0 = ideal.delivered_force_b(t, 0.03, -0.05);
                assert!(
                    (f - (1.0 + bias) * f0).norm() <= 1e-15 * f.norm(),
                    "{f} {f0}"
                );
                // Mass flow at the nominal Isp: the delivered thrust plus back pressure.
                let p = 12_000.0;
                let mdot = e.mass_rate(true, t, p);
                let a = EngineConfig::default().nozzle_exit_area_m2;
                let expect = -((1.0 + bias) * t + a * p) / (282.0 * 9.81);
                assert!(
                    (mdot - expect).abs() <= 1e-15 * expect.abs(),
                    "{mdot} {expect}"
                );
                assert_eq!(e.mass_rate(false, t, p), 0.0);
            }
        }
        assert_eq!(ideal.delivered_force_b(50_000.0, 0.0, 0.0)[0], 50_000.0);
    }

    #[test]
    fn misalignment_gives_the_analytic_side_force_and_torque() {
        let (ey_deg, ez_deg) = (0.25_f64, -0.2_f64);
        let e = engine(0.0, ey_deg, ez_deg);
        let (ey, ez) = (ey_deg.to_radians(), ez_deg.to_radians());
        let t = 80_000.0;
        let xcg = 5.1;
        let arm = 0.96 - xcg;
        // Gimbal at zero: the thrust line is the misalignment alone.
        let f = e.delivered_force_b(t, 0.0, 0.0);
        let expect_f = Vector3::new(
            t * ey.cos() * ez.cos(),
            t * ey.cos() * ez.sin(),
            -t * ey.sin(),
        );
        assert!((f - expect_f).norm() <= 1e-9, "{f} vs {expect_f}");
        // Side forces: -T sin(e_y) along z (~349 N for 0.25 deg at 80 kN), T cos e_y sin e_z
        // along y.
        assert!((f[2] + 349.065).abs() < 1e-2, "{}", f[2]);
        let m = e.moment_b(&f, xcg);
        // M = arm e_x x F = (0, -arm F_z, arm F_y), about the CG.
        let expect_m = Vector3::new(0.0, arm * t * ey.sin(), arm * t * ey.cos() * ez.sin());
        assert!((m - expect_m).norm() <= 1e-8, "{m} vs {expect_m}");
        assert!(m[1] < 0.0 && m[2] > 0.0, "{m}");
        // The gimbal angles add to the misalignment, and the limit does not clamp it.
        let lim = e.clamp_gimbal(1.0);
        let f = e.delivered_force_b(t, lim, 0.0);
        assert!((f[2] + t * (lim + ey).sin()).abs() < 1e-9, "{f}");
        // A zero misalignment leaves the ideal Eq. (4) force.
        let ideal = engine(0.0, 0.0, 0.0);
        assert_eq!(
            ideal.delivered_force_b(t, 0.02, 0.01),
            Engine::force_b(t, 0.02, 0.01)
        );
    }

    #[test]
    fn the_plant_applies_bias_and_misalignment() {
        use crate::{Plant, PlantConfig};
        let cfg = |bias: f64, ey: f64, ez: f64| {
            let mut c = PlantConfig::default();
            c.initial.engine_on = true;
            c.initial.thrust_n = 60_000.0;
            c.engine.thrust_bias_rel = bias;
            c.engine.misalign_y_deg = ey;
            c.engine.misalign_z_deg = ez;
            c
        };
        let ideal = Plant::new(cfg(0.0, 0.0, 0.0), 1).unwrap().diagnostics();
        let biased = Plant::new(cfg(0.02, 0.0, 0.0), 1).unwrap().diagnostics();
        assert!((biased.thrust_b_n[0] - 1.02 * ideal.thrust_b_n[0]).abs() <= 1e-9);
        assert_eq!(ideal.thrust_b_n[0], 60_000.0);
        let p = ideal.atmosphere.pressure_pa;
        let ratio = biased.mass_flow_kgps / ideal.mass_flow_kgps;
        let a = EngineConfig::default().nozzle_exit_area_m2;
        let expect = (1.02 * 60_000.0 + a * p) / (60_000.0 + a * p);
        assert!((ratio - expect).abs() < 1e-12, "{ratio} {expect}");
        let mis = Plant::new(cfg(0.0, 0.25, 0.25), 1).unwrap().diagnostics();
        let (ey, ez) = (0.25_f64.to_radians(), 0.25_f64.to_radians());
        let arm = 0.96 - mis.xcg_m;
        let t = 60_000.0;
        assert!((mis.thrust_b_n[1] - t * ey.cos() * ez.sin()).abs() < 1e-9);
        assert!((mis.thrust_b_n[2] + t * ey.sin()).abs() < 1e-9);
        assert!((mis.thrust_moment_b_nm[1] - arm * t * ey.sin()).abs() < 1e-8);
        assert!((mis.thrust_moment_b_nm[2] - arm * t * ey.cos() * ez.sin()).abs() < 1e-8);
        assert_eq!(ideal.thrust_moment_b_nm, [0.0; 3]);
    }

    #[test]
    fn out_of_range_engine_errors_are_refused_by_name() {
        let mut c = crate::PlantConfig::default();
        c.engine.thrust_bias_rel = 0.7;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "engine.thrust_bias_rel", "{e}");
        let mut c = crate::PlantConfig::default();
        c.engine.misalign_z_deg = f64::NAN;
        assert_eq!(c.validate().unwrap_err().field, "engine.misalign_z_deg");
        let mut c = crate::PlantConfig::default();
        c.engine.misalign_y_deg = -6.0;
        assert_eq!(c.validate().unwrap_err().field, "engine.misalign_y_deg");
    }
}
