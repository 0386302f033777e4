//! The 3-DoF translational model guidance plans with, its Jacobians, and the scaling that
//! makes the subproblems well conditioned.
//!
//! State `x = [m, r_x, r_y, r_z, v_x, v_y, v_z]`, control `u = T_i` (delivered thrust, N):
//!
//! ```text
//! m' = -(|T| + A_nozzle P(h)) / (Isp g0)
//! r' = v
//! v' = (T + D) / m + g,     D = -1/2 rho(h) S_a c(M) |v| v,   M = |v| / a(h),  h = r_x
//! ```
//!
//! The atmosphere is the onboard US76 ([`crate::atmos`]); `c(M)` is a [`DragModel`].

use crate::atmos;

/// Number of states.
pub const NX: usize = 7;
/// Number of controls.
pub const NU: usize = 3;

/// Drag coefficient model resolved for one guidance call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DragModel {
    /// Constant `c_a,x`.
    Constant(f64),
    /// Smoothed Mach switch between two values (see `CAeroMode::MachSwitched`).
    MachSwitched {
        /// Value for M > 1.
        supersonic: f64,
        /// Value for M < 1.
        subsonic: f64,
        /// Half-width of the switch in Mach (0: hard step).
        width: f64,
    },
}

impl DragModel {
    /// `(c, dc/dM)` at Mach `mach`.
    pub fn coefficient(&self, mach: f64) -> (f64, f64) {
        match *self {
            DragModel::Constant(c) => (c, 0.0),
            DragModel::MachSwitched {
                supersonic,
                subsonic,
                width,
            } => {
                if width > 0.0 {
                    let th = libm::tanh((mach - 1.0) / width);
                    let c = subsonic + (supersonic - subsonic) * 0.5 * (1.0 + th);
                    (c, (supersonic - subsonic) * 0.5 * (1.0 - th * th) / width)
                } else if mach > 1.0 {
                    (supersonic, 0.0)
                } else {
                    (subsonic, 0.0)
                }
            }
        }
    }
}

/// Physical parameters of the model (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    /// `1 / (Isp g0)`, s/m.
    pub inv_exhaust_speed: f64,
    /// Nozzle exit area, m^2.
    pub nozzle_area_m2: f64,
    /// Drag reference area, m^2.
    pub s_ref_m2: f64,
    /// Gravity magnitude along -x, m/s^2.
    pub gravity_mps2: f64,
    /// Drag coefficient model.
    pub drag: DragModel,
    /// Wind forecast: drag acts on the airspeed `v - w(h)`.
    pub wind: super::settings::WindTable,
}

/// Right-hand side and Jacobians at one point (SI units).
#[derive(Clone, Copy, Debug, Default)]
pub struct Eval {
    /// `f(x, u)`.
    pub f: [f64; NX],
    /// `df/dx`.
    pub a: [[f64; NX]; NX],
    /// `df/du`.
    pub b: [[f64; NU]; NX],
}

fn norm3(v: &[f64]) -> f64 {
    let (a, b, c) = (v.first().copied(), v.get(1).copied(), v.get(2).copied());
    let (a, b, c) = (a.unwrap_or(0.0), b.unwrap_or(0.0), c.unwrap_or(0.0));
    libm::sqrt(a * a + b * b + c * c)
}

impl Vehicle {
    /// Drag force (N) at altitude `h_m` and velocity `v`.
    pub fn drag_n(&self, h_m: f64, v: &[f64; 3]) -> [f64; 3] {
        let at = atmos::sample(h_m);
        let (w, _) = self.wind.at(h_m);
        let va = [v[0] - w[0], v[1] - w[1], v[2] - w[2]];
        let speed = norm3(&va);
        let (c, _) = self.drag.coefficient(speed / at.sound_speed_mps);
        let k = -0.5 * at.density_kgpm3 * self.s_ref_m2 * c * speed;
        [k * va[0], k * va[1], k * va[2]]
    }

    /// `f(x, u)` only.
    pub fn rhs(&self, x: &[f64; NX], u: &[f64; NU]) -> [f64; NX] {
        let at = atmos::sample(x[1]);
        let v = [x[4], x[5], x[6]];
        let d = self.drag_n(x[1], &v);
        let m = if x[0] > 1e-9 { x[0] } else { 1e-9 };
        let tn = norm3(u);
        [
            -(tn + self.nozzle_area_m2 * at.pressure_pa) * self.inv_exhaust_speed,
            x[4],
            x[5],
            x[6],
            (u[0] + d[0]) / m - self.gravity_mps2,
            (u[1] + d[1]) / m,
            (u[2] + d[2]) / m,
        ]
    }

    /// `f(x, u)` with its Jacobians.
    pub fn eval(&self, x: &[f64; NX], u: &[f64; NU]) -> Eval {
        let at = atmos::sample(x[1]);
        let m = if x[0] > 1e-9 { x[0] } else { 1e-9 };
        let v = [x[4], x[5], x[6]];
        // Drag acts on the airspeed; the wind forecast depends on altitude only.
        let (w, dw_dh) = self.wind.at(x[1]);
        let va = [v[0] - w[0], v[1] - w[1], v[2] - w[2]];
        let speed = norm3(&va);
        let a_snd = at.sound_speed_mps;
        let mach = speed / a_snd;
        let (c, dc_dmach) = self.drag.coefficient(mach);
        let q = 0.5 * at.density_kgpm3 * self.s_ref_m2;
        let kd = -q * c * speed;
        let d = [kd * va[0], kd * va[1], kd * va[2]];
        let tn = norm3(u);
        let mut e = Eval {
            f: [
                -(tn + self.nozzle_area_m2 * at.pressure_pa) * self.inv_exhaust_speed,
                v[0],
                v[1],
                v[2],
                (u[0] + d[0]) / m - self.gravity_mps2,
                (u[1] + d[1]) / m,
                (u[2] + d[2]) / m,
            ],
            ..Eval::default()
        };
        // Mass row.
        e.a[0][1] = -self.nozzle_area_m2 * at.dpressure_dh * self.inv_exhaust_speed;
        if tn > 1e-9 {
            for j in 0..NU {
                e.b[0][j] = -self.inv_exhaust_speed * u[j] / tn;
            }
        }
        // Position rows.
        for i in 0..3 {
            e.a[1 + i][4 + i] = 1.0;
        }
        // Velocity rows.
        // With the airspeed va = v - w(h):
        // dD/dv = -q [c (|va| I + va va^T / |va|) + |va| va (dc/dM dM/dva)^T], dM/dva =
        // va / (|va| a); dD/dh = -q_s |va| va [rho' c + rho dc/dM dM/dh] - dD/dv dw/dh with
        // dM/dh = -|va| a' / a^2.
        let mut dd_dv = [[0.0; 3]; 3];
        let mut dd_dh = [0.0; 3];
        if speed > 1e-9 {
            for i in 0..3 {
                for j in 0..3 {
                    let id = if i == j { speed } else { 0.0 };
                    let mach_term = speed * va[i] * dc_dmach * va[j] / (speed * a_snd);
                    dd_dv[i][j] = -q * (c * (id + va[i] * va[j] / speed) + mach_term);
                }
                let dmach_dh = -speed * at.dsound_speed_dh / (a_snd * a_snd);
                dd_dh[i] = -0.5
                    * self.s_ref_m2
                    * speed
                    * va[i]
                    * (at.ddensity_dh * c + at.density_kgpm3 * dc_dmach * dmach_dh);
            }
            for i in 0..3 {
                for j in 0..3 {
                    dd_dh[i] -= dd_dv[i][j] * dw_dh[j];
                }
            }
        }
        for i in 0..3 {
            e.a[4 + i][0] = -(u[i] + d[i]) / (m * m);
            e.a[4 + i][1] = dd_dh[i] / m;
            for j in 0..3 {
                e.a[4 + i][4 + j] = dd_dv[i][j] / m;
            }
            e.b[4 + i][i] = 1.0 / m;
        }
        e
    }
}

/// Reference magnitudes that make states, controls and time O(1).
///
/// `x = dx * x~`, `u = du * u~`, `t = time_s * t~`: length `L` (distance to the target),
/// mass `M` (initial mass), time `sqrt(L / g)`, speed `L / time`, force `M L / time^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    /// State scale per component.
    pub dx: [f64; NX],
    /// Control scale per component.
    pub du: [f64; NU],
    /// Time scale, s.
    pub time_s: f64,
}

impl Scales {
    /// Scales for a problem of size `length_m` and mass `mass_kg` under gravity `g`.
    pub fn new(length_m: f64, mass_kg: f64, g_mps2: f64) -> Self {
        let l = if length_m.is_finite() && length_m > 100.0 {
            length_m
        } else {
            100.0
        };
        let m = if mass_kg.is_finite() && mass_kg > 1.0 {
            mass_kg
        } else {
            1.0
        };
        let g = if g_mps2.is_finite() && g_mps2 > 0.1 {
            g_mps2
        } else {
            9.81
        };
        let t = libm::sqrt(l / g);
        let v = l / t;
        let f = m * l / (t * t);
        Self {
            dx: [m, l, l, l, v, v, v],
            du: [f, f, f],
            time_s: t,
        }
    }

    /// Nondimensional `f~` and Jacobians from the SI evaluation (`dx~/dt~`).
    pub fn scale_eval(&self, e: &Eval) -> Eval {
        let mut s = Eval::default();
        for i in 0..NX {
            s.f[i] = e.f[i] * self.time_s / self.dx[i];
            for j in 0..NX {
                s.a[i][j] = e.a[i][j] * self.time_s * self.dx[j] / self.dx[i];
            }
            for j in 0..NU {
                s.b[i][j] = e.b[i][j] * self.time_s * self.du[j] / self.dx[i];
            }
        }
        s
    }

    /// SI state from a nondimensional one.
    pub fn state_si(&self, x: &[f64; NX]) -> [f64; NX] {
        core::array::from_fn(|i| x[i] * self.dx[i])
    }

    /// Nondimensional state from an SI one.
    pub fn state_nd(&self, x: &[f64; NX]) -> [f64; NX] {
        core::array::from_fn(|i| x[i] / self.dx[i])
    }

    /// SI control from a nondimensional one.
    pub fn control_si(&self, u: &[f64; NU]) -> [f64; NU] {
        core::array::from_fn(|i| u[i] * self.du[i])
    }

    /// Nondimensional control from an SI one.
    pub fn control_nd(&self, u: &[f64; NU]) -> [f64; NU] {
        core::array::from_fn(|i| u[i] / self.du[i])
    }
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::approx_constant,
    clippy::field_reassign_with_default
)]
mod tests {
    use super::*;

    fn vehicle(drag: DragModel) -> Vehicle {
        Vehicle {
            inv_exhaust_speed: 1.0 / (282.0 * 9.81),
            nozzle_area_m2: 3.1416,
            s_ref_m2: 7.14,
            gravity_mps2: 9.81,
            drag,
            wind: crate::guidance::settings::WindTable::still_air(),
        }
    }

    /// A wind forecast whose segment around 8 km has a shear in both components.
    fn sheared() -> crate::guidance::settings::WindTable {
        crate::guidance::settings::WindTable::from_points(&[
            (0.0, [0.0, 0.0]),
            (5000.0, [15.0, -4.0]),
            (12_000.0, [35.0, 6.0]),
        ])
        .unwrap()
    }

    #[test]
    fn wind_table_interpolates_and_holds_its_ends() {
        let w = sheared();
        let (a, d) = w.at(8500.0);
        assert!((a[1] - (15.0 + 20.0 * 0.5)).abs() < 1e-12 && (a[2] - 1.0).abs() < 1e-12);
        assert!((d[1] - 20.0 / 7000.0).abs() < 1e-15 && a[0] == 0.0 && d[0] == 0.0);
        assert_eq!(w.at(20_000.0), ([0.0, 35.0, 6.0], [0.0; 3]));
        assert_eq!(w.at(-5.0), ([0.0; 3], [0.0; 3]));
        // Drag acts on the airspeed: flying with the wind's velocity, there is none.
        let mut veh = vehicle(DragModel::Constant(1.0));
        veh.wind = w;
        let d = veh.drag_n(8500.0, &[0.0, 25.0, 1.0]);
        assert!(d.iter().all(|c| c.abs() < 1e-9), "{d:?}");
    }

    #[test]
    fn jacobians_match_central_differences() {
        let drags = [
            DragModel::Constant(0.82),
            DragModel::MachSwitched {
                supersonic: 2.0,
                subsonic: 1.7,
                width: 0.05,
            },
        ];
        // Near Mach 1 at 8 km (a ~ 308 m/s) so the switch slope matters.
        let x = [9000.0, 8000.0, -3000.0, 200.0, -250.0, 150.0, 30.0];
        let u = [60_000.0, -20_000.0, 5_000.0];
        let winds = [crate::guidance::settings::WindTable::still_air(), sheared()];
        for (drag, wind) in drags.into_iter().flat_map(|d| winds.map(|w| (d, w))) {
            let mut veh = vehicle(drag);
            veh.wind = wind;
            let e = veh.eval(&x, &u);
            let f0 = veh.rhs(&x, &u);
            for i in 0..NX {
                assert!((e.f[i] - f0[i]).abs() <= 1e-12 * (1.0 + f0[i].abs()));
            }
            for j in 0..NX {
                let h = 1e-6 * (1.0 + x[j].abs());
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let (fp, fm) = (veh.rhs(&xp, &u), veh.rhs(&xm, &u));
                for i in 0..NX {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let tol = 1e-6 * (1.0 + fd.abs().max(e.a[i][j].abs()));
                    assert!(
                        (fd - e.a[i][j]).abs() < tol,
                        "A[{i}][{j}] {fd} vs {}",
                        e.a[i][j]
                    );
                }
            }
            for j in 0..NU {
                let h = 1e-3;
                let (mut up, mut um) = (u, u);
                up[j] += h;
                um[j] -= h;
                let (fp, fm) = (veh.rhs(&x, &up), veh.rhs(&x, &um));
                for i in 0..NX {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let tol = 1e-7 * (1.0 + fd.abs());
                    assert!(
                        (fd - e.b[i][j]).abs() < tol,
                        "B[{i}][{j}] {fd} vs {}",
                        e.b[i][j]
                    );
                }
            }
        }
    }

    #[test]
    fn mass_flow_includes_back_pressure() {
        // At sea level with zero thrust the back-pressure term alone costs A P / (Isp g0).
        let veh = vehicle(DragModel::Constant(0.0));
        let f = veh.rhs(&[5000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[0.0; 3]);
        let expect = -3.1416 * 101_325.0 / (282.0 * 9.81);
        assert!(
            (f[0] - expect).abs() < 1e-9 * expect.abs(),
            "{} vs {expect}",
            f[0]
        );
        assert!((expect + 115.07).abs() < 0.01);
        assert!((f[4] + 9.81).abs() < 1e-12);
    }
}
