//! First-order-hold discretisation with time dilation, by integrating the linearised dynamics
//! and their sensitivities between nodes (fixed-substep RK4).
//!
//! With `tau in [0, 1]`, `dx/dtau = sigma f(x, u)` (`sigma` = time of flight), and `u`
//! linear between nodes, the flow over interval `k` from `x_k` is linearised about the
//! reference `(x^_k, u^_k, u^_{k+1}, sigma^)` as
//!
//! ```text
//! x_{k+1} = Phi x_k + B- u_k + B+ u_{k+1} + S sigma + z
//! ```
//!
//! where `Phi = dx(tau_{k+1})/dx_k`, `B-`, `B+` and `S` are the exact sensitivities of the
//! flow (integrated with the state), and `z` makes the model exact at the reference. The
//! nonlinear defect of the reference, `x^_{k+1} - flow(x^_k)`, is what the virtual control
//! has to absorb and what the SCvx merit function penalises.

use super::model::{NU, NX, Scales, Vehicle};

/// Discrete-time matrices of one interval (nondimensional).
#[derive(Clone, Copy, Debug)]
pub struct IntervalMatrices {
    /// State transition `Phi`.
    pub phi: [[f64; NX]; NX],
    /// Sensitivity to the control at the interval start.
    pub b_minus: [[f64; NU]; NX],
    /// Sensitivity to the control at the interval end.
    pub b_plus: [[f64; NU]; NX],
    /// Sensitivity to the time of flight.
    pub s: [f64; NX],
    /// Affine term.
    pub z: [f64; NX],
    /// Propagated state at the interval end.
    pub x_end: [f64; NX],
}

impl IntervalMatrices {
    /// All zeros.
    pub const ZERO: Self = Self {
        phi: [[0.0; NX]; NX],
        b_minus: [[0.0; NU]; NX],
        b_plus: [[0.0; NU]; NX],
        s: [0.0; NX],
        z: [0.0; NX],
        x_end: [0.0; NX],
    };
}

const NAUG: usize = NX + NX * NX + 2 * NX * NU + NX;
const I_PHI: usize = NX;
const I_BM: usize = I_PHI + NX * NX;
const I_BP: usize = I_BM + NX * NU;
const I_S: usize = I_BP + NX * NU;

struct Ctx<'a> {
    veh: &'a Vehicle,
    sc: &'a Scales,
    u0: [f64; NU],
    u1: [f64; NU],
    sigma: f64,
    dtau: f64,
}

fn deriv(ctx: &Ctx<'_>, tau_local: f64, y: &[f64; NAUG]) -> [f64; NAUG] {
    let lam = tau_local / ctx.dtau;
    let u: [f64; NU] = core::array::from_fn(|j| (1.0 - lam) * ctx.u0[j] + lam * ctx.u1[j]);
    let x: [f64; NX] = core::array::from_fn(|i| y[i]);
    let e = ctx
        .sc
        .scale_eval(&ctx.veh.eval(&ctx.sc.state_si(&x), &ctx.sc.control_si(&u)));
    let sg = ctx.sigma;
    let mut d = [0.0; NAUG];
    for i in 0..NX {
        d[i] = sg * e.f[i];
        // Phi' = sigma A Phi.
        for j in 0..NX {
            let mut acc = 0.0;
            for l in 0..NX {
                acc += e.a[i][l] * y[I_PHI + l * NX + j];
            }
            d[I_PHI + i * NX + j] = sg * acc;
        }
        // B-' = sigma (A B- + B (1 - lam)), B+' = sigma (A B+ + B lam).
        for j in 0..NU {
            let (mut am, mut ap) = (0.0, 0.0);
            for l in 0..NX {
                am += e.a[i][l] * y[I_BM + l * NU + j];
                ap += e.a[i][l] * y[I_BP + l * NU + j];
            }
            d[I_BM + i * NU + j] = sg * (am + e.b[i][j] * (1.0 - lam));
            d[I_BP + i * NU + j] = sg * (ap + e.b[i][j] * lam);
        }
        // S' = sigma A S + f.
        let mut acc = 0.0;
        for l in 0..NX {
            acc += e.a[i][l] * y[I_S + l];
        }
        d[I_S + i] = sg * acc + e.f[i];
    }
    d
}

fn axpy(y: &[f64; NAUG], h: f64, k: &[f64; NAUG]) -> [f64; NAUG] {
    core::array::from_fn(|i| y[i] + h * k[i])
}

/// Discretises one interval of length `dtau` about `(x0, u0, u1, sigma)` (nondimensional),
/// with `substeps` RK4 steps.
#[allow(clippy::too_many_arguments)]
pub fn interval(
    veh: &Vehicle,
    sc: &Scales,
    x0: &[f64; NX],
    u0: &[f64; NU],
    u1: &[f64; NU],
    sigma: f64,
    dtau: f64,
    substeps: usize,
) -> IntervalMatrices {
    let ctx = Ctx {
        veh,
        sc,
        u0: *u0,
        u1: *u1,
        sigma,
        dtau,
    };
    let mut y = [0.0; NAUG];
    y[..NX].copy_from_slice(x0);
    for i in 0..NX {
        y[I_PHI + i * NX + i] = 1.0;
    }
    let n = substeps.max(1);
    let h = dtau / n as f64;
    for step in 0..n {
        let t = step as f64 * h;
        let k1 = deriv(&ctx, t, &y);
        let k2 = deriv(&ctx, t + 0.5 * h, &axpy(&y, 0.5 * h, &k1));
        let k3 = deriv(&ctx, t + 0.5 * h, &axpy(&y, 0.5 * h, &k2));
        let k4 = deriv(&ctx, t + h, &axpy(&y, h, &k3));
        for i in 0..NAUG {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let mut m = IntervalMatrices::ZERO;
    for i in 0..NX {
        m.x_end[i] = y[i];
        m.s[i] = y[I_S + i];
        for j in 0..NX {
            m.phi[i][j] = y[I_PHI + i * NX + j];
        }
        for j in 0..NU {
            m.b_minus[i][j] = y[I_BM + i * NU + j];
            m.b_plus[i][j] = y[I_BP + i * NU + j];
        }
    }
    for i in 0..NX {
        let mut lin = m.s[i] * sigma;
        for j in 0..NX {
            lin += m.phi[i][j] * x0[j];
        }
        for j in 0..NU {
            lin += m.b_minus[i][j] * u0[j] + m.b_plus[i][j] * u1[j];
        }
        m.z[i] = m.x_end[i] - lin;
    }
    m
}

/// Propagates the SI state `x` over `duration_s` with thrust linear from `u0` to `u1` (SI),
/// fixed-step RK4 with `steps` steps. Used to check a plan against the nonlinear model.
pub fn propagate_si(
    veh: &Vehicle,
    x: &[f64; NX],
    u0: &[f64; NU],
    u1: &[f64; NU],
    duration_s: f64,
    steps: usize,
) -> [f64; NX] {
    let n = steps.max(1);
    let h = duration_s / n as f64;
    let uat = |t: f64| -> [f64; NU] {
        let lam = if duration_s > 0.0 {
            t / duration_s
        } else {
            0.0
        };
        core::array::from_fn(|j| (1.0 - lam) * u0[j] + lam * u1[j])
    };
    let add = |a: &[f64; NX], s: f64, b: &[f64; NX]| -> [f64; NX] {
        core::array::from_fn(|i| a[i] + s * b[i])
    };
    let mut y = *x;
    for step in 0..n {
        let t = step as f64 * h;
        let k1 = veh.rhs(&y, &uat(t));
        let k2 = veh.rhs(&add(&y, 0.5 * h, &k1), &uat(t + 0.5 * h));
        let k3 = veh.rhs(&add(&y, 0.5 * h, &k2), &uat(t + 0.5 * h));
        let k4 = veh.rhs(&add(&y, h, &k3), &uat(t + h));
        for i in 0..NX {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    y
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::approx_constant,
    clippy::field_reassign_with_default
)]
mod tests {
    use super::super::model::DragModel;
    use super::*;

    fn setup() -> (Vehicle, Scales) {
        let veh = Vehicle {
            inv_exhaust_speed: 1.0 / (282.0 * 9.81),
            nozzle_area_m2: 3.1416,
            s_ref_m2: 7.14,
            gravity_mps2: 9.81,
            drag: DragModel::MachSwitched {
                supersonic: 2.0,
                subsonic: 1.7,
                width: 0.05,
            },
            wind: crate::guidance::settings::WindTable::still_air(),
        };
        (veh, Scales::new(32_000.0, 12_000.0, 9.81))
    }

    /// The discrete matrices must predict the nonlinear flow of a perturbed start to second
    /// order: the linearisation error shrinks ~100x when the perturbation shrinks 10x.
    #[test]
    fn sensitivities_predict_perturbed_flow() {
        let (veh, sc) = setup();
        let x0 = sc.state_nd(&[9000.0, 9000.0, -3000.0, 100.0, -300.0, 200.0, 10.0]);
        let u0 = sc.control_nd(&[60_000.0, -10_000.0, 2_000.0]);
        let u1 = sc.control_nd(&[80_000.0, 5_000.0, -3_000.0]);
        let (sigma, dtau) = (90.0 / sc.time_s, 1.0 / 29.0);
        let m = interval(&veh, &sc, &x0, &u0, &u1, sigma, dtau, 20);
        let dir_x = [0.01, 0.02, -0.01, 0.015, 0.03, -0.02, 0.01];
        let dir_u = [0.02, -0.01, 0.03];
        let mut errs = [0.0; 2];
        for (n, eps) in [1e-2, 1e-3].into_iter().enumerate() {
            let xp: [f64; NX] = core::array::from_fn(|i| x0[i] + eps * dir_x[i]);
            let u0p: [f64; NU] = core::array::from_fn(|i| u0[i] + eps * dir_u[i]);
            let u1p: [f64; NU] = core::array::from_fn(|i| u1[i] - eps * dir_u[i]);
            let sp = sigma * (1.0 + eps);
            let truth = interval(&veh, &sc, &xp, &u0p, &u1p, sp, dtau, 20).x_end;
            let mut worst: f64 = 0.0;
            for i in 0..NX {
                let mut lin = m.z[i] + m.s[i] * sp;
                for j in 0..NX {
                    lin += m.phi[i][j] * xp[j];
                }
                for j in 0..NU {
                    lin += m.b_minus[i][j] * u0p[j] + m.b_plus[i][j] * u1p[j];
                }
                worst = worst.max((lin - truth[i]).abs());
            }
            errs[n] = worst;
        }
        assert!(errs[0] < 1e-4, "{errs:?}");
        assert!(errs[1] < errs[0] / 50.0, "not second order: {errs:?}");
    }

    #[test]
    fn state_part_matches_si_propagation() {
        let (veh, sc) = setup();
        let xs = [9000.0, 9000.0, -3000.0, 100.0, -300.0, 200.0, 10.0];
        let (u0s, u1s) = (
            [60_000.0, -10_000.0, 2_000.0],
            [80_000.0, 5_000.0, -3_000.0],
        );
        let m = interval(
            &veh,
            &sc,
            &sc.state_nd(&xs),
            &sc.control_nd(&u0s),
            &sc.control_nd(&u1s),
            3.0 / sc.time_s,
            1.0,
            30,
        );
        let si = propagate_si(&veh, &xs, &u0s, &u1s, 3.0, 3000);
        let end = sc.state_si(&m.x_end);
        for i in 0..NX {
            assert!(
                (end[i] - si[i]).abs() < 1e-6 * (1.0 + si[i].abs()),
                "{i}: {} {}",
                end[i],
                si[i]
            );
        }
    }
}
