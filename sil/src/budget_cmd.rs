//! `sil budget`: the flight software's memory and timing budget.
//!
//! Memory figures are `size_of` of the flight objects as they fly (planner, solver
//! workspace, trajectory tables, bus buffers) and the embedded solver's workspace that the
//! nominal guidance problem actually needs. They are deterministic, so `--check FILE` holds
//! them against the limits of a committed `budgets.toml` and fails (exit 1) when one is
//! exceeded. Timing figures come from the nominal flight flown with the host's clock as the
//! flight software's cycle counter: they are reported beside their budgets, never gated (the
//! machine is shared and noisy).
//!
//! The solver comparison (issue 9) flies one cold nominal guidance call at K = 30 and
//! K = 50 through [`Paired`], which hands every SOCP the planner builds to both backends:
//! the embedded solver (its answer is the one the planner uses, so the sequence is the
//! flight's) and the Clarabel adapter. Each SOCP is timed on both, in one run, on the same
//! problem; the report gives the times per SOCP and per call and their ratios, beside the
//! issue's target of 3×. Clarabel is timed twice: through the adapter (a fresh setup per
//! SOCP, what the `clarabel` backend costs) and as a parametric solver (one setup per call,
//! then a data update per SOCP: Clarabel at its best on a sequence of problems with one
//! pattern). The ratios are host wall-clock figures and are not gated either.

use std::collections::BTreeMap;
use std::mem::size_of;
use std::path::PathBuf;

use fsw::FlightSoftware;
use fsw::guidance::scvx::Scvx;
use fsw::solver::{
    ClarabelParametric, ClarabelSolver, ConicProblem, ConicSolver, ProblemError, SolveInfo,
    SolveStatus, SolverSettings,
};
use fsw::traj::{PlannerState, Trajectory, TrajectoryPlanner};
use serde::{Deserialize, Serialize};
use std::time::Instant;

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
    /// Embedded solver against the Clarabel adapter on one cold guidance call per node count.
    pub solver_comparison: Vec<SolverComparison>,
    /// The same on the next call, one guidance update period later (from the first plan's
    /// state at that time), as the flight makes it: the planner, both solvers and the
    /// embedded solver's hint carried over, no setup left to pay.
    pub solver_comparison_next_call: Vec<SolverComparison>,
    /// The embedded solver's workspace for the nominal guidance problem at every node count
    /// the planner accepts (`MIN_NODES..=MAX_NODES`), from its setup alone.
    pub solver_workspace_by_nodes: Vec<NodeWorkspace>,
    /// Memory items over their limit (with `--check`).
    pub exceeded: Vec<String>,
}

/// The embedded solver's workspace at one node count.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct NodeWorkspace {
    /// Node count K.
    pub nodes: usize,
    /// Variables of the guidance SOCP.
    pub n: usize,
    /// Constraint rows.
    pub m: usize,
    /// Entries of the factor `L`.
    pub nnz_l: usize,
    /// Workspace bytes (`requirement().bytes()`).
    pub bytes: usize,
}

/// Memory sizes the human report gives the largest node count within.
const MEMORY_MARKS_KIB: [usize; 4] = [128, 256, 512, 1024];

/// A backend that only sets the embedded solver up (validation, KKT pattern, ordering,
/// symbolic factorisation) and reports every SOCP unsolved (`MaxIterations` after no
/// iteration), so the planner gives the call up after its failure limit: the workspace a
/// node count needs, without its solves.
struct SetupOnly<'a> {
    solver: &'a mut EmbeddedSolver,
    /// Sizes of the first problem: `(n, m)`, or its setup error.
    first: Option<Result<(usize, usize), ProblemError>>,
}

impl ConicSolver for SetupOnly<'_> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        _x: &mut [f64],
        _s: &mut [f64],
        _z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        let setup = self
            .solver
            .setup(problem)
            .map(|()| (problem.n(), problem.m()));
        let refused = setup.err();
        self.first.get_or_insert(setup);
        match refused {
            Some(e) => Err(e),
            None => Ok(SolveInfo {
                status: SolveStatus::MaxIterations,
                iterations: 0,
                objective: f64::NAN,
                primal_residual: f64::NAN,
                dual_residual: f64::NAN,
            }),
        }
    }
}

/// [`NodeWorkspace`] for every node count the planner accepts, on the built-in scenario.
fn workspace_by_nodes() -> anyhow::Result<Vec<NodeWorkspace>> {
    use fsw::guidance::settings::MIN_NODES;
    let mut cases = Vec::new();
    for nodes in MIN_NODES..=fsw::traj::MAX_NODES {
        let sc = load_scenario(None, &[format!("guidance.nodes={nodes}")])?;
        cases.push((nodes, from_scenario(&sc)?.guidance, sc.initial_state()));
    }
    let rows = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .stack_size(256 << 20)
            .spawn_scoped(scope, move || {
                let mut solver = Box::new(EmbeddedSolver::new());
                let mut out = Trajectory::new();
                let mut rows = Vec::new();
                for (nodes, settings, state) in cases {
                    let mut planner = Box::new(Scvx::new(settings));
                    let mut backend = SetupOnly {
                        solver: solver.as_mut(),
                        first: None,
                    };
                    let _ = planner.plan(&state, &mut backend, &mut out);
                    let row = match backend.first {
                        Some(Ok((n, m))) => {
                            let req = solver.requirement();
                            Ok(NodeWorkspace {
                                nodes,
                                n,
                                m,
                                nnz_l: req.nnz_l,
                                bytes: req.bytes(),
                            })
                        }
                        Some(Err(e)) => Err(format!("K = {nodes}: setup refused: {e}")),
                        None => Err(format!("K = {nodes}: the planner posed no SOCP")),
                    };
                    rows.push(row);
                }
                rows
            })
            .map(|h| h.join().unwrap_or_default())
    })?;
    if rows.is_empty() {
        anyhow::bail!("the workspace sweep over node counts did not run");
    }
    rows.into_iter()
        .map(|r| r.map_err(anyhow::Error::msg))
        .collect()
}

/// The largest node count K such that the workspace of every node count up to K (of
/// `rows`, in ascending order) fits `kib` KiB; `None` if the smallest does not.
pub fn largest_nodes_within(rows: &[NodeWorkspace], kib: usize) -> Option<usize> {
    rows.iter()
        .take_while(|r| r.bytes <= kib * 1024)
        .map(|r| r.nodes)
        .last()
}

/// The issue 9 speed target: the embedded solver at least this many times faster.
pub const TARGET_SPEEDUP: f64 = 3.0;

/// The issue 9 memory target: the solver workspace of the nominal guidance SOCP at
/// [`TARGET_NODES`] nodes within this many KiB (reported, not gated: the gated limits are
/// `budgets.toml`'s).
pub const TARGET_WORKSPACE_KIB: usize = 256;

/// The node count of the issue 9 memory target.
pub const TARGET_NODES: usize = 50;

/// Timed solves of each SOCP per backend, after one untimed warm-up, in rounds that
/// interleave the backends; the fastest counts (the least disturbed by the host).
const TIMING_REPS: usize = 5;

/// Node counts of the solver comparison (the issue's).
const COMPARED_NODES: [usize; 2] = [30, 50];

/// One SOCP as both backends solved it.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PairedSolve {
    /// Embedded solve with its setup cached (as in flight after the first call), ms.
    pub embedded_ms: f64,
    /// Clarabel adapter (setup and solve: what the `clarabel` backend costs per SOCP), ms.
    pub clarabel_ms: f64,
    /// Embedded interior-point iterations.
    pub embedded_iterations: u32,
    /// The embedded solve started from the previous subproblem's solution (the solver's
    /// warm start, `IpmSolver::set_warm_start`), not from the cold start.
    pub embedded_warm_started: bool,
    /// Clarabel interior-point iterations.
    pub clarabel_iterations: u32,
    /// Clarabel as a parametric solver: data update and solve, its one setup per call
    /// excluded (see [`SolverComparison::clarabel_parametric_setup_ms`]), ms.
    pub clarabel_parametric_ms: f64,
    /// Parametric Clarabel's iterations (its equilibration is the call's first problem's).
    pub clarabel_parametric_iterations: u32,
    /// Parametric Clarabel's status.
    pub clarabel_parametric_status: SolveStatus,
    /// Embedded status.
    pub embedded_status: SolveStatus,
    /// Clarabel status.
    pub clarabel_status: SolveStatus,
    /// `|f_e − f_c| / max(1, |f_c|)` of the two objectives (0 unless both are usable).
    pub rel_objective_diff: f64,
    /// The same against parametric Clarabel's objective.
    pub parametric_rel_objective_diff: f64,
}

/// A [`ConicSolver`] that solves every problem with the embedded solver (whose answer it
/// returns), with the Clarabel adapter and with parametric Clarabel, timing each (one
/// untimed warm-up round, then five timed rounds that call the three in turn, each one's
/// fastest kept). The embedded setup of the first
/// problem is timed apart, before its solves.
pub struct Paired<'a> {
    /// The embedded solver (its answers drive the planner).
    pub embedded: &'a mut EmbeddedSolver,
    /// Settings of the Clarabel adapter (the embedded solver's).
    pub settings: SolverSettings,
    /// Clarabel kept across the call's problems (one setup, then data updates).
    pub parametric: ClarabelParametric,
    /// Parametric Clarabel's setup of the first problem, ms.
    pub parametric_setup_ms: Option<f64>,
    /// Every SOCP, in call order.
    pub solves: Vec<PairedSolve>,
    /// The embedded setup of the first problem (ordering, symbolic factorisation), ms.
    pub setup_ms: Option<f64>,
    /// Variables and rows of the last problem.
    pub size: (usize, usize),
}

/// Times the backends' solves of one problem round by round: one untimed warm-up round,
/// then [`TIMING_REPS`] timed rounds, each calling every closure once in turn. Returns
/// each closure's fastest time (ms) and its last result. Interleaving the rounds spreads a
/// disturbance of the host over all the backends: one that lasts several solves hits one
/// round of each, and the fastest of the others stands, where back-to-back repetitions
/// would give that backend all of its timed solves disturbed.
fn fastest_interleaved<T, const N: usize>(mut fs: [&mut dyn FnMut() -> T; N]) -> [(f64, T); N] {
    let mut out = fs.each_mut().map(|f| (f64::INFINITY, f()));
    for _ in 0..TIMING_REPS {
        for (f, (best, last)) in fs.iter_mut().zip(out.iter_mut()) {
            let t0 = Instant::now();
            *last = f();
            *best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    out
}

impl ConicSolver for Paired<'_> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        // The first problem sets the pattern up; the others find it cached (each solve
        // still checks that, inside its timed part, as in flight).
        let t0 = Instant::now();
        self.embedded.setup(problem)?;
        if self.setup_ms.is_none() {
            self.setup_ms = Some(t0.elapsed().as_secs_f64() * 1e3);
        }
        self.size = (problem.n(), problem.m());
        let t0 = Instant::now();
        if self.parametric.setup(problem)? {
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            self.parametric_setup_ms = Some(self.parametric_setup_ms.unwrap_or(0.0) + ms);
        }
        // Every embedded repetition starts from the hint the planner passed (the previous
        // subproblem's solution, which the embedded solver may warm-start from), not from
        // the previous repetition's answer to this problem; restoring it is timed with the
        // solve (three copies of the vectors, microseconds). Clarabel's repetitions work on
        // copies of their own.
        let hint = (x.to_vec(), s.to_vec(), z.to_vec());
        let (mut xc, mut sc, mut zc) = (x.to_vec(), s.to_vec(), z.to_vec());
        let (mut xp, mut sp, mut zp) = (x.to_vec(), s.to_vec(), z.to_vec());
        let mut c = ClarabelSolver::new(self.settings);
        let par = &mut self.parametric;
        let emb = &mut *self.embedded;
        let [(cla_ms, cla), (par_ms, par), (emb_ms, info)] = fastest_interleaved([
            &mut || c.solve(problem, &mut xc, &mut sc, &mut zc),
            &mut || par.solve(problem, &mut xp, &mut sp, &mut zp),
            &mut || {
                x.copy_from_slice(&hint.0);
                s.copy_from_slice(&hint.1);
                z.copy_from_slice(&hint.2);
                emb.solve(problem, x, s, z)
            },
        ]);
        let par = par?;
        let warm_started = emb.numerics().warm_started;
        let info = info?;
        let cla = cla?;
        let rel = |other: &SolveInfo| {
            if info.status.is_usable() && other.status.is_usable() {
                (info.objective - other.objective).abs() / other.objective.abs().max(1.0)
            } else {
                0.0
            }
        };
        self.solves.push(PairedSolve {
            embedded_ms: emb_ms,
            clarabel_ms: cla_ms,
            embedded_iterations: info.iterations,
            embedded_warm_started: warm_started,
            clarabel_iterations: cla.iterations,
            clarabel_parametric_ms: par_ms,
            clarabel_parametric_iterations: par.iterations,
            clarabel_parametric_status: par.status,
            embedded_status: info.status,
            clarabel_status: cla.status,
            rel_objective_diff: rel(&cla),
            parametric_rel_objective_diff: rel(&par),
        });
        Ok(info)
    }
}

/// The embedded solver against the Clarabel adapter on one cold guidance call.
#[derive(Clone, Debug, Serialize)]
pub struct SolverComparison {
    /// Nodes.
    pub nodes: usize,
    /// Variables of the SOCPs.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Whether the embedded-driven call converged.
    pub converged: bool,
    /// Embedded setup (ordering, symbolic factorisation), once per pattern, ms.
    pub embedded_setup_ms: f64,
    /// Mean per SOCP, embedded (setup cached), ms.
    pub embedded_socp_ms: f64,
    /// Mean per SOCP, Clarabel adapter, ms.
    pub clarabel_socp_ms: f64,
    /// Smallest per-SOCP ratio Clarabel / embedded.
    pub ratio_socp_min: f64,
    /// Largest per-SOCP ratio Clarabel / embedded.
    pub ratio_socp_max: f64,
    /// The call's SOCPs, embedded (one setup included), ms.
    pub embedded_call_ms: f64,
    /// The call's SOCPs, Clarabel adapter, ms.
    pub clarabel_call_ms: f64,
    /// Per-call ratio Clarabel / embedded (the embedded setup included).
    pub ratio_call: f64,
    /// The target for the ratios.
    pub target_ratio: f64,
    /// Parametric Clarabel's setups in the call (one, as the pattern is fixed), ms.
    pub clarabel_parametric_setup_ms: f64,
    /// Mean per SOCP, parametric Clarabel (data update and solve), ms.
    pub clarabel_parametric_socp_ms: f64,
    /// The call's SOCPs, parametric Clarabel (its setup included), ms.
    pub clarabel_parametric_call_ms: f64,
    /// Smallest per-SOCP ratio parametric Clarabel / embedded.
    pub ratio_parametric_socp_min: f64,
    /// Largest per-SOCP ratio parametric Clarabel / embedded.
    pub ratio_parametric_socp_max: f64,
    /// Per-call ratio parametric Clarabel / embedded (both setups included).
    pub ratio_parametric_call: f64,
    /// Largest relative objective difference over the SOCPs both solved.
    pub max_rel_objective_diff: f64,
    /// SOCPs the embedded solver warm-started from the previous one's solution.
    pub embedded_warm_started: usize,
    /// Every SOCP of the call.
    pub solves: Vec<PairedSolve>,
    /// The call's planner time, s (0 for the first call).
    pub call_time_s: f64,
}

/// The comparison of the call just made through `paired` (its solves and setup times are
/// taken out, so `paired` can time the next call).
fn compare(
    nodes: usize,
    converged: bool,
    call_time_s: f64,
    paired: &mut Paired<'_>,
) -> SolverComparison {
    let size = paired.size;
    let solves = std::mem::take(&mut paired.solves);
    let sv = &solves;
    let count = sv.len().max(1) as f64;
    let emb: f64 = sv.iter().map(|p| p.embedded_ms).sum();
    let cla: f64 = sv.iter().map(|p| p.clarabel_ms).sum();
    let setup = paired.setup_ms.take().unwrap_or(0.0);
    let par: f64 = sv.iter().map(|p| p.clarabel_parametric_ms).sum();
    let par_setup = paired.parametric_setup_ms.take().unwrap_or(0.0);
    let ratios = sv.iter().map(|p| p.clarabel_ms / p.embedded_ms);
    let par_ratios = sv.iter().map(|p| p.clarabel_parametric_ms / p.embedded_ms);
    SolverComparison {
        nodes,
        n: size.0,
        m: size.1,
        converged,
        embedded_setup_ms: setup,
        embedded_socp_ms: emb / count,
        clarabel_socp_ms: cla / count,
        ratio_socp_min: ratios.clone().fold(f64::INFINITY, f64::min),
        ratio_socp_max: ratios.fold(0.0, f64::max),
        embedded_call_ms: emb + setup,
        clarabel_call_ms: cla,
        ratio_call: cla / (emb + setup),
        clarabel_parametric_setup_ms: par_setup,
        clarabel_parametric_socp_ms: par / count,
        clarabel_parametric_call_ms: par + par_setup,
        ratio_parametric_socp_min: par_ratios.clone().fold(f64::INFINITY, f64::min),
        ratio_parametric_socp_max: par_ratios.fold(0.0, f64::max),
        ratio_parametric_call: (par + par_setup) / (emb + setup),
        target_ratio: TARGET_SPEEDUP,
        max_rel_objective_diff: sv.iter().map(|p| p.rel_objective_diff).fold(0.0, f64::max),
        embedded_warm_started: sv.iter().filter(|p| p.embedded_warm_started).count(),
        call_time_s,
        solves,
    }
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

    let mut comparisons = Vec::new();
    let mut next_calls = Vec::new();
    // The solver workspace the nominal guidance problem needs at K = 30 (the default) and
    // K = 50 (issue 9 reports both), from one cold call with the solver comparison, and at the
    // planner's largest node count, which the SIL workspace is sized for, from the sweep over
    // node counts (a setup gives the same figure: `sil/tests/budget_cli.rs` holds the sweep
    // to the two full calls).
    let by_nodes = workspace_by_nodes()?;
    for nodes in COMPARED_NODES {
        let key = format!("solver_workspace_needed_k{nodes}");
        let sc = load_scenario(None, &[format!("guidance.nodes={nodes}")])?;
        let flight = from_scenario(&sc)?;
        let settings = flight.guidance;
        let state = sc.initial_state();
        let period_s = sc.guidance.update_period_s;
        let (needed, comparison) = std::thread::scope(|scope| {
            std::thread::Builder::new()
                .stack_size(256 << 20)
                .spawn_scoped(scope, move || {
                    let mut planner = Box::new(Scvx::new(settings));
                    let mut solver = Box::new(EmbeddedSolver::new());
                    let mut out = Trajectory::new();
                    let solver_settings = solver.settings;
                    let mut paired = Paired {
                        embedded: solver.as_mut(),
                        settings: solver_settings,
                        parametric: ClarabelParametric::new(solver_settings),
                        parametric_setup_ms: None,
                        solves: Vec::new(),
                        setup_ms: None,
                        size: (0, 0),
                    };
                    let report = planner.plan(&state, &mut paired, &mut out);
                    let first = compare(nodes, report.converged, 0.0, &mut paired);
                    // The next call, from the plan's state one update period later.
                    let next = out.sample(state.t_s + period_s).map(|node| {
                        let later = PlannerState {
                            t_s: node.t_s,
                            r_i_m: node.r_i_m,
                            v_i_mps: node.v_i_mps,
                            mass_kg: node.mass_kg,
                        };
                        let mut again = Trajectory::new();
                        let report = planner.plan(&later, &mut paired, &mut again);
                        compare(nodes, report.converged, later.t_s, &mut paired)
                    });
                    drop(paired);
                    (solver.requirement().bytes(), Some((first, next)))
                })
                .map(|h| h.join().unwrap_or((0, None)))
        })?;
        if let Some((first, next)) = comparison {
            comparisons.push(first);
            next_calls.extend(next);
        }
        // No successful setup (a refused problem or a failed thread) reports 0, which a
        // limit would pass: refuse it instead.
        if needed == 0 {
            anyhow::bail!("{key}: the K = {nodes} guidance call set up no solver workspace");
        }
        memory.insert(key, needed as u64);
    }
    let largest = by_nodes
        .iter()
        .find(|r| r.nodes == fsw::traj::MAX_NODES)
        .ok_or_else(|| {
            anyhow::anyhow!("the workspace sweep has no K = {}", fsw::traj::MAX_NODES)
        })?;
    memory.insert(
        format!("solver_workspace_needed_k{}", fsw::traj::MAX_NODES),
        largest.bytes as u64,
    );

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
        solver_comparison: comparisons,
        solver_comparison_next_call: next_calls,
        solver_workspace_by_nodes: by_nodes,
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
    for (title, calls) in [
        ("one cold guidance call", &report.solver_comparison),
        (
            "the next call, one update period later",
            &report.solver_comparison_next_call,
        ),
    ] {
        eprintln!("solver, {title} (host wall clock, not gated; target {TARGET_SPEEDUP}x)");
        print_comparisons(calls);
    }
    let by_nodes = &report.solver_workspace_by_nodes;
    let marks: Vec<String> = MEMORY_MARKS_KIB
        .iter()
        .map(|&kib| match largest_nodes_within(by_nodes, kib) {
            Some(k) => format!("{kib} KiB: K <= {k}"),
            None => format!("{kib} KiB: none"),
        })
        .collect();
    eprintln!(
        "solver workspace by node count (nominal guidance SOCP): {}",
        marks.join(", ")
    );
    let sample: Vec<String> = by_nodes
        .iter()
        .filter(|r| r.nodes % 10 == 0 || r.nodes == by_nodes.last().map_or(0, |l| l.nodes))
        .map(|r| format!("K {} {:.0} KiB", r.nodes, r.bytes as f64 / 1024.0))
        .collect();
    eprintln!("  {}", sample.join(", "));
    if let Some(r) = by_nodes.iter().find(|r| r.nodes == TARGET_NODES) {
        let kib = r.bytes as f64 / 1024.0;
        let verdict = if r.bytes <= TARGET_WORKSPACE_KIB * 1024 {
            "met"
        } else {
            "not met"
        };
        eprintln!(
            "  issue 9 target: K = {TARGET_NODES} within {TARGET_WORKSPACE_KIB} KiB: {kib:.1} KiB, {verdict} ({:.2}x the target)",
            kib / TARGET_WORKSPACE_KIB as f64
        );
    }
    for e in &report.exceeded {
        eprintln!("BUDGET EXCEEDED: {e}");
    }
    if opts.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    Ok(report.exceeded.is_empty())
}

/// The human summary's rows of solver comparisons.
fn print_comparisons(calls: &[SolverComparison]) {
    eprintln!(
        "  K  SOCPs  embedded ms/SOCP  Clarabel ms/SOCP  ratio/SOCP    embedded ms/call  Clarabel ms/call  ratio/call  max rel obj diff"
    );
    for c in calls {
        eprintln!(
            "  {:<2} {:>5}  {:>16.2}  {:>16.2}  {:>4.2}-{:<4.2}x  {:>16.1}  {:>16.1}  {:>9.2}x  {:>16.1e}",
            c.nodes,
            c.solves.len(),
            c.embedded_socp_ms,
            c.clarabel_socp_ms,
            c.ratio_socp_min,
            c.ratio_socp_max,
            c.embedded_call_ms,
            c.clarabel_call_ms,
            c.ratio_call,
            c.max_rel_objective_diff
        );
        eprintln!(
            "     parametric Clarabel (one setup per call): {:>6.2} ms/SOCP  {:>4.2}-{:<4.2}x  {:>8.1} ms/call  {:>5.2}x",
            c.clarabel_parametric_socp_ms,
            c.ratio_parametric_socp_min,
            c.ratio_parametric_socp_max,
            c.clarabel_parametric_call_ms,
            c.ratio_parametric_call,
        );
        eprintln!(
            "     embedded iterations {} (Clarabel {}), {} of {} SOCPs warm-started from the previous one",
            c.solves.iter().map(|p| p.embedded_iterations).sum::<u32>(),
            c.solves.iter().map(|p| p.clarabel_iterations).sum::<u32>(),
            c.embedded_warm_started,
            c.solves.len()
        );
        eprintln!(
            "     setups in the call figures: embedded {:.2} ms, parametric Clarabel {:.2} ms",
            c.embedded_setup_ms, c.clarabel_parametric_setup_ms
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(nodes: usize, kib: usize) -> NodeWorkspace {
        NodeWorkspace {
            nodes,
            n: 0,
            m: 0,
            nnz_l: 0,
            bytes: kib * 1024,
        }
    }

    #[test]
    fn largest_node_count_within_a_size_needs_every_smaller_one_to_fit() {
        let rows = [
            row(5, 70),
            row(6, 100),
            row(7, 256),
            row(8, 257),
            row(9, 250),
        ];
        assert_eq!(
            largest_nodes_within(&rows, 256),
            Some(7),
            "the limit is inclusive"
        );
        assert_eq!(largest_nodes_within(&rows, 99), Some(5));
        assert_eq!(largest_nodes_within(&rows, 69), None);
        // K = 9 fits 256 KiB, but K = 8 does not: the answer stays 7.
        assert_eq!(largest_nodes_within(&rows, 300), Some(9));
    }
}
