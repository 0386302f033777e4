//! Onboard propagation of the state estimate.
//!
//! Translational model (inertial frame, x up), the paper's Eqs. (1), (2) and (5):
//!
//! ```text
//! r' = v
//! v' = (T_i + D_i) / m + g,      g = [-g0, 0, 0],  D_i = -½ ρ(h) |v| S C_D v
//! m' = -(|T_i| + A_nozzle p(h)) / (Isp g0)     (engine on; 0 when off)
//! ```
//!
//! with the thrust vector `T_i` held constant over the interval (the last command), the
//! onboard atmosphere ([`crate::atmos`]) and the onboard drag coefficient. Fixed-step
//! RK4 with at most [`OnboardModel::max_step_s`] per step; the attitude turns at the
//! constant body rate (exact for constant ω).

use super::handler::Estimate;
use super::vec::{V3, add, norm, scale};
use crate::atmos;

/// Parameters of the onboard model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OnboardModel {
    /// Standard gravity (and the constant gravity of the landing-site frame), m/s².
    pub g0_mps2: f64,
    /// Vacuum Isp, s.
    pub isp_s: f64,
    /// Nozzle exit area, m².
    pub nozzle_area_m2: f64,
    /// Reference area, m².
    pub ref_area_m2: f64,
    /// Drag coefficient (0 disables drag).
    pub cd: f64,
    /// Dry mass: the mass never drops below it, kg.
    pub dry_mass_kg: f64,
    /// Largest RK4 step, s.
    pub max_step_s: f64,
}

#[derive(Clone, Copy)]
struct X {
    r: V3,
    v: V3,
    m: f64,
}

fn deriv(model: &OnboardModel, x: &X, thrust_i_n: V3, engine_on: bool) -> X {
    let atm = atmos::sample(x.r[0]);
    let speed = norm(x.v);
    let drag = scale(
        x.v,
        -0.5 * atm.density_kgpm3 * speed * model.ref_area_m2 * model.cd,
    );
    let m = x.m.max(1e-3);
    let thrust = if engine_on { thrust_i_n } else { [0.0; 3] };
    let a = add(
        scale(add(thrust, drag), 1.0 / m),
        [-model.g0_mps2, 0.0, 0.0],
    );
    let mdot = if engine_on && x.m > model.dry_mass_kg {
        -(norm(thrust) + model.nozzle_area_m2 * atm.pressure_pa) / (model.isp_s * model.g0_mps2)
    } else {
        0.0
    };
    X {
        r: x.v,
        v: a,
        m: mdot,
    }
}

fn axpy(x: &X, k: f64, d: &X) -> X {
    X {
        r: add(x.r, scale(d.r, k)),
        v: add(x.v, scale(d.v, k)),
        m: x.m + k * d.m,
    }
}

/// Propagates `est` to `t_us` (forward only; an earlier `t_us` returns `est` unchanged)
/// with the thrust vector `thrust_i_n` held and the engine state `engine_on`.
pub fn propagate(
    model: &OnboardModel,
    est: &Estimate,
    t_us: u64,
    thrust_i_n: V3,
    engine_on: bool,
) -> Estimate {
    if t_us <= est.t_us {
        return *est;
    }
    let span_s = (t_us - est.t_us) as f64 * 1e-6;
    let max_step = if model.max_step_s > 0.0 {
        model.max_step_s
    } else {
        0.05
    };
    let steps = libm::ceil(span_s / max_step).clamp(1.0, 100_000.0) as u32;
    let h = span_s / steps as f64;
    let mut x = X {
        r: est.r_i_m,
        v: est.v_i_mps,
        m: est.mass_kg,
    };
    for _ in 0..steps {
        let k1 = deriv(model, &x, thrust_i_n, engine_on);
        let k2 = deriv(model, &axpy(&x, 0.5 * h, &k1), thrust_i_n, engine_on);
        let k3 = deriv(model, &axpy(&x, 0.5 * h, &k2), thrust_i_n, engine_on);
        let k4 = deriv(model, &axpy(&x, h, &k3), thrust_i_n, engine_on);
        let sum = X {
            r: add(add(k1.r, scale(k2.r, 2.0)), add(scale(k3.r, 2.0), k4.r)),
            v: add(add(k1.v, scale(k2.v, 2.0)), add(scale(k3.v, 2.0), k4.v)),
            m: k1.m + 2.0 * k2.m + 2.0 * k3.m + k4.m,
        };
        x = axpy(&x, h / 6.0, &sum);
        x.m = x.m.max(model.dry_mass_kg.min(est.mass_kg));
    }
    Estimate {
        t_us,
        r_i_m: x.r,
        v_i_mps: x.v,
        q_bi: propagate_attitude(est.q_bi, est.omega_b_rps, span_s),
        mass_kg: x.m,
        p_amb_pa: atmos::sample(x.r[0]).pressure_pa,
        ..*est
    }
}

/// Turns `q_bi` at the constant body rate `omega_b_rps` for `dt_s` (Eq. 3 integrated
/// exactly): `q(t) = exp(½ Ω(ω) t) q(0)`.
pub fn propagate_attitude(q: [f64; 4], omega_b_rps: V3, dt_s: f64) -> [f64; 4] {
    let w = norm(omega_b_rps);
    let angle = 0.5 * w * dt_s;
    if w <= 0.0 || !w.is_finite() || !angle.is_finite() {
        return q;
    }
    let (s, c) = (libm::sin(angle) / w, libm::cos(angle));
    let e = [omega_b_rps[0] * s, omega_b_rps[1] * s, omega_b_rps[2] * s];
    // Body-frame rate: q(t) = q(0) ⊗ δq in the paper's convention, δq = [e, c]:
    // q̇ = ½ Ξ(q) ω  ⇒  q(t) = Ξ(q) e + c q.
    let (x, y, z, r) = (q[0], q[1], q[2], q[3]);
    let out = [
        c * x + r * e[0] - z * e[1] + y * e[2],
        c * y + z * e[0] + r * e[1] - x * e[2],
        c * z - y * e[0] + x * e[1] + r * e[2],
        c * r - x * e[0] - y * e[1] - z * e[2],
    ];
    let n = libm::sqrt(out.iter().map(|v| v * v).sum::<f64>());
    if n > 0.0 {
        [out[0] / n, out[1] / n, out[2] / n, out[3] / n]
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(r: V3, v: V3, m: f64) -> Estimate {
        Estimate {
            t_us: 0,
            r_i_m: r,
            v_i_mps: v,
            q_bi: [0.0, 0.0, 0.0, 1.0],
            omega_b_rps: [0.0; 3],
            mass_kg: m,
            p_amb_pa: 0.0,
        }
    }

    fn model(cd: f64, nozzle: f64) -> OnboardModel {
        OnboardModel {
            g0_mps2: 9.81,
            isp_s: 282.0,
            nozzle_area_m2: nozzle,
            ref_area_m2: 7.14,
            cd,
            dry_mass_kg: 2750.0,
            max_step_s: 0.05,
        }
    }

    #[test]
    fn ballistic_parabola_is_exact() {
        let e = est([1000.0, 0.0, 0.0], [10.0, 20.0, -5.0], 5000.0);
        let p = propagate(&model(0.0, 0.0), &e, 3_000_000, [0.0; 3], false);
        let t = 3.0;
        assert!((p.r_i_m[0] - (1000.0 + 10.0 * t - 0.5 * 9.81 * t * t)).abs() < 1e-9);
        assert!((p.r_i_m[1] - 60.0).abs() < 1e-9 && (p.r_i_m[2] + 15.0).abs() < 1e-9);
        assert!((p.v_i_mps[0] - (10.0 - 9.81 * t)).abs() < 1e-9);
        assert_eq!(p.mass_kg, 5000.0);
    }

    #[test]
    fn constant_thrust_follows_the_rocket_equation() {
        // Vertical thrust, no drag, vacuum: v(t) = v0 - g t + c ln(m0 / m(t)),
        // m(t) = m0 - T t / c, c = Isp g0.
        let (m0, thrust, t) = (10_000.0, 80_000.0, 10.0);
        let c = 282.0 * 9.81;
        let mut m = model(0.0, 0.0);
        m.max_step_s = 0.01;
        let e = est([20_000.0, 0.0, 0.0], [-100.0, 0.0, 0.0], m0);
        // Above 86 km the atmosphere is clamped, so put the nozzle term to 0 by area.
        let p = propagate(&m, &e, 10_000_000, [thrust, 0.0, 0.0], true);
        let m_t = m0 - thrust * t / c;
        let v_t = -100.0 - 9.81 * t + c * libm::log(m0 / m_t);
        assert!((p.mass_kg - m_t).abs() < 1e-6, "{} vs {m_t}", p.mass_kg);
        assert!(
            (p.v_i_mps[0] - v_t).abs() < 1e-6,
            "{} vs {v_t}",
            p.v_i_mps[0]
        );
    }

    #[test]
    fn drag_decelerates_along_velocity() {
        let e = est([5000.0, 0.0, 0.0], [-200.0, 100.0, 0.0], 5000.0);
        let with = propagate(&model(0.82, 3.0), &e, 1_000_000, [0.0; 3], false);
        let without = propagate(&model(0.0, 3.0), &e, 1_000_000, [0.0; 3], false);
        assert!(with.v_i_mps[1] < without.v_i_mps[1] && with.v_i_mps[1] > 0.0);
        assert!(with.v_i_mps[0] > without.v_i_mps[0]);
    }

    #[test]
    fn attitude_turns_at_constant_rate() {
        // 90° about body z in 1 s: q = [0, 0, sin45, cos45].
        let q = propagate_attitude(
            [0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, core::f64::consts::FRAC_PI_2],
            1.0,
        );
        let s = libm::sqrt(0.5);
        assert!((q[2] - s).abs() < 1e-12 && (q[3] - s).abs() < 1e-12);
    }
}
