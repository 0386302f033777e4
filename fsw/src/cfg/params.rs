//! The parameter table: identifiers, units, ranges and defaults.

use crate::config::MAX_GAIN_SLOTS;

/// How a parameter's value is interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Any real number in range.
    Real,
    /// A whole number in range.
    Integer,
    /// 0 (false) or 1 (true).
    Flag,
}

/// One row of the parameter table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Param {
    /// Identifier on the bus (`ConfigEntry::id`).
    pub id: u16,
    /// Name as in `docs/config.md`.
    pub name: &'static str,
    /// SI unit (or "-").
    pub unit: &'static str,
    /// Element count (1 for scalars).
    pub len: u16,
    /// Smallest allowed value (inclusive).
    pub min: f64,
    /// Largest allowed value (inclusive).
    pub max: f64,
    /// Interpretation.
    pub kind: Kind,
    /// Compiled-in default (every element; schedules are filled in by
    /// [`super::FlightConfig::defaults`]).
    pub default: f64,
}

/// Parameter identifiers (stable: part of the ICD).
pub mod ids {
    /// Dry mass, kg.
    pub const DRY_MASS_KG: u16 = 1;
    /// Mass with full tanks (mass-property model end point), kg.
    pub const FULL_MASS_KG: u16 = 2;
    /// Vacuum specific impulse, s.
    pub const ISP_S: u16 = 3;
    /// Standard gravity for Isp and the onboard gravity model, m/s².
    pub const G0_MPS2: u16 = 4;
    /// TVC pivot position along body x from the base, m.
    pub const X_PVP_M: u16 = 5;
    /// Aerodynamic reference area, m².
    pub const REF_AREA_M2: u16 = 6;
    /// Nozzle exit area (back-pressure term of Eq. 1), m².
    pub const NOZZLE_AREA_M2: u16 = 7;
    /// Centre of pressure along body x from the base, m.
    pub const X_CP_M: u16 = 8;
    /// Centre of gravity at full mass, m from the base.
    pub const X_CG_FULL_M: u16 = 9;
    /// Centre of gravity at dry mass, m from the base.
    pub const X_CG_DRY_M: u16 = 10;
    /// Principal inertia at full mass `[Jxx, Jyy, Jzz]`, kg m².
    pub const INERTIA_FULL_KGM2: u16 = 11;
    /// Principal inertia at dry mass `[Jxx, Jyy, Jzz]`, kg m².
    pub const INERTIA_DRY_KGM2: u16 = 12;
    /// Onboard drag coefficient used for state propagation, -.
    pub const ONBOARD_CD: u16 = 13;

    /// Smallest delivered thrust, N.
    pub const THRUST_MIN_N: u16 = 20;
    /// Largest delivered thrust, N.
    pub const THRUST_MAX_N: u16 = 21;
    /// Throttle rate limit, N/s.
    pub const THROTTLE_RATE_NPS: u16 = 22;
    /// Gimbal deflection limit (each axis), rad.
    pub const GIMBAL_MAX_RAD: u16 = 23;
    /// Gimbal rate limit (each axis), rad/s.
    pub const GIMBAL_RATE_RPS: u16 = 24;
    /// Thrust pointing limit from vertical, rad.
    pub const POINTING_MAX_RAD: u16 = 25;
    /// Propellant reserve below which a fault is raised, kg.
    pub const PROPELLANT_RESERVE_KG: u16 = 26;
    /// Continuous gimbal saturation tolerated before a fault, s.
    pub const SATURATION_TIME_S: u16 = 27;
    /// Sensor age, in control periods, beyond which the estimate is stale.
    pub const STALE_PERIODS: u16 = 28;
    /// Sensor age, in control periods, beyond which navigation is lost (Safe in flight).
    pub const LOST_PERIODS: u16 = 29;
    /// CRC errors within one health period that make a burst.
    pub const CRC_BURST_ERRORS: u16 = 30;
    /// Altitude below which touchdown may be sensed, m.
    pub const TOUCHDOWN_ALT_M: u16 = 31;
    /// Largest vertical speed magnitude for a touchdown, m/s.
    pub const TOUCHDOWN_SPEED_MPS: u16 = 32;
    /// Altitude at which Descent becomes Terminal (no more re-planning), m.
    pub const TERMINAL_ALT_M: u16 = 33;
    /// Consecutive guidance failures that raise the guidance fault.
    pub const GUIDANCE_FAILURE_LIMIT: u16 = 34;
    /// Consecutive invalid sensor frames that raise the invalid-sensor fault.
    pub const SENSOR_INVALID_LIMIT: u16 = 35;

    /// Control rate, Hz (50 or 100).
    pub const CONTROL_RATE_HZ: u16 = 40;
    /// Guidance rate, Hz (0.1 to 2, period a whole number of base ticks).
    pub const GUIDANCE_RATE_HZ: u16 = 41;
    /// Guidance latency: a solve started at t is installed at t + latency, s.
    pub const GUIDANCE_LATENCY_S: u16 = 42;

    /// Trajectory nodes of a guidance solve.
    pub const GUIDANCE_NODES: u16 = 50;
    /// Objective: 0 minimum time (the paper), 1 minimum fuel.
    pub const GUIDANCE_OBJECTIVE: u16 = 51;
    /// C_aero mode: 0 fixed, 1 Mach-switched, 2 adapted from the database.
    pub const C_AERO_MODE: u16 = 52;
    /// Fixed C_aero, -.
    pub const C_AERO_FIXED: u16 = 53;
    /// Mach-switched C_aero above Mach 1, -.
    pub const C_AERO_SUPERSONIC: u16 = 54;
    /// Mach-switched C_aero below Mach 1, -.
    pub const C_AERO_SUBSONIC: u16 = 55;
    /// Glide-slope half-angle measured from vertical, rad.
    pub const GLIDE_SLOPE_RAD: u16 = 56;
    /// Smallest time of flight of a plan, s.
    pub const TF_MIN_S: u16 = 57;
    /// Largest time of flight of a plan, s.
    pub const TF_MAX_S: u16 = 58;
    /// Target position, inertial, m.
    pub const TARGET_R_I_M: u16 = 59;
    /// Target velocity, inertial, m/s.
    pub const TARGET_V_I_MPS: u16 = 60;
    /// Largest SCvx iteration count of one solve.
    pub const GUIDANCE_MAX_ITERATIONS: u16 = 61;
    /// Largest rate of the thrust direction in a plan, rad/s.
    pub const THRUST_DIR_RATE_RPS: u16 = 62;

    /// Gain schedule variable: 0 normalised time, 1 dynamic pressure, 2 control
    /// effectiveness.
    pub const SCHEDULE_MODE: u16 = 70;
    /// Slots in use in the gain schedule.
    pub const SCHEDULE_SLOTS: u16 = 71;
    /// Slot normalised time of flight, - (strictly increasing, 0 to 1).
    pub const SLOT_TAU: u16 = 72;
    /// Slot dynamic pressure, Pa.
    pub const SLOT_QBAR_PA: u16 = 73;
    /// Slot control effectiveness T l / J the gains were designed for, 1/s².
    pub const SLOT_EFFECTIVENESS: u16 = 74;
    /// Pitch proportional gain per slot, rad/rad.
    pub const KP_PITCH: u16 = 75;
    /// Pitch integral gain per slot, 1/s.
    pub const KI_PITCH: u16 = 76;
    /// Pitch derivative gain per slot, s.
    pub const KD_PITCH: u16 = 77;
    /// Yaw proportional gain per slot, rad/rad.
    pub const KP_YAW: u16 = 78;
    /// Yaw integral gain per slot, 1/s.
    pub const KI_YAW: u16 = 79;
    /// Yaw derivative gain per slot, s.
    pub const KD_YAW: u16 = 80;
    /// Derivative filter time constant, s.
    pub const DERIV_FILTER_S: u16 = 81;
    /// Integrator state limit (anti-windup clamp), rad s.
    pub const INTEGRATOR_LIMIT: u16 = 82;
    /// Translational tracking loop on (1) or off (0, "paper mode").
    pub const TRACKING_ENABLED: u16 = 83;
    /// Tracking position gain, 1/s².
    pub const TRACKING_KP: u16 = 84;
    /// Tracking velocity gain, 1/s.
    pub const TRACKING_KD: u16 = 85;
    /// Largest tracking acceleration correction, m/s².
    pub const TRACKING_MAX_ACCEL_MPS2: u16 = 86;
    /// Tracking integral gain on the position error, 1/s³.
    pub const TRACKING_KI: u16 = 87;
}

use ids::*;

const S: u16 = MAX_GAIN_SLOTS as u16;

#[allow(clippy::too_many_arguments)]
const fn p(
    id: u16,
    name: &'static str,
    unit: &'static str,
    len: u16,
    min: f64,
    max: f64,
    kind: Kind,
    default: f64,
) -> Param {
    Param {
        id,
        name,
        unit,
        len,
        min,
        max,
        kind,
        default,
    }
}

/// Every parameter, in strictly increasing identifier order.
#[rustfmt::skip]
#[allow(clippy::approx_constant)] // 3.1416 m² is the paper's nozzle area, not π
pub const PARAMS: &[Param] = &[
    p(DRY_MASS_KG, "vehicle.dry_mass_kg", "kg", 1, 100.0, 1.0e6, Kind::Real, 2750.0),
    p(FULL_MASS_KG, "vehicle.full_mass_kg", "kg", 1, 100.0, 1.0e7, Kind::Real, 12000.0),
    p(ISP_S, "vehicle.isp_s", "s", 1, 50.0, 500.0, Kind::Real, 282.0),
    p(G0_MPS2, "vehicle.g0_mps2", "m/s^2", 1, 9.0, 10.5, Kind::Real, 9.81),
    p(X_PVP_M, "vehicle.x_pvp_m", "m", 1, 0.0, 100.0, Kind::Real, 0.96),
    p(REF_AREA_M2, "vehicle.ref_area_m2", "m^2", 1, 0.01, 1000.0, Kind::Real, 7.14),
    p(NOZZLE_AREA_M2, "vehicle.nozzle_area_m2", "m^2", 1, 0.0, 100.0, Kind::Real, 3.1416),
    p(X_CP_M, "vehicle.x_cp_m", "m", 1, 0.0, 100.0, Kind::Real, 6.9),
    p(X_CG_FULL_M, "vehicle.x_cg_full_m", "m", 1, 0.0, 100.0, Kind::Real, 4.599),
    p(X_CG_DRY_M, "vehicle.x_cg_dry_m", "m", 1, 0.0, 100.0, Kind::Real, 6.38697),
    p(INERTIA_FULL_KGM2, "vehicle.inertia_full_kgm2", "kg m^2", 3, 1.0, 1.0e9, Kind::Real, 0.0),
    p(INERTIA_DRY_KGM2, "vehicle.inertia_dry_kgm2", "kg m^2", 3, 1.0, 1.0e9, Kind::Real, 0.0),
    p(ONBOARD_CD, "vehicle.onboard_cd", "-", 1, 0.0, 5.0, Kind::Real, 0.82),
    p(THRUST_MIN_N, "limits.thrust_min_n", "N", 1, 0.0, 1.0e8, Kind::Real, 30_000.0),
    p(THRUST_MAX_N, "limits.thrust_max_n", "N", 1, 1.0, 1.0e8, Kind::Real, 100_000.0),
    p(THROTTLE_RATE_NPS, "limits.throttle_rate_nps", "N/s", 1, 1.0, 1.0e9, Kind::Real, 50_000.0),
    p(GIMBAL_MAX_RAD, "limits.gimbal_max_rad", "rad", 1, 0.001, 0.5, Kind::Real, 0.174_532_925_199_432_95),
    p(GIMBAL_RATE_RPS, "limits.gimbal_rate_rps", "rad/s", 1, 0.001, 10.0, Kind::Real, 0.349_065_850_398_865_9),
    p(POINTING_MAX_RAD, "limits.pointing_max_rad", "rad", 1, 0.01, core::f64::consts::FRAC_PI_2, Kind::Real, core::f64::consts::FRAC_PI_4),
    p(PROPELLANT_RESERVE_KG, "limits.propellant_reserve_kg", "kg", 1, 0.0, 1.0e6, Kind::Real, 200.0),
    p(SATURATION_TIME_S, "limits.saturation_time_s", "s", 1, 0.05, 60.0, Kind::Real, 2.0),
    p(STALE_PERIODS, "limits.stale_periods", "-", 1, 1.0, 1000.0, Kind::Integer, 5.0),
    p(LOST_PERIODS, "limits.lost_periods", "-", 1, 2.0, 10_000.0, Kind::Integer, 100.0),
    p(CRC_BURST_ERRORS, "limits.crc_burst_errors", "-", 1, 1.0, 10_000.0, Kind::Integer, 3.0),
    p(TOUCHDOWN_ALT_M, "limits.touchdown_alt_m", "m", 1, 0.0, 100.0, Kind::Real, 5.0),
    p(TOUCHDOWN_SPEED_MPS, "limits.touchdown_speed_mps", "m/s", 1, 0.1, 100.0, Kind::Real, 1.0),
    p(TERMINAL_ALT_M, "limits.terminal_alt_m", "m", 1, 1.0, 1.0e5, Kind::Real, 500.0),
    p(GUIDANCE_FAILURE_LIMIT, "limits.guidance_failure_limit", "-", 1, 1.0, 1000.0, Kind::Integer, 3.0),
    p(SENSOR_INVALID_LIMIT, "limits.sensor_invalid_limit", "-", 1, 1.0, 1000.0, Kind::Integer, 5.0),
    p(CONTROL_RATE_HZ, "rates.control_hz", "Hz", 1, 50.0, 100.0, Kind::Real, 50.0),
    p(GUIDANCE_RATE_HZ, "rates.guidance_hz", "Hz", 1, 0.1, 2.0, Kind::Real, 0.1),
    p(GUIDANCE_LATENCY_S, "rates.guidance_latency_s", "s", 1, 0.0, 10.0, Kind::Real, 0.5),
    p(GUIDANCE_NODES, "guidance.nodes", "-", 1, 3.0, crate::traj::MAX_NODES as f64, Kind::Integer, 30.0),
    p(GUIDANCE_OBJECTIVE, "guidance.objective", "-", 1, 0.0, 1.0, Kind::Integer, 0.0),
    p(C_AERO_MODE, "guidance.c_aero_mode", "-", 1, 0.0, 2.0, Kind::Integer, 1.0),
    p(C_AERO_FIXED, "guidance.c_aero_fixed", "-", 1, 0.0, 5.0, Kind::Real, 0.82),
    p(C_AERO_SUPERSONIC, "guidance.c_aero_supersonic", "-", 1, 0.0, 5.0, Kind::Real, 2.0),
    p(C_AERO_SUBSONIC, "guidance.c_aero_subsonic", "-", 1, 0.0, 5.0, Kind::Real, 1.7),
    p(GLIDE_SLOPE_RAD, "guidance.glide_slope_rad", "rad", 1, 0.01, core::f64::consts::FRAC_PI_2, Kind::Real, 1.4835298641951802),
    p(TF_MIN_S, "guidance.tf_min_s", "s", 1, 1.0, 1000.0, Kind::Real, 20.0),
    p(TF_MAX_S, "guidance.tf_max_s", "s", 1, 1.0, 1000.0, Kind::Real, 200.0),
    p(TARGET_R_I_M, "guidance.target_r_i_m", "m", 3, -1.0e5, 1.0e5, Kind::Real, 0.0),
    p(TARGET_V_I_MPS, "guidance.target_v_i_mps", "m/s", 3, -100.0, 100.0, Kind::Real, 0.0),
    p(GUIDANCE_MAX_ITERATIONS, "guidance.max_iterations", "-", 1, 1.0, 100.0, Kind::Integer, 15.0),
    p(THRUST_DIR_RATE_RPS, "guidance.thrust_dir_rate_rps", "rad/s", 1, 0.001, 2.0, Kind::Real, 0.174_532_925_199_432_95),
    p(SCHEDULE_MODE, "control.schedule_mode", "-", 1, 0.0, 2.0, Kind::Integer, 2.0),
    p(SCHEDULE_SLOTS, "control.schedule_slots", "-", 1, 1.0, MAX_GAIN_SLOTS as f64, Kind::Integer, 25.0),
    p(SLOT_TAU, "control.slot_tau", "-", S, 0.0, 1.0, Kind::Real, 0.0),
    p(SLOT_QBAR_PA, "control.slot_qbar_pa", "Pa", S, 0.0, 1.0e6, Kind::Real, 0.0),
    p(SLOT_EFFECTIVENESS, "control.slot_effectiveness", "1/s^2", S, 1.0e-4, 1.0e4, Kind::Real, 1.0),
    p(KP_PITCH, "control.kp_pitch", "rad/rad", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(KI_PITCH, "control.ki_pitch", "1/s", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(KD_PITCH, "control.kd_pitch", "s", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(KP_YAW, "control.kp_yaw", "rad/rad", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(KI_YAW, "control.ki_yaw", "1/s", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(KD_YAW, "control.kd_yaw", "s", S, 0.0, 1.0e4, Kind::Real, 0.0),
    p(DERIV_FILTER_S, "control.deriv_filter_s", "s", 1, 0.0, 1.0, Kind::Real, 0.02),
    p(INTEGRATOR_LIMIT, "control.integrator_limit", "rad s", 1, 0.0, 10.0, Kind::Real, 0.2),
    p(TRACKING_ENABLED, "control.tracking_enabled", "-", 1, 0.0, 1.0, Kind::Flag, 1.0),
    p(TRACKING_KP, "control.tracking_kp", "1/s^2", 1, 0.0, 10.0, Kind::Real, 0.068),
    p(TRACKING_KD, "control.tracking_kd", "1/s", 1, 0.0, 10.0, Kind::Real, 0.38),
    p(TRACKING_MAX_ACCEL_MPS2, "control.tracking_max_accel_mps2", "m/s^2", 1, 0.0, 50.0, Kind::Real, 0.5),
    p(TRACKING_KI, "control.tracking_ki", "1/s^3", 1, 0.0, 10.0, Kind::Real, 0.004),
];

const fn total_values() -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < PARAMS.len() {
        n += PARAMS[i].len as usize;
        i += 1;
    }
    n
}

const fn ids_increasing() -> bool {
    let mut i = 1;
    while i < PARAMS.len() {
        if PARAMS[i].id <= PARAMS[i - 1].id {
            return false;
        }
        i += 1;
    }
    true
}

/// Offset of parameter `id` in the flat value table (`usize::MAX` when unknown: only used
/// in `const` items below, where an unknown id fails the build).
pub(crate) const fn offset(id: u16) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < PARAMS.len() {
        if PARAMS[i].id == id {
            return n;
        }
        n += PARAMS[i].len as usize;
        i += 1;
    }
    usize::MAX
}

/// Number of `f64` values in a whole configuration.
pub const TOTAL_VALUES: usize = total_values();

const _: () = assert!(ids_increasing(), "PARAMS must be sorted by id");

/// Looks a parameter up by id: its table row and its offset in the value table.
pub fn find(id: u16) -> Option<(&'static Param, usize)> {
    let mut off = 0;
    for p in PARAMS {
        if p.id == id {
            return Some((p, off));
        }
        off += p.len as usize;
    }
    None
}
