//! Guidance settings: one plain `Copy` struct the core's bus configuration fills, with
//! [`GuidanceSettings::validate`] naming the first bad field.

use core::fmt;

use serde::{Deserialize, Serialize};

use crate::traj::MAX_NODES;

/// Smallest node count guidance accepts.
pub const MIN_NODES: usize = crate::config::GUIDANCE_NODES_MIN;

/// Capacity of the onboard drag-coefficient table ([`CdTable`]).
pub const CD_TABLE_CAPACITY: usize = 16;

/// Capacity of the onboard wind forecast ([`WindTable`]).
pub const WIND_TABLE_CAPACITY: usize = 12;

/// A fixed-capacity table of `D`-vector samples `y(x)` at `len` abscissae, the storage and
/// lookup shared by [`WindTable`] and [`CdTable`]: linear between points, constant beyond
/// the ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "[f64; N]: Serialize, [[f64; D]; N]: Serialize",
    deserialize = "[f64; N]: Deserialize<'de>, [[f64; D]; N]: Deserialize<'de>"
))]
struct PointTable<const N: usize, const D: usize> {
    x: [f64; N],
    y: [[f64; D]; N],
    len: usize,
}

impl<const N: usize, const D: usize> PointTable<N, D> {
    const fn empty() -> Self {
        Self {
            x: [0.0; N],
            y: [[0.0; D]; N],
            len: 0,
        }
    }

    /// `None` beyond the capacity.
    fn from_points(points: &[(f64, [f64; D])]) -> Option<Self> {
        if points.len() > N {
            return None;
        }
        let mut t = Self::empty();
        for ((x, y), &(px, py)) in t.x.iter_mut().zip(t.y.iter_mut()).zip(points) {
            *x = px;
            *y = py;
        }
        t.len = points.len();
        Some(t)
    }

    /// The stored points (capacity-clamped).
    fn points(&self) -> (&[f64], &[[f64; D]]) {
        let n = self.len.min(N);
        (&self.x[..n], &self.y[..n])
    }

    /// `true` when every abscissa is finite and they strictly increase.
    fn strictly_increasing(&self) -> bool {
        let (x, _) = self.points();
        x.iter().all(|v| v.is_finite()) && x.windows(2).all(|w| w[0] < w[1])
    }

    /// Where `at` falls: before the first point, after the last, or inside the segment
    /// `(x_a, x_b, y_a, y_b)`; `None` for an empty table.
    fn locate(&self, at: f64) -> Option<Place<D>> {
        let (x, y) = self.points();
        let (&x0, &xn) = (x.first()?, x.last()?);
        if at.is_nan() || at <= x0 {
            return Some(Place::End(*y.first()?));
        }
        if at >= xn {
            return Some(Place::End(*y.last()?));
        }
        let hi = x.partition_point(|&v| v <= at);
        let lo = hi.wrapping_sub(1);
        Some(Place::Inside(
            *x.get(lo)?,
            *x.get(hi)?,
            *y.get(lo)?,
            *y.get(hi)?,
        ))
    }
}

/// See [`PointTable::locate`].
enum Place<const D: usize> {
    /// Beyond an end: the end value.
    End([f64; D]),
    /// Between two points.
    Inside(f64, f64, [f64; D], [f64; D]),
}

/// Onboard wind forecast: horizontal wind (inertial y east, z north, m/s) against geometric
/// altitude, linear between points and constant beyond the ends; no points means still air.
/// It plays the part of a day-of-flight wind sounding: guidance computes drag (and the
/// aerodynamic cone's axis) from the airspeed `v - w(h)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindTable(PointTable<WIND_TABLE_CAPACITY, 2>);

impl Default for WindTable {
    fn default() -> Self {
        Self::still_air()
    }
}

impl WindTable {
    /// No wind.
    pub const fn still_air() -> Self {
        Self(PointTable::empty())
    }

    /// Builds a table from `(alt_m, [east, north])` points; `None` beyond
    /// [`WIND_TABLE_CAPACITY`]. Ordering and values are checked by [`WindTable::validate`].
    pub fn from_points(points: &[(f64, [f64; 2])]) -> Option<Self> {
        PointTable::from_points(points).map(Self)
    }

    /// Number of points.
    pub const fn len(&self) -> usize {
        self.0.len
    }

    /// `true` for still air.
    pub const fn is_empty(&self) -> bool {
        self.0.len == 0
    }

    /// Altitudes strictly increasing, winds finite and below 200 m/s.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.0.len > WIND_TABLE_CAPACITY {
            return Err(SettingsError::new("wind", "at most 12 points"));
        }
        if !self.0.strictly_increasing() {
            return Err(SettingsError::new(
                "wind.alt_m",
                "must be finite and strictly increasing",
            ));
        }
        let (_, w) = self.0.points();
        if !w.iter().flatten().all(|c| c.is_finite() && c.abs() < 200.0) {
            return Err(SettingsError::new("wind.wind_mps", "must be below 200 m/s"));
        }
        Ok(())
    }

    /// Wind (inertial, x up: always 0) and its altitude derivative, 1/s, at `alt_m`.
    pub fn at(&self, alt_m: f64) -> ([f64; 3], [f64; 3]) {
        match self.0.locate(alt_m) {
            None => ([0.0; 3], [0.0; 3]),
            Some(Place::End(w)) => ([0.0, w[0], w[1]], [0.0; 3]),
            Some(Place::Inside(h0, h1, w0, w1)) => {
                let f = (alt_m - h0) / (h1 - h0);
                let d = |k: usize| (w1[k] - w0[k]) / (h1 - h0);
                (
                    [
                        0.0,
                        w0[0] + f * (w1[0] - w0[0]),
                        w0[1] + f * (w1[1] - w0[1]),
                    ],
                    [0.0, d(0), d(1)],
                )
            }
        }
    }
}

/// Largest number of SCvx iterations a call may take (capacity of the per-iteration log).
pub const MAX_SCVX_ITERATIONS: usize = 64;

/// What the convex subproblems minimise (besides the virtual-control penalty).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Objective {
    /// Maximise the final mass (fuel-optimal).
    MinFuel,
    /// Minimise the time of flight (the paper's choice).
    MinTime,
}

/// The drag coefficient `c_a,x` guidance assumes (the paper's Tab. 6 and Tab. 7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum CAeroMode {
    /// One value for the whole trajectory (Tab. 6 "perfect aerodynamics": 0.82).
    Fixed(f64),
    /// One value above Mach 1 and another below, evaluated along the planned trajectory at
    /// each node's predicted Mach number (Tab. 6: 1 / 0.82 "reference", 2 / 1.7 "actual").
    /// The step is smoothed by `tanh((M - 1) / width)` so the linearisation sees a slope;
    /// `width = 0` is a hard step.
    MachSwitched {
        /// `c_a,x` for M > 1.
        supersonic: f64,
        /// `c_a,x` for M <= 1.
        subsonic: f64,
        /// Half-width of the smoothed switch, in Mach.
        width: f64,
    },
    /// `c_a,x = C_D(M(t0))` at alpha = 180 deg, looked up in [`GuidanceSettings::cd_table`]
    /// at the Mach number of the state each guidance call starts from (Tab. 7), then held
    /// constant over the planned trajectory.
    Adapted,
}

/// A small `C_D(Mach)` table at alpha = 180 deg (onboard copy of the aero database),
/// interpolated linearly in Mach and clamped at its ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CdTable(PointTable<CD_TABLE_CAPACITY, 1>);

impl Default for CdTable {
    fn default() -> Self {
        Self::empty()
    }
}

impl CdTable {
    /// A table with no points (invalid for [`CAeroMode::Adapted`]).
    pub const fn empty() -> Self {
        Self(PointTable::empty())
    }

    /// Builds a table from `(mach, cd)` points; `None` when there are more points than
    /// [`CD_TABLE_CAPACITY`]. Ordering and values are checked by [`CdTable::validate`].
    pub fn from_points(points: &[(f64, f64)]) -> Option<Self> {
        if points.len() > CD_TABLE_CAPACITY {
            return None;
        }
        let mut pts = [(0.0, [0.0]); CD_TABLE_CAPACITY];
        for (p, &(m, c)) in pts.iter_mut().zip(points) {
            *p = (m, [c]);
        }
        PointTable::from_points(pts.get(..points.len())?).map(Self)
    }

    /// Number of points.
    pub const fn len(&self) -> usize {
        self.0.len
    }

    /// `true` when the table holds no point.
    pub const fn is_empty(&self) -> bool {
        self.0.len == 0
    }

    /// Mach numbers strictly increasing and non-negative, coefficients finite and positive.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if self.0.len == 0 || self.0.len > CD_TABLE_CAPACITY {
            return Err(SettingsError::new("cd_table", "needs 1 to 16 points"));
        }
        let (mach, cd) = self.0.points();
        if !mach.iter().all(|m| m.is_finite() && *m >= 0.0) {
            return Err(SettingsError::new(
                "cd_table.mach",
                "must be finite and >= 0",
            ));
        }
        if !cd.iter().all(|[c]| c.is_finite() && *c > 0.0 && *c < 100.0) {
            return Err(SettingsError::new("cd_table.cd", "must be in (0, 100)"));
        }
        if !self.0.strictly_increasing() {
            return Err(SettingsError::new(
                "cd_table.mach",
                "must be strictly increasing",
            ));
        }
        Ok(())
    }

    /// `C_D` at `mach`, linear between points, clamped outside; `None` for an empty table.
    pub fn eval(&self, mach: f64) -> Option<f64> {
        Some(match self.0.locate(mach)? {
            Place::End([c]) => c,
            Place::Inside(m0, m1, [c0], [c1]) => c0 + (c1 - c0) * (mach - m0) / (m1 - m0),
        })
    }
}

/// Everything the SCvx planner needs besides the current state (SI units, inertial frame).
///
/// The defaults are this project's vehicle for the paper's scenario; the reasoning and the
/// feasibility sweep behind each number are in `docs/guidance.md`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuidanceSettings {
    /// Node count K of the discretisation (`MIN_NODES..=MAX_NODES`).
    pub nodes: usize,
    /// Objective of the subproblems.
    pub objective: Objective,
    /// Drag-coefficient model.
    pub c_aero: CAeroMode,
    /// Onboard `C_D(M)` table at alpha = 180 deg, used by [`CAeroMode::Adapted`].
    pub cd_table: CdTable,
    /// Smallest delivered thrust while the engine runs, N.
    pub thrust_min_n: f64,
    /// Largest delivered thrust, N.
    pub thrust_max_n: f64,
    /// Vacuum specific impulse, s.
    pub isp_s: f64,
    /// Standard gravity in the mass-flow law `Isp g0`, m/s^2.
    pub g0_mps2: f64,
    /// Gravity acceleration magnitude (along -x inertial), m/s^2.
    pub gravity_mps2: f64,
    /// Nozzle exit area (back-pressure term of the mass flow), m^2.
    pub nozzle_area_m2: f64,
    /// Drag reference area `S_a`, m^2.
    pub s_ref_m2: f64,
    /// Dry mass: the final mass may not go below it, kg.
    pub dry_mass_kg: f64,
    /// Largest angle between the thrust vector and the vertical (+x), rad (< pi/2).
    pub pointing_max_rad: f64,
    /// Enables the glide-slope cone.
    pub glide_slope_enabled: bool,
    /// Smallest elevation of the vehicle seen from the target, rad (glide slope).
    pub glide_slope_rad: f64,
    /// Enables the thrust-direction rate limit.
    pub thrust_rate_limit_enabled: bool,
    /// Largest rotation rate of the thrust direction, rad/s.
    pub thrust_rate_max_rps: f64,
    /// Enables the thrust-vector rate limit `|dT/dt| <= thrust_slew_max_nps` (throttle and
    /// turning together; a real engine's throttle rate is limited).
    pub thrust_slew_limit_enabled: bool,
    /// Largest rate of change of the thrust vector, N/s.
    pub thrust_slew_max_nps: f64,
    /// Requires the final thrust vector to be vertical (terminal attitude = identity).
    pub terminal_vertical_thrust: bool,
    /// Enables the aerodynamic cone: at every node the thrust stays within an angle of the
    /// anti-airspeed direction (`-v`, from the previous iterate) that shrinks with dynamic
    /// pressure, `angle = aero_cone_deg_kpa / q[kPa]` clamped to `[aero_cone_min_deg,
    /// aero_cone_max_deg]`. The TVC can only trim the vehicle a few degrees off the airflow
    /// when the aerodynamic moment is large; this keeps the plan flyable in 6-DoF.
    pub aero_cone_enabled: bool,
    /// Product of the allowed angle and the dynamic pressure, deg kPa.
    pub aero_cone_deg_kpa: f64,
    /// Smallest allowed angle (high dynamic pressure), deg.
    pub aero_cone_min_deg: f64,
    /// Largest allowed angle (thin air), deg (below 90).
    pub aero_cone_max_deg: f64,
    /// Onboard wind forecast (still air by default).
    pub wind: WindTable,
    /// Fraction of the maximum thrust the plan keeps in reserve for the tracking loop, in
    /// `[0, 0.5)`: the plan uses at most `(1 - thrust_margin) * thrust_max_n`, so a vehicle
    /// falling faster than planned (drag overestimated) can still be caught.
    pub thrust_margin: f64,
    /// Enables the approach funnel: at every node the horizontal speed relative to the
    /// target velocity stays below `funnel_speed_mps + funnel_rate_hz * h`, with `h` the
    /// height above the target. It only binds in the last few hundred metres, where it
    /// keeps the plan from arriving with a large sideways speed that the attitude loop
    /// would have to null in the plan's last seconds.
    pub funnel_enabled: bool,
    /// Horizontal speed allowed at the target height, m/s.
    pub funnel_speed_mps: f64,
    /// Growth of the allowed horizontal speed with height, 1/s.
    pub funnel_rate_hz: f64,
    /// Lower bound on the time of flight, s.
    pub tf_min_s: f64,
    /// Upper bound on the time of flight, s.
    pub tf_max_s: f64,
    /// Time of flight of the cold-start guess, s.
    pub tf_guess_s: f64,
    /// Target position, m.
    pub target_r_i_m: [f64; 3],
    /// Target velocity, m/s.
    pub target_v_i_mps: [f64; 3],
    /// Weight of the L1 virtual-control penalty (nondimensional).
    pub w_virtual_control: f64,
    /// Weight of the quadratic step penalty `w_tr sum_k |(x_k, u_k) - (x^_k, u^_k)|^2`
    /// (nondimensional) added to the hard trust region: it picks the smallest step among
    /// equally good ones (flat directions of the linearised problem) and vanishes at
    /// convergence.
    pub w_trust: f64,
    /// Initial trust-region radius (nondimensional, per node, 2-norm).
    pub trust_radius0: f64,
    /// Smallest trust-region radius before giving up shrinking.
    pub trust_radius_min: f64,
    /// Largest trust-region radius.
    pub trust_radius_max: f64,
    /// Ratio-test threshold below which a step is rejected.
    pub rho0: f64,
    /// Ratio below which an accepted step shrinks the radius.
    pub rho1: f64,
    /// Ratio above which an accepted step grows the radius.
    pub rho2: f64,
    /// Radius divisor on shrink (> 1).
    pub trust_shrink: f64,
    /// Radius multiplier on growth (> 1).
    pub trust_grow: f64,
    /// Convergence: largest step between iterates (nondimensional, infinity norm).
    pub step_tol: f64,
    /// Convergence: largest dynamics defect / virtual control (nondimensional).
    pub vc_tol: f64,
    /// Convergence: change of the objective between accepted iterates (nondimensional),
    /// together with a defect below `vc_tol`.
    pub objective_tol: f64,
    /// Iteration cap of one guidance call (<= [`MAX_SCVX_ITERATIONS`]).
    pub max_iterations: usize,
    /// RK4 substeps per interval of the discretisation.
    pub substeps: usize,
    /// Start from the previous solution shifted in time when one exists. Off, every call
    /// starts from a fresh guess and offers its first subproblem no solver starting point
    /// (the subproblems after the first are still offered their predecessor's solution).
    pub warm_start: bool,
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        Self::paper_default()
    }
}

impl GuidanceSettings {
    /// The project's defaults for the paper's scenario (Tab. 4, Tab. 5 and `docs/guidance.md`).
    // 3.1416 m^2 is the paper's nozzle exit area (Tab. 5), not an approximation of pi.
    #[allow(clippy::approx_constant)]
    pub const fn paper_default() -> Self {
        Self {
            nodes: crate::config::GUIDANCE_NODES_DEFAULT,
            objective: Objective::MinFuel,
            c_aero: CAeroMode::Fixed(0.82),
            cd_table: CdTable::empty(),
            thrust_min_n: 25_000.0,
            thrust_max_n: 100_000.0,
            isp_s: 282.0,
            g0_mps2: 9.81,
            gravity_mps2: 9.81,
            nozzle_area_m2: 3.1416,
            s_ref_m2: 7.14,
            dry_mass_kg: 2_750.0,
            pointing_max_rad: 45.0 * core::f64::consts::PI / 180.0,
            glide_slope_enabled: true,
            glide_slope_rad: 5.0 * core::f64::consts::PI / 180.0,
            thrust_rate_limit_enabled: true,
            thrust_rate_max_rps: 10.0 * core::f64::consts::PI / 180.0,
            thrust_slew_limit_enabled: true,
            thrust_slew_max_nps: 10_000.0,
            terminal_vertical_thrust: false,
            aero_cone_enabled: false,
            aero_cone_deg_kpa: 100.0,
            aero_cone_min_deg: 3.0,
            aero_cone_max_deg: 80.0,
            wind: WindTable::still_air(),
            thrust_margin: 0.0,
            funnel_enabled: false,
            funnel_speed_mps: 2.0,
            funnel_rate_hz: 0.1,
            tf_min_s: 10.0,
            tf_max_s: 200.0,
            tf_guess_s: 100.0,
            target_r_i_m: [0.0; 3],
            target_v_i_mps: [-5.0, 0.0, 0.0],
            w_virtual_control: 1.0e2,
            w_trust: 1.0e-3,
            trust_radius0: 1.0,
            trust_radius_min: 1.0e-6,
            trust_radius_max: 10.0,
            rho0: 0.0,
            rho1: 0.25,
            rho2: 0.7,
            trust_shrink: 2.0,
            trust_grow: 2.0,
            step_tol: 1.0e-4,
            vc_tol: 1.0e-6,
            objective_tol: 3.0e-5,
            max_iterations: 40,
            substeps: 10,
            warm_start: true,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let e = SettingsError::new;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(MIN_NODES..=MAX_NODES).contains(&self.nodes) {
            return Err(e("nodes", "must be in 5..=64"));
        }
        match self.c_aero {
            CAeroMode::Fixed(c) => {
                if !(c.is_finite() && (0.0..100.0).contains(&c)) {
                    return Err(e("c_aero", "fixed value must be in [0, 100)"));
                }
            }
            CAeroMode::MachSwitched {
                supersonic,
                subsonic,
                width,
            } => {
                let ok = |c: f64| c.is_finite() && (0.0..100.0).contains(&c);
                if !(ok(supersonic) && ok(subsonic)) {
                    return Err(e("c_aero", "switched values must be in [0, 100)"));
                }
                if !(width.is_finite() && (0.0..=1.0).contains(&width)) {
                    return Err(e("c_aero.width", "must be in [0, 1]"));
                }
            }
            CAeroMode::Adapted => self.cd_table.validate()?,
        }
        if !pos(self.thrust_min_n) {
            return Err(e("thrust_min_n", "must be > 0"));
        }
        if !(self.thrust_max_n.is_finite() && self.thrust_max_n > self.thrust_min_n) {
            return Err(e("thrust_max_n", "must be > thrust_min_n"));
        }
        if !pos(self.isp_s) {
            return Err(e("isp_s", "must be > 0"));
        }
        if !pos(self.g0_mps2) {
            return Err(e("g0_mps2", "must be > 0"));
        }
        if !(self.gravity_mps2.is_finite() && self.gravity_mps2 >= 0.0) {
            return Err(e("gravity_mps2", "must be >= 0"));
        }
        if !(self.nozzle_area_m2.is_finite() && self.nozzle_area_m2 >= 0.0) {
            return Err(e("nozzle_area_m2", "must be >= 0"));
        }
        if !(self.s_ref_m2.is_finite() && self.s_ref_m2 >= 0.0) {
            return Err(e("s_ref_m2", "must be >= 0"));
        }
        if !pos(self.dry_mass_kg) {
            return Err(e("dry_mass_kg", "must be > 0"));
        }
        let right = core::f64::consts::FRAC_PI_2;
        if !(self.pointing_max_rad.is_finite()
            && self.pointing_max_rad > 0.0
            && self.pointing_max_rad < right - 1e-3)
        {
            return Err(e("pointing_max_rad", "must be in (0, pi/2)"));
        }
        if !(self.glide_slope_rad.is_finite()
            && self.glide_slope_rad > 0.0
            && self.glide_slope_rad < right - 1e-3)
        {
            return Err(e("glide_slope_rad", "must be in (0, pi/2)"));
        }
        if !pos(self.thrust_rate_max_rps) {
            return Err(e("thrust_rate_max_rps", "must be > 0"));
        }
        if !pos(self.aero_cone_deg_kpa) {
            return Err(e("aero_cone_deg_kpa", "must be > 0"));
        }
        if !(self.aero_cone_min_deg > 0.0 && self.aero_cone_min_deg <= self.aero_cone_max_deg) {
            return Err(e("aero_cone_min_deg", "must be in (0, aero_cone_max_deg]"));
        }
        if !(self.aero_cone_max_deg.is_finite() && self.aero_cone_max_deg < 89.0) {
            return Err(e("aero_cone_max_deg", "must be below 89"));
        }
        self.wind.validate()?;
        if !(self.thrust_margin >= 0.0 && self.thrust_margin < 0.5) {
            return Err(e("thrust_margin", "must be in [0, 0.5)"));
        }
        if self.thrust_min_n >= (1.0 - self.thrust_margin) * self.thrust_max_n {
            return Err(e(
                "thrust_margin",
                "leaves no thrust range above thrust_min_n",
            ));
        }
        if !pos(self.funnel_speed_mps) {
            return Err(e("funnel_speed_mps", "must be > 0"));
        }
        if !(self.funnel_rate_hz.is_finite() && self.funnel_rate_hz >= 0.0) {
            return Err(e("funnel_rate_hz", "must be >= 0"));
        }
        if !pos(self.thrust_slew_max_nps) {
            return Err(e("thrust_slew_max_nps", "must be > 0"));
        }
        if !pos(self.tf_min_s) {
            return Err(e("tf_min_s", "must be > 0"));
        }
        if !(self.tf_max_s.is_finite() && self.tf_max_s >= self.tf_min_s) {
            return Err(e(
                "tf_max_s",
                "must be >= tf_min_s (equal: fixed final time)",
            ));
        }
        if !(self.tf_guess_s >= self.tf_min_s && self.tf_guess_s <= self.tf_max_s) {
            return Err(e("tf_guess_s", "must be in [tf_min_s, tf_max_s]"));
        }
        if !self
            .target_r_i_m
            .iter()
            .chain(&self.target_v_i_mps)
            .all(|v| v.is_finite())
        {
            return Err(e("target", "must be finite"));
        }
        if !pos(self.w_virtual_control) {
            return Err(e("w_virtual_control", "must be > 0"));
        }
        if !(self.w_trust.is_finite() && self.w_trust >= 0.0) {
            return Err(e("w_trust", "must be >= 0"));
        }
        if !(pos(self.trust_radius_min)
            && self.trust_radius0 >= self.trust_radius_min
            && self.trust_radius_max >= self.trust_radius0
            && self.trust_radius_max.is_finite())
        {
            return Err(e("trust_radius0", "need 0 < min <= radius0 <= max < inf"));
        }
        if !(self.rho0.is_finite()
            && self.rho1.is_finite()
            && self.rho2.is_finite()
            && self.rho0 >= 0.0
            && self.rho0 <= self.rho1
            && self.rho1 < self.rho2
            && self.rho2 < 1.0)
        {
            return Err(e("rho0", "need 0 <= rho0 <= rho1 < rho2 < 1"));
        }
        if !(self.trust_shrink.is_finite() && self.trust_shrink > 1.0) {
            return Err(e("trust_shrink", "must be > 1"));
        }
        if !(self.trust_grow.is_finite() && self.trust_grow > 1.0) {
            return Err(e("trust_grow", "must be > 1"));
        }
        if !pos(self.step_tol) {
            return Err(e("step_tol", "must be > 0"));
        }
        if !pos(self.vc_tol) {
            return Err(e("vc_tol", "must be > 0"));
        }
        if !pos(self.objective_tol) {
            return Err(e("objective_tol", "must be > 0"));
        }
        if !(1..=MAX_SCVX_ITERATIONS).contains(&self.max_iterations) {
            return Err(e("max_iterations", "must be in 1..=64"));
        }
        if !(1..=1000).contains(&self.substeps) {
            return Err(e("substeps", "must be in 1..=1000"));
        }
        Ok(())
    }
}

/// A refused setting: which field and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SettingsError {
    /// Name of the field (as in [`GuidanceSettings`]).
    pub field: &'static str,
    /// What is wrong.
    pub reason: &'static str,
}

impl SettingsError {
    const fn new(field: &'static str, reason: &'static str) -> Self {
        Self { field, reason }
    }
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "guidance setting `{}` {}", self.field, self.reason)
    }
}

impl core::error::Error for SettingsError {}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::approx_constant,
    clippy::field_reassign_with_default
)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        assert_eq!(GuidanceSettings::default().validate(), Ok(()));
        let mut s = GuidanceSettings::default();
        s.thrust_max_n = 10.0;
        assert_eq!(s.validate().unwrap_err().field, "thrust_max_n");
        let mut s = GuidanceSettings::default();
        s.nodes = 65;
        assert_eq!(s.validate().unwrap_err().field, "nodes");
        let mut s = GuidanceSettings::default();
        s.c_aero = CAeroMode::Adapted;
        assert_eq!(s.validate().unwrap_err().field, "cd_table");
        s.cd_table = CdTable::from_points(&[(0.5, 1.0), (0.4, 1.0)]).unwrap();
        assert_eq!(s.validate().unwrap_err().field, "cd_table.mach");
        let mut s = GuidanceSettings::default();
        s.tf_guess_s = f64::NAN;
        assert_eq!(s.validate().unwrap_err().field, "tf_guess_s");
    }

    #[test]
    fn cd_table_interpolates_and_clamps() {
        let t = CdTable::from_points(&[(0.5, 1.0), (1.0, 2.0), (2.0, 1.5)]).unwrap();
        assert_eq!(t.eval(0.0), Some(1.0));
        assert_eq!(t.eval(0.75), Some(1.5));
        assert_eq!(t.eval(1.5), Some(1.75));
        assert_eq!(t.eval(9.0), Some(1.5));
        assert_eq!(CdTable::empty().eval(1.0), None);
        assert!(CdTable::from_points(&[(0.0, 1.0); 17]).is_none());
    }
}
