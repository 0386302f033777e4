//! The whole flight software in closed loop over the bus against an in-test rigid-body
//! model: double-integrator attitude dynamics driven by the TVC moment of Eq. (4) (with a
//! 50 ms gimbal lag and a constant disturbance torque), point-mass translation under thrust
//! and gravity, and mass depletion. Guidance is the test's constant-acceleration planner.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::type_complexity
)]

mod common;

use common::*;
use fsw::bus::Body;
use fsw::bus::msg::{Command, Event, FlightMode};
use fsw::cfg::{FlightConfig, ids};
use fsw::exec::NullCounter;
use fsw::state::{dcm_bi, propagate_attitude};

struct Plant {
    r: [f64; 3],
    v: [f64; 3],
    q: [f64; 4],
    w: [f64; 3],
    m: f64,
    beta: [f64; 2],
    engine_on: bool,
    thrust_n: f64,
    beta_cmd: [f64; 2],
    /// Delivered / commanded thrust (an engine dispersion).
    thrust_factor: f64,
    /// Velocity at ground contact; the vehicle then rests on its legs (held at the ground,
    /// at rest), so the flight software can sense the touchdown.
    contact_v: Option<[f64; 3]>,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl Plant {
    fn step(&mut self, dt: f64, vehicle: &fsw::cfg::VehicleConfig, disturbance_nm: [f64; 3]) {
        let tau = 0.05;
        for k in 0..2 {
            self.beta[k] += (self.beta_cmd[k] - self.beta[k]) * dt / tau;
        }
        let t = if self.engine_on {
            self.thrust_n * self.thrust_factor
        } else {
            0.0
        };
        let (by, bz) = (self.beta[0], self.beta[1]);
        let f_b = [
            t * by.cos() * bz.cos(),
            t * by.cos() * bz.sin(),
            -t * by.sin(),
        ];
        let a_bi = dcm_bi(self.q);
        let mut f_i = [0.0; 3];
        for i in 0..3 {
            f_i[i] = a_bi[0][i] * f_b[0] + a_bi[1][i] * f_b[1] + a_bi[2][i] * f_b[2];
        }
        let lever = [vehicle.x_pvp_m - vehicle.x_cg_m(self.m), 0.0, 0.0];
        let m_b = cross(lever, f_b);
        let j = vehicle.inertia_kgm2(self.m);
        let jw = [j[0] * self.w[0], j[1] * self.w[1], j[2] * self.w[2]];
        let gyro = cross(self.w, jw);
        let wdot: Vec<f64> = (0..3)
            .map(|k| (m_b[k] + disturbance_nm[k] - gyro[k]) / j[k])
            .collect();
        self.q = propagate_attitude(self.q, self.w, dt);
        for k in 0..3 {
            self.w[k] += wdot[k] * dt;
            self.r[k] += self.v[k] * dt;
            self.v[k] += (f_i[k] / self.m + if k == 0 { -vehicle.g0_mps2 } else { 0.0 }) * dt;
        }
        self.m -= t / (vehicle.isp_s * vehicle.g0_mps2) * dt;
        if self.r[0] <= 0.0 {
            self.contact_v.get_or_insert(self.v);
            self.r[0] = 0.0;
            self.v = [0.0; 3];
            self.w = [0.0; 3];
        }
    }
}

/// What one closed-loop flight produced.
struct Flight {
    modes: Vec<FlightMode>,
    worst_error_deg: f64,
    horizontal_miss_m: f64,
    v_td: [f64; 3],
    solves: u32,
    failures: u32,
    engine_on_after: bool,
    downlink: Vec<u8>,
    final_mode: FlightMode,
}

fn fly(tracking: bool, thrust_factor: f64) -> Flight {
    let mut fsw = new_fsw();
    let mut ground = Ground::new();
    let mut cfg = FlightConfig::defaults();
    cfg.set(ids::GUIDANCE_RATE_HZ, 0, 0.5).unwrap();
    cfg.set(ids::GUIDANCE_LATENCY_S, 0, 0.2).unwrap();
    cfg.set(ids::TRACKING_ENABLED, 0, if tracking { 1.0 } else { 0.0 })
        .unwrap();
    cfg.validate().unwrap();
    let vehicle = cfg.vehicle();
    let ack = ground
        .upload(&mut fsw, 0, 7, &entries(&cfg))
        .expect("config accepted");
    assert_eq!(ack.hash, cfg.hash());
    assert_eq!(fsw.mode(), FlightMode::Configured);

    // Start tilted 3° about body y from vertical, with a body rate, 3 km up.
    let half = 0.5 * 3f64.to_radians();
    let mut plant = Plant {
        r: [3000.0, 200.0, -100.0],
        v: [-80.0, 10.0, 5.0],
        q: [0.0, half.sin(), 0.0, half.cos()],
        w: [0.02, 0.01, -0.01],
        m: 8000.0,
        beta: [0.0; 2],
        engine_on: false,
        thrust_n: 0.0,
        beta_cmd: [0.0; 2],
        thrust_factor,
        contact_v: None,
    };
    let disturbance = [0.0, 300.0, -200.0];
    let dt_plant = 0.001;
    let mut now_us: u64 = 1_000_000;
    let mut armed = false;
    let mut descent_at = None;
    let mut worst_error_deg: f64 = 0.0;
    let mut touchdown = None;
    let mut contact_at: Option<u64> = None;
    let mut downlink = Vec::new();
    let mut buf = [0u8; 1024];
    for _tick in 0..20_000u32 {
        // Sensors at 50 Hz, then the FSW tick, then the actuators.
        if (now_us / 10_000) % 2 == 0 {
            let s = sensors(plant.r, plant.v, plant.q, plant.w, plant.m);
            ground.send(&mut fsw, now_us, Body::Sensors(s));
        }
        fsw.step(now_us, &mut NullCounter);
        let mut msgs = Vec::new();
        loop {
            let n = fsw.drain_downlink(&mut buf);
            if n == 0 {
                break;
            }
            downlink.extend_from_slice(&buf[..n]);
            ground
                .rx
                .feed(&buf[..n], |m| msgs.push(m.expect("downlink decodes")));
        }
        ground.received.extend(msgs.iter().copied());
        for msg in msgs {
            match msg.body {
                Body::Actuators(a) => {
                    plant.engine_on = a.engine_on;
                    plant.thrust_n = a.thrust_n;
                    plant.beta_cmd = [a.gimbal_y_rad, a.gimbal_z_rad];
                    assert!(a.gimbal_y_rad.abs() <= 10f64.to_radians() + 1e-12);
                    assert!(a.gimbal_z_rad.abs() <= 10f64.to_radians() + 1e-12);
                }
                Body::Telemetry(t) => {
                    if let Some(t0) = descent_at {
                        if t.mode == FlightMode::Descent && now_us > t0 + 5_000_000 {
                            for e in t.attitude_error_rad {
                                worst_error_deg = worst_error_deg.max(e.abs().to_degrees());
                            }
                        }
                    }
                }
                Body::Event(Event::ModeChange {
                    to: FlightMode::Descent,
                    ..
                }) => descent_at = Some(now_us),
                Body::Event(Event::ModeChange {
                    to: FlightMode::Touchdown,
                    ..
                }) => touchdown = Some(now_us),
                _ => {}
            }
        }
        if !armed && now_us >= 1_100_000 {
            ground
                .command(&mut fsw, now_us, Command::Arm)
                .expect("arm accepted");
            armed = true;
        }
        if plant.contact_v.is_some() && contact_at.is_none() {
            contact_at = Some(now_us);
        }
        // Until the touchdown is sensed, or 2 s on the ground without it.
        if touchdown.is_some() || contact_at.is_some_and(|t| now_us > t + 2_000_000) {
            break;
        }
        if std::env::var("CL_TRACE").is_ok() && now_us % 2_000_000 == 0 {
            eprintln!(
                "t {:.1} mode {:?} r {:?} v {:?} m {:.0} T {:.0}",
                now_us as f64 * 1e-6,
                fsw.mode(),
                plant.r,
                plant.v,
                plant.m,
                plant.thrust_n
            );
        }
        for _ in 0..10 {
            plant.step(dt_plant, &vehicle, disturbance);
        }
        now_us += 10_000;
    }
    let modes = ground
        .events()
        .iter()
        .filter_map(|e| {
            if let Event::ModeChange { to, .. } = e {
                Some(*to)
            } else {
                None
            }
        })
        .collect();
    let g = fsw.guidance_counters();
    Flight {
        modes,
        worst_error_deg,
        horizontal_miss_m: plant.r[1].hypot(plant.r[2]),
        v_td: plant.contact_v.unwrap_or(plant.v),
        solves: g.solves,
        failures: g.failures,
        engine_on_after: plant.engine_on,
        downlink,
        final_mode: fsw.mode(),
    }
}

/// Stated requirement: after a 5 s transient in Descent, both attitude errors stay below 1°;
/// touchdown within 5 m of the pad, within 2 m/s of -5 m/s vertical and 1 m/s horizontal.
#[test]
fn closed_loop_over_the_bus_holds_attitude_and_lands() {
    let f = fly(true, 1.0);
    eprintln!(
        "worst attitude error {:.3} deg, miss {:.2} m, v {:?}, solves {}",
        f.worst_error_deg, f.horizontal_miss_m, f.v_td, f.solves
    );
    assert_eq!(
        f.modes,
        [
            FlightMode::Configured,
            FlightMode::Armed,
            FlightMode::Descent,
            FlightMode::Terminal,
            FlightMode::Touchdown
        ]
    );
    assert!(
        f.worst_error_deg < 1.0,
        "attitude error {} deg",
        f.worst_error_deg
    );
    assert!(f.horizontal_miss_m < 5.0, "miss {} m", f.horizontal_miss_m);
    assert!(
        (f.v_td[0] + 5.0).abs() < 2.0 && f.v_td[1].hypot(f.v_td[2]) < 1.0,
        "v {:?}",
        f.v_td
    );
    assert!(f.solves > 10 && f.failures == 0);
    assert!(!f.engine_on_after, "engine commanded off at touchdown");
    assert_eq!(f.final_mode, FlightMode::Touchdown);
}

/// Same inputs, same bytes: the whole downlink of two flights is identical.
#[test]
fn closed_loop_is_deterministic() {
    let (a, b) = (fly(true, 1.0), fly(true, 1.0));
    assert!(!a.downlink.is_empty());
    assert!(
        a.downlink == b.downlink,
        "downlink differs between identical runs"
    );
}

/// With a 4 % thrust shortfall the open-loop "paper mode" (re-planning every 2 s above the
/// terminal altitude, open loop below it) lands hard and off target (measured: 16.5 m,
/// 21.5 m/s off), the tracking loop meets the landing criteria (0.2 m, 0.4 m/s).
#[test]
fn tracking_loop_beats_paper_mode_under_a_thrust_dispersion() {
    let paper = fly(false, 0.96);
    let tracked = fly(true, 0.96);
    let err =
        |f: &Flight| ((f.v_td[0] + 5.0).powi(2) + f.v_td[1].powi(2) + f.v_td[2].powi(2)).sqrt();
    eprintln!(
        "paper: miss {:.2} m, dv {:.2} m/s, modes {:?}; tracking: miss {:.2} m, dv {:.2} m/s, v {:?}",
        paper.horizontal_miss_m,
        err(&paper),
        paper.modes,
        tracked.horizontal_miss_m,
        err(&tracked),
        tracked.v_td
    );
    assert!(err(&tracked) < 2.0 && tracked.horizontal_miss_m < 5.0);
    assert!(
        err(&paper) > 5.0 && paper.horizontal_miss_m > 5.0,
        "paper mode unexpectedly good"
    );
}
