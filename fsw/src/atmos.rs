//! The one onboard atmosphere: a compact US Standard Atmosphere 1976 (0–86 km) for guidance,
//! state propagation and control.
//!
//! Independent of the plant's truth model on purpose (see ARCHITECTURE.md section 1). The
//! model is the seven-layer piecewise-linear temperature profile of US76 in *geopotential*
//! altitude, with hydrostatic pressure; the input is *geometric* altitude above mean sea level
//! (the pad is at sea level), converted with the US76 Earth radius. Below 0 m the first layer
//! is extended (down to [`MIN_ALT_M`]); above 84.852 km geopotential the last layer's base
//! temperature is held (isothermal extension, up to [`MAX_ALT_M`]). Inputs outside that range
//! are clamped, so any finite altitude gives finite, positive results.
//!
//! Besides density, pressure and speed of sound, [`sample`] returns their derivatives with
//! respect to geometric altitude, which the SCvx linearisation needs. They are exact
//! derivatives of the model (hydrostatic `dP/dH = -rho g0`), zero where the input is clamped.

/// Standard gravity used by US76 for geopotential altitude, m/s^2.
const G0_US76: f64 = 9.80665;
/// Mean molar mass of air, kg/mol.
const MOLAR_MASS: f64 = 0.028_964_4;
/// Universal gas constant as US76 defines it, J/(mol K).
const R_STAR: f64 = 8.314_32;
/// Effective Earth radius of US76, m.
const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Ratio of specific heats.
const GAMMA: f64 = 1.4;

/// Lowest altitude the model evaluates (lower inputs are clamped), m.
pub const MIN_ALT_M: f64 = -5_000.0;
/// Highest altitude the model evaluates (higher inputs are clamped), m.
pub const MAX_ALT_M: f64 = 100_000.0;

/// Layer bases: geopotential altitude (m), base temperature (K), lapse rate (K/m), base pressure (Pa).
const LAYERS: [(f64, f64, f64, f64); 8] = [
    (0.0, 288.15, -0.0065, 101_325.0),
    (11_000.0, 216.65, 0.0, 22_632.06),
    (20_000.0, 216.65, 0.001, 5_474.889),
    (32_000.0, 228.65, 0.0028, 868.018_7),
    (47_000.0, 270.65, 0.0, 110.906_3),
    (51_000.0, 270.65, -0.0028, 66.938_87),
    (71_000.0, 214.65, -0.002, 3.956_420),
    (84_852.0, 186.946, 0.0, 0.373_38),
];

/// Atmospheric properties at one altitude, with derivatives along geometric altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosSample {
    /// Temperature, K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m^3.
    pub density_kgpm3: f64,
    /// Speed of sound, m/s.
    pub sound_speed_mps: f64,
    /// d(pressure)/d(altitude), Pa/m.
    pub dpressure_dh: f64,
    /// d(density)/d(altitude), kg/m^4.
    pub ddensity_dh: f64,
    /// d(speed of sound)/d(altitude), 1/s.
    pub dsound_speed_dh: f64,
}

/// Evaluates the model at geometric altitude `alt_m` (m above sea level).
///
/// Non-finite input is treated as sea level (the caller validates its inputs; this function
/// only guarantees a finite result).
pub fn sample(alt_m: f64) -> AtmosSample {
    let h_raw = if alt_m.is_finite() { alt_m } else { 0.0 };
    let clamped = !(MIN_ALT_M..=MAX_ALT_M).contains(&h_raw);
    let h = h_raw.clamp(MIN_ALT_M, MAX_ALT_M);
    // Geopotential altitude and its derivative.
    let denom = EARTH_RADIUS_M + h;
    let hp = EARTH_RADIUS_M * h / denom;
    let dhp_dh = (EARTH_RADIUS_M / denom) * (EARTH_RADIUS_M / denom);
    let mut layer = LAYERS[0];
    for l in LAYERS.iter() {
        if hp >= l.0 {
            layer = *l;
        }
    }
    let (hb, tb, lapse, pb) = layer;
    let dh = hp - hb;
    let t = tb + lapse * dh;
    let k = G0_US76 * MOLAR_MASS / R_STAR;
    let p = if lapse == 0.0 {
        pb * libm::exp(-k * dh / tb)
    } else {
        pb * libm::pow(tb / t, k / lapse)
    };
    let rho = p * MOLAR_MASS / (R_STAR * t);
    let a = libm::sqrt(GAMMA * R_STAR * t / MOLAR_MASS);
    // Derivatives along geopotential altitude, then chain to geometric.
    let dp = -rho * G0_US76;
    let dt = lapse;
    let drho = rho * (dp / p - dt / t);
    let da = 0.5 * a * dt / t;
    let s = if clamped { 0.0 } else { dhp_dh };
    AtmosSample {
        temperature_k: t,
        pressure_pa: p,
        density_kgpm3: rho,
        sound_speed_mps: a,
        dpressure_dh: dp * s,
        ddensity_dh: drho * s,
        dsound_speed_dh: da * s,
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

    /// US Standard Atmosphere 1976 (NOAA-S/T 76-1562), Table I, geometric altitude:
    /// (altitude m, temperature K, pressure Pa, density kg/m^3).
    const TABLE: [(f64, f64, f64, f64); 9] = [
        (0.0, 288.150, 101_325.0, 1.2250),
        (5_000.0, 255.676, 54_048.0, 0.736_43),
        (10_000.0, 223.252, 26_500.0, 0.413_51),
        (11_000.0, 216.774, 22_700.0, 0.364_80),
        (20_000.0, 216.650, 5_529.3, 0.088_910),
        (25_000.0, 221.552, 2_549.2, 0.040_084),
        (30_000.0, 226.509, 1_197.0, 0.018_410),
        // The 2.8 K/km layer above 32 km geopotential.
        (40_000.0, 250.350, 287.14, 0.003_995_7),
        (50_000.0, 270.650, 79.779, 0.001_026_9),
    ];

    #[test]
    fn matches_published_us76_table() {
        for &(h, t, p, rho) in TABLE.iter() {
            let s = sample(h);
            assert!(
                (s.temperature_k - t).abs() < 0.01,
                "T at {h}: {}",
                s.temperature_k
            );
            assert!(
                (s.pressure_pa / p - 1.0).abs() < 1e-3,
                "P at {h}: {}",
                s.pressure_pa
            );
            assert!(
                (s.density_kgpm3 / rho - 1.0).abs() < 1e-3,
                "rho at {h}: {}",
                s.density_kgpm3
            );
        }
        assert!((sample(0.0).sound_speed_mps - 340.294).abs() < 0.01);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for &h in &[100.0, 7_000.0, 15_000.0, 24_000.0, 40_000.0, 60_000.0] {
            let d = 0.5;
            let (lo, hi, mid) = (sample(h - d), sample(h + d), sample(h));
            let fd_p = (hi.pressure_pa - lo.pressure_pa) / (2.0 * d);
            let fd_rho = (hi.density_kgpm3 - lo.density_kgpm3) / (2.0 * d);
            let fd_a = (hi.sound_speed_mps - lo.sound_speed_mps) / (2.0 * d);
            assert!(
                (mid.dpressure_dh - fd_p).abs() <= 1e-6 * fd_p.abs() + 1e-9,
                "dP at {h}"
            );
            assert!(
                (mid.ddensity_dh - fd_rho).abs() <= 1e-6 * fd_rho.abs() + 1e-12,
                "drho at {h}"
            );
            assert!(
                (mid.dsound_speed_dh - fd_a).abs() <= 1e-6 * fd_a.abs() + 1e-12,
                "da at {h}"
            );
        }
    }

    #[test]
    fn finite_everywhere() {
        for h in [f64::NAN, f64::INFINITY, -1e9, -5_001.0, 1e7, 86_000.0] {
            let s = sample(h);
            assert!(s.density_kgpm3.is_finite() && s.density_kgpm3 > 0.0);
            assert!(s.pressure_pa.is_finite() && s.pressure_pa > 0.0);
        }
    }
}
