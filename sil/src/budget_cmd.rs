//! `sil budget`: the flight software's memory and timing budget.
//!
//! Memory figures are `size_of` of the flight objects as they fly (planner, solver
//! workspace, trajectory tables, bus buffers) and the embedded solver's workspace that the
//! nominal guidance problem actually needs. They are deterministic, so `--check FILE` holds
//! them against the limits of a committed `budgets.toml` and fails (exit 1) when one is
//! exceeded. Timing figures come from the nominal flight flown with the host's clock as the
//! flight software's cycle counter: they are reported beside their budgets, never gated (the
//! machine is shared and noisy).

use std::collections::BTreeMap;
use std::mem::size_of;
use std::path::PathBuf;

use fsw::FlightSoftware;
use fsw::guidance::scvx::Scvx;
use fsw::traj::{Trajectory, TrajectoryPlanner};
use serde::{Deserialize, Serialize};

use crate::fly_cmd::{EmbeddedSolver, SolverChoice, fly_scenario, load_scenario};
use crate::setup::from_scenario;

/// Options of `sil budget`.
#[derive(Clone, Debug)]
pub struct BudgetOptions {
    /// Limits file to check the memory figures against.
    pub check: Option<PathBuf>,
    /// JSON on stdout.
    pub json: bool,
}

/// `budgets.toml`: limits in bytes per memory item and in ms per timing item.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budgets {
    /// Memory limits, bytes, by item name.
    #[serde(default)]
    pub memory_bytes: BTreeMap<String, u64>,
    /// Timing budgets, ms, by item name (reported, not gated).
    #[serde(default)]
    pub timing_ms: BTreeMap<String, f64>,
}

/// The report.
#[derive(Clone, Debug, Serialize)]
pub struct BudgetReport {
    /// Memory items, bytes.
    pub memory_bytes: BTreeMap<String, u64>,
    /// Timing items, ms.
    pub timing_ms: BTreeMap<String, f64>,
    /// Cycle slips per rate group (control, mode, telemetry, guidance).
    pub cycle_slips: [u32; 4],
    /// Memory items over their limit (with `--check`).
    pub exceeded: Vec<String>,
}

/// Measures the budget.
pub fn measure() -> anyhow::Result<BudgetReport> {
    let mut memory = BTreeMap::new();
    let mut put = |k: &str, v: usize| memory.insert(k.to_string(), v as u64);
    put(
        "fsw_total_embedded",
        size_of::<FlightSoftware<Scvx, EmbeddedSolver>>(),
    );
    put("guidance_planner", size_of::<Scvx>());
    put("solver_workspace_capacity", size_of::<EmbeddedSolver>());
    put("trajectory_table", size_of::<Trajectory>());
    put("downlink_buffer", fsw::config::DOWNLINK_BUFFER_BYTES);
    put("bus_receiver", size_of::<fsw::bus::Receiver>());

    // The solver workspace the nominal guidance problem needs (one cold call) at K = 30 (the
    // default), K = 50 (issue 9 reports both) and the planner's largest node count, which the
    // SIL workspace is sized for.
    for (key, nodes) in [
        ("solver_workspace_needed_k30", 30),
        ("solver_workspace_needed_k50", 50),
        ("solver_workspace_needed_k64", fsw::traj::MAX_NODES),
    ] {
        let sc = load_scenario(None, &[format!("guidance.nodes={nodes}")])?;
        let flight = from_scenario(&sc)?;
        let settings = flight.guidance;
        let state = sc.initial_state();
        let needed = std::thread::scope(|scope| {
            std::thread::Builder::new()
                .stack_size(256 << 20)
                .spawn_scoped(scope, move || {
                    let mut planner = Box::new(Scvx::new(settings));
                    let mut solver = Box::new(EmbeddedSolver::new());
                    let mut out = Trajectory::new();
                    let _ = planner.plan(&state, solver.as_mut(), &mut out);
                    solver.requirement().bytes()
                })
                .map(|h| h.join().unwrap_or(0))
        })?;
        // No successful setup (a refused problem or a failed thread) reports 0, which a
        // limit would pass: refuse it instead.
        if needed == 0 {
            anyhow::bail!("{key}: the K = {nodes} guidance call set up no solver workspace");
        }
        memory.insert(key.into(), needed as u64);
    }

    // Timing: the nominal flight with the host clock as the cycle counter.
    let timed = load_scenario(None, &["sim.host_cycle_counter=true".into()])?;
    let record = fly_scenario(&timed, SolverChoice::Embedded)?;
    let t = &record.summary.timing;
    let mut timing = BTreeMap::new();
    let names = ["control", "mode", "telemetry", "guidance"];
    for (name, g) in names.iter().zip(t.rate_groups.iter()) {
        timing.insert(format!("{name}_max"), f64::from(g.max_ticks) / 1000.0);
    }
    timing.insert("socp_mean".into(), t.mean_socp_ms);
    timing.insert("socp_max".into(), t.max_socp_ms);
    timing.insert("flight_wall".into(), t.wall_s * 1000.0);
    timing.insert("plant".into(), t.plant_s * 1000.0);
    timing.insert("fsw".into(), t.fsw_s * 1000.0);
    Ok(BudgetReport {
        memory_bytes: memory,
        timing_ms: timing,
        cycle_slips: core::array::from_fn(|k| t.rate_groups[k].slips),
        exceeded: Vec::new(),
    })
}

/// Runs the command; `Ok(false)` when a memory budget is exceeded.
pub fn run(opts: &BudgetOptions) -> anyhow::Result<bool> {
    let budgets = match &opts.check {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
            toml::from_str::<Budgets>(&text)
                .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))?
        }
        None => Budgets::default(),
    };
    let mut report = measure()?;
    for (name, limit) in &budgets.memory_bytes {
        match report.memory_bytes.get(name) {
            Some(v) if v > limit => report.exceeded.push(format!("{name}: {v} > {limit} bytes")),
            Some(_) => {}
            None => anyhow::bail!("budgets file names an unknown memory item `{name}`"),
        }
    }
    eprintln!("memory (bytes)                 used      limit");
    for (k, v) in &report.memory_bytes {
        let lim = budgets
            .memory_bytes
            .get(k)
            .map_or("-".to_string(), |l| l.to_string());
        eprintln!("  {k:<28} {v:>9} {lim:>10}");
    }
    eprintln!("timing (ms, host, not gated)   measured  budget");
    for (k, v) in &report.timing_ms {
        let b = budgets
            .timing_ms
            .get(k)
            .map_or("-".to_string(), |l| format!("{l}"));
        eprintln!("  {k:<28} {v:>9.3} {b:>10}");
    }
    eprintln!(
        "cycle slips (control, mode, telemetry, guidance): {:?}",
        report.cycle_slips
    );
    for e in &report.exceeded {
        eprintln!("BUDGET EXCEEDED: {e}");
    }
    if opts.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    Ok(report.exceeded.is_empty())
}
