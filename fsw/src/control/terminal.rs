//! Terminal descent law: what control flies once the guidance plan has run out.
//!
//! A plan ends at its predicted touchdown. If the vehicle is not on the ground then (it is
//! high, low, or still moving sideways because the plan was flown imperfectly), holding the
//! last node's thrust would climb or crash. From then on control follows a velocity-command
//! law towards the target, which needs no optimiser:
//!
//! ```text
//! v_des,x  = v_t,x - k_h max(h, 0),  limited to [-V_SINK_MAX, v_t,x]
//! v_des,yz = -k_r (r_yz - r_t,yz),    each limited to ±V_SIDE_MAX
//! a_cmd,x  = g + k_v (v_des,x - v_x) + dv_des,x/dt
//! a_cmd,yz = k_vh (v_des,yz - v_yz)     (inertial, x up; then limited)
//! T_cmd    = m a_cmd
//! ```
//!
//! The vertical acceleration command is kept within `[A_UP_MIN_G, A_UP_MAX_G]` g (the
//! thrust always points up) and the horizontal one within `TILT_MAX` of the vertical, so
//! the attitude loop is never asked for a large or sudden rotation. Below
//! `TILT_FADE_ALT_M` above the pad (the inertial origin) the tilt limit shrinks with the
//! altitude, down to `TILT_FADE_MIN` of it, so the vehicle touches down upright.
//!
//! The vertical channel is a first-order approach of the target sink rate; the horizontal
//! channels null the miss. The attitude loop then points the body along `T_cmd` as usual.

use crate::state::vec::V3;

/// Sink-rate gain on the height above the target, 1/s.
pub const K_HEIGHT: f64 = 0.12;
/// Horizontal position gain, 1/s.
pub const K_SIDE: f64 = 0.15;
/// Vertical velocity gain, 1/s (thrust magnitude: no attitude in the loop).
pub const K_VELOCITY: f64 = 2.5;
/// Horizontal velocity gain, 1/s. The horizontal channels act through the attitude loop
/// (about 2 rad/s), so they are kept about five times slower.
pub const K_VELOCITY_SIDE: f64 = 0.25;
/// Largest sink rate commanded, m/s.
pub const V_SINK_MAX: f64 = 40.0;
/// Largest horizontal speed commanded, m/s.
pub const V_SIDE_MAX: f64 = 5.0;
/// Smallest vertical acceleration command, in g.
pub const A_UP_MIN_G: f64 = 0.3;
/// Largest vertical acceleration command, in g.
pub const A_UP_MAX_G: f64 = 3.0;
/// Largest tilt of the thrust from the vertical, as tan(angle) (about 8.5 deg).
pub const TILT_MAX_TAN: f64 = 0.15;
/// Below this altitude above the pad the tilt limit shrinks in proportion, m: the vehicle
/// touches down upright rather than still nulling the last metre of miss.
pub const TILT_FADE_ALT_M: f64 = 20.0;
/// Smallest fraction of [`TILT_MAX_TAN`] the fade leaves (at the ground).
pub const TILT_FADE_MIN: f64 = 0.15;

/// Thrust vector (inertial, N) of the terminal law.
pub fn terminal_thrust(
    r_i_m: V3,
    v_i_mps: V3,
    mass_kg: f64,
    g_mps2: f64,
    target_r_i_m: V3,
    target_v_i_mps: V3,
) -> V3 {
    let h = (r_i_m[0] - target_r_i_m[0]).max(0.0);
    let v_sink = (target_v_i_mps[0] - K_HEIGHT * h).clamp(-V_SINK_MAX, target_v_i_mps[0]);
    let side = |k: usize| (-K_SIDE * (r_i_m[k] - target_r_i_m[k])).clamp(-V_SIDE_MAX, V_SIDE_MAX);
    let v_des = [v_sink, side(1), side(2)];
    // Feed-forward of d(v_des,x)/dt = -k_h dh/dt while the sink command is not limited, so
    // the sink rate follows the command without lag and meets v_t,x at the target height.
    let unclamped = h > 0.0 && v_sink > -V_SINK_MAX && v_sink < target_v_i_mps[0];
    let feed_forward = if unclamped {
        -K_HEIGHT * v_i_mps[0]
    } else {
        0.0
    };
    let a_up = (g_mps2 + K_VELOCITY * (v_des[0] - v_i_mps[0]) + feed_forward)
        .clamp(A_UP_MIN_G * g_mps2, A_UP_MAX_G * g_mps2);
    let mut a_y = K_VELOCITY_SIDE * (v_des[1] - v_i_mps[1]);
    let mut a_z = K_VELOCITY_SIDE * (v_des[2] - v_i_mps[2]);
    let a_h = libm::sqrt(a_y * a_y + a_z * a_z);
    let fade = (r_i_m[0] / TILT_FADE_ALT_M).clamp(TILT_FADE_MIN, 1.0);
    let a_h_max = TILT_MAX_TAN * fade * a_up;
    if a_h > a_h_max && a_h > 0.0 {
        a_y *= a_h_max / a_h;
        a_z *= a_h_max / a_h;
    }
    [mass_kg * a_up, mass_kg * a_y, mass_kg * a_z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_at_target_rate_needs_weight_only() {
        // At the target with the target velocity: thrust balances gravity.
        let t = terminal_thrust(
            [0.0; 3],
            [-5.0, 0.0, 0.0],
            3000.0,
            9.81,
            [0.0; 3],
            [-5.0, 0.0, 0.0],
        );
        assert!((t[0] - 3000.0 * 9.81).abs() < 1e-9 && t[1] == 0.0 && t[2] == 0.0);
    }

    #[test]
    fn climbing_vehicle_is_sent_down_and_miss_is_nulled() {
        // 60 m up, climbing at 2 m/s, 10 m east of the pad.
        let t = terminal_thrust(
            [60.0, 10.0, 0.0],
            [2.0, 0.0, 0.0],
            3000.0,
            9.81,
            [0.0; 3],
            [-5.0, 0.0, 0.0],
        );
        assert!(t[0] < 3000.0 * 9.81, "less than the weight: descend");
        assert!(t[1] < 0.0, "thrust west to return to the pad");
    }

    /// A point mass under this law reaches the ground at the target sink rate, on the pad.
    #[test]
    fn closed_loop_point_mass_lands_softly_on_target() {
        let (g, m, dt) = (9.81, 3000.0, 0.01);
        // What the law is for: small leftovers when the plan ends (here 100 m up, 4.5 m off).
        let (mut r, mut v) = ([100.0, 4.0, -2.0], [-8.0, 0.5, 0.0]);
        for _ in 0..20_000 {
            let t = terminal_thrust(r, v, m, g, [0.0; 3], [-5.0, 0.0, 0.0]);
            for k in 0..3 {
                let a = t[k] / m - if k == 0 { g } else { 0.0 };
                v[k] += a * dt;
                r[k] += v[k] * dt;
            }
            if r[0] <= 0.0 {
                break;
            }
        }
        assert!(r[0] <= 0.0, "reached the ground");
        assert!((v[0] + 5.0).abs() < 0.5, "sink rate {}", v[0]);
        assert!(r[1].hypot(r[2]) < 2.0, "miss {:?}", r);
    }

    #[test]
    fn tilt_limit_fades_to_the_ground() {
        // 50 m off the pad: the horizontal command saturates at the tilt limit, which
        // is the full limit at 30 m and TILT_FADE_MIN of it at 1 m.
        let tilt = |alt: f64| {
            let t = terminal_thrust(
                [alt, 50.0, 0.0],
                [-5.0, 0.0, 0.0],
                3000.0,
                9.81,
                [10.0, 0.0, 0.0],
                [-5.0, 0.0, 0.0],
            );
            t[1].hypot(t[2]) / t[0]
        };
        assert!((tilt(30.0) - TILT_MAX_TAN).abs() < 1e-12, "{}", tilt(30.0));
        assert!((tilt(1.0) - TILT_MAX_TAN * TILT_FADE_MIN).abs() < 1e-12);
        assert!((tilt(10.0) - TILT_MAX_TAN * 10.0 / TILT_FADE_ALT_M).abs() < 1e-12);
    }

    /// Below a landing gate the law holds the target sink rate to the ground.
    #[test]
    fn below_the_gate_the_sink_rate_is_held() {
        let (g, m, dt) = (9.81, 3000.0, 0.01);
        let (mut r, mut v) = ([10.0, 1.0, 0.0], [-9.0, 0.0, 0.0]);
        while r[0] > 0.0 {
            let t = terminal_thrust(r, v, m, g, [10.0, 0.0, 0.0], [-5.0, 0.0, 0.0]);
            for k in 0..3 {
                v[k] += (t[k] / m - if k == 0 { g } else { 0.0 }) * dt;
                r[k] += v[k] * dt;
            }
        }
        assert!((v[0] + 5.0).abs() < 0.3, "sink rate {}", v[0]);
    }
}
