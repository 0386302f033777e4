//! One closed-loop flight: plant and flight software connected through the bus only.
//!
//! The runner advances the plant at its step (default 1 ms). At each sensor sample it frames
//! a `Sensors` message into the uplink [`LinkPipe`]; every step it delivers the uplink bytes
//! that have arrived to [`FlightSoftware::receive`], calls [`FlightSoftware::step`], frames the
//! drained downlink bytes into the downlink pipe and decodes what arrives on the ground:
//! `Actuators` drive the plant's engine and TVC, `Telemetry` and `Event` are recorded. The
//! harness never reads flight-software memory.
//!
//! Before the flight the harness says `Hello`, uploads the configuration, commits it and arms,
//! all over the bus, and waits for the `Ack`s; a refused configuration ends the run with the
//! flight software's reason and no flight happens.
//!
//! Determinism: the flight software is given a simulated cycle counter (it reads the harness
//! clock, so no run depends on the host's speed); wall-clock figures are measured around the
//! calls by the harness and reported only in [`Timing`].

use std::cell::RefCell;
use std::rc::Rc;
use std::time::{Duration, Instant};

use fsw::FlightSoftware;
use fsw::bus::msg::{Actuators, Command, Event, FlightMode, Nack, Sensors, Telemetry};
use fsw::bus::{Body, Message};
use fsw::cfg::FlightConfig;
use fsw::exec::CycleCounter;
use fsw::solver::{ConicProblem, ConicSolver, ProblemError, SolveInfo};
use fsw::traj::TrajectoryPlanner;
use plant::{Plant, PlantConfig, StepOutcome, VehicleState};
use rand::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::ground::{Ground, split_frames};
use crate::link::{LinkConfig, LinkPipe, PipeStats};

/// Harness settings of one flight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Scenario seed: plant noise and turbulence, link faults (derived streams).
    pub seed: u64,
    /// Flight time limit, s.
    pub t_max_s: f64,
    /// Telemetry recording rate, Hz.
    pub record_hz: f64,
    /// Pre-flight time allowed for configuration and arming, s.
    pub preflight_timeout_s: f64,
    /// Divergence bound: any position component beyond this, m.
    pub bound_m: f64,
    /// Start of a sensor blackout (no `Sensors` frames), s; negative for none.
    pub sensor_blackout_start_s: f64,
    /// Duration of the sensor blackout, s.
    pub sensor_blackout_s: f64,
    /// Random garbage bytes injected on the uplink per second (in bursts every 100 ms, each
    /// followed by a delimiter).
    pub uplink_garbage_bytes_per_s: f64,
    /// Keep the raw bus capture of both directions, and the flight software's inputs and
    /// outputs step by step (the steps of a bus trace, `fsw::replay`).
    pub capture: bool,
    /// Give the flight software the host's clock as its cycle counter (µs) instead of the
    /// simulated one: rate-group execution times become real (`sil budget`), and a guidance
    /// solve slower than its latency is declared late. Runs are then no longer
    /// deterministic.
    pub host_cycle_counter: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            t_max_s: 400.0,
            record_hz: 10.0,
            preflight_timeout_s: 2.0,
            bound_m: 200_000.0,
            sensor_blackout_start_s: -1.0,
            sensor_blackout_s: 0.0,
            uplink_garbage_bytes_per_s: 0.0,
            capture: false,
            host_cycle_counter: false,
        }
    }
}

/// Landing success envelope (ARCHITECTURE.md section 7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SuccessCriteria {
    /// Largest horizontal miss, m.
    pub max_miss_m: f64,
    /// Largest |v - v_target| at touchdown, m/s.
    pub max_speed_error_mps: f64,
    /// Largest tilt of the body axis from vertical, deg.
    pub max_tilt_deg: f64,
    /// Largest angular rate, deg/s.
    pub max_rate_dps: f64,
    /// Radius of the paper's "recovery" circle, m.
    pub recovery_radius_m: f64,
}

impl Default for SuccessCriteria {
    fn default() -> Self {
        Self {
            max_miss_m: 10.0,
            max_speed_error_mps: 2.0,
            max_tilt_deg: 5.0,
            max_rate_dps: 5.0,
            recovery_radius_m: 250.0,
        }
    }
}

/// Everything one flight needs.
#[derive(Clone, Debug)]
pub struct FlightSetup {
    /// Scenario name.
    pub name: String,
    /// Truth model.
    pub plant: PlantConfig,
    /// Flight configuration uploaded over the bus.
    pub fsw: FlightConfig,
    /// Uplink (ground → vehicle).
    pub uplink: LinkConfig,
    /// Downlink (vehicle → ground).
    pub downlink: LinkConfig,
    /// Harness settings.
    pub sim: SimConfig,
    /// Success envelope.
    pub criteria: SuccessCriteria,
    /// Target velocity used for the touchdown speed error, m/s.
    pub target_velocity_mps: [f64; 3],
    /// Dry mass for the success check, kg.
    pub dry_mass_kg: f64,
    /// Aero database shared between runs (loaded once), when the plant needs one.
    pub database: Option<std::sync::Arc<plant::AeroDatabase>>,
    /// Error of the onboard wind forecast against the plant's mean wind, for campaigns that
    /// load each run's forecast from its own profile (identity: a perfect sounding).
    pub forecast_error: ForecastError,
}

/// Error of the onboard wind forecast: the planner's forecast is the plant's mean wind
/// profile scaled by `scale` and turned by `dir_deg` about the vertical
/// ([`plant::environment::WindProfile::rotated`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForecastError {
    /// Speed factor (1: exact).
    pub scale: f64,
    /// Direction error, deg from y towards z (0: exact).
    pub dir_deg: f64,
}

impl Default for ForecastError {
    fn default() -> Self {
        Self {
            scale: 1.0,
            dir_deg: 0.0,
        }
    }
}

/// How a flight ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Ground contact inside the success envelope (and no time in `Safe`).
    Landed,
    /// Ground contact outside the envelope.
    Crashed,
    /// Propellant ran out before the ground.
    OutOfPropellant,
    /// NaN state or out of the bounding box.
    Diverged,
    /// Time limit.
    Timeout,
    /// The flight software refused the configuration (no flight).
    ConfigRefused,
    /// The flight software did not reach `Armed` in the pre-flight time (no flight).
    NotArmed,
}

/// Guidance figures of the summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GuidanceSummary {
    /// Solves installed.
    pub solves: u32,
    /// Solves failed or late.
    pub failures: u32,
    /// Mean SCvx iterations per guidance call.
    pub mean_iterations: f64,
}

/// Bus figures of the summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct BusSummary {
    /// Uplink frames sent by the ground.
    pub frames_up: u64,
    /// Downlink frames decoded by the ground.
    pub frames_down: u64,
    /// CRC errors seen by either end.
    pub crc_errors: u64,
    /// Frames lost on either link.
    pub dropped: u64,
    /// Uplink link-model counters.
    pub uplink: PipeStats,
    /// Downlink link-model counters.
    pub downlink: PipeStats,
    /// Uplink counters as the flight software reported them last.
    pub fsw_uplink: fsw::bus::msg::LinkCounters,
}

/// Wall-clock figures: the only part of a summary that may differ between identical runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Whole run, s.
    pub wall_s: f64,
    /// Plant stepping, s.
    pub plant_s: f64,
    /// Flight software calls (control, modes, telemetry and guidance), s.
    pub fsw_s: f64,
    /// Of which conic solves, s.
    pub solver_s: f64,
    /// Conic solves.
    pub socp_solves: u64,
    /// Longest conic solve, ms.
    pub max_socp_ms: f64,
    /// Mean conic solve, ms.
    pub mean_socp_ms: f64,
    /// Simulated time divided by wall time.
    pub real_time_factor: f64,
    /// Rate-group statistics the flight software reported last (control, mode/health,
    /// telemetry, guidance); execution times are 0 unless `sim.host_cycle_counter`.
    pub rate_groups: [fsw::bus::msg::RateGroupStats; 4],
}

/// The flight summary (ARCHITECTURE.md section 7).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlightSummary {
    /// Scenario name.
    pub scenario: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Inside the success envelope.
    pub success: bool,
    /// The paper's looser criterion: ground contact inside the recovery circle.
    pub recovered: bool,
    /// Horizontal distance from the pad at the end, m.
    pub landing_error_m: f64,
    /// Velocity at the end, m/s (inertial).
    pub touchdown_velocity_mps: [f64; 3],
    /// |v - v_target| at the end, m/s.
    pub touchdown_speed_error_mps: f64,
    /// Tilt of the body axis from vertical at the end, deg.
    pub tilt_deg: f64,
    /// Angular rate magnitude at the end, deg/s.
    pub angular_rate_dps: f64,
    /// Mass at the end, kg.
    pub final_mass_kg: f64,
    /// Propellant used, kg.
    pub propellant_used_kg: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Largest dynamic pressure, Pa.
    pub max_dynamic_pressure_pa: f64,
    /// Time spent in `Safe`, s.
    pub safe_time_s: f64,
    /// Last flight mode reported.
    pub final_mode: String,
    /// Reason text when the flight software refused the configuration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refusal: Option<String>,
    /// Conic solver of the flight software (`"embedded"` or `"clarabel"`), where the caller
    /// recorded it (`sil fly`, `sil cases`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<String>,
    /// The numerical-sensitivity probe's SOCP cost perturbation, when one was flown
    /// (`sil fly --cost-perturbation`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_perturbation: Option<crate::perturb::CostPerturbation>,
    /// Guidance figures.
    pub guidance: GuidanceSummary,
    /// Bus figures.
    pub bus: BusSummary,
    /// Fault codes raised at least once.
    pub faults_raised: Vec<u16>,
    /// Wall-clock figures (the only part that may differ between identical runs).
    pub timing: Timing,
}

/// One telemetry row (recorded at [`SimConfig::record_hz`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Flight time, s.
    pub t_s: f64,
    /// Flight mode (last telemetry).
    pub mode: FlightMode,
    /// Truth state.
    pub state: VehicleState,
    /// Plant diagnostics.
    pub diag: plant::plant::Diagnostics,
    /// Last telemetry frame received.
    pub telemetry: Option<Telemetry>,
}

/// An event as the ground received it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// Flight time when received, s (negative: pre-flight).
    pub t_s: f64,
    /// The event.
    pub event: Event,
}

/// Everything a flight produced.
#[derive(Clone, Debug)]
pub struct FlightRecord {
    /// The summary.
    pub summary: FlightSummary,
    /// Telemetry rows.
    pub rows: Vec<Row>,
    /// Events.
    pub events: Vec<EventRecord>,
    /// Raw uplink bytes as delivered to the flight software (when `sim.capture`).
    pub capture_up: Vec<u8>,
    /// Raw downlink bytes as delivered to the ground (when `sim.capture`).
    pub capture_down: Vec<u8>,
    /// The steps of the flight's bus trace (`fsw::replay` format, without the header: the
    /// planner's settings are not known here; `fly_cmd::bus_trace` adds it), when
    /// `sim.capture`: per call of `FlightSoftware::step` its time, the uplink bytes received
    /// before it and the downlink bytes drained after it.
    pub trace_steps: Vec<u8>,
}

/// The flight software's cycle counter in SIL: the harness clock in µs. It does not advance
/// inside a call, so execution times read 0 and behaviour never depends on the host.
struct SimCounter {
    /// `Some(origin)`: the host clock in µs since `origin` (`SimConfig::host_cycle_counter`).
    host: Option<Instant>,
}

impl CycleCounter for SimCounter {
    fn now(&mut self) -> u32 {
        self.host.map_or(0, |t0| t0.elapsed().as_micros() as u32)
    }
    fn ticks_per_second(&self) -> u64 {
        1_000_000
    }
}

/// A solver wrapper that measures each solve's wall time for the report.
pub struct TimedSolver<S> {
    inner: S,
    times: Rc<RefCell<Vec<Duration>>>,
}

impl<S> TimedSolver<S> {
    /// Wraps `inner`; the returned handle reads the recorded times.
    pub fn new(inner: S) -> (Self, Rc<RefCell<Vec<Duration>>>) {
        let times = Rc::new(RefCell::new(Vec::new()));
        (
            Self {
                inner,
                times: times.clone(),
            },
            times,
        )
    }
}

impl<S: ConicSolver> ConicSolver for TimedSolver<S> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        let t0 = Instant::now();
        let r = self.inner.solve(problem, x, s, z);
        self.times.borrow_mut().push(t0.elapsed());
        r
    }
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Tilt of the body x axis from the inertial vertical, deg.
pub fn tilt_deg(state: &VehicleState) -> f64 {
    let dcm = state.dcm_bi();
    // Body x in inertial coordinates is the first row of the inertial→body DCM.
    let up = dcm[(0, 0)].clamp(-1.0, 1.0);
    up.acos().to_degrees()
}

fn sensors_body(r: &plant::sensors::SensorReading) -> Sensors {
    Sensors {
        r_i_m: r.position_m,
        v_i_mps: r.velocity_mps,
        q_bi: r.q_bi,
        omega_b_rps: r.omega_b_rps,
        mass_kg: r.mass_kg,
        p_amb_pa: r.pressure_pa,
    }
}

fn nack_text(n: &Nack) -> String {
    let name = fsw::cfg::find(n.field).map(|(p, _)| p.name).unwrap_or("-");
    format!(
        "configuration refused: reason {} ({}), field id {} `{}` index {}",
        n.reason,
        nack_reason_name(n.reason),
        n.field,
        name,
        n.index
    )
}

/// Name of a `Nack` reason code (`fsw::mode::NackReason`).
pub fn nack_reason_name(code: u16) -> &'static str {
    use fsw::mode::NackReason as R;
    const ALL: [R; 8] = [
        R::NotAllowedInMode,
        R::NoValidConfig,
        R::BadChunk,
        R::ConfigIncomplete,
        R::ConfigHashMismatch,
        R::ConfigInvalid,
        R::NoState,
        R::IcdVersion,
    ];
    let names = [
        "not allowed in this mode",
        "no valid configuration",
        "malformed configuration chunk",
        "configuration incomplete",
        "configuration hash mismatch",
        "invalid configuration field",
        "no valid state estimate",
        "ICD version mismatch",
    ];
    ALL.iter()
        .zip(names)
        .find(|(r, _)| **r as u16 == code)
        .map_or("unknown", |(_, n)| n)
}

/// Flies `setup` with the given planner and solver. The flight runs on a thread with a
/// large stack (the flight-software object holds all its buffers inline).
pub fn fly<P, S>(setup: &FlightSetup, planner: P, solver: S) -> anyhow::Result<FlightRecord>
where
    P: TrajectoryPlanner + Send,
    S: ConicSolver + Send,
{
    fly_built(setup, move || (planner, solver))
}

/// Flies `setup` with the planner and solver that `make` builds on the flight thread (large
/// planners and solvers are then never on the caller's stack).
pub fn fly_built<P, S, F>(setup: &FlightSetup, make: F) -> anyhow::Result<FlightRecord>
where
    P: TrajectoryPlanner,
    S: ConicSolver,
    F: FnOnce() -> (P, S) + Send,
{
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name(format!("flight {}", setup.name))
            .stack_size(256 << 20)
            .spawn_scoped(scope, move || {
                let (planner, solver) = make();
                fly_inline(setup, planner, solver)
            })?
            .join()
            .map_err(|_| anyhow::anyhow!("the flight thread panicked"))?
    })
}

struct Links {
    up: LinkPipe,
    down: LinkPipe,
    capture: bool,
    capture_up: Vec<u8>,
    capture_down: Vec<u8>,
    trace_steps: Vec<u8>,
}

fn fly_inline<P: TrajectoryPlanner, S: ConicSolver>(
    setup: &FlightSetup,
    planner: P,
    solver: S,
) -> anyhow::Result<FlightRecord> {
    let wall0 = Instant::now();
    let host_clock = setup.sim.host_cycle_counter.then_some(wall0);
    let seed = setup.sim.seed;
    let mut plant = match &setup.database {
        Some(db) => Plant::with_database(setup.plant.clone(), db.clone(), seed)?,
        None => Plant::new(setup.plant.clone(), seed)?,
    };
    let (timed, solve_times) = TimedSolver::new(solver);
    let mut fsw = Box::new(FlightSoftware::new(planner, timed));
    let mut links = Links {
        up: LinkPipe::new(LinkConfig {
            seed: seed ^ 0x5550_4c49_4e4b,
            ..setup.uplink.clone()
        })?,
        down: LinkPipe::new(LinkConfig {
            seed: seed ^ 0x444f_574e,
            ..setup.downlink.clone()
        })?,
        capture: setup.sim.capture,
        capture_up: Vec::new(),
        capture_down: Vec::new(),
        trace_steps: Vec::new(),
    };
    let mut ground = Ground::new();
    let mut garbage_rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x4741_5242);

    let dt_us = (setup.plant.step_s * 1e6).round() as u64;
    let mut now_us: u64 = 0;
    let mut fsw_time = Duration::ZERO;
    let mut plant_time = Duration::ZERO;
    let mut events: Vec<EventRecord> = Vec::new();
    let mut last_tm: Option<Telemetry> = None;
    let mut actuators: Option<Actuators> = None;
    let mut acks: Vec<(u32, u32)> = Vec::new();
    let mut nacks: Vec<Nack> = Vec::new();
    let mut faults_raised: Vec<u16> = Vec::new();
    let mut frames_down = 0u64;

    // One harness step of the bus and the flight software at `now_us`.
    let exchange = |now_us: u64,
                    fsw: &mut FlightSoftware<P, TimedSolver<S>>,
                    links: &mut Links,
                    ground: &mut Ground,
                    fsw_time: &mut Duration,
                    on_message: &mut dyn FnMut(Message)| {
        let mut up = Vec::new();
        links.up.deliver(now_us, &mut up);
        if links.capture {
            links.capture_up.extend_from_slice(&up);
        }
        let t0 = Instant::now();
        fsw.receive(&up);
        fsw.step(now_us, &mut SimCounter { host: host_clock });
        let mut down = [0u8; 4096];
        let mut bytes = Vec::new();
        loop {
            let n = fsw.drain_downlink(&mut down);
            if n == 0 {
                break;
            }
            bytes.extend_from_slice(&down[..n]);
        }
        *fsw_time += t0.elapsed();
        if links.capture {
            let h = fsw::replay::step_header(now_us, up.len() as u32, bytes.len() as u32);
            links.trace_steps.extend_from_slice(&h);
            links.trace_steps.extend_from_slice(&up);
            links.trace_steps.extend_from_slice(&bytes);
        }
        for frame in split_frames(&bytes) {
            links.down.send(now_us, frame);
        }
        let mut arrived = Vec::new();
        links.down.deliver(now_us, &mut arrived);
        if links.capture {
            links.capture_down.extend_from_slice(&arrived);
        }
        ground.receive(&arrived, |r| {
            if let Ok(m) = r {
                on_message(m);
            }
        });
    };

    // ---- pre-flight: hello, configuration, arm ----------------------------------------
    let preflight_end_us = (setup.sim.preflight_timeout_s * 1e6) as u64;
    let hello = ground.hello(0);
    links.up.send(0, &hello);
    // The upload is retried (as a new set) when the commit is not acknowledged in time or
    // is refused for a transport reason (a chunk lost or corrupted on the link); a refusal
    // of the content itself ends the run with the flight software's reason.
    const RETRY_US: u64 = 200_000;
    const MAX_UPLOADS: u16 = 5;
    const TRANSPORT_REASONS: [u16; 3] = [3, 4, 5]; // bad chunk, incomplete, hash mismatch
    let mut set_id: u16 = 1;
    let mut upload = ground.upload(0, set_id, &setup.fsw);
    for f in &upload.frames {
        links.up.send(0, f);
    }
    let mut upload_sent_us = 0u64;
    let mut arm_sent_us = 0u64;
    let mut arm_seq: Option<u32> = None;
    let mut armed = false;
    let mut refusal: Option<String> = None;
    let sensor_period_us = (1e6 / setup.plant.sensors.rate_hz).round().max(1.0) as u64;
    while now_us < preflight_end_us && !armed && refusal.is_none() {
        // The vehicle's initial state, sampled at the sensor rate (the plant does not move
        // before the flight starts).
        if now_us % sensor_period_us == 0 {
            let s = plant.truth();
            let f = ground.sensors(
                now_us,
                Sensors {
                    r_i_m: [s.r_i_m[0], s.r_i_m[1], s.r_i_m[2]],
                    v_i_mps: [s.v_i_mps[0], s.v_i_mps[1], s.v_i_mps[2]],
                    q_bi: [s.q_bi[0], s.q_bi[1], s.q_bi[2], s.q_bi[3]],
                    omega_b_rps: [s.omega_b_rps[0], s.omega_b_rps[1], s.omega_b_rps[2]],
                    mass_kg: Some(s.mass_kg),
                    p_amb_pa: plant.diagnostics().atmosphere.pressure_pa,
                },
            );
            links.up.send(now_us, &f);
        }
        let mut handler = |m: Message| match m.body {
            Body::Ack(a) => acks.push((a.ack_seq, a.hash)),
            Body::Nack(n) => nacks.push(n),
            Body::Event(e) => events.push(EventRecord {
                t_s: -1.0,
                event: e,
            }),
            Body::Telemetry(t) => last_tm = Some(t),
            _ => {}
        };
        exchange(
            now_us,
            &mut fsw,
            &mut links,
            &mut ground,
            &mut fsw_time,
            &mut handler,
        );
        let committed = acks.iter().any(|(s, h)| *s == upload.commit_seq && *h != 0);
        let refused = nacks
            .iter()
            .find(|n| n.nack_seq == upload.commit_seq)
            .copied();
        let transport = refused.is_some_and(|n| TRANSPORT_REASONS.contains(&n.reason));
        let timed_out = !committed && refused.is_none() && now_us >= upload_sent_us + RETRY_US;
        if let Some(n) = refused.filter(|_| !transport || set_id >= MAX_UPLOADS) {
            refusal = Some(nack_text(&n));
        } else if (transport || timed_out) && set_id < MAX_UPLOADS {
            set_id += 1;
            upload = ground.upload(now_us, set_id, &setup.fsw);
            for f in &upload.frames {
                links.up.send(now_us, f);
            }
            upload_sent_us = now_us;
        }
        let arm_due = arm_seq.is_none() || now_us >= arm_sent_us + RETRY_US;
        if committed && !armed && arm_due {
            let f = ground.command(now_us, Command::Arm);
            arm_seq = Some(ground.frames_sent() - 1);
            arm_sent_us = now_us;
            links.up.send(now_us, &f);
        }
        if let Some(seq) = arm_seq {
            if let Some(n) = nacks.iter().find(|n| n.nack_seq == seq) {
                refusal = Some(format!(
                    "arm refused: reason {} ({})",
                    n.reason,
                    nack_reason_name(n.reason)
                ));
            }
            armed = last_tm.is_some_and(|t| t.mode == FlightMode::Armed)
                || events.iter().any(|e| {
                    matches!(
                        e.event,
                        Event::ModeChange {
                            to: FlightMode::Armed,
                            ..
                        }
                    )
                });
        }
        now_us += dt_us;
    }
    let t0_us = now_us;
    for e in &mut events {
        e.t_s = -((t0_us as f64) * 1e-6);
    }

    let initial_mass = setup.plant.initial.mass_kg;
    let mut rows = Vec::new();
    let record_every = ((1.0 / setup.sim.record_hz) / setup.plant.step_s)
        .round()
        .max(1.0) as u64;
    let mut step_index: u64 = 0;
    let mut max_q = 0.0f64;
    let mut safe_steps: u64 = 0;
    let mut iteration_sum = 0u64;
    let mut calls_seen = 0u64;
    let mut outcome: Option<Outcome> = if refusal.is_some() {
        Some(Outcome::ConfigRefused)
    } else if !armed {
        Some(Outcome::NotArmed)
    } else {
        None
    };
    let blackout = (
        setup.sim.sensor_blackout_start_s,
        setup.sim.sensor_blackout_start_s + setup.sim.sensor_blackout_s,
    );
    let garbage_burst = (setup.sim.uplink_garbage_bytes_per_s * 0.1).round() as usize;
    let garbage_every = (0.1 / setup.plant.step_s).round().max(1.0) as u64;

    // ---- the flight ----------------------------------------------------------------------
    while outcome.is_none() {
        let t_s = plant.time_s();
        // Sensors at their rate (the plant keeps the sample clock).
        if plant.sensors_due() {
            let reading = plant.read_sensors();
            let in_blackout = reading.time_s >= blackout.0 && reading.time_s < blackout.1;
            if !in_blackout {
                let stamp = t0_us + (reading.time_s * 1e6).round() as u64;
                let f = ground.sensors(stamp, sensors_body(&reading));
                links.up.send(now_us, &f);
            }
        }
        if garbage_burst > 0 && step_index % garbage_every == garbage_every / 2 {
            let mut g = vec![0u8; garbage_burst];
            garbage_rng.fill_bytes(&mut g);
            g.push(0);
            links.up.send(now_us, &g);
        }
        let mut handler = |m: Message| match m.body {
            Body::Actuators(a) => actuators = Some(a),
            Body::Telemetry(tm) => {
                let calls = u64::from(tm.guidance_solves) + u64::from(tm.guidance_failures);
                if calls > calls_seen {
                    iteration_sum += u64::from(tm.guidance_iterations) * (calls - calls_seen);
                    calls_seen = calls;
                }
                last_tm = Some(tm);
            }
            Body::Event(e) => {
                if let Event::Fault {
                    code, active: true, ..
                } = e
                {
                    if !faults_raised.contains(&code) {
                        faults_raised.push(code);
                    }
                }
                events.push(EventRecord { t_s, event: e });
            }
            Body::Ack(a) => acks.push((a.ack_seq, a.hash)),
            Body::Nack(n) => nacks.push(n),
            _ => {}
        };
        exchange(
            now_us,
            &mut fsw,
            &mut links,
            &mut ground,
            &mut fsw_time,
            &mut handler,
        );
        frames_down = u64::from(ground.downlink_counters().frames_ok);
        if let Some(a) = actuators.take() {
            plant.set_actuators(a.engine_on, a.thrust_n, a.gimbal_y_rad, a.gimbal_z_rad);
        }
        if last_tm.is_some_and(|t| t.mode == FlightMode::Safe) {
            safe_steps += 1;
        }
        let diag = plant.diagnostics();
        max_q = max_q.max(diag.q_dyn_pa);
        if step_index % record_every == 0 {
            rows.push(Row {
                t_s,
                mode: last_tm.map_or(FlightMode::Boot, |t| t.mode),
                state: *plant.truth(),
                diag,
                telemetry: last_tm,
            });
        }
        let p0 = Instant::now();
        let stepped = plant.step(setup.plant.step_s);
        plant_time += p0.elapsed();
        step_index += 1;
        now_us += dt_us;
        match stepped {
            Ok(StepOutcome::Touchdown(_)) => outcome = Some(Outcome::Landed),
            Ok(StepOutcome::Flying) => {}
            Err(plant::plant::PlantError::NonFinite { .. }) => outcome = Some(Outcome::Diverged),
            Err(e) => return Err(e.into()),
        }
        let s = plant.truth();
        if outcome.is_none() {
            let r = [s.r_i_m[0], s.r_i_m[1], s.r_i_m[2]];
            if !s.is_finite() || r.iter().any(|x| x.abs() > setup.sim.bound_m) {
                outcome = Some(Outcome::Diverged);
            } else if plant.propellant_exhausted() {
                outcome = Some(Outcome::OutOfPropellant);
            } else if plant.time_s() >= setup.sim.t_max_s {
                outcome = Some(Outcome::Timeout);
            }
        }
    }

    // ---- the verdict -----------------------------------------------------------------------
    let end = plant.touchdown().map_or(*plant.truth(), |t| t.state);
    let r = [end.r_i_m[0], end.r_i_m[1], end.r_i_m[2]];
    let v = [end.v_i_mps[0], end.v_i_mps[1], end.v_i_mps[2]];
    let w = [end.omega_b_rps[0], end.omega_b_rps[1], end.omega_b_rps[2]];
    let landing_error_m = (r[1] * r[1] + r[2] * r[2]).sqrt();
    let tv = setup.target_velocity_mps;
    let speed_error = norm(&[v[0] - tv[0], v[1] - tv[1], v[2] - tv[2]]);
    let tilt = tilt_deg(&end);
    let rate_dps = norm(&w).to_degrees();
    let safe_time_s = safe_steps as f64 * setup.plant.step_s;
    let c = &setup.criteria;
    let touched = outcome == Some(Outcome::Landed);
    let success = touched
        && landing_error_m <= c.max_miss_m
        && speed_error <= c.max_speed_error_mps
        && tilt <= c.max_tilt_deg
        && rate_dps <= c.max_rate_dps
        && end.mass_kg >= setup.dry_mass_kg
        && safe_time_s == 0.0;
    let outcome = match outcome {
        Some(Outcome::Landed) if !success => Outcome::Crashed,
        Some(o) => o,
        None => Outcome::Timeout,
    };
    let times = solve_times.borrow();
    let solver_s: f64 = times.iter().map(Duration::as_secs_f64).sum();
    let max_socp = times.iter().map(Duration::as_secs_f64).fold(0.0, f64::max);
    let wall_s = wall0.elapsed().as_secs_f64();
    let up_stats = links.up.stats();
    let down_stats = links.down.stats();
    let fsw_uplink = last_tm.map(|t| t.uplink).unwrap_or_default();
    let gs = last_tm.map_or(0, |t| t.guidance_solves);
    let gf = last_tm.map_or(0, |t| t.guidance_failures);
    let summary = FlightSummary {
        scenario: setup.name.clone(),
        outcome,
        success,
        recovered: touched && landing_error_m <= c.recovery_radius_m,
        landing_error_m,
        touchdown_velocity_mps: v,
        touchdown_speed_error_mps: speed_error,
        tilt_deg: tilt,
        angular_rate_dps: rate_dps,
        final_mass_kg: end.mass_kg,
        propellant_used_kg: initial_mass - end.mass_kg,
        flight_time_s: plant.touchdown().map_or(plant.time_s(), |t| t.time_s),
        max_dynamic_pressure_pa: max_q,
        safe_time_s,
        final_mode: format!("{:?}", last_tm.map_or(FlightMode::Boot, |t| t.mode)),
        refusal,
        solver: None,
        cost_perturbation: None,
        guidance: GuidanceSummary {
            solves: gs,
            failures: gf,
            mean_iterations: if calls_seen > 0 {
                iteration_sum as f64 / calls_seen as f64
            } else {
                0.0
            },
        },
        bus: BusSummary {
            frames_up: u64::from(ground.frames_sent()),
            frames_down,
            crc_errors: u64::from(fsw_uplink.crc_errors)
                + u64::from(ground.downlink_counters().crc_errors),
            dropped: up_stats.dropped + down_stats.dropped,
            uplink: up_stats,
            downlink: down_stats,
            fsw_uplink,
        },
        faults_raised,
        timing: Timing {
            wall_s,
            plant_s: plant_time.as_secs_f64(),
            fsw_s: fsw_time.as_secs_f64(),
            solver_s,
            socp_solves: times.len() as u64,
            max_socp_ms: max_socp * 1e3,
            mean_socp_ms: if times.is_empty() {
                0.0
            } else {
                solver_s / times.len() as f64 * 1e3
            },
            rate_groups: last_tm.map(|t| t.rate_groups).unwrap_or_default(),
            real_time_factor: if wall_s > 0.0 {
                plant.time_s() / wall_s
            } else {
                0.0
            },
        },
    };
    drop(times);
    Ok(FlightRecord {
        summary,
        rows,
        events,
        capture_up: links.capture_up,
        capture_down: links.capture_down,
        trace_steps: links.trace_steps,
    })
}
