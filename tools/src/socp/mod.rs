//! `tools socp`: read SOCPs in CBF, solve them with the embedded solver and/or Clarabel,
//! compare, and benchmark the two on the real guidance SOCPs (and the synthetic
//! powered-descent family).
//!
//! - [`cbf`]: CBF reader (line-numbered errors) and writer.
//! - [`fill`]: fill and flops of the KKT factor under an ordering, AMD as the reference.
//! - [`guidance`]: the SOCPs of one nominal guidance call, recorded through a
//!   [`ConicSolver`] wrapper (`--dump-guidance DIR` writes them as CBF).
//! - [`problems`]: seeded generators (known-optimum random problems, infeasible/unbounded
//!   instances, the powered-descent family).
//! - [`run`]: the command.

pub mod cbf;
pub mod fill;
pub mod guidance;
pub mod problems;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use fsw::solver::{
    ClarabelSolver, ConicProblem, ConicSolver, IpmSolver, SolveInfo, SolveStatus, SolverSettings,
};
use serde::Serialize;

/// Doubles in the embedded solver's workspace used by the command (2 MiB; the supernodal
/// factor of the K = 50 guidance SOCPs needs more than 1 MiB).
pub const F_CAP: usize = 1 << 18;
/// Integers in the embedded solver's workspace used by the command (1 MiB).
pub const I_CAP: usize = 1 << 18;
/// The embedded solver as sized for the command line.
pub type Embedded = IpmSolver<F_CAP, I_CAP>;

/// Which backend(s) to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Which {
    /// The flight solver (`fsw::solver::IpmSolver`).
    Embedded,
    /// Clarabel through its `ConicSolver` adapter.
    Clarabel,
    /// Both, side by side.
    Both,
}

/// Arguments of `tools socp`.
#[derive(clap::Args, Debug)]
pub struct SocpArgs {
    /// Problem file in CBF (Conic Benchmark Format).
    #[arg(long, value_name = "FILE")]
    pub cbf: Option<PathBuf>,
    /// Backend.
    #[arg(long, value_enum, default_value = "both")]
    pub solver: Which,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Benchmark embedded versus Clarabel on the SOCPs of one nominal guidance call per node
    /// count (with `--synthetic`: on the synthetic powered-descent family).
    #[arg(long)]
    pub bench: bool,
    /// `--bench` on the synthetic powered-descent family instead of the guidance SOCPs.
    #[arg(long)]
    pub synthetic: bool,
    /// Node counts for `--bench`.
    #[arg(long, value_delimiter = ',', default_value = "30,50")]
    pub nodes: Vec<usize>,
    /// Instances (seeds) per node count for `--bench`.
    #[arg(long, default_value_t = 5)]
    pub instances: u64,
    /// Timed repetitions per instance for `--bench` (the minimum is reported).
    #[arg(long, default_value_t = 10)]
    pub reps: usize,
    /// Benchmark the lean synthetic family (no virtual control, 11 variables per node)
    /// instead (implies `--synthetic`).
    #[arg(long)]
    pub lean: bool,
    /// Write the SOCPs of one nominal guidance call (built-in default scenario, `--nodes`
    /// node counts) as CBF files `guidance_k{K}_{i}.cbf` into this directory.
    #[arg(long, value_name = "DIR")]
    pub dump_guidance: Option<PathBuf>,
    /// Write the synthetic powered-descent SOCP with this many nodes as CBF to `--out`.
    #[arg(long, value_name = "K")]
    pub write_pd: Option<usize>,
    /// Output file for `--write-pd`.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// `--bench` of the guidance SOCPs with the embedded solver's supernodal factor forced
    /// (`fsw::solver::ipm::Amalgamation::min_flop_width = 0`; by default these SOCPs use the
    /// scalar factor).
    #[arg(long)]
    pub supernodal: bool,
}

/// One backend's result in the report.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Backend name.
    pub solver: &'static str,
    /// Status name.
    pub status: String,
    /// Objective in the file's sense (with the constant term).
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// ‖Ax + s − b‖∞.
    pub primal_residual: f64,
    /// ‖Px + Aᵀz + c‖∞.
    pub dual_residual: f64,
    /// Wall time of the solve call, seconds (includes setup).
    pub solve_time_s: f64,
    /// Workspace bytes the problem needs (embedded only).
    pub workspace_bytes: Option<usize>,
}

/// Solves with one backend; returns the run and the primal solution.
pub fn solve_with(which: Which, p: &cbf::OwnedProblem) -> Result<(Run, Vec<f64>)> {
    let view = p.view();
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let t0 = Instant::now();
    let (name, info, ws): (&'static str, SolveInfo, Option<usize>) = match which {
        Which::Embedded | Which::Both => {
            let mut solver = Box::new(Embedded::new());
            let info = solver
                .solve(&view, &mut x, &mut s, &mut z)
                .map_err(|e| anyhow::anyhow!("embedded solver refused the problem: {e}"))?;
            ("embedded", info, Some(solver.requirement().bytes()))
        }
        Which::Clarabel => {
            let info = ClarabelSolver::new(SolverSettings::default())
                .solve(&view, &mut x, &mut s, &mut z)
                .map_err(|e| anyhow::anyhow!("Clarabel refused the problem: {e}"))?;
            ("clarabel", info, None)
        }
    };
    let dt = t0.elapsed().as_secs_f64();
    Ok((
        Run {
            solver: name,
            status: format!("{:?}", info.status),
            objective: p.file_objective(info.objective),
            iterations: info.iterations,
            primal_residual: info.primal_residual,
            dual_residual: info.dual_residual,
            solve_time_s: dt,
            workspace_bytes: ws,
        },
        x,
    ))
}

/// Relative difference `|a − b| / max(1, |a|, |b|)`.
pub fn rel_diff(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    (a - b).abs() / 1f64.max(a.abs()).max(b.abs())
}

/// Entry point of `tools socp`.
pub fn run(args: &SocpArgs) -> Result<()> {
    if let Some(k) = args.write_pd {
        let out = args.out.as_ref().context("--write-pd needs --out FILE")?;
        let p = problems::powered_descent(k, 1);
        let text = cbf::write(&p.view()).map_err(anyhow::Error::msg)?;
        std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
        println!(
            "wrote {} (K = {k}, n = {}, m = {})",
            out.display(),
            p.n,
            p.m
        );
        return Ok(());
    }
    if let Some(dir) = &args.dump_guidance {
        return dump_guidance(dir, &args.nodes);
    }
    if args.bench {
        if args.synthetic || args.lean {
            return bench(args);
        }
        return bench_guidance(args);
    }
    let Some(path) = &args.cbf else {
        bail!("give --cbf FILE, --bench, --dump-guidance DIR or --write-pd K --out FILE");
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let p = cbf::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    // With `both`, a problem the embedded solver refuses (too large for its workspace or
    // its 16-bit indices) is still solved by Clarabel, and the refusal is reported.
    let (runs, embedded_refused): (Vec<Run>, Option<String>) = match args.solver {
        Which::Both => match solve_with(Which::Embedded, &p) {
            Ok((emb, _)) => (vec![emb, solve_with(Which::Clarabel, &p)?.0], None),
            Err(e) => (
                vec![solve_with(Which::Clarabel, &p)?.0],
                Some(e.to_string()),
            ),
        },
        w => (vec![solve_with(w, &p)?.0], None),
    };
    let rel = (runs.len() == 2).then(|| rel_diff(runs[0].objective, runs[1].objective));
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            file: String,
            n: usize,
            m: usize,
            runs: &'a [Run],
            relative_objective_difference: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            embedded_refused: Option<&'a str>,
        }
        let o = Out {
            file: path.display().to_string(),
            n: p.n,
            m: p.m,
            runs: &runs,
            relative_objective_difference: rel,
            embedded_refused: embedded_refused.as_deref(),
        };
        println!("{}", serde_json::to_string_pretty(&o)?);
    } else {
        println!(
            "{}: n = {}, m = {}, cones = {}",
            path.display(),
            p.n,
            p.m,
            p.cones.len()
        );
        println!(
            "{:<10} {:<17} {:>22} {:>5} {:>10} {:>10} {:>11} {:>10}",
            "solver", "status", "objective", "iter", "r_prim", "r_dual", "time [ms]", "ws [KiB]"
        );
        for r in &runs {
            println!(
                "{:<10} {:<17} {:>22.14e} {:>5} {:>10.2e} {:>10.2e} {:>11.3} {:>10}",
                r.solver,
                r.status,
                r.objective,
                r.iterations,
                r.primal_residual,
                r.dual_residual,
                r.solve_time_s * 1e3,
                r.workspace_bytes
                    .map_or("-".to_string(), |b| format!("{:.1}", b as f64 / 1024.0))
            );
        }
        if let Some(d) = rel {
            println!("relative objective difference: {d:.3e}");
        }
        if let Some(why) = &embedded_refused {
            println!("{why}");
        }
    }
    Ok(())
}

/// Timing figures of one node count.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Nodes.
    pub nodes: usize,
    /// Variables.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Stored entries of the KKT upper triangle.
    pub nnz_kkt: usize,
    /// Entries of `L`.
    pub nnz_l: usize,
    /// Embedded workspace bytes including the setup's peak (exact for this problem).
    pub workspace_bytes: usize,
    /// Embedded workspace bytes after setup (what the iterations use).
    pub workspace_solve_bytes: usize,
    /// Embedded iterations (mean over instances).
    pub iter_embedded: f64,
    /// Clarabel iterations (mean).
    pub iter_clarabel: f64,
    /// Embedded solve with the symbolic factorisation reused, ms (mean of per-instance minima).
    pub embedded_ms: f64,
    /// Embedded solve including setup (ordering, symbolic), ms.
    pub embedded_setup_ms: f64,
    /// Clarabel `solve()` only (its setup excluded), ms.
    pub clarabel_solve_ms: f64,
    /// Clarabel setup + solve (what the `ClarabelSolver` adapter costs per call), ms.
    pub clarabel_total_ms: f64,
    /// Largest relative objective difference over the instances.
    pub max_rel_obj_diff: f64,
    /// One emulated guidance call: 10 SOCPs with the same pattern and different data (the
    /// instances' seeds), solved in sequence. Embedded: one setup, then cached. ms.
    pub call_embedded_ms: f64,
    /// The same 10 SOCPs through the `ClarabelSolver` path (setup + solve each), ms.
    pub call_clarabel_ms: f64,
}

fn clarabel_direct(p: &ConicProblem<'_>) -> (f64, f64, u32, f64) {
    use clarabel::algebra as ca;
    use clarabel::solver as cs;
    use clarabel::solver::IPSolver;
    let t0 = Instant::now();
    let a = ca::CscMatrix::new(
        p.a.m,
        p.a.n,
        p.a.colptr.to_vec(),
        p.a.rowval.to_vec(),
        p.a.nzval.to_vec(),
    );
    let pm = match &p.p {
        Some(q) => ca::CscMatrix::new(
            q.m,
            q.n,
            q.colptr.to_vec(),
            q.rowval.to_vec(),
            q.nzval.to_vec(),
        ),
        None => ca::CscMatrix::zeros((p.n(), p.n())),
    };
    let cones: Vec<cs::SupportedConeT<f64>> = p
        .cones
        .iter()
        .map(|c| match *c {
            fsw::solver::Cone::Zero(d) => cs::ZeroConeT(d),
            fsw::solver::Cone::Nonnegative(d) => cs::NonnegativeConeT(d),
            fsw::solver::Cone::SecondOrder(d) => cs::SecondOrderConeT(d),
        })
        .collect();
    let settings = cs::DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_threads(1)
        .build()
        .unwrap_or_default();
    let Ok(mut solver) = cs::DefaultSolver::new(&pm, p.c, &a, p.b, &cones, settings) else {
        return (f64::NAN, f64::NAN, 0, f64::NAN);
    };
    let t1 = Instant::now();
    solver.solve();
    let t2 = Instant::now();
    (
        (t2 - t1).as_secs_f64(),
        (t2 - t0).as_secs_f64(),
        solver.solution.iterations,
        solver.solution.obj_val,
    )
}

/// The benchmarks' embedded solver: warm start off. Their repetitions re-solve one problem
/// with the vectors of the previous solve, whose solution the warm start would otherwise
/// take as its starting point; the timed solves are cold, as Clarabel's are. (`sil budget`
/// times the flight's warm-started sequence.)
fn cold_embedded() -> Box<Embedded> {
    let mut e = Box::new(Embedded::new());
    e.set_warm_start(false);
    e
}

/// A timed repetition must repeat the first solve: the same iterations and objective (the
/// solver is deterministic), else the timings are of some other computation.
fn same_solve(first: &SolveInfo, rep: &SolveInfo) -> Result<()> {
    if rep.iterations != first.iterations || rep.objective.to_bits() != first.objective.to_bits() {
        bail!(
            "a timed repetition took {} iterations (objective {}) where the first solve took {} ({})",
            rep.iterations,
            rep.objective,
            first.iterations,
            first.objective
        );
    }
    Ok(())
}

/// Resets `e` to a fresh [`cold_embedded`] solver in place (the next solve sets up again).
fn reset_cold(e: &mut Embedded) {
    *e = Embedded::new();
    e.set_warm_start(false);
}

fn bench(args: &SocpArgs) -> Result<()> {
    let mut rows = Vec::new();
    let mut solver = cold_embedded();
    for &k in &args.nodes {
        let mut acc = BenchRow {
            nodes: k,
            n: 0,
            m: 0,
            nnz_kkt: 0,
            nnz_l: 0,
            workspace_bytes: 0,
            workspace_solve_bytes: 0,
            iter_embedded: 0.0,
            iter_clarabel: 0.0,
            embedded_ms: 0.0,
            embedded_setup_ms: 0.0,
            clarabel_solve_ms: 0.0,
            clarabel_total_ms: 0.0,
            max_rel_obj_diff: 0.0,
            call_embedded_ms: 0.0,
            call_clarabel_ms: 0.0,
        };
        for seed in 0..args.instances {
            let p = if args.lean {
                problems::powered_descent_lean(k, seed + 1)
            } else {
                problems::powered_descent(k, seed + 1)
            };
            let view = p.view();
            let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
            // Fresh pattern: force a setup, timed once.
            reset_cold(&mut solver);
            let t0 = Instant::now();
            let info = solver
                .solve(&view, &mut x, &mut s, &mut z)
                .map_err(|e| anyhow::anyhow!("K = {k}: {e}"))?;
            let setup_solve = t0.elapsed().as_secs_f64();
            if !info.status.is_usable() {
                bail!("K = {k}, seed {seed}: embedded status {:?}", info.status);
            }
            let mut best = f64::INFINITY;
            for _ in 0..args.reps {
                let t0 = Instant::now();
                let i2 = solver
                    .solve(&view, &mut x, &mut s, &mut z)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                best = best.min(t0.elapsed().as_secs_f64());
                same_solve(&info, &i2)?;
            }
            let (mut cs_best, mut ct_best, mut cit, mut cobj) =
                (f64::INFINITY, f64::INFINITY, 0, 0.0);
            for _ in 0..args.reps {
                let (cs_t, ct_t, it, obj) = clarabel_direct(&view);
                cs_best = cs_best.min(cs_t);
                ct_best = ct_best.min(ct_t);
                cit = it;
                cobj = obj;
            }
            let req = solver.requirement();
            acc.n = p.n;
            acc.m = p.m;
            acc.nnz_kkt = req.nnz_kkt;
            acc.nnz_l = req.nnz_l;
            acc.workspace_bytes = req.bytes();
            acc.workspace_solve_bytes = 8 * req.f64_len + 4 * req.u32_len;
            let w = 1.0 / args.instances as f64;
            acc.iter_embedded += w * f64::from(info.iterations);
            acc.iter_clarabel += w * f64::from(cit);
            acc.embedded_ms += w * best * 1e3;
            acc.embedded_setup_ms += w * setup_solve * 1e3;
            acc.clarabel_solve_ms += w * cs_best * 1e3;
            acc.clarabel_total_ms += w * ct_best * 1e3;
            acc.max_rel_obj_diff = acc.max_rel_obj_diff.max(rel_diff(info.objective, cobj));
        }
        // Emulated guidance call: 10 SCvx-like subproblems sharing one sparsity pattern.
        let call: Vec<_> = (0..10u64)
            .map(|i| {
                if args.lean {
                    problems::powered_descent_lean(k, 100 + i)
                } else {
                    problems::powered_descent(k, 100 + i)
                }
            })
            .collect();
        let (mut best_e, mut best_c) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..args.reps.clamp(1, 5) {
            reset_cold(&mut solver);
            let t0 = Instant::now();
            for p in &call {
                let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
                let info = solver
                    .solve(&p.view(), &mut x, &mut s, &mut z)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                std::hint::black_box(info);
            }
            best_e = best_e.min(t0.elapsed().as_secs_f64());
            let t0 = Instant::now();
            for p in &call {
                std::hint::black_box(clarabel_direct(&p.view()));
            }
            best_c = best_c.min(t0.elapsed().as_secs_f64());
        }
        acc.call_embedded_ms = best_e * 1e3;
        acc.call_clarabel_ms = best_c * 1e3;
        rows.push(acc);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "synthetic powered-descent SOCP ({}), {} instances x {} reps (minimum), single thread",
        if args.lean {
            "lean: no virtual control"
        } else {
            "with L1 virtual control"
        },
        args.instances,
        args.reps
    );
    println!(
        "{:>3} {:>5} {:>5} {:>7} {:>7} {:>9} {:>9} {:>6} {:>6} {:>9} {:>10} {:>10} {:>10} {:>7} {:>7} {:>9}",
        "K",
        "n",
        "m",
        "nnzKKT",
        "nnzL",
        "ws[KiB]",
        "wsit[KiB]",
        "it_e",
        "it_c",
        "emb[ms]",
        "emb+su[ms]",
        "cla_s[ms]",
        "cla_t[ms]",
        "x_solve",
        "x_total",
        "rel_obj"
    );
    for r in &rows {
        println!(
            "{:>3} {:>5} {:>5} {:>7} {:>7} {:>9.1} {:>9.1} {:>6.1} {:>6.1} {:>9.3} {:>10.3} {:>10.3} {:>10.3} {:>7.2} {:>7.2} {:>9.2e}",
            r.nodes,
            r.n,
            r.m,
            r.nnz_kkt,
            r.nnz_l,
            r.workspace_bytes as f64 / 1024.0,
            r.workspace_solve_bytes as f64 / 1024.0,
            r.iter_embedded,
            r.iter_clarabel,
            r.embedded_ms,
            r.embedded_setup_ms,
            r.clarabel_solve_ms,
            r.clarabel_total_ms,
            r.clarabel_solve_ms / r.embedded_ms,
            r.clarabel_total_ms / r.embedded_ms,
            r.max_rel_obj_diff
        );
    }
    println!("guidance call (10 SOCPs, one pattern): embedded (1 setup) vs Clarabel (setup each)");
    for r in &rows {
        println!(
            "K = {:>3}: embedded {:>8.2} ms, Clarabel {:>8.2} ms, ratio {:.2}",
            r.nodes,
            r.call_embedded_ms,
            r.call_clarabel_ms,
            r.call_clarabel_ms / r.call_embedded_ms
        );
    }
    Ok(())
}

/// `tools socp --dump-guidance DIR`: one nominal guidance call per node count, as CBF.
fn dump_guidance(dir: &std::path::Path, nodes: &[usize]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for &k in nodes {
        let call = guidance::nominal_call(k)?;
        for (i, p) in call.problems.iter().enumerate() {
            let text =
                cbf::write(&p.view()).map_err(|e| anyhow::anyhow!("K = {k}, SOCP {i}: {e}"))?;
            let path = dir.join(format!("guidance_k{k}_{i:02}.cbf"));
            std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        }
        let (n, m) = call.problems.first().map_or((0, 0), |p| (p.n, p.m));
        let statuses: Vec<String> = call
            .infos
            .iter()
            .map(|r| match r {
                Ok(i) => format!("{:?}", i.status),
                Err(e) => format!("refused ({e})"),
            })
            .collect();
        println!(
            "K = {k}: {} SOCPs (n = {n}, m = {m}), guidance {} after {} SCvx iterations (status code {}), {} IPM iterations (Clarabel) -> {}/guidance_k{k}_*.cbf\n  Clarabel statuses: {}",
            call.problems.len(),
            if call.report.converged {
                "converged"
            } else {
                "did NOT converge"
            },
            call.report.iterations,
            call.report.status_code,
            call.report.solver_iterations,
            dir.display(),
            statuses.join(", ")
        );
    }
    Ok(())
}

/// Timing of the SOCPs of one nominal guidance call (`tools socp --bench`).
#[derive(Clone, Debug, Serialize)]
pub struct GuidanceBenchRow {
    /// Nodes.
    pub nodes: usize,
    /// SOCPs in the call.
    pub socps: usize,
    /// Variables.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Stored entries of the KKT upper triangle.
    pub nnz_kkt: usize,
    /// Entries of `L`.
    pub nnz_l: usize,
    /// Exact embedded workspace bytes of this problem family (`requirement().bytes()`).
    pub workspace_bytes: usize,
    /// Embedded workspace bytes after setup (what the iterations use).
    pub workspace_solve_bytes: usize,
    /// Embedded IPM iterations, mean per SOCP.
    pub iter_embedded: f64,
    /// Clarabel IPM iterations, mean per SOCP.
    pub iter_clarabel: f64,
    /// Embedded solve (symbolic factorisation cached), mean per SOCP of the minima, ms.
    pub embedded_ms: f64,
    /// Clarabel `solve()` only, mean per SOCP of the minima, ms.
    pub clarabel_solve_ms: f64,
    /// Clarabel setup + solve (the `ClarabelSolver` adapter), mean per SOCP, ms.
    pub clarabel_total_ms: f64,
    /// Smallest per-SOCP ratio `clarabel_solve / embedded`.
    pub min_ratio_solve: f64,
    /// Largest per-SOCP ratio `clarabel_solve / embedded`.
    pub max_ratio_solve: f64,
    /// Largest relative objective difference over the SOCPs.
    pub max_rel_obj_diff: f64,
    /// The call's SOCPs in sequence on one fresh embedded solver (one setup), ms (minimum).
    pub call_embedded_ms: f64,
    /// The same SOCPs through Clarabel, setup + solve each (the adapter), ms (minimum).
    pub call_clarabel_ms: f64,
    /// The same SOCPs through Clarabel, `solve()` only, ms (sum of the minima).
    pub call_clarabel_solve_ms: f64,
    /// A whole cold `plan()` call with the embedded backend, ms (minimum).
    pub plan_embedded_ms: f64,
    /// A whole cold `plan()` call with the Clarabel adapter, ms (minimum).
    pub plan_clarabel_ms: f64,
    /// Whether the embedded `plan()` call converged.
    pub plan_embedded_converged: bool,
    /// SCvx iterations of the embedded `plan()` call.
    pub plan_embedded_socps: u16,
    /// Whether the Clarabel `plan()` call converged.
    pub plan_clarabel_converged: bool,
    /// SCvx iterations of the Clarabel `plan()` call.
    pub plan_clarabel_socps: u16,
}

/// `tools socp --bench`: embedded versus Clarabel on the SOCPs of one nominal guidance call
/// per node count, measured in one run on the same problems.
fn bench_guidance(args: &SocpArgs) -> Result<()> {
    let mut rows = Vec::new();
    let reps = args.reps.max(1);
    for &k in &args.nodes {
        let call = guidance::nominal_call(k)?;
        let rule = fsw::solver::ipm::Amalgamation {
            min_flop_width: if args.supernodal {
                0.0
            } else {
                fsw::solver::ipm::Amalgamation::DEFAULT.min_flop_width
            },
            ..fsw::solver::ipm::Amalgamation::DEFAULT
        };
        let mut solver = cold_embedded();
        solver.set_amalgamation(rule);
        let nsocp = call.problems.len();
        let mut row = GuidanceBenchRow {
            nodes: k,
            socps: nsocp,
            n: 0,
            m: 0,
            nnz_kkt: 0,
            nnz_l: 0,
            workspace_bytes: 0,
            workspace_solve_bytes: 0,
            iter_embedded: 0.0,
            iter_clarabel: 0.0,
            embedded_ms: 0.0,
            clarabel_solve_ms: 0.0,
            clarabel_total_ms: 0.0,
            min_ratio_solve: f64::INFINITY,
            max_ratio_solve: 0.0,
            max_rel_obj_diff: 0.0,
            call_embedded_ms: 0.0,
            call_clarabel_ms: 0.0,
            call_clarabel_solve_ms: 0.0,
            plan_embedded_ms: f64::NAN,
            plan_clarabel_ms: f64::NAN,
            plan_embedded_converged: false,
            plan_embedded_socps: 0,
            plan_clarabel_converged: false,
            plan_clarabel_socps: 0,
        };
        let w = 1.0 / nsocp.max(1) as f64;
        for (i, p) in call.problems.iter().enumerate() {
            let view = p.view();
            let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
            let info = solver
                .solve(&view, &mut x, &mut s, &mut z)
                .map_err(|e| anyhow::anyhow!("K = {k}, SOCP {i}: {e}"))?;
            let cla_status = call.infos.get(i).and_then(|r| r.ok()).map(|r| r.status);
            let infeasible = info.status == SolveStatus::PrimalInfeasible
                && cla_status == Some(SolveStatus::PrimalInfeasible);
            if !info.status.is_usable() && !infeasible {
                bail!(
                    "K = {k}, SOCP {i}: embedded status {:?} (Clarabel {cla_status:?})",
                    info.status
                );
            }
            let mut best = f64::INFINITY;
            for _ in 0..reps {
                let t0 = Instant::now();
                let i2 = solver
                    .solve(&view, &mut x, &mut s, &mut z)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                best = best.min(t0.elapsed().as_secs_f64());
                same_solve(&info, &i2)?;
            }
            let (mut cs_best, mut ct_best, mut cit, mut cobj) =
                (f64::INFINITY, f64::INFINITY, 0, 0.0);
            for _ in 0..reps {
                let (cs_t, ct_t, it, obj) = clarabel_direct(&view);
                cs_best = cs_best.min(cs_t);
                ct_best = ct_best.min(ct_t);
                cit = it;
                cobj = obj;
            }
            let req = solver.requirement();
            row.n = p.n;
            row.m = p.m;
            row.nnz_kkt = req.nnz_kkt;
            row.nnz_l = req.nnz_l;
            row.workspace_bytes = req.bytes();
            row.workspace_solve_bytes = 8 * req.f64_len + 4 * req.u32_len;
            row.iter_embedded += w * f64::from(info.iterations);
            row.iter_clarabel += w * f64::from(cit);
            row.embedded_ms += w * best * 1e3;
            row.clarabel_solve_ms += w * cs_best * 1e3;
            row.clarabel_total_ms += w * ct_best * 1e3;
            row.call_clarabel_solve_ms += cs_best * 1e3;
            row.min_ratio_solve = row.min_ratio_solve.min(cs_best / best);
            row.max_ratio_solve = row.max_ratio_solve.max(cs_best / best);
            if !infeasible {
                row.max_rel_obj_diff = row.max_rel_obj_diff.max(rel_diff(info.objective, cobj));
            }
        }
        // The call's SOCPs in sequence: embedded sets up once, the adapter every time.
        let (mut best_e, mut best_c) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..reps.clamp(1, 5) {
            reset_cold(&mut solver);
            solver.set_amalgamation(rule);
            let t0 = Instant::now();
            for p in &call.problems {
                let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
                let info = solver
                    .solve(&p.view(), &mut x, &mut s, &mut z)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                std::hint::black_box(info);
            }
            best_e = best_e.min(t0.elapsed().as_secs_f64());
            let mut cla = ClarabelSolver::new(SolverSettings::default());
            let t0 = Instant::now();
            for p in &call.problems {
                let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
                let info = cla
                    .solve(&p.view(), &mut x, &mut s, &mut z)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                std::hint::black_box(info);
            }
            best_c = best_c.min(t0.elapsed().as_secs_f64());
        }
        row.call_embedded_ms = best_e * 1e3;
        row.call_clarabel_ms = best_c * 1e3;
        // Whole cold guidance calls (SCvx included) with each backend.
        let (mut pe, mut pc) = (f64::INFINITY, f64::INFINITY);
        let mut emb = Box::new(Embedded::new());
        for _ in 0..reps.clamp(1, 3) {
            let (r, t, back) = guidance::timed_call(k, emb)?;
            emb = back;
            row.plan_embedded_converged = r.converged;
            row.plan_embedded_socps = r.iterations;
            pe = pe.min(t);
            let (r, t, _) =
                guidance::timed_call(k, Box::new(ClarabelSolver::new(SolverSettings::default())))?;
            row.plan_clarabel_converged = r.converged;
            row.plan_clarabel_socps = r.iterations;
            pc = pc.min(t);
        }
        row.plan_embedded_ms = pe * 1e3;
        row.plan_clarabel_ms = pc * 1e3;
        rows.push(row);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "SOCPs of one nominal guidance call (built-in default scenario), {reps} reps (minimum), single thread"
    );
    println!(
        "{:>3} {:>5} {:>5} {:>5} {:>7} {:>7} {:>9} {:>9} {:>6} {:>6} {:>9} {:>10} {:>10} {:>7} {:>11} {:>9}",
        "K",
        "socps",
        "n",
        "m",
        "nnzKKT",
        "nnzL",
        "ws[KiB]",
        "wsit[KiB]",
        "it_e",
        "it_c",
        "emb[ms]",
        "cla_s[ms]",
        "cla_t[ms]",
        "x_solve",
        "x_range",
        "rel_obj"
    );
    for r in &rows {
        println!(
            "{:>3} {:>5} {:>5} {:>5} {:>7} {:>7} {:>9.1} {:>9.1} {:>6.1} {:>6.1} {:>9.3} {:>10.3} {:>10.3} {:>7.2} {:>5.2}-{:<5.2} {:>9.2e}",
            r.nodes,
            r.socps,
            r.n,
            r.m,
            r.nnz_kkt,
            r.nnz_l,
            r.workspace_bytes as f64 / 1024.0,
            r.workspace_solve_bytes as f64 / 1024.0,
            r.iter_embedded,
            r.iter_clarabel,
            r.embedded_ms,
            r.clarabel_solve_ms,
            r.clarabel_total_ms,
            r.clarabel_solve_ms / r.embedded_ms,
            r.min_ratio_solve,
            r.max_ratio_solve,
            r.max_rel_obj_diff
        );
    }
    println!(
        "per guidance call (same SOCPs): embedded (1 setup) vs Clarabel adapter (setup each) / Clarabel solve() only; whole cold plan() calls"
    );
    for r in &rows {
        println!(
            "K = {:>3}: SOCPs embedded {:>8.2} ms, Clarabel {:>8.2} ms (ratio {:.2}), solve-only {:>8.2} ms (ratio {:.2}); plan() embedded {:>8.2} ms ({} SCvx it., {}), Clarabel {:>8.2} ms ({} SCvx it., {}) (ratio {:.2})",
            r.nodes,
            r.call_embedded_ms,
            r.call_clarabel_ms,
            r.call_clarabel_ms / r.call_embedded_ms,
            r.call_clarabel_solve_ms,
            r.call_clarabel_solve_ms / r.call_embedded_ms,
            r.plan_embedded_ms,
            r.plan_embedded_socps,
            if r.plan_embedded_converged {
                "converged"
            } else {
                "not converged"
            },
            r.plan_clarabel_ms,
            r.plan_clarabel_socps,
            if r.plan_clarabel_converged {
                "converged"
            } else {
                "not converged"
            },
            r.plan_clarabel_ms / r.plan_embedded_ms
        );
    }
    Ok(())
}
