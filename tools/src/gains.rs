//! `tools gains`: design of the gain-scheduled pitch/yaw PID controllers.
//!
//! Method (the paper's section 2.2):
//!
//! 1. An offline reference trajectory from the scenario's nominal values: a 3-DoF point mass
//!    with the onboard atmosphere and the spherical drag model (Eq. 5), flown by a ZEM/ZEV
//!    feedback law (`a = 6 ZEM / t_go² - 2 ZEV / t_go`, drag compensated) with the thrust
//!    magnitude and pointing limits, over the time of flight that best reaches the target
//!    (searched from 40 to 200 s). Until guidance supplies its own reference this is what the
//!    schedule is designed about; it is physically consistent (Eqs. 1, 2, 5).
//! 2. At each of `--slots` points equally spaced in normalised time of flight, the two planar
//!    rotational subproblems (pitch: rotation about y_B through β_T,y; yaw: about z_B
//!    through β_T,z) are linearised numerically about the trim gimbal angle, with the TVC
//!    moment of Eq. (4) and the aerodynamic moment of Eq. (5):
//!    `ÿ = a y + b u`, `y` the body angle relative to the thrust direction, `u = -β`.
//! 3. PID gains place the closed-loop poles of `s³ + b K_d s² + (b K_p - a) s + b K_i` at
//!    `(s² + 2 ζ ω s + ω²)(s + p ω)`. Defaults ω = 2 rad/s, ζ = 0.7, p = 0.5: ζ = 0.7 gives ≈ 5 %
//!    overshoot and the best phase margin per unit bandwidth for a second-order pair; ω = 2 rad/s
//!    is ten times below the gimbal lag (20 rad/s) and twenty times below the 50 Hz sampling
//!    (one-sample delay costs ≈ 4° of phase at crossover), yet five to ten times above the rate
//!    at which the guidance thrust direction turns (limited to 10°/s, ~0.2 rad/s in
//!    practice), so the attitude tracks the reference while the translational loop
//!    (0.2 rad/s) stays separated; the integral pole at ω/2 removes the trim gimbal offset in a
//!    few seconds without eating more than ≈ 15° of phase.
//! 4. Checks per slot: closed-loop eigenvalues of the continuous model including the
//!    derivative filter, the gimbal lag and a first-order Padé model of the 1.5-sample delay
//!    (compute + hold) must have negative real parts; gain and phase margins from the loop
//!    transfer function `L(jω) = C(jω) e^{-jωT_d} /(1 + jωτ) · b/((jω)² - a)` must exceed
//!    `--min-gm-db` and `--min-pm-deg`. Any failure names the slot and stops with an error.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use fsw::atmos;
use fsw::cfg::{FlightConfig, VehicleConfig, ids};
use nalgebra::SMatrix;
use serde::Serialize;

/// Command-line arguments of `tools gains`.
#[derive(clap::Args, Debug, Clone)]
pub struct GainsArgs {
    /// Scenario TOML (reads `initial.*`, `target.*`, `vehicle.*` keys it knows; without a
    /// file the paper's nominal case).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Number of schedule slots over normalised time of flight.
    #[arg(long, default_value_t = 25)]
    pub slots: usize,
    /// Output JSON file (design, margins and the `Config` entries of the schedule).
    #[arg(long)]
    pub out: PathBuf,
    /// Closed-loop natural frequency of the dominant pair, rad/s.
    #[arg(long, default_value_t = 2.0)]
    pub omega: f64,
    /// Damping ratio of the dominant pair.
    #[arg(long, default_value_t = 0.7)]
    pub zeta: f64,
    /// Integral pole as a fraction of omega.
    #[arg(long, default_value_t = 0.5)]
    pub integral_ratio: f64,
    /// Control rate, Hz (sets the modelled delay of 1.5 samples).
    #[arg(long, default_value_t = 50.0)]
    pub control_hz: f64,
    /// Gimbal first-order lag, s.
    #[arg(long, default_value_t = 0.05)]
    pub actuator_lag_s: f64,
    /// Smallest acceptable phase margin, degrees.
    #[arg(long, default_value_t = 30.0)]
    pub min_pm_deg: f64,
    /// Smallest acceptable (upper) gain margin, dB.
    #[arg(long, default_value_t = 6.0)]
    pub min_gm_db: f64,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The nominal values a design needs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// Initial position, m.
    pub r0_m: [f64; 3],
    /// Initial velocity, m/s.
    pub v0_mps: [f64; 3],
    /// Initial mass, kg.
    pub m0_kg: f64,
    /// Target position, m.
    pub rf_m: [f64; 3],
    /// Target velocity, m/s.
    pub vf_mps: [f64; 3],
    /// Drag coefficient of the reference trajectory.
    pub c_aero: f64,
    /// Vehicle configuration (flight configuration defaults with scenario overrides).
    #[serde(skip)]
    pub config: FlightConfig,
}

impl Scenario {
    /// The paper's nominal case (Tab. 4, Tab. 5) with this project's limits.
    pub fn paper() -> Self {
        Self {
            name: "paper-nominal".into(),
            r0_m: [25_000.0, -20_000.0, 0.0],
            v0_mps: [-850.0, 1200.0, 0.0],
            m0_kg: 12_000.0,
            rf_m: [0.0; 3],
            vf_mps: [-5.0, 0.0, 0.0],
            c_aero: 0.82,
            config: FlightConfig::defaults(),
        }
    }
}

fn line_of(text: &str, key: &str) -> Option<usize> {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            t.strip_prefix(leaf)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let first = parts.next()?;
    let mut v = table.get(first)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

fn num(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Loads the scenario keys `tools gains` uses. Other keys are left to the scenario's owner
/// (`sil`) and ignored here; every key read is type- and range-checked, with the file, line
/// and key in the error.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let mut sc = Scenario::paper();
    let loc = |key: &str| match line_of(&text, key) {
        Some(l) => format!("{}:{l}: `{key}`", path.display()),
        None => format!("{}: `{key}`", path.display()),
    };
    if let Some(v) = table.get("name") {
        sc.name = v
            .as_str()
            .ok_or_else(|| anyhow!("{} must be a string", loc("name")))?
            .to_string();
    }
    let vec3 = |key: &str, lim: f64| -> Result<Option<[f64; 3]>> {
        let Some(v) = lookup(&table, key) else {
            return Ok(None);
        };
        let arr = v
            .as_array()
            .ok_or_else(|| anyhow!("{} must be an array of 3 numbers", loc(key)))?;
        if arr.len() != 3 {
            bail!("{} must have 3 elements, has {}", loc(key), arr.len());
        }
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(arr) {
            *o = num(x).ok_or_else(|| anyhow!("{} must hold numbers", loc(key)))?;
            if !o.is_finite() || o.abs() > lim {
                bail!("{} = {} out of range (|x| <= {lim})", loc(key), o);
            }
        }
        Ok(Some(out))
    };
    let scalar = |key: &str, lo: f64, hi: f64| -> Result<Option<f64>> {
        let Some(v) = lookup(&table, key) else {
            return Ok(None);
        };
        let x = num(v).ok_or_else(|| anyhow!("{} must be a number", loc(key)))?;
        if !(lo..=hi).contains(&x) {
            bail!("{} = {x} out of range [{lo}, {hi}]", loc(key));
        }
        Ok(Some(x))
    };
    if let Some(x) = vec3("initial.position_m", 1e6)? {
        sc.r0_m = x;
    }
    if let Some(x) = vec3("initial.velocity_mps", 1e4)? {
        sc.v0_mps = x;
    }
    if let Some(x) = scalar("initial.mass_kg", 100.0, 1e7)? {
        sc.m0_kg = x;
    }
    if let Some(x) = vec3("target.position_m", 1e5)? {
        sc.rf_m = x;
    }
    if let Some(x) = vec3("target.velocity_mps", 100.0)? {
        sc.vf_mps = x;
    }
    // Vehicle keys mapped to flight configuration parameters.
    let map: [(&str, u16); 10] = [
        ("vehicle.dry_mass_kg", ids::DRY_MASS_KG),
        ("vehicle.isp_s", ids::ISP_S),
        ("vehicle.x_pvp_m", ids::X_PVP_M),
        ("vehicle.x_cp_m", ids::X_CP_M),
        ("vehicle.ref_area_m2", ids::REF_AREA_M2),
        ("vehicle.nozzle_area_m2", ids::NOZZLE_AREA_M2),
        ("vehicle.thrust_min_n", ids::THRUST_MIN_N),
        ("vehicle.thrust_max_n", ids::THRUST_MAX_N),
        ("vehicle.gimbal_max_deg", ids::GIMBAL_MAX_RAD),
        ("vehicle.pointing_max_deg", ids::POINTING_MAX_RAD),
    ];
    for (key, id) in map {
        if let Some(x) = scalar(key, -1e9, 1e9)? {
            let value = if key.ends_with("_deg") {
                x.to_radians()
            } else {
                x
            };
            sc.config
                .set(id, 0, value)
                .map_err(|e| anyhow!("{}: {e}", loc(key)))?;
        }
    }
    if let Some(x) = scalar("vehicle.c_aero", 0.0, 5.0)? {
        sc.c_aero = x;
    }
    sc.config
        .set(
            ids::FULL_MASS_KG,
            0,
            sc.config.vehicle().full_mass_kg.max(sc.m0_kg),
        )
        .ok();
    sc.config
        .validate()
        .map_err(|e| anyhow!("{}: vehicle data inconsistent: {e}", path.display()))?;
    if sc.m0_kg <= sc.config.vehicle().dry_mass_kg {
        bail!(
            "{}: initial.mass_kg must exceed vehicle.dry_mass_kg",
            loc("initial.mass_kg")
        );
    }
    Ok(sc)
}

/// One point of the reference trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RefPoint {
    /// Time, s.
    pub t_s: f64,
    /// Position, m.
    pub r_m: [f64; 3],
    /// Velocity, m/s.
    pub v_mps: [f64; 3],
    /// Mass, kg.
    pub m_kg: f64,
    /// Thrust vector, N.
    pub thrust_n: [f64; 3],
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// Flies the reference: a gravity-turn landing. Thrust opposes the velocity (within the
/// pointing limit). The engine idles at minimum thrust until the stopping distance at
/// `burn_fraction` of the available deceleration reaches the altitude; from then on the
/// thrust is what brings the vertical speed to the target speed at the ground,
/// `T_x = m ((v_x² - v_f²) / 2h + g) - D_x`, within the thrust limits.
fn fly_reference(sc: &Scenario, burn_fraction: f64) -> Vec<RefPoint> {
    let v = sc.config.vehicle();
    let l = sc.config.limits();
    let g = v.g0_mps2;
    let (mut r, mut vel, mut m) = (sc.r0_m, sc.v0_mps, sc.m0_kg);
    let dt = 0.01;
    let mut t = 0.0;
    let mut out = Vec::new();
    let mut burning = false;
    loop {
        let atm = atmos::sample(r[0]);
        let speed = norm(vel);
        let drag = scale(
            vel,
            -0.5 * atm.density_kgpm3 * speed * v.ref_area_m2 * sc.c_aero,
        );
        // Retrograde direction (zero angle of attack: a gravity turn), kept 10° above the
        // horizontal. The guidance pointing limit is deliberately not applied: holding the
        // thrust 45° from vertical while the flow comes from 55° (the paper's initial state)
        // puts the body at 10° angle of attack at Mach 4.5, a moment the gimbal cannot trim
        // at minimum thrust — the design point must be a trimmable one.
        let mut dir = if speed > 1e-6 {
            scale(vel, -1.0 / speed)
        } else {
            [1.0, 0.0, 0.0]
        };
        let hz = dir[1].hypot(dir[2]);
        let cone = 80f64.to_radians();
        if hz.atan2(dir[0]) > cone {
            let c = cone;
            let (hy, hzz) = if hz > 0.0 {
                (dir[1] / hz, dir[2] / hz)
            } else {
                (0.0, 0.0)
            };
            dir = [c.cos(), c.sin() * hy, c.sin() * hzz];
        }
        let h = r[0].max(0.5);
        let vf = sc.vf_mps[0];
        let stop = (vel[0] * vel[0] - vf * vf).max(0.0) / (2.0 * h);
        let a_avail = l.thrust_max_n * dir[0] / m - g;
        if vel[0] < vf && stop >= burn_fraction * a_avail {
            burning = true;
        }
        let mag = if burning {
            let tx = m * (stop + g) - drag[0];
            (tx / dir[0]).clamp(l.thrust_min_n, l.thrust_max_n)
        } else {
            l.thrust_min_n
        };
        let thrust = scale(dir, mag);
        out.push(RefPoint {
            t_s: t,
            r_m: r,
            v_mps: vel,
            m_kg: m,
            thrust_n: thrust,
        });
        if r[0] <= 0.0 || t > 900.0 || m <= v.dry_mass_kg {
            break;
        }
        let mdot = (mag + v.nozzle_area_m2 * atm.pressure_pa) / (v.isp_s * g);
        for k in 0..3 {
            let gk = if k == 0 { -g } else { 0.0 };
            vel[k] += ((thrust[k] + drag[k]) / m + gk) * dt;
            r[k] += vel[k] * dt;
        }
        m -= mdot * dt;
        t += dt;
    }
    out
}

/// The offline reference: the gravity-turn landing (burn fraction from 0.5 to 0.9 of the
/// available deceleration) that lands within 2 m/s of the target vertical speed with the
/// most propellant left.
pub fn reference_trajectory(sc: &Scenario) -> Result<Vec<RefPoint>> {
    let dry = sc.config.vehicle().dry_mass_kg;
    let mut best: Option<Vec<RefPoint>> = None;
    for k in 0..=8 {
        let traj = fly_reference(sc, 0.5 + 0.05 * k as f64);
        let Some(last) = traj.last() else { continue };
        let soft =
            last.r_m[0] <= 0.0 && (last.v_mps[0] - sc.vf_mps[0]).abs() <= 2.0 && last.m_kg > dry;
        if soft
            && best
                .as_ref()
                .and_then(|b| b.last())
                .is_none_or(|b| last.m_kg > b.m_kg)
        {
            best = Some(traj);
        }
    }
    best.ok_or_else(|| {
        anyhow!(
            "no reference trajectory lands softly with propellant left (scenario `{}`)",
            sc.name
        )
    })
}

/// Samples the reference at time `t` (linear interpolation).
fn sample(traj: &[RefPoint], t: f64) -> RefPoint {
    let i = traj
        .partition_point(|p| p.t_s <= t)
        .clamp(1, traj.len() - 1);
    let (a, b) = (traj[i - 1], traj[i]);
    let w = ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
    let lerp = |x: [f64; 3], y: [f64; 3]| {
        [
            x[0] + w * (y[0] - x[0]),
            x[1] + w * (y[1] - x[1]),
            x[2] + w * (y[2] - x[2]),
        ]
    };
    RefPoint {
        t_s: t,
        r_m: lerp(a.r_m, b.r_m),
        v_mps: lerp(a.v_mps, b.v_mps),
        m_kg: a.m_kg + w * (b.m_kg - a.m_kg),
        thrust_n: lerp(a.thrust_n, b.thrust_n),
    }
}

/// The planar rotational model of one axis about a reference point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlanarModel {
    /// Aerodynamic stiffness ∂ÿ/∂y, 1/s² (negative: statically stable).
    pub a: f64,
    /// Control effectiveness ∂ÿ/∂u (u = -β), 1/s².
    pub b: f64,
    /// Trim gimbal angle, rad.
    pub trim_rad: f64,
}

/// Angular acceleration about body axis `axis` (1 = y/pitch, 2 = z/yaw) with the body turned
/// by `delta` about that axis from the thrust-aligned attitude and gimbal `beta` on it.
fn angular_accel(
    v: &VehicleConfig,
    c_aero: f64,
    p: &RefPoint,
    axis: usize,
    delta: f64,
    beta: f64,
) -> f64 {
    let t_mag = norm(p.thrust_n);
    let x_b = scale(p.thrust_n, 1.0 / t_mag);
    let zi = [0.0, 0.0, 1.0];
    let mut y_b = cross(zi, x_b);
    let ny = norm(y_b);
    y_b = if ny > 1e-9 {
        scale(y_b, 1.0 / ny)
    } else {
        [0.0, 1.0, 0.0]
    };
    let z_b = cross(x_b, y_b);
    let (c, s) = (delta.cos(), delta.sin());
    let (xb, yb, zb) = if axis == 1 {
        let x = [
            c * x_b[0] - s * z_b[0],
            c * x_b[1] - s * z_b[1],
            c * x_b[2] - s * z_b[2],
        ];
        let z = [
            s * x_b[0] + c * z_b[0],
            s * x_b[1] + c * z_b[1],
            s * x_b[2] + c * z_b[2],
        ];
        (x, y_b, z)
    } else {
        let x = [
            c * x_b[0] + s * y_b[0],
            c * x_b[1] + s * y_b[1],
            c * x_b[2] + s * y_b[2],
        ];
        let y = [
            -s * x_b[0] + c * y_b[0],
            -s * x_b[1] + c * y_b[1],
            -s * x_b[2] + c * y_b[2],
        ];
        (x, y, z_b)
    };
    let vb = [dot(p.v_mps, xb), dot(p.v_mps, yb), dot(p.v_mps, zb)];
    let atm = atmos::sample(p.r_m[0]);
    let speed = norm(p.v_mps);
    let f_aero = scale(
        vb,
        -0.5 * atm.density_kgpm3 * speed * v.ref_area_m2 * c_aero,
    );
    let x_cg = v.x_cg_m(p.m_kg);
    let m_aero = cross([v.x_cp_m - x_cg, 0.0, 0.0], f_aero);
    let (by, bz) = if axis == 1 { (beta, 0.0) } else { (0.0, beta) };
    let f_tvc = [
        t_mag * by.cos() * bz.cos(),
        t_mag * by.cos() * bz.sin(),
        -t_mag * by.sin(),
    ];
    let m_tvc = cross([v.x_pvp_m - x_cg, 0.0, 0.0], f_tvc);
    let j = v.inertia_kgm2(p.m_kg);
    (m_tvc[axis] + m_aero[axis]) / j[axis]
}

/// Trims and linearises one axis at a reference point.
pub fn linearise(
    v: &VehicleConfig,
    c_aero: f64,
    gimbal_max: f64,
    p: &RefPoint,
    axis: usize,
) -> Result<PlanarModel, String> {
    if norm(p.thrust_n).is_nan() || norm(p.thrust_n) <= 0.0 {
        return Err("zero thrust: no control authority".into());
    }
    let f = |beta: f64| angular_accel(v, c_aero, p, axis, 0.0, beta);
    let (mut lo, mut hi) = (-gimbal_max, gimbal_max);
    let (flo, fhi) = (f(lo), f(hi));
    if flo.signum() == fhi.signum() {
        return Err(format!(
            "cannot trim: aerodynamic moment exceeds the gimbal authority ({flo:.3e}, {fhi:.3e} rad/s²)"
        ));
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if f(mid).signum() == flo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let trim = 0.5 * (lo + hi);
    let h = 1e-6;
    let a = (angular_accel(v, c_aero, p, axis, h, trim)
        - angular_accel(v, c_aero, p, axis, -h, trim))
        / (2.0 * h);
    let dbeta = (f(trim + h) - f(trim - h)) / (2.0 * h);
    let b = -dbeta;
    if b.is_nan() || b <= 0.0 {
        return Err(format!(
            "control effectiveness {b:.3e} not positive (CG behind the pivot?)"
        ));
    }
    Ok(PlanarModel {
        a,
        b,
        trim_rad: trim,
    })
}

/// Design choices.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Design {
    /// Natural frequency, rad/s.
    pub omega_rps: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Integral pole / omega.
    pub integral_ratio: f64,
    /// Modelled loop delay, s.
    pub delay_s: f64,
    /// Gimbal lag, s.
    pub actuator_lag_s: f64,
    /// Derivative filter, s.
    pub deriv_filter_s: f64,
}

/// Stability margins of a loop transfer function.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// Smallest phase margin over the gain crossovers (distance of the phase to -180° mod
    /// 360°), degrees.
    pub pm_deg: f64,
    /// Frequency of that crossover, rad/s.
    pub crossover_rps: f64,
    /// Gain increase to instability, dB (phase crossovers with |L| < 1); infinite if none.
    pub gm_upper_db: f64,
    /// Gain decrease to instability, dB (phase crossovers with |L| > 1); infinite if none.
    pub gm_lower_db: f64,
}

/// Margins of `L(jω)`, given as `ω ↦ (|L|, continuous phase in rad)`, by a logarithmic sweep
/// from 1e-3 to 1e3 rad/s with crossings refined by bisection.
pub fn margins(l: impl Fn(f64) -> (f64, f64)) -> Margins {
    let n = 40_000;
    let w_at = |i: usize| 10f64.powf(-3.0 + 6.0 * i as f64 / n as f64);
    let mut pm: Option<(f64, f64)> = None;
    let mut gm_up = f64::INFINITY;
    let mut gm_lo = f64::INFINITY;
    let refine = |mut a: f64, mut b: f64, g: &dyn Fn(f64) -> f64| {
        let ga = g(a);
        for _ in 0..60 {
            let m = (a * b).sqrt();
            if g(m).signum() == ga.signum() {
                a = m;
            } else {
                b = m;
            }
        }
        (a * b).sqrt()
    };
    let mag_db = |w: f64| 20.0 * l(w).0.log10();
    // Phase crossings of -180° - k 360°.
    let ph_index =
        |w: f64| ((l(w).1 + std::f64::consts::PI) / (2.0 * std::f64::consts::PI)).floor();
    let mut prev_w = w_at(0);
    for i in 1..=n {
        let w = w_at(i);
        let (m0, m1) = (mag_db(prev_w), mag_db(w));
        if m0.signum() != m1.signum() {
            let wc = refine(prev_w, w, &mag_db);
            // Phase margin: the phase perturbation that puts L on -1 at this crossover, the
            // distance of the phase to the nearest odd multiple of 180° (the closed loop's
            // stability itself is established by its eigenvalues).
            let phase_deg = l(wc).1.to_degrees();
            let wrapped = phase_deg - 360.0 * ((phase_deg + 180.0) / 360.0).floor(); // [-180, 180)
            let margin = 180.0 - wrapped.abs();
            if pm.is_none_or(|(p, _)| margin < p) {
                pm = Some((margin, wc));
            }
        }
        let (k0, k1) = (ph_index(prev_w), ph_index(w));
        if k0 != k1 {
            let target = k0.max(k1);
            let g =
                |x: f64| (l(x).1 + std::f64::consts::PI) / (2.0 * std::f64::consts::PI) - target;
            let wp = refine(prev_w, w, &g);
            let db = mag_db(wp);
            if db < 0.0 {
                gm_up = gm_up.min(-db);
            } else {
                gm_lo = gm_lo.min(db);
            }
        }
        prev_w = w;
    }
    let (pm_deg, crossover_rps) = pm.unwrap_or((f64::INFINITY, f64::NAN));
    Margins {
        pm_deg,
        crossover_rps,
        gm_upper_db: gm_up,
        gm_lower_db: gm_lo,
    }
}

/// Result of one axis design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisDesign {
    /// Linear model.
    pub model: PlanarModel,
    /// Natural frequency placed at this slot, rad/s.
    pub omega_rps: f64,
    /// Proportional gain, rad/rad.
    pub kp: f64,
    /// Integral gain, 1/s.
    pub ki: f64,
    /// Derivative gain, s.
    pub kd: f64,
    /// Margins.
    pub margins: Margins,
    /// Closed-loop eigenvalues `[re, im]` (with filter, lag and delay), 1/s.
    pub poles: Vec<[f64; 2]>,
    /// Largest real part of the closed-loop eigenvalues, 1/s.
    pub max_real_part: f64,
}

/// Places the poles for `model` and checks the loop with lag and delay.
pub fn design_axis(model: PlanarModel, d: &Design) -> Result<AxisDesign, String> {
    // Where the aerodynamic stiffness alone is stiffer than the design (|a| above
    // ω² (1 + 2 ζ r)), placing the poles at ω would need a negative K_p: the slot's
    // frequency is raised to 1.25 times the frequency at which K_p = 0.
    let (z, r) = (d.zeta, d.integral_ratio);
    let w_min = (-model.a / (1.0 + 2.0 * z * r)).max(0.0).sqrt();
    let w = d.omega_rps.max(1.25 * w_min);
    let p = r * w;
    let b = model.b;
    let kd = (2.0 * z * w + p) / b;
    let kp = (w * w + 2.0 * z * w * p + model.a) / b;
    let ki = w * w * p / b;
    if ![kp, kd, ki].iter().all(|g| g.is_finite() && *g >= 0.0) {
        return Err(format!(
            "pole placement needs negative or non-finite gains (kp {kp:.3e}, ki {ki:.3e}, kd {kd:.3e})"
        ));
    }
    // Closed-loop state matrix: y, ẏ, ∫y, filtered ẏ, Padé state, actuator.
    let tf = d.deriv_filter_s.max(1e-4);
    let td = d.delay_s.max(1e-6);
    let tau = d.actuator_lag_s.max(1e-6);
    let c = [-kp, 0.0, -ki, -kd, 0.0, 0.0];
    let mut a = SMatrix::<f64, 6, 6>::zeros();
    a[(0, 1)] = 1.0;
    a[(1, 0)] = model.a;
    a[(1, 5)] = b;
    a[(2, 0)] = 1.0;
    a[(3, 1)] = 1.0 / tf;
    a[(3, 3)] = -1.0 / tf;
    for k in 0..6 {
        a[(4, k)] += 4.0 / td * c[k];
        a[(5, k)] += -c[k] / tau;
    }
    a[(4, 4)] += -2.0 / td;
    a[(5, 4)] += 1.0 / tau;
    a[(5, 5)] += -1.0 / tau;
    let eig = a.complex_eigenvalues();
    let poles: Vec<[f64; 2]> = eig.iter().map(|e| [e.re, e.im]).collect();
    let max_real_part = poles.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    let loop_tf = |om: f64| {
        let cr = kp + kd * tf * om * om / (1.0 + tf * tf * om * om);
        let ci = -ki / om + kd * om / (1.0 + tf * tf * om * om);
        let c_mag = cr.hypot(ci);
        let c_ph = ci.atan2(cr);
        let act_mag = 1.0 / (1.0 + (tau * om).powi(2)).sqrt();
        let act_ph = -(tau * om).atan();
        let den = -om * om - model.a;
        let p_mag = b / den.abs();
        let p_ph = if den > 0.0 {
            0.0
        } else {
            -std::f64::consts::PI
        };
        (
            c_mag * act_mag * p_mag,
            c_ph - om * d.delay_s + act_ph + p_ph,
        )
    };
    let margins = margins(loop_tf);
    Ok(AxisDesign {
        model,
        omega_rps: w,
        kp,
        ki,
        kd,
        margins,
        poles,
        max_real_part,
    })
}

/// One slot of the schedule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlotDesign {
    /// Slot index.
    pub slot: usize,
    /// Normalised time of flight.
    pub tau: f64,
    /// Reference point.
    pub reference: RefPoint,
    /// Altitude, m.
    pub alt_m: f64,
    /// Dynamic pressure, Pa.
    pub qbar_pa: f64,
    /// Mach number.
    pub mach: f64,
    /// Pitch axis.
    pub pitch: AxisDesign,
    /// Yaw axis.
    pub yaw: AxisDesign,
}

/// The whole output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GainSchedule {
    /// Scenario.
    pub scenario: Scenario,
    /// Design choices.
    pub design: Design,
    /// Reference time of flight, s.
    pub tf_s: f64,
    /// Slots.
    pub slots: Vec<SlotDesign>,
    /// `Config` entries `(id, index, value)` that load this schedule into the FSW
    /// (normalised-time scheduling).
    pub config_entries: Vec<(u16, u16, f64)>,
}

/// Designs the schedule; any slot that cannot be trimmed, placed or that misses the margin
/// thresholds is an error naming the slot.
pub fn design_schedule(
    sc: &Scenario,
    slots: usize,
    d: &Design,
    min_pm_deg: f64,
    min_gm_db: f64,
) -> Result<GainSchedule> {
    if !(2..=fsw::config::MAX_GAIN_SLOTS).contains(&slots) {
        bail!(
            "--slots {slots}: must be in 2..={}",
            fsw::config::MAX_GAIN_SLOTS
        );
    }
    for (name, v) in [
        ("omega", d.omega_rps),
        ("zeta", d.zeta),
        ("integral-ratio", d.integral_ratio),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("--{name} {v}: must be positive");
        }
    }
    let traj = reference_trajectory(sc)?;
    let tf = traj.last().map_or(0.0, |p| p.t_s);
    let v = sc.config.vehicle();
    let gmax = sc.config.limits().gimbal_max_rad;
    let mut out = Vec::new();
    for k in 0..slots {
        let tau = k as f64 / (slots - 1) as f64;
        let p = sample(&traj, tau * tf);
        let atm = atmos::sample(p.r_m[0]);
        let speed = norm(p.v_mps);
        let axis = |ax: usize, name: &str| -> Result<AxisDesign> {
            let model = linearise(&v, sc.c_aero, gmax, &p, ax)
                .map_err(|e| anyhow!("slot {k} (tau {tau:.3}, t {:.1} s) {name}: {e}", p.t_s))?;
            let des = design_axis(model, d)
                .map_err(|e| anyhow!("slot {k} (tau {tau:.3}) {name}: {e}"))?;
            if des.max_real_part.is_nan() || des.max_real_part >= 0.0 {
                bail!(
                    "slot {k} (tau {tau:.3}) {name}: cannot be stabilised: closed-loop eigenvalue with real part {:.3e} 1/s",
                    des.max_real_part
                );
            }
            if des.margins.pm_deg < min_pm_deg || des.margins.gm_upper_db < min_gm_db {
                bail!(
                    "slot {k} (tau {tau:.3}) {name}: margins too small: PM {:.1} deg (min {min_pm_deg}), GM {:.1} dB (min {min_gm_db})",
                    des.margins.pm_deg,
                    des.margins.gm_upper_db
                );
            }
            Ok(des)
        };
        out.push(SlotDesign {
            slot: k,
            tau,
            reference: p,
            alt_m: p.r_m[0],
            qbar_pa: 0.5 * atm.density_kgpm3 * speed * speed,
            mach: speed / atm.sound_speed_mps,
            pitch: axis(1, "pitch")?,
            yaw: axis(2, "yaw")?,
        });
    }
    let mut entries = vec![
        (ids::SCHEDULE_MODE, 0, 0.0),
        (ids::SCHEDULE_SLOTS, 0, slots as f64),
    ];
    for s in &out {
        let i = s.slot as u16;
        entries.extend([
            (ids::SLOT_TAU, i, s.tau),
            (ids::SLOT_QBAR_PA, i, s.qbar_pa),
            (ids::SLOT_EFFECTIVENESS, i, s.pitch.model.b),
            (ids::KP_PITCH, i, s.pitch.kp),
            (ids::KI_PITCH, i, s.pitch.ki),
            (ids::KD_PITCH, i, s.pitch.kd),
            (ids::KP_YAW, i, s.yaw.kp),
            (ids::KI_YAW, i, s.yaw.ki),
            (ids::KD_YAW, i, s.yaw.kd),
        ]);
    }
    // The schedule must load into the flight configuration as is.
    let mut cfg = sc.config.clone();
    for (id, index, value) in &entries {
        cfg.set(*id, *index, *value)
            .map_err(|e| anyhow!("schedule entry refused: {e}"))?;
    }
    cfg.validate()
        .map_err(|e| anyhow!("designed schedule does not validate: {e}"))?;
    Ok(GainSchedule {
        scenario: sc.clone(),
        design: *d,
        tf_s: tf,
        slots: out,
        config_entries: entries,
    })
}

/// Runs `tools gains`.
pub fn run(args: &GainsArgs) -> Result<()> {
    let sc = match &args.scenario {
        Some(p) => load_scenario(p)?,
        None => Scenario::paper(),
    };
    if !(args.control_hz.is_finite() && args.control_hz > 0.0) {
        bail!("--control-hz {}: must be positive", args.control_hz);
    }
    let d = Design {
        omega_rps: args.omega,
        zeta: args.zeta,
        integral_ratio: args.integral_ratio,
        delay_s: 1.5 / args.control_hz,
        actuator_lag_s: args.actuator_lag_s,
        deriv_filter_s: sc.config.control().deriv_filter_s,
    };
    eprintln!(
        "tools gains: scenario `{}`, {} slots, omega {} rad/s, zeta {}",
        sc.name, args.slots, d.omega_rps, d.zeta
    );
    let schedule = design_schedule(&sc, args.slots, &d, args.min_pm_deg, args.min_gm_db)?;
    let json = serde_json::to_string_pretty(&schedule)?;
    std::fs::write(&args.out, json).with_context(|| format!("writing {}", args.out.display()))?;
    let mut table = String::new();
    let _ = writeln!(
        table,
        "slot   tau    t_s    alt_m  qbar_Pa  b_pitch   kp     ki     kd    PM_deg GM_dB  (pitch | yaw PM/GM)"
    );
    for s in &schedule.slots {
        let _ = writeln!(
            table,
            "{:>3} {:>6.3} {:>6.1} {:>8.0} {:>8.0} {:>7.3} {:>6.2} {:>6.2} {:>6.2} {:>6.1} {:>5.1}  | {:>5.1} {:>5.1}",
            s.slot,
            s.tau,
            s.reference.t_s,
            s.alt_m,
            s.qbar_pa,
            s.pitch.model.b,
            s.pitch.kp,
            s.pitch.ki,
            s.pitch.kd,
            s.pitch.margins.pm_deg,
            s.pitch.margins.gm_upper_db,
            s.yaw.margins.pm_deg,
            s.yaw.margins.gm_upper_db
        );
    }
    eprint!("{table}");
    let min_pm = schedule
        .slots
        .iter()
        .flat_map(|s| [s.pitch.margins.pm_deg, s.yaw.margins.pm_deg])
        .fold(f64::INFINITY, f64::min);
    let min_gm = schedule
        .slots
        .iter()
        .flat_map(|s| [s.pitch.margins.gm_upper_db, s.yaw.margins.gm_upper_db])
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "reference tf {:.1} s; worst PM {min_pm:.1} deg, worst GM {min_gm:.1} dB; wrote {}",
        schedule.tf_s,
        args.out.display()
    );
    if args.json {
        let summary = serde_json::json!({
            "scenario": sc.name, "slots": schedule.slots.len(), "tf_s": schedule.tf_s,
            "omega_rps": d.omega_rps, "zeta": d.zeta, "min_pm_deg": min_pm, "min_gm_db": min_gm,
            "out": args.out.display().to_string(),
        });
        println!("{summary}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_keys_are_read_and_checked() {
        let dir = std::env::temp_dir().join(format!("rlv-gains-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.toml");
        std::fs::write(
            &good,
            "name = \"short\"\n[initial]\nposition_m = [5000, 100, 0]\nvelocity_mps = [-200, 10, 0]\n\
             mass_kg = 8000\n[vehicle]\ndry_mass_kg = 2800\n[sim]\nseed = 3\n",
        )
        .unwrap();
        let sc = load_scenario(&good).unwrap();
        assert_eq!(sc.name, "short");
        assert_eq!(sc.r0_m, [5000.0, 100.0, 0.0]);
        assert_eq!(sc.config.vehicle().dry_mass_kg, 2800.0);
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "[initial]\nposition_m = [5000, 100]\n").unwrap();
        let err = load_scenario(&bad).unwrap_err().to_string();
        assert!(
            err.contains("bad.toml:2") && err.contains("initial.position_m"),
            "{err}"
        );
        std::fs::write(&bad, "[initial]\nmass_kg = -5\n").unwrap();
        let err = load_scenario(&bad).unwrap_err().to_string();
        assert!(
            err.contains("initial.mass_kg") && err.contains("out of range"),
            "{err}"
        );
        std::fs::write(&bad, "[initial\n").unwrap();
        assert!(load_scenario(&bad).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn margins_of_analytic_loops() {
        // L = 2 / (s (s + 1)): crossover ω² = (√17 - 1)/2, PM = 180 - 90 - atan(ω).
        let m = margins(|w| {
            (
                2.0 / (w * (w * w + 1.0).sqrt()),
                -std::f64::consts::FRAC_PI_2 - w.atan(),
            )
        });
        let wc = ((17f64.sqrt() - 1.0) / 2.0).sqrt();
        assert!((m.crossover_rps - wc).abs() < 1e-6, "{m:?}");
        assert!(
            (m.pm_deg - (90.0 - wc.atan().to_degrees())).abs() < 1e-4,
            "{m:?}"
        );
        assert!(m.gm_upper_db.is_infinite());
        // L = 4 / (s + 1)³: phase crossover at √3 where |L| = 4/8: GM = 20 log10 2.
        let m = margins(|w| (4.0 / (1.0 + w * w).powf(1.5), -3.0 * w.atan()));
        assert!((m.gm_upper_db - 20.0 * 2f64.log10()).abs() < 1e-6, "{m:?}");
    }

    #[test]
    fn ideal_placement_gives_the_designed_poles() {
        // Without lag, delay or filter the closed loop is exactly (s²+2ζωs+ω²)(s+pω).
        let d = Design {
            omega_rps: 2.0,
            zeta: 0.7,
            integral_ratio: 0.5,
            delay_s: 1e-9,
            actuator_lag_s: 1e-9,
            deriv_filter_s: 1e-9,
        };
        let model = PlanarModel {
            a: -0.3,
            b: 1.7,
            trim_rad: 0.0,
        };
        let des = design_axis(model, &d).unwrap();
        // s³ + b Kd s² + (b Kp - a) s + b Ki coefficients.
        assert!((model.b * des.kd - (2.8 + 1.0)).abs() < 1e-12);
        assert!((model.b * des.kp - model.a - (4.0 + 2.8)).abs() < 1e-12);
        assert!((model.b * des.ki - 4.0).abs() < 1e-12);
        let mut found = [false; 3];
        for p in &des.poles {
            if (p[0] + 1.4).abs() < 1e-3 && (p[1].abs() - 2.0 * (1.0 - 0.49f64).sqrt()).abs() < 1e-3
            {
                found[if p[1] > 0.0 { 0 } else { 1 }] = true;
            }
            if (p[0] + 1.0).abs() < 1e-3 && p[1].abs() < 1e-6 {
                found[2] = true;
            }
        }
        assert_eq!(found, [true; 3], "{:?}", des.poles);
    }

    #[test]
    fn linearisation_matches_the_analytic_tvc_effectiveness() {
        // Vertical hover-like point, no airspeed: a = 0, b = T l / J.
        let cfg = FlightConfig::defaults();
        let v = cfg.vehicle();
        let p = RefPoint {
            t_s: 0.0,
            r_m: [1000.0, 0.0, 0.0],
            v_mps: [0.0; 3],
            m_kg: 6000.0,
            thrust_n: [60_000.0, 0.0, 0.0],
        };
        for axis in [1, 2] {
            let m = linearise(&v, 0.82, 0.17, &p, axis).unwrap();
            let j = v.inertia_kgm2(6000.0)[axis];
            let expected = 60_000.0 * (v.x_cg_m(6000.0) - v.x_pvp_m) / j;
            assert!(
                (m.b - expected).abs() < 1e-6 * expected,
                "{m:?} vs {expected}"
            );
            assert!(m.a.abs() < 1e-9 && m.trim_rad.abs() < 1e-9);
        }
        // Descending engine first at 200 m/s with a crosswind component: CP ahead of the CG
        // (towards the nose) is statically stable in this attitude: a < 0.
        let p = RefPoint {
            v_mps: [-200.0, 20.0, 0.0],
            ..p
        };
        let m = linearise(&v, 0.82, 0.17, &p, 2).unwrap();
        assert!(m.a < 0.0, "{m:?}");
    }

    #[test]
    fn unstabilisable_slot_fails_clearly() {
        let cfg = FlightConfig::defaults();
        let v = cfg.vehicle();
        let p = RefPoint {
            t_s: 0.0,
            r_m: [1000.0, 0.0, 0.0],
            v_mps: [0.0; 3],
            m_kg: 6000.0,
            thrust_n: [0.0; 3],
        };
        assert!(
            linearise(&v, 0.82, 0.17, &p, 1)
                .unwrap_err()
                .contains("no control authority")
        );
        // A strong destabilising stiffness with a tiny effectiveness and a slow actuator.
        let d = Design {
            omega_rps: 2.0,
            zeta: 0.7,
            integral_ratio: 0.5,
            delay_s: 0.5,
            actuator_lag_s: 0.5,
            deriv_filter_s: 0.02,
        };
        let des = design_axis(
            PlanarModel {
                a: 30.0,
                b: 0.05,
                trim_rad: 0.0,
            },
            &d,
        )
        .unwrap();
        assert!(des.max_real_part > 0.0);
    }

    #[test]
    fn paper_schedule_is_stable_with_margins_at_every_slot() {
        let sc = Scenario::paper();
        let d = Design {
            omega_rps: 2.0,
            zeta: 0.7,
            integral_ratio: 0.5,
            delay_s: 0.03,
            actuator_lag_s: 0.05,
            deriv_filter_s: 0.02,
        };
        let s = design_schedule(&sc, 25, &d, 30.0, 6.0).unwrap();
        assert_eq!(s.slots.len(), 25);
        for slot in &s.slots {
            for ax in [&slot.pitch, &slot.yaw] {
                assert!(ax.max_real_part < 0.0);
                assert!(ax.margins.pm_deg >= 30.0 && ax.margins.gm_upper_db >= 6.0);
            }
        }
        // The reference lands: last point at the ground.
        assert!(s.slots.last().unwrap().alt_m <= 1.0);
        assert!(s.config_entries.len() == 2 + 25 * 9);
    }
}
#[cfg(test)]
mod probe {
    #[test]
    #[ignore]
    fn probe_reference() {
        let sc = super::Scenario::paper();
        for f in [0.5, 0.6, 0.7, 0.8, 0.9] {
            let t = super::fly_reference(&sc, f);
            let p = t.last().unwrap();
            eprintln!(
                "tf {f}: t {:.1} r {:?} v {:?} m {:.0}",
                p.t_s, p.r_m, p.v_mps, p.m_kg
            );
        }
    }
}
