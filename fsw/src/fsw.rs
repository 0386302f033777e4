//! The flight software object and its two entry points.
//!
//! [`FlightSoftware::receive`] feeds uplink bytes to the bus decoder (decoded messages wait
//! in a fixed queue); [`FlightSoftware::step`] processes them at the caller's time, runs the
//! rate groups that are due and queues downlink frames into a fixed byte buffer, which the
//! caller empties with [`FlightSoftware::drain_downlink`]. There is no other way in or out
//! (the read-only accessors are diagnostics for tests and budgets).
//!
//! ```
//! use fsw::{FlightSoftware, exec::NullCounter};
//! # use fsw::traj::{TrajectoryPlanner, PlannerState, PlanReport, Trajectory};
//! # use fsw::solver::ConicSolver;
//! # struct NoPlan; impl TrajectoryPlanner for NoPlan { fn plan<S: ConicSolver>(&mut self,
//! #   _: &PlannerState, _: &mut S, _: &mut Trajectory) -> PlanReport { PlanReport {
//! #   converged: false, iterations: 0, solver_iterations: 0, tf_s: 0.0, final_mass_kg: 0.0,
//! #   max_virtual_control: 0.0, status_code: 1 } } }
//! # struct NoSolver; impl ConicSolver for NoSolver { fn solve(&mut self, _: &fsw::solver::ConicProblem<'_>,
//! #   _: &mut [f64], _: &mut [f64], _: &mut [f64]) -> Result<fsw::solver::SolveInfo, fsw::solver::ProblemError> {
//! #   Err(fsw::solver::ProblemError::NotUpperTriangular) } }
//! let mut fsw = FlightSoftware::new(NoPlan, NoSolver);
//! fsw.receive(&[0x00]);
//! fsw.step(0, &mut NullCounter);
//! let mut out = [0u8; 4096];
//! let n = fsw.drain_downlink(&mut out);
//! assert!(n > 0); // the first control tick sent an Actuators frame
//! ```

use heapless::Deque;

use crate::bus::msg::{
    Ack, Actuators, Body, Command, Event, FlightMode, Hello, Message, Nack, Telemetry,
};
use crate::bus::{Receiver, Transmitter};
use crate::cfg::{
    ConfigError, ControlConfig, FlightConfig, LimitsConfig, RatesConfig, UploadError, Uploader,
    VehicleConfig,
};
use crate::config::{
    BASE_TICK_US, DOWNLINK_BUFFER_BYTES, ICD_VERSION, MAX_FRAME_BYTES, MODE_PERIOD_TICKS,
    RX_QUEUE_MESSAGES,
};
use crate::control::{ControlInput, ControlLaw, ControlOutput};
use crate::exec::{CycleCounter, Due, Executive, Group};
use crate::mode::{self, Decision, Fault, FaultSet, ModeEvent, NackReason};
use crate::solver::ConicSolver;
use crate::state::{Estimate, OnboardModel, SensorLimits, StateHandler, propagate, vec};
use crate::traj::{Node, PlannerState, Trajectory, TrajectoryPlanner};

/// Guidance bookkeeping (telemetry counters).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuidanceCounters {
    /// Solves that converged in time and were installed (or are pending).
    pub solves: u32,
    /// Solves that failed or were late.
    pub failures: u32,
    /// Failures since the last good solve.
    pub consecutive_failures: u32,
    /// Retries scheduled after failures.
    pub retries: u32,
    /// SCvx iterations of the last solve.
    pub last_iterations: u16,
    /// Planner status code of the last solve.
    pub last_status: u8,
}

/// The flight software. `P` plans trajectories (guidance), `S` solves its conic
/// subproblems.
pub struct FlightSoftware<P: TrajectoryPlanner, S: ConicSolver> {
    planner: P,
    solver: S,
    rx: Receiver,
    rx_queue: Deque<Message, RX_QUEUE_MESSAGES>,
    rx_dropped: u32,
    tx: Transmitter,
    downlink: [u8; DOWNLINK_BUFFER_BYTES],
    downlink_len: usize,
    downlink_dropped: u32,
    exec: Executive,
    config: FlightConfig,
    config_valid: bool,
    config_hash: u32,
    vehicle: VehicleConfig,
    limits: LimitsConfig,
    rates: RatesConfig,
    control: ControlConfig,
    uploader: Uploader,
    state: StateHandler,
    mode: FlightMode,
    faults: FaultSet,
    law: ControlLaw,
    /// The terminal law (not a plan) is flying the vehicle.
    on_terminal_law: bool,
    trajectory: Trajectory,
    candidate: Trajectory,
    pending: Trajectory,
    pending_install_us: Option<u64>,
    descent_start_us: Option<u64>,
    output: ControlOutput,
    engine_on: bool,
    reference: Node,
    guidance: GuidanceCounters,
    retry_tick: Option<u64>,
    saturated_s: f64,
    crc_errors_seen: u32,
    now_us: u64,
    tick: u64,
}

impl<P: TrajectoryPlanner, S: ConicSolver> FlightSoftware<P, S> {
    /// Flight software in `Boot` with the compiled-in defaults (not yet a valid
    /// configuration: arming needs a committed one).
    pub fn new(planner: P, solver: S) -> Self {
        let config = FlightConfig::defaults();
        let vehicle = config.vehicle();
        let rates = config.rates();
        Self {
            planner,
            solver,
            rx: Receiver::new(),
            rx_queue: Deque::new(),
            rx_dropped: 0,
            tx: Transmitter::new(),
            downlink: [0; DOWNLINK_BUFFER_BYTES],
            downlink_len: 0,
            downlink_dropped: 0,
            exec: Executive::new(rates.control_period_ticks, rates.guidance_period_ticks),
            vehicle,
            limits: config.limits(),
            rates,
            control: config.control(),
            config_hash: 0,
            config_valid: false,
            config,
            uploader: Uploader::new(),
            state: StateHandler::new(
                SensorLimits::for_vehicle(vehicle.dry_mass_kg, vehicle.full_mass_kg),
                vehicle.full_mass_kg,
            ),
            mode: FlightMode::Boot,
            faults: FaultSet(1 << Fault::ConfigMissing as u32),
            law: ControlLaw::new(),
            on_terminal_law: false,
            trajectory: Trajectory::new(),
            candidate: Trajectory::new(),
            pending: Trajectory::new(),
            pending_install_us: None,
            descent_start_us: None,
            output: ControlOutput::default(),
            engine_on: false,
            reference: Node::default(),
            guidance: GuidanceCounters::default(),
            retry_tick: None,
            saturated_s: 0.0,
            crc_errors_seen: 0,
            now_us: 0,
            tick: 0,
        }
    }

    // ----- entry points -------------------------------------------------------------

    /// Feeds received uplink bytes (any chunking). Decoded messages are queued for the next
    /// [`FlightSoftware::step`]; bad frames are counted by the receiver.
    pub fn receive(&mut self, bytes: &[u8]) {
        let queue = &mut self.rx_queue;
        let dropped = &mut self.rx_dropped;
        self.rx.feed(bytes, |result| {
            if let Ok(message) = result {
                if queue.push_back(message).is_err() {
                    *dropped = dropped.saturating_add(1);
                }
            }
        });
    }

    /// Runs at the caller's time `now_us`: handles queued uplink messages, then every rate
    /// group due at the current base tick, timing each with `cycles`.
    pub fn step<C: CycleCounter>(&mut self, now_us: u64, cycles: &mut C) {
        self.now_us = now_us;
        while let Some(message) = self.rx_queue.pop_front() {
            self.handle(message);
        }
        self.install_pending();
        let Some((tick, mut due)) = self.exec.poll(now_us) else {
            return;
        };
        self.tick = tick;
        if self.retry_tick.is_some_and(|t| tick >= t) {
            due = due_with_guidance(due);
        }
        let tps = cycles.ticks_per_second();
        for group in crate::exec::GROUPS {
            if !due.has(group) {
                continue;
            }
            let c0 = cycles.now();
            match group {
                Group::Control => self.control_group(),
                Group::Mode => self.mode_group(),
                Group::Telemetry => self.telemetry_group(),
                Group::Guidance => self.guidance_group(cycles),
            }
            let elapsed = cycles.now().wrapping_sub(c0);
            self.exec.record(group, elapsed, tps);
        }
    }

    /// Moves queued downlink bytes into `out`; returns how many. Call until it returns 0 to
    /// empty the queue.
    pub fn drain_downlink(&mut self, out: &mut [u8]) -> usize {
        let n = out.len().min(self.downlink_len);
        out[..n].copy_from_slice(&self.downlink[..n]);
        self.downlink.copy_within(n..self.downlink_len, 0);
        self.downlink_len -= n;
        n
    }

    // ----- diagnostics --------------------------------------------------------------

    /// Current flight mode.
    pub const fn mode(&self) -> FlightMode {
        self.mode
    }

    /// Active faults.
    pub const fn faults(&self) -> FaultSet {
        self.faults
    }

    /// Hash of the configuration in use (0 before the first commit).
    pub const fn config_hash(&self) -> u32 {
        self.config_hash
    }

    /// Guidance counters.
    pub const fn guidance_counters(&self) -> GuidanceCounters {
        self.guidance
    }

    /// The trajectory control is tracking.
    pub const fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// Rate-group statistics.
    pub const fn rate_group_stats(
        &self,
    ) -> [crate::bus::msg::RateGroupStats; crate::config::RATE_GROUPS] {
        self.exec.stats()
    }

    /// Latest accepted state estimate.
    pub const fn estimate(&self) -> Option<&Estimate> {
        self.state.estimate()
    }

    // ----- bus input ----------------------------------------------------------------

    fn send(&mut self, body: Body) {
        let mut frame = [0u8; MAX_FRAME_BYTES];
        match self.tx.send(self.now_us, body, &mut frame) {
            Ok(n) if self.downlink_len + n <= DOWNLINK_BUFFER_BYTES => {
                self.downlink[self.downlink_len..self.downlink_len + n]
                    .copy_from_slice(&frame[..n]);
                self.downlink_len += n;
            }
            _ => self.downlink_dropped = self.downlink_dropped.saturating_add(1),
        }
    }

    fn nack(&mut self, seq: u32, reason: NackReason, field: u16, index: u16) {
        self.send(Body::Nack(Nack {
            nack_seq: seq,
            reason: reason as u16,
            field,
            index,
        }));
    }

    fn ack(&mut self, seq: u32, hash: u32) {
        self.send(Body::Ack(Ack { ack_seq: seq, hash }));
    }

    fn handle(&mut self, message: Message) {
        let seq = message.header.seq;
        match message.body {
            Body::Sensors(s) => {
                let _ = self.state.accept(&message.header, &s, self.now_us);
            }
            Body::Config(chunk) => {
                if !matches!(self.mode, FlightMode::Boot | FlightMode::Configured) {
                    self.nack(seq, NackReason::NotAllowedInMode, 0, 0);
                } else {
                    match self.uploader.accept(&chunk) {
                        Ok(()) => self.ack(seq, 0),
                        Err(_) => self.nack(seq, NackReason::BadChunk, 0, 0),
                    }
                }
            }
            Body::Command(cmd) => self.command(seq, cmd),
            Body::Hello(h) => {
                if h.icd_version == ICD_VERSION {
                    self.send(Body::Hello(Hello {
                        icd_version: ICD_VERSION,
                        node: 1,
                    }));
                } else {
                    self.nack(seq, NackReason::IcdVersion, 0, 0);
                }
            }
            // Downlink messages on the uplink are ignored.
            Body::Actuators(_)
            | Body::Telemetry(_)
            | Body::Event(_)
            | Body::Ack(_)
            | Body::Nack(_) => {}
        }
    }

    fn command(&mut self, seq: u32, cmd: Command) {
        let event = match cmd {
            Command::Arm => ModeEvent::Arm,
            Command::Abort => ModeEvent::Abort,
            Command::SetMode(m) => ModeEvent::SetMode(m),
            Command::CommitConfig {
                set_id,
                entries,
                hash,
            } => {
                self.commit(seq, set_id, entries, hash);
                return;
            }
        };
        match self.transition(event) {
            Decision::Refuse(reason) => self.nack(seq, reason, 0, 0),
            Decision::To(_) | Decision::Stay => self.ack(seq, 0),
        }
    }

    fn commit(&mut self, seq: u32, set_id: u16, entries: u16, hash: u32) {
        if !matches!(self.mode, FlightMode::Boot | FlightMode::Configured) {
            self.nack(seq, NackReason::NotAllowedInMode, 0, 0);
            return;
        }
        let result = self.uploader.commit(set_id, entries, hash).and_then(|cfg| {
            match self.planner.configure(&cfg.guidance()) {
                Ok(()) => Ok(cfg),
                Err(id) => Err(UploadError::Invalid(ConfigError {
                    id,
                    index: 0,
                    kind: crate::cfg::ConfigErrorKind::Inconsistent,
                })),
            }
        });
        match result {
            Ok(cfg) => {
                self.apply_config(cfg);
                self.raise(Fault::ConfigInvalid, false, 0);
                self.raise(Fault::ConfigMissing, false, 0);
                self.ack(seq, self.config_hash);
                self.transition(ModeEvent::ConfigAccepted);
            }
            Err(e) => {
                let (reason, field, index) = match e {
                    UploadError::BadChunk | UploadError::ChunkCountChanged => {
                        (NackReason::BadChunk, 0, 0)
                    }
                    UploadError::WrongSet | UploadError::Incomplete => {
                        (NackReason::ConfigIncomplete, 0, 0)
                    }
                    UploadError::HashMismatch => (NackReason::ConfigHashMismatch, 0, 0),
                    UploadError::Invalid(err) => (NackReason::ConfigInvalid, err.id, err.index),
                };
                self.raise(Fault::ConfigInvalid, true, field as u32);
                self.nack(seq, reason, field, index);
            }
        }
    }

    fn apply_config(&mut self, cfg: FlightConfig) {
        self.vehicle = cfg.vehicle();
        self.limits = cfg.limits();
        self.rates = cfg.rates();
        self.control = cfg.control();
        self.config_hash = cfg.hash();
        self.exec.set_periods(
            self.rates.control_period_ticks,
            self.rates.guidance_period_ticks,
        );
        self.state.set_limits(SensorLimits::for_vehicle(
            self.vehicle.dry_mass_kg,
            self.vehicle.full_mass_kg,
        ));
        self.config = cfg;
        self.config_valid = true;
    }

    // ----- modes and faults ---------------------------------------------------------

    fn estimate_fresh(&self) -> bool {
        let limit = self.limits.stale_periods as u64 * self.control_period_us();
        self.state
            .age_us(self.now_us)
            .is_some_and(|age| age <= limit)
    }

    fn control_period_us(&self) -> u64 {
        self.rates.control_period_ticks as u64 * BASE_TICK_US
    }

    /// The single place where the mode changes.
    fn transition(&mut self, event: ModeEvent) -> Decision {
        let decision = mode::decide(self.mode, event, self.config_valid, self.estimate_fresh());
        if let Decision::To(to) = decision {
            if to != self.mode {
                let from = self.mode;
                self.mode = to;
                self.send(Body::Event(Event::ModeChange {
                    from,
                    to,
                    reason: mode::reason_code(event),
                }));
                self.on_entry(to);
            }
        }
        decision
    }

    fn on_entry(&mut self, mode: FlightMode) {
        match mode {
            FlightMode::Armed => self.retry_tick = Some(self.tick + 1),
            FlightMode::Descent => {
                self.descent_start_us = Some(self.now_us);
                self.law = ControlLaw::new();
                self.on_terminal_law = false;
                self.engine_on = true;
            }
            FlightMode::Touchdown | FlightMode::Safe => {
                self.engine_on = false;
                self.output = ControlOutput::default();
                self.retry_tick = None;
            }
            FlightMode::Configured => {
                self.trajectory.clear();
                self.pending_install_us = None;
            }
            FlightMode::Boot | FlightMode::Terminal => {}
        }
    }

    fn raise(&mut self, fault: Fault, active: bool, detail: u32) {
        if self.faults.set(fault, active) {
            self.send(Body::Event(Event::Fault {
                code: fault as u16,
                active,
                detail,
            }));
        }
    }

    fn in_flight(&self) -> bool {
        matches!(self.mode, FlightMode::Descent | FlightMode::Terminal)
    }

    fn onboard_model(&self) -> OnboardModel {
        let v = &self.vehicle;
        OnboardModel {
            g0_mps2: v.g0_mps2,
            isp_s: v.isp_s,
            nozzle_area_m2: v.nozzle_area_m2,
            ref_area_m2: v.ref_area_m2,
            cd: v.onboard_cd,
            dry_mass_kg: v.dry_mass_kg,
            max_step_s: 0.05,
        }
    }

    fn estimate_at(&self, t_us: u64) -> Option<Estimate> {
        let est = self.state.estimate()?;
        Some(propagate(
            &self.onboard_model(),
            est,
            t_us,
            self.output.thrust_cmd_i_n,
            self.engine_on,
        ))
    }

    fn install_pending(&mut self) {
        if self.pending_install_us.is_some_and(|t| self.now_us >= t) {
            core::mem::swap(&mut self.trajectory, &mut self.pending);
            self.pending_install_us = None;
        }
    }

    // ----- rate groups --------------------------------------------------------------

    fn control_group(&mut self) {
        let dt = self.rates.control_dt_s();
        if self.in_flight() {
            if let Some(est) = self.estimate_at(self.now_us) {
                let v_up = est.v_i_mps[0];
                if mode::touchdown_sensed(
                    est.r_i_m[0],
                    v_up,
                    self.limits.touchdown_alt_m,
                    self.limits.touchdown_speed_mps,
                ) {
                    self.transition(ModeEvent::TouchdownSensed);
                } else {
                    self.fly(&est, dt);
                }
            }
        }
        let act = if self.engine_on && self.in_flight() {
            Actuators {
                engine_on: true,
                thrust_n: self.output.thrust_n,
                gimbal_y_rad: self.output.gimbal_y_rad,
                gimbal_z_rad: self.output.gimbal_z_rad,
            }
        } else {
            Actuators {
                engine_on: false,
                thrust_n: 0.0,
                gimbal_y_rad: 0.0,
                gimbal_z_rad: 0.0,
            }
        };
        self.send(Body::Actuators(act));
    }

    fn fly(&mut self, est: &Estimate, dt: f64) {
        let t_s = self.now_us as f64 * 1e-6;
        // Past the end of the plan (or without one): the terminal law, with the estimate
        // as the reference so the tracking loop adds nothing.
        // The plan is also over once the vehicle is down at its final height (the landing
        // gate): a vehicle ahead of its plan would otherwise be pulled back up to it.
        let gate_m = self.config.guidance().target_r_i_m[0];
        let past_plan = self.trajectory.end_time_s().is_none_or(|end| t_s >= end)
            || (gate_m > 0.0 && est.r_i_m[0] <= gate_m);
        let reference = match self.trajectory.sample(t_s) {
            Some(node) if !past_plan => node,
            _ => {
                if !self.on_terminal_law {
                    // The plan's attitude integrals belong to its thrust history, not to the
                    // near-vertical thrust of the terminal law.
                    self.law.reset_integrators();
                    self.on_terminal_law = true;
                }
                self.law.reset_tracking();
                let g = self.config.guidance();
                Node {
                    t_s,
                    r_i_m: est.r_i_m,
                    v_i_mps: est.v_i_mps,
                    mass_kg: est.mass_kg,
                    thrust_i_n: crate::control::terminal::terminal_thrust(
                        est.r_i_m,
                        est.v_i_mps,
                        est.mass_kg,
                        self.vehicle.g0_mps2,
                        g.target_r_i_m,
                        g.target_v_i_mps,
                    ),
                }
            }
        };
        let start_s = self.descent_start_us.unwrap_or(self.now_us) as f64 * 1e-6;
        let end_s = self.trajectory.end_time_s().unwrap_or(t_s);
        let tau = if end_s > start_s {
            ((t_s - start_s) / (end_s - start_s)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let atm = crate::atmos::sample(est.r_i_m[0]);
        let speed = vec::norm(est.v_i_mps);
        let input = ControlInput {
            dt_s: dt,
            r_i_m: est.r_i_m,
            v_i_mps: est.v_i_mps,
            q_bi: est.q_bi,
            omega_b_rps: est.omega_b_rps,
            mass_kg: est.mass_kg,
            reference,
            tau,
            qbar_pa: 0.5 * atm.density_kgpm3 * speed * speed,
        };
        self.output = self
            .law
            .step(&input, &self.vehicle, &self.limits, &self.control);
        self.reference = reference;
        self.saturated_s = if self.output.saturated {
            self.saturated_s + dt
        } else {
            0.0
        };
        let v = &self.vehicle;
        let mdot =
            (self.output.thrust_n + v.nozzle_area_m2 * atm.pressure_pa) / (v.isp_s * v.g0_mps2);
        if est.mass_kg > v.dry_mass_kg {
            self.state.burn(-mdot * dt);
        }
    }

    fn mode_group(&mut self) {
        let cp = self.control_period_us();
        let age = self.state.age_us(self.now_us);
        let armed_or_flying = matches!(
            self.mode,
            FlightMode::Armed | FlightMode::Descent | FlightMode::Terminal
        );
        let stale = age.is_none_or(|a| a > self.limits.stale_periods as u64 * cp);
        let lost = age.is_none_or(|a| a > self.limits.lost_periods as u64 * cp);
        let age_detail = age.map_or(u32::MAX, |a| a.min(u32::MAX as u64) as u32);
        let crc = self.rx.counters().crc_errors;
        let burst = crc.wrapping_sub(self.crc_errors_seen);
        self.crc_errors_seen = crc;
        self.raise(
            Fault::CrcBurst,
            burst >= self.limits.crc_burst_errors,
            burst,
        );
        if matches!(self.mode, FlightMode::Safe | FlightMode::Touchdown) {
            // Final modes: flight faults stay latched as they were (the record of why).
            return;
        }
        self.raise(Fault::SensorStale, armed_or_flying && stale, age_detail);
        self.raise(Fault::SensorLost, self.in_flight() && lost, age_detail);
        let rejects = self.state.consecutive_rejects();
        self.raise(
            Fault::SensorInvalid,
            rejects >= self.limits.sensor_invalid_limit,
            rejects,
        );

        let saturated = self.in_flight() && self.saturated_s >= self.limits.saturation_time_s;
        if saturated && !self.faults.has(Fault::ActuatorSaturation) {
            // Response: the reference is out of reach; clear the wound-up integrators and
            // re-plan from the current state at once.
            self.law.reset_integrators();
            if self.mode == FlightMode::Descent {
                self.retry_tick = Some(self.tick + 1);
            }
        }
        self.raise(
            Fault::ActuatorSaturation,
            saturated,
            (self.saturated_s * 1000.0) as u32,
        );

        let mass = self.state.onboard_mass_kg();
        let dry = self.vehicle.dry_mass_kg;
        self.raise(
            Fault::PropellantLow,
            self.in_flight() && mode::propellant_low(mass, dry, self.limits.propellant_reserve_kg),
            mass as u32,
        );
        let exhausted = self.in_flight() && mode::propellant_exhausted(mass, dry);
        self.raise(Fault::PropellantExhausted, exhausted, mass as u32);

        if self.in_flight() && lost {
            self.transition(ModeEvent::FatalFault(Fault::SensorLost));
        } else if exhausted {
            self.transition(ModeEvent::FatalFault(Fault::PropellantExhausted));
        }
        match self.mode {
            FlightMode::Armed if mode::descent_ready(!stale, !self.trajectory.is_empty()) => {
                self.transition(ModeEvent::DescentReady);
            }
            FlightMode::Descent => {
                if let Some(est) = self.estimate_at(self.now_us) {
                    if mode::terminal_reached(est.r_i_m[0], self.limits.terminal_alt_m) {
                        self.transition(ModeEvent::TerminalReached);
                    }
                }
            }
            _ => {}
        }
    }

    fn telemetry_group(&mut self) {
        let est = self.state.estimate().copied();
        let t = Telemetry {
            mode: self.mode,
            faults: self.faults.0,
            guidance_status: self.guidance.last_status,
            guidance_solves: self.guidance.solves,
            guidance_failures: self.guidance.failures,
            guidance_iterations: self.guidance.last_iterations,
            r_ref_i_m: self.reference.r_i_m,
            v_ref_i_mps: self.reference.v_i_mps,
            thrust_ref_i_n: self.reference.thrust_i_n,
            attitude_error_rad: self.output.attitude_error_rad,
            roll_rate_rps: est.map_or(0.0, |e| e.omega_b_rps[0]),
            estimate_age_us: self
                .state
                .age_us(self.now_us)
                .map_or(u32::MAX, |a| a.min(u32::MAX as u64) as u32),
            rate_groups: self.exec.stats(),
            uplink: self.rx.counters(),
            config_hash: self.config_hash,
            mass_est_kg: self.state.onboard_mass_kg(),
            thrust_cmd_n: self.output.thrust_n,
            gimbal_cmd_rad: [self.output.gimbal_y_rad, self.output.gimbal_z_rad],
            sensor_rejects: self.state.total_rejects(),
            guidance_retries: self.guidance.retries,
            schedule_slot: self.output.slot.min(u8::MAX as usize) as u8,
            downlink_dropped: self.downlink_dropped,
            uplink_dropped: self.rx_dropped,
        };
        self.send(Body::Telemetry(t));
    }

    fn guidance_group<C: CycleCounter>(&mut self, cycles: &mut C) {
        self.retry_tick = None;
        if !matches!(self.mode, FlightMode::Armed | FlightMode::Descent) {
            return;
        }
        let latency_us = self.rates.guidance_latency_us;
        let start_us = self.now_us.saturating_add(latency_us);
        let Some(est) = self.estimate_at(start_us) else {
            return;
        };
        let state = PlannerState {
            t_s: start_us as f64 * 1e-6,
            r_i_m: est.r_i_m,
            v_i_mps: est.v_i_mps,
            mass_kg: est.mass_kg,
        };
        let tps = cycles.ticks_per_second();
        let budget_us = if latency_us > 0 {
            latency_us
        } else {
            self.rates.guidance_period_ticks as u64 * BASE_TICK_US
        };
        let budget = budget_us.saturating_mul(tps) / 1_000_000;
        let c0 = cycles.now();
        let report = self
            .planner
            .plan(&state, &mut self.solver, &mut self.candidate);
        let elapsed = cycles.now().wrapping_sub(c0) as u64;
        let late = budget > 0 && elapsed > budget;
        self.guidance.last_iterations = report.iterations;
        self.guidance.last_status = report.status_code;
        self.raise(
            Fault::GuidanceOverrun,
            late,
            elapsed.min(u32::MAX as u64) as u32,
        );
        if report.converged && !late && !self.candidate.is_empty() {
            self.pending.clone_from(&self.candidate);
            self.pending_install_us = Some(start_us);
            self.guidance.solves = self.guidance.solves.saturating_add(1);
            self.guidance.consecutive_failures = 0;
            self.raise(Fault::GuidanceFailure, false, 0);
            self.install_pending();
        } else {
            self.guidance.failures = self.guidance.failures.saturating_add(1);
            self.guidance.consecutive_failures =
                self.guidance.consecutive_failures.saturating_add(1);
            let n = self.guidance.consecutive_failures;
            if n >= self.limits.guidance_failure_limit {
                self.raise(Fault::GuidanceFailure, true, n);
            } else {
                // Retry at the next health period, keeping the previous trajectory.
                self.guidance.retries = self.guidance.retries.saturating_add(1);
                self.retry_tick = Some(self.tick + MODE_PERIOD_TICKS as u64);
            }
        }
    }

    /// The planner (diagnostics and test fault injection).
    pub fn planner_mut(&mut self) -> &mut P {
        &mut self.planner
    }

    /// The configuration in use (compiled-in defaults until a commit).
    pub const fn config(&self) -> &FlightConfig {
        &self.config
    }

    /// `true` once a configuration was validated and applied.
    pub const fn config_valid(&self) -> bool {
        self.config_valid
    }
}

fn due_with_guidance(due: Due) -> Due {
    let mut d = due;
    d.add(Group::Guidance);
    d
}
