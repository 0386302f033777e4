//! Test harness shared by the `fsw` integration tests: a ground station speaking the bus,
//! a simple but real planner (constant-acceleration descent) and a solver that must not be
//! called by it.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fsw::FlightSoftware;
use fsw::bus::msg::{Ack, Command, ConfigChunk, ConfigEntry, Event, Nack, Sensors, Telemetry};
use fsw::bus::{Body, Message, Receiver, Transmitter};
use fsw::cfg::{FlightConfig, upload_hash};
use fsw::config::{CONFIG_ENTRIES_PER_CHUNK, MAX_FRAME_BYTES};
use fsw::solver::{ConicProblem, ConicSolver, ProblemError, SolveInfo};
use fsw::traj::{Node, PlanReport, PlannerState, Trajectory, TrajectoryPlanner};

/// A solver the test planner never needs (it plans in closed form).
pub struct NoSolver;

impl ConicSolver for NoSolver {
    fn solve(
        &mut self,
        _: &ConicProblem<'_>,
        _: &mut [f64],
        _: &mut [f64],
        _: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        Err(ProblemError::NotUpperTriangular)
    }
}

/// Constant-acceleration descent: reaches the target altitude and the target velocity
/// together (tf from the vertical channel), thrust = m (a - g), drag neglected. Can be told
/// to fail the next `fail_next` calls.
pub struct StraightLinePlanner {
    pub target_r_i_m: [f64; 3],
    pub target_v_i_mps: [f64; 3],
    pub g0: f64,
    pub isp_s: f64,
    pub nodes: usize,
    pub fail_next: u32,
    pub calls: u32,
    pub configured: u32,
}

impl StraightLinePlanner {
    pub fn new() -> Self {
        Self {
            target_r_i_m: [0.0; 3],
            target_v_i_mps: [-5.0, 0.0, 0.0],
            g0: 9.81,
            isp_s: 282.0,
            nodes: 20,
            fail_next: 0,
            calls: 0,
            configured: 0,
        }
    }
}

impl TrajectoryPlanner for StraightLinePlanner {
    fn configure(&mut self, c: &fsw::cfg::GuidanceConfig) -> Result<(), u16> {
        self.target_r_i_m = c.target_r_i_m;
        self.target_v_i_mps = c.target_v_i_mps;
        self.g0 = c.g0_mps2;
        self.isp_s = c.isp_s;
        self.nodes = c.nodes;
        self.configured += 1;
        Ok(())
    }

    fn plan<S: ConicSolver>(
        &mut self,
        s: &PlannerState,
        _: &mut S,
        out: &mut Trajectory,
    ) -> PlanReport {
        self.calls += 1;
        let fail = PlanReport {
            converged: false,
            iterations: 1,
            solver_iterations: 0,
            tf_s: 0.0,
            final_mass_kg: 0.0,
            max_virtual_control: 0.0,
            status_code: 2,
        };
        if self.fail_next > 0 {
            self.fail_next -= 1;
            return fail;
        }
        let (r0, v0, rf, vf) = (s.r_i_m, s.v_i_mps, self.target_r_i_m, self.target_v_i_mps);
        let denom = v0[0] + vf[0];
        if denom >= 0.0 || denom.is_nan() || r0[0] <= rf[0] {
            return fail;
        }
        let tf = 2.0 * (rf[0] - r0[0]) / denom;
        // Horizontal: reach rf and vf with a linear-in-time acceleration a(t) = a0 + a1 t.
        let mut a0 = [0.0; 3];
        let mut a1 = [0.0; 3];
        a0[0] = (vf[0] - v0[0]) / tf;
        for k in 1..3 {
            let dr = rf[k] - r0[k] - v0[k] * tf;
            let dv = vf[k] - v0[k];
            // dv = a0 tf + a1 tf²/2 ; dr = a0 tf²/2 + a1 tf³/6
            a1[k] = (dv * tf / 2.0 - dr) * 12.0 / (tf * tf * tf);
            a0[k] = (dv - a1[k] * tf * tf / 2.0) / tf;
        }
        out.clear();
        let n = self.nodes.max(2);
        let mut mass = s.mass_kg;
        let c_eff = self.isp_s * self.g0;
        for i in 0..n {
            let t = tf * i as f64 / (n - 1) as f64;
            let mut r = [0.0; 3];
            let mut v = [0.0; 3];
            let mut a = [0.0; 3];
            for k in 0..3 {
                r[k] = r0[k] + v0[k] * t + a0[k] * t * t / 2.0 + a1[k] * t * t * t / 6.0;
                v[k] = v0[k] + a0[k] * t + a1[k] * t * t / 2.0;
                a[k] = a0[k] + a1[k] * t;
            }
            let thrust = [mass * (a[0] + self.g0), mass * a[1], mass * a[2]];
            if out
                .push(Node {
                    t_s: s.t_s + t,
                    r_i_m: r,
                    v_i_mps: v,
                    mass_kg: mass,
                    thrust_i_n: thrust,
                })
                .is_err()
            {
                return fail;
            }
            // Mass at the next node (thrust held over the interval, vacuum Isp).
            let mag =
                (thrust[0] * thrust[0] + thrust[1] * thrust[1] + thrust[2] * thrust[2]).sqrt();
            mass -= mag / c_eff * tf / (n - 1) as f64;
        }
        PlanReport {
            converged: true,
            iterations: 1,
            solver_iterations: 0,
            tf_s: tf,
            final_mass_kg: s.mass_kg,
            max_virtual_control: 0.0,
            status_code: 0,
        }
    }
}

pub type Fsw = FlightSoftware<StraightLinePlanner, NoSolver>;

pub fn new_fsw() -> Box<Fsw> {
    Box::new(FlightSoftware::new(StraightLinePlanner::new(), NoSolver))
}

/// The ground side of the bus.
pub struct Ground {
    pub tx: Transmitter,
    pub rx: Receiver,
    pub received: Vec<Message>,
}

impl Ground {
    pub fn new() -> Self {
        Self {
            tx: Transmitter::new(),
            rx: Receiver::new(),
            received: Vec::new(),
        }
    }

    pub fn send(&mut self, fsw: &mut Fsw, time_us: u64, body: Body) -> u32 {
        let seq = self.tx.next_seq();
        let mut buf = [0u8; MAX_FRAME_BYTES];
        let n = self.tx.send(time_us, body, &mut buf).unwrap();
        fsw.receive(&buf[..n]);
        seq
    }

    /// Drains the downlink and decodes it; returns the new messages.
    pub fn pump(&mut self, fsw: &mut Fsw) -> Vec<Message> {
        let mut buf = [0u8; 1024];
        let mut new = Vec::new();
        loop {
            let n = fsw.drain_downlink(&mut buf);
            if n == 0 {
                break;
            }
            self.rx
                .feed(&buf[..n], |m| new.push(m.expect("downlink frame decodes")));
        }
        self.received.extend(new.iter().copied());
        new
    }

    /// Uploads `entries` as set `set_id` and commits; runs the FSW at `now_us`; returns the
    /// Ack or Nack of the commit.
    pub fn upload(
        &mut self,
        fsw: &mut Fsw,
        now_us: u64,
        set_id: u16,
        entries: &[ConfigEntry],
    ) -> Result<Ack, Nack> {
        let chunks = entries.len().div_ceil(CONFIG_ENTRIES_PER_CHUNK).max(1);
        for (k, part) in entries.chunks(CONFIG_ENTRIES_PER_CHUNK).enumerate() {
            let mut e = [ConfigEntry::default(); CONFIG_ENTRIES_PER_CHUNK];
            e[..part.len()].copy_from_slice(part);
            let chunk = ConfigChunk {
                set_id,
                chunk: k as u16,
                chunks: chunks as u16,
                count: part.len() as u8,
                entries: e,
            };
            self.send(fsw, now_us, Body::Config(chunk));
            // The receive queue holds 16 messages: step between chunks.
            fsw.step(now_us, &mut fsw::exec::NullCounter);
            self.pump(fsw);
        }
        let hash = upload_hash(entries.iter());
        let seq = self.send(
            fsw,
            now_us,
            Body::Command(Command::CommitConfig {
                set_id,
                entries: entries.len() as u16,
                hash,
            }),
        );
        fsw.step(now_us, &mut fsw::exec::NullCounter);
        reply_to(&self.pump(fsw), seq)
    }

    pub fn command(&mut self, fsw: &mut Fsw, now_us: u64, cmd: Command) -> Result<Ack, Nack> {
        let seq = self.send(fsw, now_us, Body::Command(cmd));
        fsw.step(now_us, &mut fsw::exec::NullCounter);
        reply_to(&self.pump(fsw), seq)
    }

    pub fn telemetry(&self) -> Vec<Telemetry> {
        self.received
            .iter()
            .filter_map(|m| {
                if let Body::Telemetry(t) = m.body {
                    Some(t)
                } else {
                    None
                }
            })
            .collect()
    }

    pub fn events(&self) -> Vec<Event> {
        self.received
            .iter()
            .filter_map(|m| {
                if let Body::Event(e) = m.body {
                    Some(e)
                } else {
                    None
                }
            })
            .collect()
    }
}

pub fn reply_to(messages: &[Message], seq: u32) -> Result<Ack, Nack> {
    for m in messages {
        match m.body {
            Body::Ack(a) if a.ack_seq == seq => return Ok(a),
            Body::Nack(n) if n.nack_seq == seq => return Err(n),
            _ => {}
        }
    }
    panic!("no reply to seq {seq} in {messages:?}");
}

pub fn entries(cfg: &FlightConfig) -> Vec<ConfigEntry> {
    cfg.entries()
        .map(|(id, index, value)| ConfigEntry { id, index, value })
        .collect()
}

pub fn sensors(r: [f64; 3], v: [f64; 3], q: [f64; 4], w: [f64; 3], m: f64) -> Sensors {
    Sensors {
        r_i_m: r,
        v_i_mps: v,
        q_bi: q,
        omega_b_rps: w,
        mass_kg: Some(m),
        p_amb_pa: fsw::atmos::sample(r[0]).pressure_pa,
    }
}
