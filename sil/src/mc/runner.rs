//! The campaign runner: `jobs` std threads pull run indices from a shared counter, fly each
//! run's dispersed setup and send one [`RunRow`] back; the caller sees rows as they finish
//! (progress) and gets them sorted by index at the end.
//!
//! A run that fails in any way (the flight returns an error, or anything panics) becomes a
//! row with outcome `error` and the message as its reason; the campaign goes on.
//!
//! Stopping: when the `stop` flag is raised (Ctrl-C in the CLI) no new run starts and
//! [`run`] returns at once with the runs finished so far (`interrupted = true`); runs in
//! flight at that moment are abandoned (their threads are detached and their results
//! dropped).

use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use fsw::guidance::scvx::Scvx;
use fsw::guidance::settings::GuidanceSettings;
use fsw::solver::ClarabelSolver;

use super::{CampaignSpec, Shard};
use crate::flight::{FlightRecord, FlightSetup, FlightSummary, Outcome};
use crate::fly_cmd::{EmbeddedSolver, SolverChoice};

/// How a campaign flies one setup.
pub type FlyFn = dyn Fn(&FlightSetup) -> anyhow::Result<FlightRecord> + Send + Sync;

/// The flight software's SCvx planner on the built-in scenario's settings with the
/// embedded flight solver (the default backend, as in `sil fly`), each run's forecast from
/// its own wind. The planner is a large fixed-size structure, so it is built on a thread
/// with a large stack: the function may be called from any thread.
pub fn fly_scvx() -> Arc<FlyFn> {
    let settings = crate::scenario::Scenario::builtin()
        .guidance_settings()
        .unwrap_or_else(|_| GuidanceSettings::paper_default());
    fly_scvx_forecasting(settings, SolverChoice::default())
}

/// How a campaign on `base` flies: the base's planner settings and solver, and with
/// [`super::base::Base::wind_forecast`] each run's own mean wind profile (with the run's
/// forecast error) as the forecast.
pub fn fly_scvx_base(base: &super::base::Base) -> Arc<FlyFn> {
    if base.wind_forecast {
        fly_scvx_forecasting(base.guidance, base.solver)
    } else {
        fly_scvx_with(base.guidance, base.solver)
    }
}

/// One flight of `setup` with the planner's `settings` and the `solver` backend.
fn fly_planned(
    setup: &FlightSetup,
    settings: GuidanceSettings,
    solver: SolverChoice,
) -> anyhow::Result<FlightRecord> {
    match solver {
        SolverChoice::Clarabel => crate::flight::fly_built(setup, move || {
            (Scvx::new(settings), ClarabelSolver::default())
        }),
        SolverChoice::Embedded => {
            crate::flight::fly_built(setup, move || (Scvx::new(settings), EmbeddedSolver::new()))
        }
    }
}

/// The onboard forecast of one run: its mean wind profile with its forecast error
/// ([`crate::flight::ForecastError`]) applied.
pub fn run_forecast(setup: &FlightSetup) -> anyhow::Result<fsw::guidance::settings::WindTable> {
    let err = setup.forecast_error;
    let forecast = setup.plant.environment.wind.rotated(err.dir_deg, err.scale);
    crate::scenario::wind_forecast(&forecast).ok_or_else(|| {
        anyhow::anyhow!("plant.environment.wind: more points than the onboard forecast holds")
    })
}

/// [`fly_scvx_with`] with each run's forecast from its own wind ([`run_forecast`]).
pub fn fly_scvx_forecasting(settings: GuidanceSettings, solver: SolverChoice) -> Arc<FlyFn> {
    Arc::new(move |setup: &FlightSetup| {
        let mut s = settings;
        s.wind = run_forecast(setup)?;
        fly_planned(setup, s, solver)
    })
}

/// The planner's build-time settings given (a fixed forecast) and the `solver` backend.
pub fn fly_scvx_with(settings: GuidanceSettings, solver: SolverChoice) -> Arc<FlyFn> {
    Arc::new(move |setup: &FlightSetup| fly_planned(setup, settings, solver))
}

/// Spacing of the recorded trajectory points, s.
pub const TRACK_PERIOD_S: f64 = 1.0;

/// One run's result: a `runs.csv` row, plus its trajectory for the plots.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    /// Run index in the campaign.
    pub index: u64,
    /// Run seed ([`super::run_seed`]).
    pub seed: u64,
    /// Drawn values, in [`CampaignSpec::columns`] order.
    pub dispersed: Vec<f64>,
    /// Outcome (`landed`, `crashed`, ...), or `error` when the run failed to fly.
    pub outcome: String,
    /// Inside the success envelope.
    pub success: bool,
    /// The paper's recovery: ground contact inside the 250 m circle.
    pub recovered: bool,
    /// Short failure class (empty on success): the outcome, or `crashed:CRITERION`, or
    /// `crashed:no_plan` (ground contact without any guidance plan installed), or
    /// `error`.
    pub failure: String,
    /// Human-readable reason (empty on success).
    pub reason: String,
    /// Horizontal miss, m (NaN for errors, as every flight figure).
    pub landing_error_m: f64,
    /// Final position (inertial), m.
    pub final_r_m: [f64; 3],
    /// Touchdown velocity (inertial), m/s.
    pub touchdown_v_mps: [f64; 3],
    /// |v - v_target|, m/s.
    pub touchdown_speed_error_mps: f64,
    /// Tilt from vertical, deg.
    pub tilt_deg: f64,
    /// Angular rate, deg/s.
    pub angular_rate_dps: f64,
    /// Final mass, kg.
    pub final_mass_kg: f64,
    /// Propellant used, kg.
    pub propellant_used_kg: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Largest dynamic pressure, Pa.
    pub max_q_pa: f64,
    /// Guidance solves installed.
    pub guidance_solves: u32,
    /// Guidance solves failed or late.
    pub guidance_failures: u32,
    /// Fault codes raised, `;`-separated.
    pub faults: String,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Longest conic solve, ms.
    pub wall_max_solve_ms: f64,
    /// Mean conic solve, ms.
    pub wall_mean_solve_ms: f64,
    /// Trajectory samples `[t_s, x_m, y_m, z_m]` every [`TRACK_PERIOD_S`] and at the end.
    pub track: Vec<[f64; 4]>,
}

impl RunRow {
    /// Every non-`wall_` field equal (the determinism contract).
    pub fn same_result(&self, other: &RunRow) -> bool {
        let strip = |r: &RunRow| RunRow {
            wall_s: 0.0,
            wall_max_solve_ms: 0.0,
            wall_mean_solve_ms: 0.0,
            ..r.clone()
        };
        // NaN-aware comparison through the CSV text form.
        format!("{:?}", strip(self)) == format!("{:?}", strip(other))
    }

    fn error(index: u64, seed: u64, dispersed: Vec<f64>, message: String, wall_s: f64) -> Self {
        RunRow {
            index,
            seed,
            dispersed,
            outcome: "error".into(),
            success: false,
            recovered: false,
            failure: "error".into(),
            reason: message,
            landing_error_m: f64::NAN,
            final_r_m: [f64::NAN; 3],
            touchdown_v_mps: [f64::NAN; 3],
            touchdown_speed_error_mps: f64::NAN,
            tilt_deg: f64::NAN,
            angular_rate_dps: f64::NAN,
            final_mass_kg: f64::NAN,
            propellant_used_kg: f64::NAN,
            flight_time_s: f64::NAN,
            max_q_pa: f64::NAN,
            guidance_solves: 0,
            guidance_failures: 0,
            faults: String::new(),
            wall_s,
            wall_max_solve_ms: 0.0,
            wall_mean_solve_ms: 0.0,
            track: Vec::new(),
        }
    }

    /// The row of a flown run.
    pub fn from_record(
        index: u64,
        seed: u64,
        dispersed: Vec<f64>,
        setup: &FlightSetup,
        rec: &FlightRecord,
    ) -> Self {
        let s = &rec.summary;
        let (failure, reason) = classify(setup, s);
        let mut track = Vec::new();
        let mut next_t = 0.0;
        for row in &rec.rows {
            if row.t_s + 1e-9 >= next_t {
                let r = row.state.r_i_m;
                track.push([row.t_s, r[0], r[1], r[2]]);
                next_t += TRACK_PERIOD_S;
            }
        }
        let final_r = rec.rows.last().map_or([f64::NAN; 3], |r| {
            [r.state.r_i_m[0], r.state.r_i_m[1], r.state.r_i_m[2]]
        });
        // The touchdown point is more precise than the last recorded row.
        let final_r = if s.outcome == Outcome::Landed || s.outcome == Outcome::Crashed {
            final_r_from_summary(final_r, s)
        } else {
            final_r
        };
        track.push([s.flight_time_s, final_r[0], final_r[1], final_r[2]]);
        RunRow {
            index,
            seed,
            dispersed,
            outcome: outcome_name(s.outcome).into(),
            success: s.success,
            recovered: s.recovered,
            failure,
            reason,
            landing_error_m: s.landing_error_m,
            final_r_m: final_r,
            touchdown_v_mps: s.touchdown_velocity_mps,
            touchdown_speed_error_mps: s.touchdown_speed_error_mps,
            tilt_deg: s.tilt_deg,
            angular_rate_dps: s.angular_rate_dps,
            final_mass_kg: s.final_mass_kg,
            propellant_used_kg: s.propellant_used_kg,
            flight_time_s: s.flight_time_s,
            max_q_pa: s.max_dynamic_pressure_pa,
            guidance_solves: s.guidance.solves,
            guidance_failures: s.guidance.failures,
            faults: s
                .faults_raised
                .iter()
                .map(u16::to_string)
                .collect::<Vec<_>>()
                .join(";"),
            wall_s: s.timing.wall_s,
            wall_max_solve_ms: s.timing.max_socp_ms,
            wall_mean_solve_ms: s.timing.mean_socp_ms,
            track,
        }
    }
}

/// The last recorded row lags touchdown by up to one recording period; the summary's
/// horizontal miss is exact, so the horizontal position is scaled to it (direction kept).
fn final_r_from_summary(last: [f64; 3], s: &FlightSummary) -> [f64; 3] {
    let h = (last[1] * last[1] + last[2] * last[2]).sqrt();
    if h > 0.0 && h.is_finite() {
        let f = s.landing_error_m / h;
        [0.0, last[1] * f, last[2] * f]
    } else {
        [0.0, last[1], last[2]]
    }
}

/// The snake-case name of an outcome (as in the flight summary JSON).
pub fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Landed => "landed",
        Outcome::Crashed => "crashed",
        Outcome::OutOfPropellant => "out_of_propellant",
        Outcome::Diverged => "diverged",
        Outcome::Timeout => "timeout",
        Outcome::ConfigRefused => "config_refused",
        Outcome::NotArmed => "not_armed",
    }
}

/// Failure class and reason of a flown run (empty strings on success).
fn classify(setup: &FlightSetup, s: &FlightSummary) -> (String, String) {
    if s.success {
        return (String::new(), String::new());
    }
    let c = &setup.criteria;
    match s.outcome {
        Outcome::Crashed | Outcome::Landed => {
            let checks = [
                (
                    "miss",
                    s.landing_error_m > c.max_miss_m,
                    format!("miss {:.1} m > {} m", s.landing_error_m, c.max_miss_m),
                ),
                (
                    "speed",
                    s.touchdown_speed_error_mps > c.max_speed_error_mps,
                    format!(
                        "speed error {:.2} m/s > {} m/s",
                        s.touchdown_speed_error_mps, c.max_speed_error_mps
                    ),
                ),
                (
                    "tilt",
                    s.tilt_deg > c.max_tilt_deg,
                    format!("tilt {:.1} deg > {} deg", s.tilt_deg, c.max_tilt_deg),
                ),
                (
                    "rate",
                    s.angular_rate_dps > c.max_rate_dps,
                    format!(
                        "rate {:.1} deg/s > {} deg/s",
                        s.angular_rate_dps, c.max_rate_dps
                    ),
                ),
                (
                    "mass",
                    s.final_mass_kg < setup.dry_mass_kg,
                    format!(
                        "mass {:.1} kg < dry {:.1} kg",
                        s.final_mass_kg, setup.dry_mass_kg
                    ),
                ),
                (
                    "safe_mode",
                    s.safe_time_s > 0.0,
                    format!("{:.2} s in Safe", s.safe_time_s),
                ),
            ];
            let failed: Vec<_> = checks.iter().filter(|c| c.1).collect();
            let mut class = failed
                .first()
                .map_or("crashed".to_string(), |c| format!("crashed:{}", c.0));
            let mut reason = failed
                .iter()
                .map(|c| c.2.as_str())
                .collect::<Vec<_>>()
                .join(", ");
            // No plan was ever installed: the cause, whatever criterion the impact violates.
            if s.guidance.solves == 0 {
                class = "crashed:no_plan".into();
                let engine = if s.propellant_used_kg == 0.0 {
                    "the engine never ignited"
                } else {
                    "the engine burned without a plan"
                };
                reason = format!(
                    "no guidance plan installed ({} failed solves), {engine}: {reason}",
                    s.guidance.failures
                );
            }
            (class, reason)
        }
        Outcome::ConfigRefused => (
            "config_refused".into(),
            s.refusal
                .clone()
                .unwrap_or_else(|| "configuration refused".into()),
        ),
        o => (
            outcome_name(o).into(),
            format!(
                "{} at t = {:.1} s (mode {}, {} guidance failures)",
                outcome_name(o),
                s.flight_time_s,
                s.final_mode,
                s.guidance.failures
            ),
        ),
    }
}

/// Flies run `k` of `spec` over `base` and returns its row; never panics.
pub fn run_one(spec: &CampaignSpec, base: &FlightSetup, fly: &FlyFn, k: u64) -> RunRow {
    let t0 = Instant::now();
    let prepared = std::panic::catch_unwind(AssertUnwindSafe(|| spec.setup_for_run(base, k)));
    let (setup, seed, values) = match prepared {
        Ok(p) => p,
        Err(_) => {
            let seed = super::run_seed(spec.seed, k);
            return RunRow::error(
                k,
                seed,
                Vec::new(),
                "panic while dispersing the setup".into(),
                0.0,
            );
        }
    };
    let flown = std::panic::catch_unwind(AssertUnwindSafe(|| fly(&setup)));
    match flown {
        Ok(Ok(rec)) => RunRow::from_record(k, seed, values, &setup, &rec),
        Ok(Err(e)) => RunRow::error(
            k,
            seed,
            values,
            format!("{e:#}"),
            t0.elapsed().as_secs_f64(),
        ),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            RunRow::error(
                k,
                seed,
                values,
                format!("panic: {msg}"),
                t0.elapsed().as_secs_f64(),
            )
        }
    }
}

/// What [`run`] returns.
#[derive(Clone, Debug)]
pub struct CampaignResult {
    /// Finished rows, sorted by index.
    pub rows: Vec<RunRow>,
    /// Runs of the shard that did not finish (stopped).
    pub missing: Vec<u64>,
    /// The stop flag ended the campaign early.
    pub interrupted: bool,
    /// Wall time, s.
    pub wall_s: f64,
}

/// Runs the indices of `shard` of `spec` on `jobs` threads (at least 1). `on_done` sees each
/// row as it finishes (in completion order). See the module doc for `stop`.
pub fn run(
    spec: &CampaignSpec,
    base: Arc<FlightSetup>,
    fly: Arc<FlyFn>,
    jobs: usize,
    shard: Shard,
    stop: Option<Arc<AtomicBool>>,
    on_done: &mut dyn FnMut(&RunRow),
) -> CampaignResult {
    let t0 = Instant::now();
    let indices: Arc<Vec<u64>> = Arc::new((0..spec.runs).filter(|k| shard.contains(*k)).collect());
    let next = Arc::new(AtomicUsize::new(0));
    let stop = stop.unwrap_or_else(|| Arc::new(AtomicBool::new(false)));
    let (tx, rx) = mpsc::channel::<RunRow>();
    let jobs = jobs.max(1).min(indices.len().max(1));
    let mut handles = Vec::new();
    for _ in 0..jobs {
        let (indices, next, stop, tx) = (indices.clone(), next.clone(), stop.clone(), tx.clone());
        let (spec, base, fly) = (spec.clone(), base.clone(), fly.clone());
        // The setup (with the flight configuration) is large: give workers room.
        let worker = std::thread::Builder::new()
            .name("mc worker".into())
            .stack_size(64 << 20)
            .spawn(move || {
                while !stop.load(Ordering::SeqCst) {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&k) = indices.get(i) else { break };
                    let row = run_one(&spec, &base, &*fly, k);
                    if tx.send(row).is_err() {
                        break;
                    }
                }
            });
        match worker {
            Ok(h) => handles.push(h),
            Err(e) => eprintln!("sil mc: could not start a worker thread: {e}"),
        }
    }
    drop(tx);
    let mut rows = Vec::with_capacity(indices.len());
    let mut interrupted = false;
    loop {
        match rx.recv_timeout(Duration::from_millis(100)) {
            Ok(row) => {
                on_done(&row);
                rows.push(row);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            // Collect whatever else has already finished, then leave the rest.
            while let Ok(row) = rx.try_recv() {
                on_done(&row);
                rows.push(row);
            }
            break;
        }
    }
    if !interrupted {
        for h in handles {
            let _ = h.join();
        }
    }
    rows.sort_by_key(|r| r.index);
    let done: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.index).collect();
    let missing = indices
        .iter()
        .copied()
        .filter(|k| !done.contains(k))
        .collect::<Vec<_>>();
    CampaignResult {
        interrupted: interrupted && !missing.is_empty(),
        rows,
        missing,
        wall_s: t0.elapsed().as_secs_f64(),
    }
}

/// Flies the undispersed base (seed = the master seed) for the plots' nominal trajectory;
/// its row has index `spec.runs` and no dispersed values.
pub fn run_nominal(spec: &CampaignSpec, base: &FlightSetup, fly: &FlyFn) -> RunRow {
    let t0 = Instant::now();
    let mut setup = base.clone();
    setup.sim.seed = spec.seed;
    setup.name = format!("{} nominal", base.name);
    match std::panic::catch_unwind(AssertUnwindSafe(|| fly(&setup))) {
        Ok(Ok(rec)) => RunRow::from_record(spec.runs, spec.seed, Vec::new(), &setup, &rec),
        Ok(Err(e)) => RunRow::error(
            spec.runs,
            spec.seed,
            Vec::new(),
            format!("{e:#}"),
            t0.elapsed().as_secs_f64(),
        ),
        Err(_) => RunRow::error(
            spec.runs,
            spec.seed,
            Vec::new(),
            "panic".into(),
            t0.elapsed().as_secs_f64(),
        ),
    }
}
