//! Onboard atmosphere for state propagation and control: density, pressure, temperature and
//! speed of sound from the one onboard model, the US Standard Atmosphere 1976 of
//! [`crate::guidance::atmos`] (written independently of the plant's truth model). Input is
//! geometric altitude; the guidance module adds the altitude derivatives its linearisation
//! needs.

/// Density, pressure, temperature and speed of sound at one altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosphereSample {
    /// Density, kg/m³.
    pub rho_kgpm3: f64,
    /// Static pressure, Pa.
    pub p_pa: f64,
    /// Temperature, K.
    pub t_k: f64,
    /// Speed of sound, m/s.
    pub a_mps: f64,
}

/// Onboard atmosphere at geometric altitude `alt_m` (the range and clamping of
/// [`crate::guidance::atmos::sample`]).
pub fn atmosphere(alt_m: f64) -> AtmosphereSample {
    let s = crate::guidance::atmos::sample(alt_m);
    AtmosphereSample {
        rho_kgpm3: s.density_kgpm3,
        p_pa: s.pressure_pa,
        t_k: s.temperature_k,
        a_mps: s.sound_speed_mps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_ussa76_table_values() {
        // USSA76 tables (geometric altitude): 0 m 101325 Pa 1.2250 kg/m3; 11 km 22700 Pa
        // (geometric 11 km ≈ geopotential 10 981 m); 25 km 2549.2 Pa 0.040084 kg/m3.
        let s0 = atmosphere(0.0);
        assert!((s0.p_pa - 101_325.0).abs() < 0.5 && (s0.rho_kgpm3 - 1.225).abs() < 1e-4);
        let s25 = atmosphere(25_000.0);
        assert!((s25.p_pa / 2549.2 - 1.0).abs() < 2e-3, "{}", s25.p_pa);
        assert!(
            (s25.rho_kgpm3 / 0.040_084 - 1.0).abs() < 2e-3,
            "{}",
            s25.rho_kgpm3
        );
        assert!((s0.a_mps - 340.294).abs() < 0.01);
        // Above 32 km geopotential the 2.8 K/km layer (the old three-layer onboard model
        // extended 1 K/km there): USSA76 at 40 km geometric, 250.35 K, 287.14 Pa,
        // 3.9957e-3 kg/m3.
        let s40 = atmosphere(40_000.0);
        assert!((s40.t_k - 250.35).abs() < 0.01, "{}", s40.t_k);
        assert!((s40.p_pa / 287.14 - 1.0).abs() < 2e-3, "{}", s40.p_pa);
        assert!((s40.rho_kgpm3 / 3.9957e-3 - 1.0).abs() < 2e-3);
    }
}
