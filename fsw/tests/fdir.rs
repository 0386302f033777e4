//! FDIR over the bus: every fault of `docs/fdir.md` is provoked and its response checked,
//! plus command refusals, configuration upload and executive slips seen in telemetry.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::type_complexity
)]

mod common;

use std::cell::Cell;
use std::rc::Rc;

use common::*;
use fsw::FlightSoftware;
use fsw::bus::Body;
use fsw::bus::msg::{Command, Event, FlightMode, Hello, Sensors};
use fsw::cfg::{FlightConfig, ids};
use fsw::exec::{CycleCounter, NullCounter};
use fsw::mode::{Fault, NackReason};
use fsw::solver::ConicSolver;
use fsw::traj::{PlanReport, PlannerState, Trajectory, TrajectoryPlanner};

const Q0: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

fn test_config() -> FlightConfig {
    let mut cfg = FlightConfig::defaults();
    cfg.set(ids::GUIDANCE_RATE_HZ, 0, 1.0).unwrap();
    cfg.set(ids::GUIDANCE_LATENCY_S, 0, 0.1).unwrap();
    cfg.validate().unwrap();
    cfg
}

/// A vehicle "flying" along a straight line (no dynamics: FDIR tests need frames, not
/// physics): altitude 2000 m at t = 0, 50 m/s down.
fn state_at(now_us: u64) -> Sensors {
    let t = now_us as f64 * 1e-6;
    sensors(
        [2000.0 - 50.0 * t, 0.0, 0.0],
        [-50.0, 0.0, 0.0],
        Q0,
        [0.0; 3],
        6000.0,
    )
}

struct Run {
    fsw: Box<Fsw>,
    ground: Ground,
    now_us: u64,
}

impl Run {
    fn configured() -> Self {
        let mut fsw = new_fsw();
        let mut ground = Ground::new();
        let cfg = test_config();
        let ack = ground.upload(&mut fsw, 0, 1, &entries(&cfg)).unwrap();
        assert_eq!(ack.hash, cfg.hash());
        Self {
            fsw,
            ground,
            now_us: 0,
        }
    }

    /// One base tick: optional sensors (from `frame`), step, drain.
    fn tick_with<F: FnMut(u64) -> Option<Sensors>>(&mut self, mut frame: F) {
        self.now_us += 10_000;
        if let Some(s) = frame(self.now_us) {
            let now = self.now_us;
            self.ground.send(&mut self.fsw, now, Body::Sensors(s));
        }
        self.fsw.step(self.now_us, &mut NullCounter);
        self.ground.pump(&mut self.fsw);
    }

    fn ticks(&mut self, n: u32) {
        for _ in 0..n {
            self.tick_with(|t| Some(state_at(t)));
        }
    }

    fn arm_and_descend(&mut self) {
        self.ticks(5);
        let now = self.now_us;
        self.ground
            .command(&mut self.fsw, now, Command::Arm)
            .unwrap();
        for _ in 0..100 {
            self.ticks(1);
            if self.fsw.mode() == FlightMode::Descent {
                return;
            }
        }
        panic!("no descent: {:?}", self.fsw.mode());
    }

    fn fault_events(&self, fault: Fault) -> Vec<bool> {
        self.ground
            .events()
            .iter()
            .filter_map(|e| match e {
                Event::Fault { code, active, .. } if *code == fault as u16 => Some(*active),
                _ => None,
            })
            .collect()
    }
}

#[test]
fn config_missing_refuses_arming() {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    fsw.step(0, &mut NullCounter);
    ground.send(&mut fsw, 0, Body::Sensors(state_at(0)));
    let nack = ground.command(&mut fsw, 10_000, Command::Arm).unwrap_err();
    assert_eq!(nack.reason, NackReason::NoValidConfig as u16);
    assert!(fsw.faults().has(Fault::ConfigMissing));
    assert_eq!(fsw.mode(), FlightMode::Boot);
    // Telemetry shows the fault.
    for k in 2..20 {
        fsw.step(k * 10_000, &mut NullCounter);
    }
    ground.pump(&mut fsw);
    let tm = ground.telemetry();
    assert!(
        !tm.is_empty()
            && tm
                .iter()
                .all(|t| t.faults & (1 << Fault::ConfigMissing as u32) != 0)
    );
}

#[test]
fn config_round_trip_and_invalid_fields_over_the_bus() {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    let mut cfg = test_config();
    cfg.set(ids::KP_PITCH, 3, 1.25).unwrap();
    cfg.set(ids::TARGET_R_I_M, 1, 12.5).unwrap();
    let ack = ground.upload(&mut fsw, 0, 1, &entries(&cfg)).unwrap();
    assert_eq!(ack.hash, cfg.hash());
    assert_eq!(fsw.config(), &cfg);
    assert_eq!(fsw.config_hash(), cfg.hash());
    assert_eq!(fsw.planner_mut().configured, 1);

    // A partial upload (patch over the defaults) with one bad field: refused with its id and
    // index; the configuration in use is unchanged.
    let bad = [
        fsw::bus::msg::ConfigEntry {
            id: ids::ISP_S,
            index: 0,
            value: 300.0,
        },
        fsw::bus::msg::ConfigEntry {
            id: ids::KD_YAW,
            index: 7,
            value: -1.0,
        },
    ];
    let nack = ground.upload(&mut fsw, 10_000, 2, &bad).unwrap_err();
    assert_eq!(
        (nack.reason, nack.field, nack.index),
        (NackReason::ConfigInvalid as u16, ids::KD_YAW, 7)
    );
    assert!(fsw.faults().has(Fault::ConfigInvalid));
    assert_eq!(fsw.config_hash(), cfg.hash());
    // Unknown id, bad index.
    let nack = ground
        .upload(
            &mut fsw,
            20_000,
            3,
            &[fsw::bus::msg::ConfigEntry {
                id: 999,
                index: 0,
                value: 1.0,
            }],
        )
        .unwrap_err();
    assert_eq!(
        (nack.reason, nack.field),
        (NackReason::ConfigInvalid as u16, 999)
    );
    let nack = ground
        .upload(
            &mut fsw,
            30_000,
            4,
            &[fsw::bus::msg::ConfigEntry {
                id: ids::ISP_S,
                index: 1,
                value: 1.0,
            }],
        )
        .unwrap_err();
    assert_eq!((nack.field, nack.index), (ids::ISP_S, 1));
    // Inconsistent pair: latency longer than the guidance period.
    let nack = ground
        .upload(
            &mut fsw,
            40_000,
            5,
            &[
                fsw::bus::msg::ConfigEntry {
                    id: ids::GUIDANCE_RATE_HZ,
                    index: 0,
                    value: 2.0,
                },
                fsw::bus::msg::ConfigEntry {
                    id: ids::GUIDANCE_LATENCY_S,
                    index: 0,
                    value: 0.6,
                },
            ],
        )
        .unwrap_err();
    assert_eq!(nack.field, ids::GUIDANCE_LATENCY_S);
    // A good patch clears the fault.
    let ack = ground
        .upload(
            &mut fsw,
            50_000,
            6,
            &[fsw::bus::msg::ConfigEntry {
                id: ids::ISP_S,
                index: 0,
                value: 300.0,
            }],
        )
        .unwrap();
    let mut expected = FlightConfig::defaults();
    expected.set(ids::ISP_S, 0, 300.0).unwrap();
    assert_eq!(ack.hash, expected.hash());
    assert!(!fsw.faults().has(Fault::ConfigInvalid));
}

#[test]
fn corrupted_or_incomplete_uploads_are_refused() {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    let e = entries(&test_config());
    // Wrong hash.
    let mut chunk_entries = [fsw::bus::msg::ConfigEntry::default(); 16];
    chunk_entries[0] = e[0];
    let chunk = fsw::bus::msg::ConfigChunk {
        set_id: 9,
        chunk: 0,
        chunks: 2,
        count: 1,
        entries: chunk_entries,
    };
    ground.send(&mut fsw, 0, Body::Config(chunk));
    let commit = Command::CommitConfig {
        set_id: 9,
        entries: 1,
        hash: 0,
    };
    let nack = ground.command(&mut fsw, 0, commit).unwrap_err();
    assert_eq!(
        nack.reason,
        NackReason::ConfigIncomplete as u16,
        "chunk 1 of 2 missing"
    );
    let chunk1 = fsw::bus::msg::ConfigChunk {
        chunk: 1,
        count: 0,
        ..chunk
    };
    ground.send(&mut fsw, 0, Body::Config(chunk1));
    let nack = ground.command(&mut fsw, 0, commit).unwrap_err();
    assert_eq!(nack.reason, NackReason::ConfigHashMismatch as u16);
    let bad_chunk = fsw::bus::msg::ConfigChunk { chunk: 5, ..chunk };
    let seq = ground.send(&mut fsw, 0, Body::Config(bad_chunk));
    fsw.step(0, &mut NullCounter);
    let nack = reply_to(&ground.pump(&mut fsw), seq).unwrap_err();
    assert_eq!(nack.reason, NackReason::BadChunk as u16);
    assert_eq!(fsw.mode(), FlightMode::Boot);
}

#[test]
fn commands_refused_when_not_allowed() {
    let mut run = Run::configured();
    run.ticks(3);
    let now = run.now_us;
    run.ground.command(&mut run.fsw, now, Command::Arm).unwrap();
    let nack = run
        .ground
        .command(&mut run.fsw, now, Command::Arm)
        .unwrap_err();
    assert_eq!(nack.reason, NackReason::NotAllowedInMode as u16);
    // No configuration changes once armed.
    let nack = run
        .ground
        .upload(&mut run.fsw, now, 5, &entries(&test_config())[..4])
        .unwrap_err();
    assert_eq!(nack.reason, NackReason::NotAllowedInMode as u16);
    let nack = run
        .ground
        .command(&mut run.fsw, now, Command::SetMode(FlightMode::Touchdown))
        .unwrap_err();
    assert_eq!(nack.reason, NackReason::NotAllowedInMode as u16);
    // Hello is answered.
    let seq = run.ground.send(
        &mut run.fsw,
        now,
        Body::Hello(Hello {
            icd_version: fsw::config::ICD_VERSION,
            node: 0,
        }),
    );
    run.fsw.step(now, &mut NullCounter);
    assert!(
        seq > 0
            && run
                .ground
                .pump(&mut run.fsw)
                .iter()
                .any(|m| matches!(m.body, Body::Hello(h) if h.node == 1))
    );
    run.ground
        .command(&mut run.fsw, now, Command::Abort)
        .unwrap();
    assert_eq!(run.fsw.mode(), FlightMode::Safe);
    let nack = run
        .ground
        .command(&mut run.fsw, now, Command::Arm)
        .unwrap_err();
    assert_eq!(nack.reason, NackReason::NotAllowedInMode as u16);
}

#[test]
fn arming_needs_fresh_state() {
    let mut run = Run::configured();
    let now = run.now_us;
    let nack = run
        .ground
        .command(&mut run.fsw, now, Command::Arm)
        .unwrap_err();
    assert_eq!(nack.reason, NackReason::NoState as u16);
}

#[test]
fn stale_sensors_propagate_then_lose_navigation_to_safe() {
    let mut run = Run::configured();
    run.arm_and_descend();
    run.ticks(50);
    // Dropout: no frames. Stale limit 5 control periods (100 ms), lost limit 100 (2 s).
    for _ in 0..50 {
        run.tick_with(|_| None);
    }
    assert!(run.fsw.faults().has(Fault::SensorStale));
    assert_eq!(
        run.fsw.mode(),
        FlightMode::Descent,
        "dead-reckoning through a brief dropout"
    );
    // Frames come back: the fault clears.
    run.ticks(20);
    assert!(!run.fsw.faults().has(Fault::SensorStale));
    assert_eq!(run.fault_events(Fault::SensorStale), [true, false]);
    // A long dropout: navigation lost, Safe, engine off.
    for _ in 0..250 {
        run.tick_with(|_| None);
    }
    assert!(run.fsw.faults().has(Fault::SensorLost));
    assert_eq!(run.fsw.mode(), FlightMode::Safe);
    let last = run
        .ground
        .received
        .iter()
        .rev()
        .find_map(|m| {
            if let Body::Actuators(a) = m.body {
                Some(a)
            } else {
                None
            }
        })
        .unwrap();
    assert!(!last.engine_on && last.thrust_n == 0.0);
}

#[test]
fn invalid_sensor_frames_raise_the_fault_and_keep_the_last_estimate() {
    let mut run = Run::configured();
    run.arm_and_descend();
    let good_t = run.fsw.estimate().unwrap().t_us;
    for _ in 0..10 {
        run.tick_with(|t| {
            Some(Sensors {
                v_i_mps: [f64::NAN, 0.0, 0.0],
                ..state_at(t)
            })
        });
    }
    assert!(run.fsw.faults().has(Fault::SensorInvalid));
    assert_eq!(run.fsw.estimate().unwrap().t_us, good_t);
    run.ticks(10);
    assert!(!run.fsw.faults().has(Fault::SensorInvalid));
    let tm = run.ground.telemetry();
    assert!(tm.last().unwrap().sensor_rejects >= 10);
}

#[test]
fn crc_error_burst_is_detected_and_clears() {
    let mut run = Run::configured();
    run.ticks(10);
    // Five corrupted frames within one health period (threshold 3).
    for _ in 0..5 {
        let mut buf = [0u8; fsw::config::MAX_FRAME_BYTES];
        let n = run
            .ground
            .tx
            .send(run.now_us, Body::Sensors(state_at(run.now_us)), &mut buf)
            .unwrap();
        buf[3] ^= 0x40;
        if buf[3] == 0 {
            buf[3] = 1;
        }
        run.fsw.receive(&buf[..n]);
    }
    run.ticks(10);
    assert_eq!(run.fault_events(Fault::CrcBurst), [true]);
    run.ticks(10);
    assert_eq!(run.fault_events(Fault::CrcBurst), [true, false]);
    let tm = run.ground.telemetry();
    assert!(tm.last().unwrap().uplink.crc_errors >= 4);
}

#[test]
fn guidance_failures_keep_the_trajectory_retry_and_count() {
    let mut run = Run::configured();
    run.arm_and_descend();
    run.ticks(120);
    let before = run.fsw.trajectory().clone();
    let solves = run.fsw.guidance_counters().solves;
    run.fsw.planner_mut().fail_next = 5;
    run.ticks(400);
    let g = run.fsw.guidance_counters();
    assert_eq!(g.failures, 5);
    assert!(g.retries >= 2, "{g:?}");
    assert_eq!(run.fault_events(Fault::GuidanceFailure), [true, false]);
    assert!(g.solves > solves, "recovered after the failures");
    assert_ne!(
        run.fsw.trajectory(),
        &before,
        "a later good solve was installed"
    );
    assert_eq!(run.fsw.mode(), FlightMode::Descent);
    // While failing, the previous trajectory was kept.
    let mut run = Run::configured();
    run.arm_and_descend();
    run.ticks(5);
    let before = run.fsw.trajectory().clone();
    run.fsw.planner_mut().fail_next = u32::MAX;
    run.ticks(300);
    assert_eq!(run.fsw.trajectory(), &before);
    assert!(run.fsw.faults().has(Fault::GuidanceFailure));
}

/// A cycle counter fed by the test; the planner below advances it.
struct SharedCounter(Rc<Cell<u32>>);

impl CycleCounter for SharedCounter {
    fn now(&mut self) -> u32 {
        let v = self.0.get();
        self.0.set(v.wrapping_add(10)); // every read costs 10 µs
        v
    }
    fn ticks_per_second(&self) -> u64 {
        1_000_000
    }
}

struct SlowPlanner {
    inner: StraightLinePlanner,
    clock: Rc<Cell<u32>>,
    cost_us: Rc<Cell<u32>>,
}

impl TrajectoryPlanner for SlowPlanner {
    fn plan<S: ConicSolver>(
        &mut self,
        s: &PlannerState,
        solver: &mut S,
        out: &mut Trajectory,
    ) -> PlanReport {
        self.clock
            .set(self.clock.get().wrapping_add(self.cost_us.get()));
        self.inner.plan(s, solver, out)
    }
}

#[test]
fn guidance_overrun_discards_the_late_solve_and_slips_are_counted() {
    let clock = Rc::new(Cell::new(0u32));
    let cost = Rc::new(Cell::new(1_000u32));
    let planner = SlowPlanner {
        inner: StraightLinePlanner::new(),
        clock: clock.clone(),
        cost_us: cost.clone(),
    };
    let mut fsw: Box<FlightSoftware<SlowPlanner, NoSolver>> =
        Box::new(FlightSoftware::new(planner, NoSolver));
    let mut counter = SharedCounter(clock.clone());
    let mut tx = fsw::bus::Transmitter::new();
    let mut send = |fsw: &mut FlightSoftware<SlowPlanner, NoSolver>, t: u64, body: Body| {
        let mut buf = [0u8; fsw::config::MAX_FRAME_BYTES];
        let n = tx.send(t, body, &mut buf).unwrap();
        fsw.receive(&buf[..n]);
    };
    // Upload the test configuration (latency 0.1 s, guidance 1 Hz).
    let cfg = test_config();
    let e = entries(&cfg);
    for (k, part) in e.chunks(16).enumerate() {
        let mut entries = [fsw::bus::msg::ConfigEntry::default(); 16];
        entries[..part.len()].copy_from_slice(part);
        let chunks = e.len().div_ceil(16) as u16;
        send(
            &mut fsw,
            0,
            Body::Config(fsw::bus::msg::ConfigChunk {
                set_id: 1,
                chunk: k as u16,
                chunks,
                count: part.len() as u8,
                entries,
            }),
        );
        fsw.step(0, &mut counter);
    }
    send(
        &mut fsw,
        0,
        Body::Command(Command::CommitConfig {
            set_id: 1,
            entries: e.len() as u16,
            hash: fsw::cfg::upload_hash(e.iter()),
        }),
    );
    let mut now = 0;
    let mut sink = [0u8; 8192];
    let mut tick =
        |fsw: &mut FlightSoftware<SlowPlanner, NoSolver>,
         counter: &mut SharedCounter,
         now: &mut u64,
         send: &mut dyn FnMut(&mut FlightSoftware<SlowPlanner, NoSolver>, u64, Body)| {
            *now += 10_000;
            send(fsw, *now, Body::Sensors(state_at(*now)));
            fsw.step(*now, counter);
            while fsw.drain_downlink(&mut sink) > 0 {}
        };
    for _ in 0..5 {
        tick(&mut fsw, &mut counter, &mut now, &mut send);
    }
    send(&mut fsw, now, Body::Command(Command::Arm));
    for _ in 0..50 {
        tick(&mut fsw, &mut counter, &mut now, &mut send);
    }
    assert_eq!(fsw.mode(), FlightMode::Descent);
    let solves = fsw.guidance_counters().solves;
    // Now each solve costs 150 ms > the 100 ms latency budget: discarded, counted.
    cost.set(150_000);
    for _ in 0..250 {
        tick(&mut fsw, &mut counter, &mut now, &mut send);
    }
    let g = fsw.guidance_counters();
    assert_eq!(g.solves, solves);
    assert!(g.failures >= 2, "{g:?}");
    assert!(fsw.faults().has(Fault::GuidanceOverrun));
    // The 150 ms guidance run overran its own group? No (period 1 s) – but the tick it ran
    // in overran the control period: the executive sees the next calls arrive on time here,
    // so slips come only from the group's own period.
    let stats = fsw.rate_group_stats();
    assert!(stats[3].max_ticks >= 150_000);
    assert_eq!(stats[3].slips, 0);
    // A 2.5 s solve overruns the guidance period itself (1 s): two slips per run.
    cost.set(2_500_000);
    for _ in 0..100 {
        tick(&mut fsw, &mut counter, &mut now, &mut send);
    }
    assert!(fsw.rate_group_stats()[3].slips >= 2);
    assert_eq!(fsw.rate_group_stats()[0].slips, 0);
}

#[test]
fn actuator_saturation_beyond_the_time_limit() {
    let mut run = Run::configured();
    run.arm_and_descend();
    // The vehicle stays tilted 30° (a stuck attitude the gimbal cannot correct).
    let tilt = 0.5 * 30f64.to_radians();
    for _ in 0..400 {
        run.tick_with(|t| {
            Some(Sensors {
                q_bi: [0.0, tilt.sin(), 0.0, tilt.cos()],
                ..state_at(t)
            })
        });
    }
    assert!(run.fsw.faults().has(Fault::ActuatorSaturation));
    assert_eq!(run.fault_events(Fault::ActuatorSaturation), [true]);
    let tm = run.ground.telemetry();
    let last = tm.last().unwrap();
    assert!(
        (last.gimbal_cmd_rad[0].abs() - 10f64.to_radians()).abs() < 1e-9,
        "saturated at the limit"
    );
    run.ticks(100);
    assert_eq!(run.fault_events(Fault::ActuatorSaturation), [true, false]);
}

#[test]
fn propellant_reserve_and_exhaustion() {
    let mut run = Run::configured();
    run.arm_and_descend();
    // Dry mass 2750 kg, reserve 200 kg.
    for _ in 0..20 {
        run.tick_with(|t| {
            Some(Sensors {
                mass_kg: Some(2900.0),
                ..state_at(t)
            })
        });
    }
    assert!(run.fsw.faults().has(Fault::PropellantLow));
    assert_eq!(run.fsw.mode(), FlightMode::Descent);
    for _ in 0..20 {
        run.tick_with(|t| {
            Some(Sensors {
                mass_kg: Some(2750.0),
                ..state_at(t)
            })
        });
    }
    assert!(run.fsw.faults().has(Fault::PropellantExhausted));
    assert_eq!(run.fsw.mode(), FlightMode::Safe);
}

#[test]
fn terminal_then_touchdown_cuts_the_engine() {
    let mut run = Run::configured();
    run.arm_and_descend();
    // Jump the state to 400 m: Terminal (below 500 m), then to the ground at 4 m/s down.
    for _ in 0..20 {
        run.tick_with(|t| {
            Some(sensors(
                [400.0, 0.0, 0.0],
                [-20.0, 0.0, 0.0],
                Q0,
                [0.0; 3],
                5000.0 - t as f64 * 1e-9,
            ))
        });
    }
    assert_eq!(run.fsw.mode(), FlightMode::Terminal);
    // 0.3 m up and still sinking at 4 m/s: not down yet (an altitude reading low must not
    // cut the engine above the pad).
    run.tick_with(|_| {
        Some(sensors(
            [0.3, 0.0, 0.0],
            [-4.0, 0.0, 0.0],
            Q0,
            [0.0; 3],
            5000.0,
        ))
    });
    run.ticks(0);
    for _ in 0..2 {
        run.tick_with(|_| None);
    }
    assert_eq!(run.fsw.mode(), FlightMode::Terminal);
    // On the legs: stopped within the touchdown band.
    run.tick_with(|_| {
        Some(sensors(
            [0.3, 0.0, 0.0],
            [-0.2, 0.0, 0.0],
            Q0,
            [0.0; 3],
            5000.0,
        ))
    });
    run.ticks(0);
    for _ in 0..2 {
        run.tick_with(|_| None);
    }
    assert_eq!(run.fsw.mode(), FlightMode::Touchdown);
    let last = run
        .ground
        .received
        .iter()
        .rev()
        .find_map(|m| {
            if let Body::Actuators(a) = m.body {
                Some(a)
            } else {
                None
            }
        })
        .unwrap();
    assert!(!last.engine_on);
}

/// A counter whose every read costs `per_read` µs: each group run then lasts `per_read`.
struct CostlyCounter {
    t: u32,
    per_read: u32,
}

impl CycleCounter for CostlyCounter {
    fn now(&mut self) -> u32 {
        self.t = self.t.wrapping_add(self.per_read);
        self.t
    }
    fn ticks_per_second(&self) -> u64 {
        1_000_000
    }
}

#[test]
fn control_overrun_is_counted_as_slips_in_telemetry() {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    ground
        .upload(&mut fsw, 0, 1, &entries(&test_config()))
        .unwrap();
    // 30 ms per run: the control group (20 ms period) slips once per run; mode and
    // telemetry (100 ms) do not.
    let mut counter = CostlyCounter {
        t: 0,
        per_read: 30_000,
    };
    for k in 1..=200u64 {
        fsw.step(k * 10_000, &mut counter);
        ground.pump(&mut fsw);
    }
    let t = *ground.telemetry().last().unwrap();
    let [control, mode, telemetry, _] = t.rate_groups;
    // Every run but the first (made during the upload, with a null counter) slipped.
    assert!(
        control.runs >= 95 && control.slips == control.runs - 1,
        "{control:?}"
    );
    assert_eq!(t.downlink_dropped, 0);
    assert_eq!(control.max_ticks, 30_000);
    assert_eq!((mode.slips, telemetry.slips), (0, 0));
}

#[test]
fn every_parameter_out_of_range_is_refused_over_the_bus_with_its_id() {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    for (k, p) in fsw::cfg::PARAMS.iter().enumerate() {
        let index = p.len - 1;
        let value = p.max + 1.0 + p.max.abs();
        let entry = fsw::bus::msg::ConfigEntry {
            id: p.id,
            index,
            value,
        };
        let nack = ground
            .upload(&mut fsw, 0, k as u16 + 1, &[entry])
            .unwrap_err();
        assert_eq!(
            (nack.reason, nack.field, nack.index),
            (NackReason::ConfigInvalid as u16, p.id, index),
            "{}",
            p.name
        );
    }
    assert_eq!(fsw.mode(), FlightMode::Boot);
    assert!(!fsw.config_valid());
}
