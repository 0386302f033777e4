//! Mean wind profile versus altitude and discrete "1-cosine" gusts.
//!
//! Wind vectors are in the inertial frame (x up, y east, z north), in m/s, and give the air's
//! velocity (the air-relative velocity is `v_I - w_I`).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// One point of a tabulated wind profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindPoint {
    /// Geometric altitude, m.
    pub alt_m: f64,
    /// Wind velocity (inertial), m/s.
    pub wind_mps: [f64; 3],
}

/// Mean wind profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindProfile {
    /// No mean wind (default).
    #[default]
    None,
    /// Power law `w(h) = w_ref (h / h_ref)^exponent` for `0 < h <= max_alt_m`, constant above,
    /// zero at and below the ground.
    PowerLaw {
        /// Wind at the reference altitude (inertial), m/s.
        ref_wind_mps: [f64; 3],
        /// Reference altitude, m (> 0).
        ref_alt_m: f64,
        /// Exponent (about 1/7 for a neutral surface layer).
        exponent: f64,
        /// Altitude above which the wind is held constant, m.
        max_alt_m: f64,
    },
    /// Linear interpolation in a table sorted by strictly increasing altitude, held constant
    /// beyond its ends.
    Table {
        /// The table points.
        points: Vec<WindPoint>,
    },
}

impl WindProfile {
    /// The profile with every wind vector scaled by `scale` and turned by `dir_deg` about the
    /// vertical (x), from y (east) towards z (north); the vertical component is scaled only.
    pub fn rotated(&self, dir_deg: f64, scale: f64) -> WindProfile {
        let (s, c) = dir_deg.to_radians().sin_cos();
        let turn = |v: [f64; 3]| {
            [
                scale * v[0],
                scale * (c * v[1] - s * v[2]),
                scale * (s * v[1] + c * v[2]),
            ]
        };
        let mut out = self.clone();
        match &mut out {
            WindProfile::None => {}
            WindProfile::PowerLaw { ref_wind_mps, .. } => *ref_wind_mps = turn(*ref_wind_mps),
            WindProfile::Table { points } => {
                for pt in points.iter_mut() {
                    pt.wind_mps = turn(pt.wind_mps);
                }
            }
        }
        out
    }

    /// Mean wind at geometric altitude `alt_m`.
    pub fn at(&self, alt_m: f64) -> Vector3<f64> {
        match self {
            WindProfile::None => Vector3::zeros(),
            WindProfile::PowerLaw {
                ref_wind_mps,
                ref_alt_m,
                exponent,
                max_alt_m,
            } => {
                if alt_m.is_nan() || alt_m <= 0.0 {
                    return Vector3::zeros();
                }
                let h = alt_m.min(*max_alt_m);
                Vector3::from(*ref_wind_mps) * (h / ref_alt_m).powf(*exponent)
            }
            WindProfile::Table { points } => {
                let (Some(first), Some(last)) = (points.first(), points.last()) else {
                    return Vector3::zeros();
                };
                if alt_m.is_nan() || alt_m <= first.alt_m {
                    return Vector3::from(first.wind_mps);
                }
                if alt_m >= last.alt_m {
                    return Vector3::from(last.wind_mps);
                }
                let i = points
                    .partition_point(|p| p.alt_m <= alt_m)
                    .clamp(1, points.len() - 1)
                    - 1;
                let (a, b) = (&points[i], &points[i + 1]);
                let f = (alt_m - a.alt_m) / (b.alt_m - a.alt_m);
                Vector3::from(a.wind_mps) * (1.0 - f) + Vector3::from(b.wind_mps) * f
            }
        }
    }
}

/// A local expansion of a [`WindProfile::PowerLaw`] about one altitude for the integrator's
/// stages: `(h / h_ref)^p = (h0 / h_ref)^p (1 + d)^p` with `d = (h - h0) / h0` and the binomial
/// series to `d^4` (truncation below 1e-15 relative for `|d| <= 1e-3`); other stages, and the
/// other profiles, use the exact [`WindProfile::at`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalWind {
    h0_m: f64,
    w0_mps: [f64; 3],
    exponent: f64,
    max_alt_m: f64,
}

impl LocalWind {
    /// Expansion of `profile` about `h0_m`, if the profile is a power law and `h0_m > 0`
    /// (above `max_alt_m` it is the constant top value).
    pub fn new(profile: &WindProfile, h0_m: f64) -> Option<Self> {
        match profile {
            WindProfile::PowerLaw {
                exponent,
                max_alt_m,
                ..
            } if h0_m > 0.0 => Some(Self {
                h0_m,
                w0_mps: profile.at(h0_m).into(),
                exponent: *exponent,
                max_alt_m: *max_alt_m,
            }),
            _ => None,
        }
    }

    /// Wind at `alt_m` from the expansion, or `None` if `alt_m` is outside its validity.
    #[inline]
    pub fn at(&self, alt_m: f64) -> Option<Vector3<f64>> {
        if self.h0_m >= self.max_alt_m {
            // Above the profile's top the wind is constant.
            return (alt_m >= self.max_alt_m).then(|| Vector3::from(self.w0_mps));
        }
        let d = (alt_m - self.h0_m) / self.h0_m;
        if !(d.abs() <= 1e-3 && alt_m < self.max_alt_m) {
            return None;
        }
        let p = self.exponent;
        let f = 1.0
            + p * d
                * (1.0
                    + (p - 1.0) * d / 2.0
                        * (1.0 + (p - 2.0) * d / 3.0 * (1.0 + (p - 3.0) * d / 4.0)));
        Some(Vector3::from(self.w0_mps) * f)
    }
}

/// A discrete gust with the MIL-F-8785C "1-cosine" shape, met while descending.
///
/// The penetration distance is `x = start_alt_m - alt` (vertical distance travelled below the
/// gust's top). The gust velocity is `V/2 (1 - cos(pi x / d))` for `0 <= x <= d` (build-up over
/// `d = length_m`), then `V` for `hold_m`, then, if `ramp_down`, `V/2 (1 + cos(pi x' / d))` over a
/// further `d` back to zero. With `ramp_down = false` it stays at `V` (the MIL-F-8785C form).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gust {
    /// Amplitude `V` (inertial), m/s.
    pub amplitude_mps: [f64; 3],
    /// Altitude where the gust starts, m.
    pub start_alt_m: f64,
    /// Build-up length `d`, m (> 0).
    pub length_m: f64,
    /// Hold length at full amplitude, m (>= 0).
    #[serde(default)]
    pub hold_m: f64,
    /// Whether the gust decays again after the hold.
    #[serde(default = "default_true")]
    pub ramp_down: bool,
}

fn default_true() -> bool {
    true
}

impl Gust {
    /// Gust velocity at altitude `alt_m`.
    pub fn at(&self, alt_m: f64) -> Vector3<f64> {
        let x = self.start_alt_m - alt_m;
        let d = self.length_m;
        let shape = if x.is_nan() || x <= 0.0 {
            0.0
        } else if x <= d {
            0.5 * (1.0 - (std::f64::consts::PI * x / d).cos())
        } else if x <= d + self.hold_m || !self.ramp_down {
            1.0
        } else if x <= 2.0 * d + self.hold_m {
            0.5 * (1.0 + (std::f64::consts::PI * (x - d - self.hold_m) / d).cos())
        } else {
            0.0
        };
        Vector3::from(self.amplitude_mps) * shape
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn rotated_profile_turns_and_scales_every_altitude() {
        let law = WindProfile::PowerLaw {
            ref_wind_mps: [0.0, 8.0, 0.0],
            ref_alt_m: 10.0,
            exponent: 1.0 / 7.0,
            max_alt_m: 10_000.0,
        };
        let table = WindProfile::Table {
            points: vec![
                WindPoint {
                    alt_m: 0.0,
                    wind_mps: [0.5, 3.0, 0.0],
                },
                WindPoint {
                    alt_m: 5000.0,
                    wind_mps: [0.0, 20.0, 0.0],
                },
            ],
        };
        for p in [law, table] {
            // A quarter turn from east (y) to north (z) at 1.5 times the speed.
            let r = p.rotated(90.0, 1.5);
            for h in [0.0, 5.0, 10.0, 800.0, 4000.0, 20_000.0] {
                let (w, wr) = (p.at(h), r.at(h));
                assert!((wr[0] - 1.5 * w[0]).abs() < 1e-12, "vertical at {h}");
                assert!(
                    wr[1].abs() < 1e-12 && (wr[2] - 1.5 * w[1]).abs() < 1e-12,
                    "{h}"
                );
            }
        }
        assert_eq!(WindProfile::None.rotated(30.0, 2.0), WindProfile::None);
    }

    #[test]
    fn local_power_law_equals_the_exact_profile() {
        let p = WindProfile::PowerLaw {
            ref_wind_mps: [0.0, 8.0, -3.0],
            ref_alt_m: 10.0,
            exponent: 0.14,
            max_alt_m: 12_000.0,
        };
        for h0 in [1_000.0, 5_000.0, 11_999.0] {
            let l = LocalWind::new(&p, h0).unwrap();
            for dh in [-0.9, -0.01, 0.0, 0.5, 0.99] {
                let a = l.at(h0 + dh);
                let b = p.at(h0 + dh);
                match a {
                    Some(a) => assert!((a - b).norm() <= 1e-14 * b.norm(), "{h0} {dh}"),
                    None => assert!(h0 + dh >= 12_000.0),
                }
            }
        }
        assert!(LocalWind::new(&p, 20.0).unwrap().at(25.0).is_none());
        let above = LocalWind::new(&p, 13_000.0).unwrap();
        assert_eq!(above.at(12_500.0), Some(p.at(12_500.0)));
        assert_eq!(above.at(11_999.0), None);
        assert!(LocalWind::new(&WindProfile::None, 100.0).is_none());
    }
}
