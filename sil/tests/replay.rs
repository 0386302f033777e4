//! Bus traces: a recorded flight replays byte for byte into a fresh flight software, and a
//! replay notices a changed downlink byte, changed planner settings and a cut trace
//! (`fsw::replay`, `sil bus replay`). The same traces replay on the flight targets under
//! QEMU (`xtarget/run.sh`, a CI step).

use std::process::Command;

use fsw::replay::{Trace, step_header};
use sil::fly_cmd::{SolverChoice, bus_trace, fly_scenario, load_scenario};
use sil::setup::from_scenario;

/// The default scenario's first 30 s of flight (three guidance calls), with the trace on.
fn recorded() -> (
    Vec<u8>,
    fsw::guidance::GuidanceSettings,
    sil::flight::FlightRecord,
) {
    let sc = load_scenario(None, &["sim.capture=true".into(), "sim.t_max_s=30".into()]).unwrap();
    let record = fly_scenario(&sc, SolverChoice::Embedded).unwrap();
    let settings = from_scenario(&sc).unwrap().guidance;
    let trace = bus_trace(&settings, SolverChoice::Embedded, &record.trace_steps).unwrap();
    (trace, settings, record)
}

#[test]
fn a_recorded_flight_replays_byte_for_byte_and_a_changed_byte_is_found() {
    let (trace, settings, record) = recorded();
    let parsed = Trace::parse(&trace).unwrap();
    assert_eq!(*parsed.settings(), settings);
    let steps: Vec<_> = parsed.steps().map(|s| s.unwrap()).collect();
    assert!(steps.len() > 30_000, "{} steps", steps.len());
    let down: Vec<u8> = steps.iter().flat_map(|s| s.down.iter().copied()).collect();
    let up: usize = steps.iter().map(|s| s.up.len()).sum();
    // The trace holds what the flight software emitted, before the link; the link here is
    // lossless, so the ground received the same bytes.
    assert_eq!(down, record.capture_down);
    assert_eq!(up, record.capture_up.len());
    assert!(
        record.summary.guidance.solves >= 3,
        "{:?}",
        record.summary.guidance
    );

    let sum = sil::busreplay::replay_bytes(&trace, None).unwrap();
    assert_eq!(sum.steps, steps.len() as u64);
    assert_eq!(sum.up_bytes, up as u64);
    assert_eq!(sum.down_bytes, down.len() as u64);
    assert_eq!(
        sum.down_fnv,
        fsw::replay::fnv1a(fsw::replay::FNV1A_OFFSET, &down)
    );
    assert_eq!(sum.last_us, steps.last().unwrap().now_us);

    // One downlink byte changed, in a step after the first guidance call: found at that
    // step and byte, with both values.
    let k = steps.len() * 2 / 3;
    let (idx, step) = steps
        .iter()
        .enumerate()
        .skip(k)
        .find(|(_, s)| s.down.len() > 8)
        .unwrap();
    let at = step.offset + 16 + step.up.len() + 5;
    let mut bad = trace.clone();
    bad[at] ^= 0x40;
    let err = sil::busreplay::replay_bytes(&bad, None)
        .unwrap_err()
        .to_string();
    let want = format!(
        "downlink differs at step {idx} (t = {} us), byte 5",
        step.now_us
    );
    assert!(err.starts_with(&want), "{err}\nwanted {want}");
    // The replay up to just before that step still passes.
    let until = (step.now_us - 1) as f64 * 1e-6;
    let early = sil::busreplay::replay_bytes(&bad, Some(until)).unwrap();
    assert_eq!(early.steps, idx as u64);

    // Other planner settings emit other plans: found at the first plan. (The thrust margin
    // is a construction argument; the node count, for one, would not do: the configuration
    // upload sets it.)
    let other = fsw::guidance::GuidanceSettings {
        thrust_margin: settings.thrust_margin + 0.05,
        ..settings
    };
    let mut changed = bus_trace(&other, SolverChoice::Embedded, &record.trace_steps).unwrap();
    let err = sil::busreplay::replay_bytes(&changed, None)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("downlink differs at step"), "{err}");
    // A trace cut inside a step is refused with the place, after replaying what is whole.
    changed = trace[..trace.len() - 3].to_vec();
    let err = sil::busreplay::replay_bytes(&changed, None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("the trace ends inside the"), "{err}");
    // A step that goes back in time.
    let mut back = trace.clone();
    back.extend_from_slice(&step_header(1, 0, 0));
    let err = sil::busreplay::replay_bytes(&back, None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("goes back in time"), "{err}");
}

#[test]
fn sil_bus_replay_prints_the_summary_line_and_fails_on_a_bad_file() {
    let dir = std::env::temp_dir().join(format!("rlv-sil-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sil = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_sil"))
            .args(args)
            .output()
            .unwrap()
    };
    let out = dir.join("fly");
    let o = sil(&[
        "fly",
        "--set",
        "sim.capture=true",
        "--set",
        "sim.t_max_s=12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let trace = out.join("trace.bin");
    let o = sil(&["bus", "replay", trace.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = String::from_utf8_lossy(&o.stdout).trim().to_string();
    let sum = sil::busreplay::replay_bytes(&std::fs::read(&trace).unwrap(), None).unwrap();
    assert_eq!(line, sum.to_string());
    assert!(
        line.starts_with("replay steps=") && line.contains("down_fnv="),
        "{line}"
    );
    let o = sil(&["bus", "replay", "--json", trace.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["steps"].as_u64(), Some(sum.steps));
    assert_eq!(v["identical"], true);
    // Not a trace: refused, naming the file and the reason.
    let junk = dir.join("junk.bin");
    std::fs::write(&junk, b"not a trace at all").unwrap();
    let o = sil(&["bus", "replay", junk.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("junk.bin") && err.contains("not a bus trace"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A flight flown with Clarabel records that in its header and replays with Clarabel; the
/// same steps under an embedded-solver header differ at the first plan (the two solvers'
/// solutions differ in their last bits).
#[test]
fn a_clarabel_flight_replays_with_clarabel() {
    let sc = load_scenario(None, &["sim.capture=true".into(), "sim.t_max_s=12".into()]).unwrap();
    let record = fly_scenario(&sc, SolverChoice::Clarabel).unwrap();
    let settings = from_scenario(&sc).unwrap().guidance;
    let trace = bus_trace(&settings, SolverChoice::Clarabel, &record.trace_steps).unwrap();
    assert_eq!(
        Trace::parse(&trace).unwrap().solver(),
        fsw::replay::TraceSolver::Clarabel
    );
    let sum = sil::busreplay::replay_bytes(&trace, None).unwrap();
    assert_eq!(sum.down_bytes, record.capture_down.len() as u64);
    let relabelled = bus_trace(&settings, SolverChoice::Embedded, &record.trace_steps).unwrap();
    let err = sil::busreplay::replay_bytes(&relabelled, None)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("downlink differs at step"), "{err}");
}
