//! `sil bus replay`: feed a recorded bus trace (`sil fly --set sim.capture=true` writes
//! `trace.bin`) to a fresh flight software and check that it emits the recorded downlink,
//! byte for byte (`fsw::replay`). It tells whether a change to the flight code changed what
//! it sends, and it is the host half of the cross-target check (`docs/xtarget.md`): the
//! same trace replayed on `thumbv7em` and `riscv32imac` under QEMU must give the same
//! summary line.

use std::path::Path;

use fsw::FlightSoftware;
use fsw::exec::NullCounter;
use fsw::guidance::scvx::Scvx;
use fsw::replay::{ReplaySummary, Trace, TraceSolver, replay};
use fsw::solver::{ClarabelSolver, ConicSolver};

use crate::fly_cmd::EmbeddedSolver;

/// Replays the trace in `bytes` up to `until_s` (all of it when `None`).
pub fn replay_bytes(bytes: &[u8], until_s: Option<f64>) -> anyhow::Result<ReplaySummary> {
    let trace = Trace::parse(bytes).map_err(|e| anyhow::anyhow!("{e}"))?;
    let until_us = match until_s {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            anyhow::bail!("--until-s must be a finite time >= 0, got {t}")
        }
        Some(t) => Some((t * 1e6) as u64),
        None => None,
    };
    fn run<S: ConicSolver>(
        trace: &Trace<'_>,
        until_us: Option<u64>,
        solver: S,
    ) -> anyhow::Result<ReplaySummary> {
        let planner = Scvx::new(*trace.settings());
        let mut fsw = Box::new(FlightSoftware::new(planner, solver));
        replay(trace, &mut fsw, until_us, &mut NullCounter, &mut |_| {})
            .map_err(|e| anyhow::anyhow!("{e}"))
    }
    // The planner and the solver workspace are large: build them on a big stack, as
    // `sil fly` does.
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("replay".into())
            .stack_size(256 << 20)
            .spawn_scoped(scope, || match trace.solver() {
                TraceSolver::Embedded => run(&trace, until_us, EmbeddedSolver::new()),
                TraceSolver::Clarabel => run(&trace, until_us, ClarabelSolver::default()),
            })?
            .join()
            .map_err(|_| anyhow::anyhow!("the replay thread panicked"))?
    })
}

/// Runs `sil bus replay FILE`: prints the summary line (the same line the cross-target
/// runner prints) on stdout, a human line on stderr. Fails on any difference.
pub fn run(path: &Path, until_s: Option<f64>, json: bool) -> anyhow::Result<()> {
    let bytes = std::fs::read(path)
        .map_err(|e| anyhow::anyhow!("cannot read trace file {}: {e}", path.display()))?;
    let sum =
        replay_bytes(&bytes, until_s).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "steps": sum.steps,
                "up_bytes": sum.up_bytes,
                "down_bytes": sum.down_bytes,
                "last_us": sum.last_us,
                "down_fnv": format!("{:016x}", sum.down_fnv),
                "identical": true,
            })
        );
    } else {
        println!("{sum}");
    }
    eprintln!(
        "sil bus replay: {} steps up to t = {:.3} s: {} uplink bytes in, {} downlink bytes out, identical to the recording",
        sum.steps,
        sum.last_us as f64 * 1e-6,
        sum.up_bytes,
        sum.down_bytes
    );
    Ok(())
}
