//! Equations of motion (paper Eqs. 1-4) and the fixed-step RK4 integrator.
//!
//! State: mass, position and velocity in I, attitude `q_bi`, body rates, and the actuator
//! states (delivered thrust, gimbal angles). Derivatives:
//! - `m_dot` from Eq. (1) (see [`crate::engine`]);
//! - `r_dot = v`, `v_dot = (A^T (F_T,B + F_aero,B)) / m + g` (Eq. 2);
//! - `q_dot = 1/2 Xi(q) omega` (Eq. 3, scalar-last, renormalised after every step);
//! - `omega_dot = J^-1 (M_T + M_aero - omega x J omega)` with the full inertia tensor `J(m)`
//!   about the current CG: the gyroscopic coupling of all three axes is kept (the paper drops
//!   it); `J_dot omega`, jet damping and CG-migration terms are neglected;
//! - actuator rates from [`crate::engine::Engine`].
//!
//! Gravity is constant (default 9.81 m/s^2 along -x) or inverse-square about the Earth's centre
//! at `-R e_x`. Held inputs for the whole step: the actuator commands and the turbulence
//! velocity.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::aero::{AeroModel, AeroOutput};
use crate::attitude::{self, Quat};
use crate::engine::{ActuatorCommand, Engine};
use crate::environment::EnvironmentConfig;
use crate::environment::{AtmosphereModel, LocalWind};
use crate::mass::{MassModel, MassProperties};
use crate::us76::{Atmosphere, LocalAtmosphere};

/// Gravity model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Gravity {
    /// Constant `g` along -x (the paper's landing-site frame).
    Constant {
        /// Magnitude, m/s^2 (default 9.81).
        g_mps2: f64,
    },
    /// Inverse-square, centre at `-radius_m` along x.
    InverseSquare {
        /// Gravitational parameter, m^3/s^2 (Earth: 3.986004418e14).
        mu_m3ps2: f64,
        /// Distance from the centre to the pad, m (Earth: 6 371 000).
        radius_m: f64,
    },
}

impl Default for Gravity {
    fn default() -> Self {
        Gravity::Constant { g_mps2: 9.81 }
    }
}

impl Gravity {
    /// Gravitational acceleration at `r_i_m`, m/s^2.
    pub fn at(&self, r_i_m: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Gravity::Constant { g_mps2 } => Vector3::new(-g_mps2, 0.0, 0.0),
            Gravity::InverseSquare { mu_m3ps2, radius_m } => {
                let d = r_i_m + Vector3::new(radius_m, 0.0, 0.0);
                let n = d.norm();
                -mu_m3ps2 / (n * n * n) * d
            }
        }
    }
}

/// The integrated state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Position of the CG (inertial), m. `r_i_m[0]` is the altitude above the pad.
    pub r_i_m: Vector3<f64>,
    /// Velocity (inertial), m/s.
    pub v_i_mps: Vector3<f64>,
    /// Attitude `q_bi` (scalar last).
    pub q_bi: Quat,
    /// Body angular rate, rad/s.
    pub omega_b_rps: Vector3<f64>,
    /// Delivered thrust, N.
    pub thrust_n: f64,
    /// Gimbal angle about body y, rad.
    pub gimbal_y_rad: f64,
    /// Gimbal angle about body z, rad.
    pub gimbal_z_rad: f64,
}

impl VehicleState {
    fn axpy(&self, h: f64, d: &VehicleState) -> VehicleState {
        VehicleState {
            mass_kg: self.mass_kg + h * d.mass_kg,
            r_i_m: self.r_i_m + h * d.r_i_m,
            v_i_mps: self.v_i_mps + h * d.v_i_mps,
            q_bi: self.q_bi + h * d.q_bi,
            omega_b_rps: self.omega_b_rps + h * d.omega_b_rps,
            thrust_n: self.thrust_n + h * d.thrust_n,
            gimbal_y_rad: self.gimbal_y_rad + h * d.gimbal_y_rad,
            gimbal_z_rad: self.gimbal_z_rad + h * d.gimbal_z_rad,
        }
    }

    /// True if every component is finite.
    pub fn is_finite(&self) -> bool {
        self.mass_kg.is_finite()
            && self.r_i_m.iter().all(|x| x.is_finite())
            && self.v_i_mps.iter().all(|x| x.is_finite())
            && self.q_bi.iter().all(|x| x.is_finite())
            && self.omega_b_rps.iter().all(|x| x.is_finite())
            && self.thrust_n.is_finite()
            && self.gimbal_y_rad.is_finite()
            && self.gimbal_z_rad.is_finite()
    }

    /// Attitude matrix `A(q_bi)` (inertial to body).
    pub fn dcm_bi(&self) -> Matrix3<f64> {
        attitude::dcm_bi(&self.q_bi)
    }
}

/// Everything evaluated alongside the derivative (for diagnostics).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Evaluation {
    /// Atmosphere at the current altitude.
    pub atmosphere: Option<Atmosphere>,
    /// Total wind (inertial), m/s.
    pub wind_i_mps: Vector3<f64>,
    /// Aerodynamics.
    pub aero: AeroOutput,
    /// Mass properties.
    pub mass: Option<MassProperties>,
    /// Thrust force in body axes, N.
    pub thrust_b_n: Vector3<f64>,
    /// Thrust moment in body axes, N m.
    pub thrust_moment_b_nm: Vector3<f64>,
    /// Mass flow, kg/s (negative while burning).
    pub mass_rate_kgps: f64,
    /// Total force (inertial), N.
    pub force_i_n: Vector3<f64>,
    /// Acceleration (inertial), m/s^2.
    pub accel_i_mps2: Vector3<f64>,
}

/// The physical model: everything the derivative needs except the state.
#[derive(Clone, Debug)]
pub struct Model {
    /// Engine parameters.
    pub engine: Engine,
    /// Mass model.
    pub mass: MassModel,
    /// Aerodynamics.
    pub aero: AeroModel,
    /// Environment (atmosphere, wind, gusts; turbulence configuration).
    pub environment: EnvironmentConfig,
    /// Gravity.
    pub gravity: Gravity,
    /// Dry mass, kg (propellant exhausted below it).
    pub dry_mass_kg: f64,
}

/// Inputs held constant over a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldInputs {
    /// Actuator commands (already clamped to the limits).
    pub command: ActuatorCommand,
    /// Whether the engine burns (on and propellant left).
    pub burning: bool,
    /// Turbulence velocity (inertial), m/s.
    pub turbulence_i_mps: Vector3<f64>,
    /// Local expansion of the US76 atmosphere about the step's start (integrator stages only;
    /// equal to the exact formula to rounding).
    pub local_atmosphere: Option<LocalAtmosphere>,
    /// Local expansion of a power-law wind profile about the step's start (integrator stages
    /// only; equal to the exact profile to rounding).
    pub local_wind: Option<LocalWind>,
}

impl Model {
    /// State derivative and the quantities computed on the way.
    pub fn derivative(&self, s: &VehicleState, u: &HeldInputs) -> (VehicleState, Evaluation) {
        self.derivative_impl(s, u, true)
    }

    #[inline(always)]
    fn derivative_impl(
        &self,
        s: &VehicleState,
        u: &HeldInputs,
        full: bool,
    ) -> (VehicleState, Evaluation) {
        let alt = s.r_i_m[0];
        let atm = match (&u.local_atmosphere, full, self.environment.atmosphere) {
            (Some(local), false, AtmosphereModel::Us76) => local.at(alt),
            _ => self.environment.atmosphere.at(alt),
        };
        let mp = self.mass.at(s.mass_kg);
        let a_bi = attitude::dcm_bi(&s.q_bi);

        let local_wind = if full { None } else { u.local_wind.as_ref() };
        let wind = self.environment.deterministic_wind_local(alt, local_wind) + u.turbulence_i_mps;
        let v_air_b = a_bi * (s.v_i_mps - wind);
        let aero = if full {
            self.aero.evaluate(&v_air_b, &atm, mp.xcg_m)
        } else {
            self.aero.evaluate_for_dynamics(&v_air_b, &atm, mp.xcg_m)
        };

        let burning = u.burning;
        let thrust = if burning { s.thrust_n } else { 0.0 };
        let f_t_b = self
            .engine
            .delivered_force_b(thrust, s.gimbal_y_rad, s.gimbal_z_rad);
        let m_t_b = self.engine.moment_b(&f_t_b, mp.xcg_m);
        let mdot = self.engine.mass_rate(burning, thrust, atm.pressure_pa);

        let force_i = a_bi.transpose() * (f_t_b + aero.force_b_n);
        let accel = force_i / s.mass_kg + self.gravity.at(&s.r_i_m);

        let j = mp.inertia_kgm2;
        let h = j * s.omega_b_rps;
        let torque = m_t_b + aero.moment_b_nm - s.omega_b_rps.cross(&h);
        let omega_dot = mp.inertia_inv_kgm2 * torque;

        let thrust_dot = if burning {
            self.engine.thrust_rate(s.thrust_n, u.command.thrust_n)
        } else {
            0.0
        };
        let d = VehicleState {
            mass_kg: mdot,
            r_i_m: s.v_i_mps,
            v_i_mps: accel,
            q_bi: attitude::kinematics(&s.q_bi, &s.omega_b_rps),
            omega_b_rps: omega_dot,
            thrust_n: thrust_dot,
            gimbal_y_rad: self
                .engine
                .gimbal_rate(s.gimbal_y_rad, u.command.gimbal_y_rad),
            gimbal_z_rad: self
                .engine
                .gimbal_rate(s.gimbal_z_rad, u.command.gimbal_z_rad),
        };
        let ev = Evaluation {
            atmosphere: Some(atm),
            wind_i_mps: wind,
            aero,
            mass: Some(mp),
            thrust_b_n: f_t_b,
            thrust_moment_b_nm: m_t_b,
            mass_rate_kgps: mdot,
            force_i_n: force_i,
            accel_i_mps2: accel,
        };
        (d, ev)
    }

    /// One classical RK4 step of size `h` (no renormalisation or clamping: see
    /// [`Model::finish_step`]). Returns the new state and the first-stage evaluation (in which
    /// alpha and beta are only filled where the aero convention needs them).
    pub fn rk4(&self, s: &VehicleState, u: &HeldInputs, h: f64) -> (VehicleState, Evaluation) {
        let (k1, ev) = self.derivative_impl(s, u, false);
        let (k2, _) = self.derivative_impl(&s.axpy(0.5 * h, &k1), u, false);
        let (k3, _) = self.derivative_impl(&s.axpy(0.5 * h, &k2), u, false);
        let (k4, _) = self.derivative_impl(&s.axpy(h, &k3), u, false);
        let mut sum = k1.axpy(2.0, &k2);
        sum = sum.axpy(2.0, &k3);
        sum = sum.axpy(1.0, &k4);
        (s.axpy(h / 6.0, &sum), ev)
    }

    /// Renormalise the quaternion and keep the actuator states inside their limits.
    pub fn finish_step(&self, s: &mut VehicleState, burning: bool) {
        let n = s.q_bi.norm();
        if n > 0.0 && n.is_finite() {
            s.q_bi /= n;
        }
        let lim = self.engine.gimbal_limit_rad;
        s.gimbal_y_rad = s.gimbal_y_rad.clamp(-lim, lim);
        s.gimbal_z_rad = s.gimbal_z_rad.clamp(-lim, lim);
        s.thrust_n = if burning {
            s.thrust_n
                .clamp(self.engine.thrust_min_n, self.engine.thrust_max_n)
        } else {
            0.0
        };
    }
}
