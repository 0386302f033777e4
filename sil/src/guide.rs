//! `sil guide`: one open-loop guidance solve from a scenario's initial state, with its
//! figures, and `--bench` timing of guidance calls at several node counts.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use fsw::guidance::{GuidanceSettings, Scvx, reintegrate, violations};
use fsw::solver::{
    ClarabelSolver, ConicProblem, ConicSolver, ProblemError, SolveInfo, SolverSettings,
};
use fsw::traj::{PlannerState, Trajectory, TrajectoryPlanner};
use serde_json::{Value, json};

use crate::flight::TimedSolver;
use crate::fly_cmd::{EmbeddedSolver, SolverChoice};
use crate::scenario::Scenario;

/// Options of `sil guide`.
#[derive(Clone, Debug)]
pub struct GuideOptions {
    /// Scenario file (built-in default when `None`).
    pub scenario: Option<PathBuf>,
    /// `--set key=value` overrides.
    pub overrides: Vec<String>,
    /// Print the JSON summary on stdout.
    pub json: bool,
    /// Output directory (trajectory CSV and summary JSON).
    pub out: PathBuf,
    /// Run the timing benchmark instead of a single solve.
    pub bench: bool,
    /// Repetitions per benchmark case.
    pub bench_runs: usize,
    /// Conic solver of the single solve (`None`: the scenario's `guidance.solver`, itself
    /// the embedded flight solver by default). `--bench` times every backend.
    pub solver: Option<SolverChoice>,
}

/// Structure of a problem: `A` colptr and rowval, `P` colptr and rowval, cones.
type PatternKey = (
    Vec<usize>,
    Vec<usize>,
    Vec<usize>,
    Vec<usize>,
    Vec<fsw::solver::Cone>,
);

/// Clarabel kept alive across calls: when a problem has the same structure as the previous
/// one (dimensions, CSC patterns of `A` and `P`, cones), only the values are pushed with
/// Clarabel's `update_A/P/q/b` (presolve and zero-dropping off), which skips the setup
/// (equilibration, ordering, symbolic factorisation). The equilibration scaling of the first
/// problem of a pattern is kept, as Clarabel's update API does. Any change of structure
/// rebuilds the solver.
pub struct ReusingClarabel {
    settings: SolverSettings,
    solver: Option<clarabel::solver::DefaultSolver<f64>>,
    key: Option<PatternKey>,
    /// Solves that reused the previous setup.
    pub reused: usize,
}

impl ReusingClarabel {
    /// A backend with the given tolerances.
    pub fn new(settings: SolverSettings) -> Self {
        Self {
            settings,
            solver: None,
            key: None,
            reused: 0,
        }
    }
}

impl ConicSolver for ReusingClarabel {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{self as cs, IPSolver};
        problem.validate()?;
        let (m, n) = (problem.m(), problem.n());
        if x.len() != n || s.len() != m || z.len() != m {
            return Err(ProblemError::OutputLength);
        }
        let (pcol, prow, pval): (Vec<usize>, Vec<usize>, Vec<f64>) = match &problem.p {
            Some(p) => (p.colptr.to_vec(), p.rowval.to_vec(), p.nzval.to_vec()),
            None => (vec![0; n + 1], vec![], vec![]),
        };
        let key = (
            problem.a.colptr.to_vec(),
            problem.a.rowval.to_vec(),
            pcol.clone(),
            prow.clone(),
            problem.cones.to_vec(),
        );
        let same = self.key.as_ref() == Some(&key) && self.solver.is_some();
        let mut updated = false;
        if same {
            if let Some(sv) = self.solver.as_mut() {
                updated = sv.update_A(&problem.a.nzval.to_vec()).is_ok()
                    && (pval.is_empty() || sv.update_P(&pval).is_ok())
                    && sv.update_q(&problem.c.to_vec()).is_ok()
                    && sv.update_b(&problem.b.to_vec()).is_ok();
            }
        }
        if updated {
            self.reused += 1;
        } else {
            let a = CscMatrix::new(m, n, key.0.clone(), key.1.clone(), problem.a.nzval.to_vec());
            let p = CscMatrix::new(n, n, pcol, prow, pval);
            let cones = fsw::solver::clarabel_cones(problem.cones);
            let settings = fsw::solver::clarabel_settings(&self.settings)?;
            self.solver = Some(
                cs::DefaultSolver::new(&p, problem.c, &a, problem.b, &cones, settings)
                    .map_err(|_| ProblemError::Backend)?,
            );
            self.key = Some(key);
        }
        let sv = self.solver.as_mut().ok_or(ProblemError::Backend)?;
        sv.solve();
        Ok(fsw::solver::clarabel_solution(&sv.solution, x, s, z))
    }
}

/// CPU time consumed by the calling thread, ns (Linux `/proc/thread-self/schedstat`), so
/// that benchmark figures stay meaningful on a loaded machine. `None` elsewhere.
pub fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn cpu_ms_since(start: Option<u64>) -> f64 {
    match (start, thread_cpu_ns()) {
        (Some(a), Some(b)) => (b.saturating_sub(a)) as f64 * 1e-6,
        _ => f64::NAN,
    }
}

/// Writes to stdout; a closed pipe (`sil guide | head`) is not an error.
fn out(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|()| o.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Runs `f` on a thread with a stack big enough for the planner's inline buffers.
pub fn with_big_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T> {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(f)
        .context("cannot spawn the guidance thread")?
        .join()
        .map_err(|_| anyhow::anyhow!("the guidance thread panicked"))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Writes the trajectory table as CSV.
pub fn write_csv(path: &Path, traj: &Trajectory) -> Result<()> {
    let mut s = String::from(
        "t_s,r_x_m,r_y_m,r_z_m,v_x_mps,v_y_mps,v_z_mps,mass_kg,thrust_x_n,thrust_y_n,thrust_z_n,thrust_n,thrust_tilt_deg\n",
    );
    for n in traj.nodes() {
        let t = norm(n.thrust_i_n);
        let tilt = if t > 0.0 {
            (n.thrust_i_n[0] / t).clamp(-1.0, 1.0).acos().to_degrees()
        } else {
            0.0
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            n.t_s,
            n.r_i_m[0],
            n.r_i_m[1],
            n.r_i_m[2],
            n.v_i_mps[0],
            n.v_i_mps[1],
            n.v_i_mps[2],
            n.mass_kg,
            n.thrust_i_n[0],
            n.thrust_i_n[1],
            n.thrust_i_n[2],
            t,
            tilt
        );
    }
    std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
}

/// Result of one solve, for the summary.
struct Solve {
    summary: Value,
    traj: Trajectory,
    converged: bool,
}

fn solve_once(
    scenario: &Scenario,
    settings: GuidanceSettings,
    choice: SolverChoice,
) -> Result<Solve> {
    let state = scenario.initial_state();
    let name = scenario.name.clone();
    with_big_stack(move || {
        let mut planner = Box::new(Scvx::new(settings));
        let backend = Backend::new(match choice {
            SolverChoice::Embedded => BackendKind::Embedded,
            SolverChoice::Clarabel => BackendKind::ClarabelFresh,
        });
        let (mut solver, solve_times) = TimedSolver::new(backend);
        let mut traj = Trajectory::new();
        let t0 = Instant::now();
        let rep = planner.plan(&state, &mut solver, &mut traj);
        let total = t0.elapsed();
        let stats = *planner.last_call();
        let v = violations(&settings, &traj);
        let reint = reintegrate(&settings, stats.drag, &traj, 200);
        let (miss_m, speed_err) = match reint {
            Some(x) if rep.converged => (
                Some(norm([
                    x[1] - settings.target_r_i_m[0],
                    x[2] - settings.target_r_i_m[1],
                    x[3] - settings.target_r_i_m[2],
                ])),
                Some(norm([
                    x[4] - settings.target_v_i_mps[0],
                    x[5] - settings.target_v_i_mps[1],
                    x[6] - settings.target_v_i_mps[2],
                ])),
            ),
            _ => (None, None),
        };
        let times: Vec<f64> = solve_times.borrow().iter().map(|d| ms(*d)).collect();
        let mean = if times.is_empty() {
            0.0
        } else {
            times.iter().sum::<f64>() / times.len() as f64
        };
        let max = times.iter().copied().fold(0.0, f64::max);
        let log: Vec<Value> = stats
            .records()
            .iter()
            .zip(times.iter())
            .map(|(r, t)| {
                json!({
                    "solver_status": format!("{:?}", r.solver_status),
                    "solver_iterations": r.solver_iterations,
                    "radius": r.radius,
                    "rho": if r.rho.is_finite() { json!(r.rho) } else { Value::Null },
                    "step": r.step,
                    "virtual_control": r.virtual_control,
                    "defect": r.defect,
                    "accepted": r.accepted,
                    "outside_trust_region": r.outside_trust_region,
                    "solve_ms": t,
                })
            })
            .collect();
        let summary = json!({
            "scenario": name,
            "solver": choice.name(),
            "converged": rep.converged,
            "status": format!("{:?}", stats.status),
            "status_code": rep.status_code,
            "warm_started": stats.warm_started,
            "nodes": settings.nodes,
            "c_aero": format!("{:?}", stats.drag),
            "objective": format!("{:?}", settings.objective),
            "iterations": rep.iterations,
            "rejected_steps": stats.rejected,
            "solver_iterations": rep.solver_iterations,
            "tf_s": rep.tf_s,
            "final_mass_kg": rep.final_mass_kg,
            "propellant_used_kg": state.mass_kg - rep.final_mass_kg,
            "max_virtual_control": rep.max_virtual_control,
            "max_defect": stats.max_defect,
            "problem": { "variables": stats.problem_size.0, "rows": stats.problem_size.1, "nonzeros": stats.problem_size.2 },
            "constraint_violations": {
                "thrust_max_n": v.thrust_max_n.max(0.0),
                "thrust_min_n": v.thrust_min_n.max(0.0),
                "pointing_deg": v.pointing_rad.max(0.0).to_degrees(),
                "glide_slope_m": v.glide_slope_m.max(0.0),
                "thrust_rate_dps": v.thrust_rate_rps.max(0.0).to_degrees(),
                "dry_mass_kg": v.mass_kg.max(0.0),
                "terminal_position_m": v.terminal_position_m,
                "terminal_velocity_mps": v.terminal_velocity_mps,
            },
            "reintegration": { "miss_m": miss_m, "speed_error_mps": speed_err },
            "scvx_log": log,
            "timing": { "total_ms": ms(total), "socp_count": times.len(), "socp_mean_ms": mean, "socp_max_ms": max },
        });
        Solve {
            summary,
            traj,
            converged: rep.converged,
        }
    })
}

fn human(summary: &Value) -> String {
    let g = |k: &str| summary.get(k).cloned().unwrap_or(Value::Null);
    let v = &summary["constraint_violations"];
    let t = &summary["timing"];
    let r = &summary["reintegration"];
    format!(
        "guidance solve `{}` ({} solver): {} ({}), {} SCvx iterations ({} rejected), {} IPM iterations\n\
         tf {:.3} s, final mass {:.1} kg, max virtual control {:.2e}, max defect {:.2e}\n\
         violations: thrust max {:.3} N, thrust min {:.3} N, pointing {:.2e} deg, glide slope {:.2e} m, \
         thrust rate {:.2e} deg/s, dry mass {:.2e} kg, terminal {:.2e} m / {:.2e} m/s\n\
         re-integration (RK4, 200 steps/interval): miss {} m, speed error {} m/s\n\
         timing: {:.1} ms total, {} SOCPs, {:.2} ms mean, {:.2} ms max per SOCP",
        g("scenario").as_str().unwrap_or(""),
        g("solver").as_str().unwrap_or("?"),
        if g("converged").as_bool().unwrap_or(false) {
            "converged"
        } else {
            "NOT converged"
        },
        g("status").as_str().unwrap_or(""),
        g("iterations"),
        g("rejected_steps"),
        g("solver_iterations"),
        g("tf_s").as_f64().unwrap_or(f64::NAN),
        g("final_mass_kg").as_f64().unwrap_or(f64::NAN),
        g("max_virtual_control").as_f64().unwrap_or(f64::NAN),
        g("max_defect").as_f64().unwrap_or(f64::NAN),
        v["thrust_max_n"].as_f64().unwrap_or(f64::NAN),
        v["thrust_min_n"].as_f64().unwrap_or(f64::NAN),
        v["pointing_deg"].as_f64().unwrap_or(f64::NAN),
        v["glide_slope_m"].as_f64().unwrap_or(f64::NAN),
        v["thrust_rate_dps"].as_f64().unwrap_or(f64::NAN),
        v["dry_mass_kg"].as_f64().unwrap_or(f64::NAN),
        v["terminal_position_m"].as_f64().unwrap_or(f64::NAN),
        v["terminal_velocity_mps"].as_f64().unwrap_or(f64::NAN),
        r["miss_m"]
            .as_f64()
            .map_or("-".into(), |x| format!("{x:.4}")),
        r["speed_error_mps"]
            .as_f64()
            .map_or("-".into(), |x| format!("{x:.5}")),
        t["total_ms"].as_f64().unwrap_or(f64::NAN),
        t["socp_count"],
        t["socp_mean_ms"].as_f64().unwrap_or(f64::NAN),
        t["socp_max_ms"].as_f64().unwrap_or(f64::NAN),
    )
}

fn load(opts: &GuideOptions) -> Result<Scenario> {
    Ok(match &opts.scenario {
        Some(p) => Scenario::load(p, &opts.overrides)?,
        None => Scenario::parse("", "<built-in>", &opts.overrides)?,
    })
}

/// Runs `sil guide`.
pub fn run(opts: &GuideOptions) -> Result<()> {
    let scenario = load(opts)?;
    if opts.bench {
        return bench(&scenario, opts);
    }
    let settings = scenario
        .guidance_settings()
        .map_err(|(k, m)| anyhow::anyhow!("`{k}`: {m}"))?;
    let choice = opts.solver.unwrap_or(scenario.guidance.solver);
    let solve = solve_once(&scenario, settings, choice)?;
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    let csv = opts.out.join("trajectory.csv");
    if solve.converged {
        write_csv(&csv, &solve.traj)?;
    }
    let summary_path = opts.out.join("guide.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&solve.summary)? + "\n",
    )
    .with_context(|| format!("cannot write {}", summary_path.display()))?;
    if opts.json {
        out(&format!("{}\n", serde_json::to_string(&solve.summary)?))?;
        eprintln!("{}", human(&solve.summary));
    } else {
        out(&format!("{}\n", human(&solve.summary)))?;
        if solve.converged {
            out(&format!("trajectory: {}\n", csv.display()))?;
        }
        out(&format!("summary: {}\n", summary_path.display()))?;
    }
    if !solve.converged {
        bail!("guidance did not converge: {}", solve.summary["status"]);
    }
    Ok(())
}

struct CaseTiming {
    cold_ms: Vec<f64>,
    warm_ms: Vec<f64>,
    cold_cpu_ms: Vec<f64>,
    warm_cpu_ms: Vec<f64>,
    socp_ms: Vec<f64>,
    cold_iters: u16,
    warm_iters: u16,
    converged: bool,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `sil guide --bench`: cold and warm guidance calls at K = 20, 30, 50.
fn bench(scenario: &Scenario, opts: &GuideOptions) -> Result<()> {
    let mut all = Vec::new();
    let mut text = String::new();
    for kind in [
        BackendKind::Embedded,
        BackendKind::ClarabelFresh,
        BackendKind::ClarabelReusing,
    ] {
        let (rows, t) = bench_backend(scenario, opts, kind)?;
        let name = match kind {
            BackendKind::Embedded => "embedded (the flight solver), setup kept across calls",
            BackendKind::ClarabelFresh => "clarabel, fresh solver per SOCP",
            BackendKind::ClarabelReusing => "clarabel, setup reused across SCvx iterations",
        };
        let _ = writeln!(text, "{name}:\n{t}");
        all.push(json!({ "backend": name, "cases": rows }));
    }
    let summary =
        json!({ "scenario": scenario.name, "runs": opts.bench_runs.max(1), "bench": all });
    if opts.json {
        out(&format!("{}\n", serde_json::to_string(&summary)?))?;
        eprint!("{text}");
    } else {
        out(&text)?;
    }
    Ok(())
}

fn bench_backend(
    scenario: &Scenario,
    opts: &GuideOptions,
    kind: BackendKind,
) -> Result<(Vec<Value>, String)> {
    if cfg!(debug_assertions) {
        eprintln!(
            "warning: debug build; run `cargo run -p sil --release -- guide --bench` for real figures"
        );
    }
    let runs = opts.bench_runs.max(1);
    let mut rows = Vec::new();
    let mut text = String::new();
    for k in [20usize, 30, 50] {
        let mut settings = scenario
            .guidance_settings()
            .map_err(|(key, m)| anyhow::anyhow!("`{key}`: {m}"))?;
        settings.nodes = k;
        let state0 = scenario.initial_state();
        let t = with_big_stack(move || {
            let mut r = CaseTiming {
                cold_ms: vec![],
                warm_ms: vec![],
                cold_cpu_ms: vec![],
                warm_cpu_ms: vec![],
                socp_ms: vec![],
                cold_iters: 0,
                warm_iters: 0,
                converged: true,
            };
            for _ in 0..runs {
                let mut planner = Box::new(Scvx::new(settings));
                let (mut solver, solve_times) = TimedSolver::new(Backend::new(kind));
                let mut traj = Trajectory::new();
                let c0 = thread_cpu_ns();
                let t0 = Instant::now();
                let cold = planner.plan(&state0, &mut solver, &mut traj);
                r.cold_ms.push(ms(t0.elapsed()));
                r.cold_cpu_ms.push(cpu_ms_since(c0));
                r.cold_iters = cold.iterations;
                r.converged &= cold.converged;
                // The next guidance call (the paper's 10 s period) from a slightly
                // perturbed state on the plan.
                let Some(n) = traj.sample(10.0) else {
                    r.converged = false;
                    continue;
                };
                let state = PlannerState {
                    t_s: 10.0,
                    r_i_m: [n.r_i_m[0] - 20.0, n.r_i_m[1] + 30.0, n.r_i_m[2] - 10.0],
                    v_i_mps: [n.v_i_mps[0] + 1.0, n.v_i_mps[1] - 1.0, n.v_i_mps[2] + 0.5],
                    mass_kg: n.mass_kg,
                };
                let c1 = thread_cpu_ns();
                let t1 = Instant::now();
                let warm = planner.plan(&state, &mut solver, &mut traj);
                r.warm_ms.push(ms(t1.elapsed()));
                r.warm_cpu_ms.push(cpu_ms_since(c1));
                r.warm_iters = warm.iterations;
                r.converged &= warm.converged;
                r.socp_ms
                    .extend(solve_times.borrow().iter().map(|d| ms(*d)));
            }
            r
        })?;
        let mut c = t.cold_ms.clone();
        let mut w = t.warm_ms.clone();
        let mut sp = t.socp_ms.clone();
        let (cm, wm, sm) = (median(&mut c), median(&mut w), median(&mut sp));
        let (mut cc, mut wc) = (t.cold_cpu_ms.clone(), t.warm_cpu_ms.clone());
        let (ccm, wcm) = (median(&mut cc), median(&mut wc));
        let per_socp_cpu = ccm / f64::from(t.cold_iters.max(1));
        let _ = writeln!(
            text,
            "K = {k:2}: cold {cm:7.1} ms wall / {ccm:6.1} ms CPU ({:2} it), warm {wm:7.1} ms wall / {wcm:6.1} ms CPU ({:2} it), \
             SOCP median {sm:5.2} ms wall, ~{per_socp_cpu:5.2} ms CPU{}",
            t.cold_iters,
            t.warm_iters,
            if t.converged {
                ""
            } else {
                "  [NOT all converged]"
            }
        );
        rows.push(json!({
            "nodes": k, "converged": t.converged,
            "cold": { "iterations": t.cold_iters, "median_ms": cm, "min_ms": c.first().copied(), "median_cpu_ms": ccm },
            "warm": { "iterations": t.warm_iters, "median_ms": wm, "min_ms": w.first().copied(), "median_cpu_ms": wcm },
            "socp": { "count": sp.len(), "median_ms": sm, "max_ms": sp.last().copied() },
        }));
    }
    Ok((rows, text))
}

/// The backends `--bench` times.
#[derive(Clone, Copy)]
enum BackendKind {
    Embedded,
    ClarabelFresh,
    ClarabelReusing,
}

/// A backend chosen at run time: the embedded flight solver or either Clarabel form.
enum Backend {
    Embedded(Box<EmbeddedSolver>),
    Fresh(ClarabelSolver),
    Reusing(Box<ReusingClarabel>),
}

impl Backend {
    fn new(kind: BackendKind) -> Self {
        match kind {
            BackendKind::Embedded => Backend::Embedded(Box::new(EmbeddedSolver::new())),
            BackendKind::ClarabelFresh => {
                Backend::Fresh(ClarabelSolver::new(SolverSettings::default()))
            }
            BackendKind::ClarabelReusing => {
                Backend::Reusing(Box::new(ReusingClarabel::new(SolverSettings::default())))
            }
        }
    }
}

impl ConicSolver for Backend {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        match self {
            Backend::Embedded(b) => b.solve(problem, x, s, z),
            Backend::Fresh(b) => b.solve(problem, x, s, z),
            Backend::Reusing(b) => b.solve(problem, x, s, z),
        }
    }
}
