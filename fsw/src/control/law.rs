//! The control law of one control tick.

use super::pid::{Pid, PidLimits};
use super::schedule::{ScheduleInput, scheduled_gains};
use crate::cfg::{ControlConfig, LimitsConfig, PidGains, VehicleConfig};
use crate::state::vec::{V3, add, dcm_bi, mul, norm, scale, sub};
use crate::traj::Node;

/// What the law needs at one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlInput {
    /// Control period, s.
    pub dt_s: f64,
    /// Position, inertial, m.
    pub r_i_m: V3,
    /// Velocity, inertial, m/s.
    pub v_i_mps: V3,
    /// Attitude, scalar-last.
    pub q_bi: [f64; 4],
    /// Body rate, rad/s.
    pub omega_b_rps: V3,
    /// Mass estimate, kg.
    pub mass_kg: f64,
    /// Reference node sampled from the trajectory at the current time.
    pub reference: Node,
    /// Normalised time of flight.
    pub tau: f64,
    /// Dynamic pressure estimate, Pa.
    pub qbar_pa: f64,
}

/// Dynamic pressure above which the tracking correction is limited to the configured
/// `tracking_max_accel_mps2`, Pa. Below it the limit grows as `Q_TRACK_FULL_PA / q`, up to
/// [`TRACK_LOW_Q_FACTOR`] times the configured value: a correction turns the thrust off the
/// airflow, which costs trim authority and unmodelled lift only at high dynamic pressure,
/// while near the ground the plan's last seconds need the larger correction.
pub const Q_TRACK_FULL_PA: f64 = 20_000.0;
/// Largest growth of the tracking-correction limit at low dynamic pressure.
pub const TRACK_LOW_Q_FACTOR: f64 = 4.0;

/// Tracking-correction limit at dynamic pressure `qbar_pa`, m/s^2.
pub fn tracking_accel_limit(configured_mps2: f64, qbar_pa: f64) -> f64 {
    let factor = if qbar_pa > Q_TRACK_FULL_PA / TRACK_LOW_Q_FACTOR {
        (Q_TRACK_FULL_PA / qbar_pa).clamp(1.0, TRACK_LOW_Q_FACTOR)
    } else {
        TRACK_LOW_Q_FACTOR
    };
    configured_mps2 * factor
}

/// What the law commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// Thrust magnitude command, N.
    pub thrust_n: f64,
    /// Gimbal about body y (β_T,y), rad.
    pub gimbal_y_rad: f64,
    /// Gimbal about body z (β_T,z), rad.
    pub gimbal_z_rad: f64,
    /// Commanded thrust vector (after tracking and limits), inertial, N.
    pub thrust_cmd_i_n: V3,
    /// Pitch and yaw attitude errors (reference relative to body), rad.
    pub attitude_error_rad: [f64; 2],
    /// `true` when a gimbal output was limited this tick.
    pub saturated: bool,
    /// Nearest gain-schedule slot.
    pub slot: usize,
    /// Gains used (pitch, yaw).
    pub gains: [PidGains; 2],
}

/// Pitch and yaw errors of the desired body-x direction `d_i` (inertial, any length):
/// `d_b = A(q) d_i`, `e_pitch = atan2(-d_b,z, d_b,x)` (rotation about +y_B that brings x_B
/// onto d), `e_yaw = atan2(d_b,y, d_b,x)` (about +z_B).
pub fn attitude_errors(q_bi: [f64; 4], d_i: V3) -> [f64; 2] {
    let d_b = mul(&dcm_bi(q_bi), d_i);
    [libm::atan2(-d_b[2], d_b[0]), libm::atan2(d_b[1], d_b[0])]
}

/// Limits the angle between `t` and the vertical (+x) to `max_rad`, keeping its azimuth.
fn limit_pointing(t: V3, max_rad: f64) -> V3 {
    let mag = norm(t);
    if mag.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return [1.0, 0.0, 0.0];
    }
    let horizontal = libm::sqrt(t[1] * t[1] + t[2] * t[2]);
    let angle = libm::atan2(horizontal, t[0]);
    if angle <= max_rad {
        return t;
    }
    let (s, c) = (libm::sin(max_rad), libm::cos(max_rad));
    let (hy, hz) = if horizontal > 0.0 {
        (t[1] / horizontal, t[2] / horizontal)
    } else {
        (0.0, 0.0)
    };
    [mag * c, mag * s * hy, mag * s * hz]
}

/// The control law's state: two PID axes and the last commands (for rate limits).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControlLaw {
    pitch: Pid,
    yaw: Pid,
    last_thrust_n: Option<f64>,
    track_integral: V3,
}

impl ControlLaw {
    /// A law at rest.
    pub const fn new() -> Self {
        Self {
            pitch: Pid::new(),
            yaw: Pid::new(),
            last_thrust_n: None,
            track_integral: [0.0; 3],
        }
    }

    /// Resets the integrators (after a saturation fault or a mode change).
    pub fn reset_integrators(&mut self) {
        self.pitch.reset();
        self.yaw.reset();
    }

    /// Clears the translational tracking integral (when no plan is being tracked, so that
    /// an integral built up on the last plan does not bias the terminal law).
    pub fn reset_tracking(&mut self) {
        self.track_integral = [0.0; 3];
    }

    /// Integrator states (pitch, yaw), rad s.
    pub fn integrals(&self) -> [f64; 2] {
        [self.pitch.integral(), self.yaw.integral()]
    }

    /// One control tick.
    pub fn step(
        &mut self,
        input: &ControlInput,
        vehicle: &VehicleConfig,
        limits: &LimitsConfig,
        control: &ControlConfig,
    ) -> ControlOutput {
        let reference = &input.reference;
        let mut thrust_i = reference.thrust_i_n;
        if control.tracking_enabled {
            // Track the reference *acceleration* with the current mass estimate, then add
            // the position/velocity/integral correction.
            if reference.mass_kg > 0.0 && input.mass_kg > 0.0 {
                thrust_i = scale(thrust_i, input.mass_kg / reference.mass_kg);
            }
            // PID on the position error: the integral removes the steady lag that a thrust
            // or drag bias leaves (clamped so that its share stays within the limit).
            let e_r = sub(reference.r_i_m, input.r_i_m);
            if control.tracking_ki > 0.0 && input.dt_s > 0.0 && e_r.iter().all(|x| x.is_finite()) {
                let lim = control.tracking_max_accel_mps2 / control.tracking_ki;
                for (i, e) in self.track_integral.iter_mut().zip(e_r) {
                    *i = (*i + e * input.dt_s).clamp(-lim, lim);
                }
            }
            let accel = add(
                add(
                    scale(e_r, control.tracking_kp),
                    scale(sub(reference.v_i_mps, input.v_i_mps), control.tracking_kd),
                ),
                scale(self.track_integral, control.tracking_ki),
            );
            let a = norm(accel);
            let a_max = tracking_accel_limit(control.tracking_max_accel_mps2, input.qbar_pa);
            let accel = if a > a_max && a > 0.0 {
                scale(accel, a_max / a)
            } else {
                accel
            };
            if accel.iter().all(|x| x.is_finite()) {
                thrust_i = add(thrust_i, scale(accel, input.mass_kg));
            }
        }
        if !thrust_i.iter().all(|x| x.is_finite()) {
            thrust_i = [limits.thrust_min_n, 0.0, 0.0];
        }
        let dir = limit_pointing(thrust_i, limits.pointing_max_rad);
        let mag = norm(dir).clamp(limits.thrust_min_n, limits.thrust_max_n);
        let mag = match self.last_thrust_n {
            Some(prev) => {
                let step = limits.throttle_rate_nps * input.dt_s;
                mag.clamp(prev - step, prev + step)
            }
            None => mag,
        };
        self.last_thrust_n = Some(mag);
        let n = norm(dir);
        let thrust_cmd = if n > 0.0 {
            scale(dir, mag / n)
        } else {
            [mag, 0.0, 0.0]
        };

        let errors = attitude_errors(input.q_bi, thrust_cmd);
        let b = vehicle.effectiveness(mag, input.mass_kg);
        let sched = |pitch: bool, b: f64| {
            scheduled_gains(
                control,
                pitch,
                &ScheduleInput {
                    tau: input.tau,
                    qbar_pa: input.qbar_pa,
                    effectiveness: b,
                },
            )
        };
        let (g_pitch, slot) = sched(true, b[0]);
        let (g_yaw, _) = sched(false, b[1]);
        let lim = PidLimits {
            out_max: limits.gimbal_max_rad,
            rate_max: limits.gimbal_rate_rps,
            integrator_max: control.integrator_limit,
        };
        let tf = control.deriv_filter_s;
        let u_pitch = self.pitch.update(
            &g_pitch,
            0.0,
            -errors[0],
            Some(input.omega_b_rps[1]),
            input.dt_s,
            tf,
            &lim,
        );
        let u_yaw = self.yaw.update(
            &g_yaw,
            0.0,
            -errors[1],
            Some(input.omega_b_rps[2]),
            input.dt_s,
            tf,
            &lim,
        );
        ControlOutput {
            thrust_n: mag,
            gimbal_y_rad: -u_pitch,
            gimbal_z_rad: -u_yaw,
            thrust_cmd_i_n: thrust_cmd,
            attitude_error_rad: errors,
            saturated: self.pitch.saturated() || self.yaw.saturated(),
            slot,
            gains: [g_pitch, g_yaw],
        }
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn tracking_limit_grows_only_at_low_dynamic_pressure() {
        assert_eq!(tracking_accel_limit(0.5, 60_000.0), 0.5);
        assert_eq!(tracking_accel_limit(0.5, Q_TRACK_FULL_PA), 0.5);
        assert!((tracking_accel_limit(0.5, 10_000.0) - 1.0).abs() < 1e-12);
        assert_eq!(tracking_accel_limit(0.5, 100.0), 0.5 * TRACK_LOW_Q_FACTOR);
        assert_eq!(tracking_accel_limit(0.5, 0.0), 0.5 * TRACK_LOW_Q_FACTOR);
        // Continuous at the corner.
        let corner = Q_TRACK_FULL_PA / TRACK_LOW_Q_FACTOR;
        assert!((tracking_accel_limit(0.5, corner * 1.000001) - 2.0).abs() < 1e-5);
    }

    use super::*;

    #[test]
    fn errors_have_the_documented_signs() {
        // Body aligned with inertial (q = identity): body x = inertial x (up).
        let q = [0.0, 0.0, 0.0, 1.0];
        // Desired direction tilted towards -z_B: positive pitch error.
        let e = attitude_errors(q, [1.0, 0.0, -0.1]);
        assert!(e[0] > 0.0 && e[1].abs() < 1e-15);
        let e = attitude_errors(q, [1.0, 0.1, 0.0]);
        assert!(e[1] > 0.0 && e[0].abs() < 1e-15);
        assert!((e[1] - libm::atan(0.1)).abs() < 1e-15);
    }

    fn input(r: V3, v: V3) -> ControlInput {
        ControlInput {
            dt_s: 0.02,
            r_i_m: r,
            v_i_mps: v,
            q_bi: [0.0, 0.0, 0.0, 1.0],
            omega_b_rps: [0.0; 3],
            mass_kg: 5000.0,
            reference: Node {
                t_s: 0.0,
                r_i_m: [1000.0, 0.0, 0.0],
                v_i_mps: [-50.0, 0.0, 0.0],
                mass_kg: 5000.0,
                thrust_i_n: [60_000.0, 0.0, 0.0],
            },
            tau: 0.5,
            qbar_pa: 1000.0,
        }
    }

    #[test]
    fn paper_mode_flies_the_reference_open_loop_and_tracking_corrects() {
        let cfg = crate::cfg::FlightConfig::defaults();
        let (v, l) = (cfg.vehicle(), cfg.limits());
        let mut c = cfg.control();
        // 20 m east of the reference and 2 m/s too fast downwards.
        let inp = input([1000.0, 20.0, 0.0], [-52.0, 0.0, 0.0]);
        // A correction limit the test's errors stay within (the default is tighter).
        c.tracking_max_accel_mps2 = 3.0;
        c.tracking_enabled = false;
        let open = ControlLaw::new().step(&inp, &v, &l, &c);
        assert_eq!(open.thrust_cmd_i_n, [60_000.0, 0.0, 0.0]);
        c.tracking_enabled = true;
        let closed = ControlLaw::new().step(&inp, &v, &l, &c);
        // More thrust up (brake the extra speed), a push west (negative y).
        let expected_up = 60_000.0 + 5000.0 * c.tracking_kd * 2.0;
        assert!(
            (closed.thrust_cmd_i_n[0] - expected_up).abs() < 1e-6,
            "{closed:?}"
        );
        let lateral = 5000.0 * (c.tracking_kp * 20.0 + c.tracking_ki * 20.0 * 0.02);
        assert!((closed.thrust_cmd_i_n[1] + lateral).abs() < 1e-6);
        // The body is vertical, the command leans west: yaw error negative, gimbal reacts.
        assert!(closed.attitude_error_rad[1] < 0.0 && closed.gimbal_z_rad != 0.0);
    }

    #[test]
    fn thrust_limits_and_throttle_rate() {
        let cfg = crate::cfg::FlightConfig::defaults();
        let (v, l, c) = (cfg.vehicle(), cfg.limits(), cfg.control());
        let mut law = ControlLaw::new();
        let mut inp = input([1000.0, 0.0, 0.0], [-50.0, 0.0, 0.0]);
        inp.reference.thrust_i_n = [10.0, 0.0, 0.0];
        assert_eq!(law.step(&inp, &v, &l, &c).thrust_n, l.thrust_min_n);
        inp.reference.thrust_i_n = [1.0e6, 0.0, 0.0];
        let next = law.step(&inp, &v, &l, &c).thrust_n;
        assert!((next - (l.thrust_min_n + l.throttle_rate_nps * 0.02)).abs() < 1e-9);
    }

    #[test]
    fn pointing_limit_keeps_azimuth() {
        let t = limit_pointing([1.0, 1.0, 1.0], 0.3);
        let h = libm::sqrt(t[1] * t[1] + t[2] * t[2]);
        assert!((libm::atan2(h, t[0]) - 0.3).abs() < 1e-12);
        assert!((t[1] - t[2]).abs() < 1e-12);
        assert!((norm(t) - libm::sqrt(3.0)).abs() < 1e-12);
    }
}
