//! Monte-Carlo speed benchmark (issue #8): runs per second of the default scenario with 1 and
//! 2 jobs (and the speed-up), the wall time of a 100-run `aero` campaign, and the wall time of
//! an `all` campaign, extrapolated to 1000 runs (or measured with `--all-runs 1000`).
//!
//! Run it in release on an otherwise idle machine (it prints the load average it saw):
//!
//! ```text
//! cargo run --release -p sil --example mc_bench -- [--speed-runs N] [--aero-runs M]
//!     [--all-runs K] [--seed S] [--solver clarabel|embedded]
//! ```
//!
//! Defaults: N = 10, M = 100, K = 100, the embedded solver (as `sil mc`). Every campaign flies the real
//! closed loop (plant, bus, flight software, SCvx with the chosen conic solver) through
//! `sil::mc::runner`, exactly as `sil mc` does;
//! the 1-job and 2-job rows are checked identical outside the `wall_` columns. Results are
//! reported in `docs/montecarlo.md`.

use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use sil::fly_cmd::SolverChoice;
use sil::mc::disperse;
use sil::mc::output::Summary;
use sil::mc::runner::{self, FlyFn, RunRow};
use sil::mc::{CampaignSpec, Shard, base};

struct Options {
    speed_runs: u64,
    aero_runs: u64,
    all_runs: u64,
    seed: u64,
    solver: SolverChoice,
}

fn parse_args() -> anyhow::Result<Options> {
    let mut o = Options {
        speed_runs: 10,
        aero_runs: 100,
        all_runs: 100,
        seed: 1,
        solver: SolverChoice::default(),
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .with_context(|| format!("argument `{flag}` needs a value"))?;
        if flag == "--solver" {
            o.solver = match value.as_str() {
                "clarabel" => SolverChoice::Clarabel,
                "embedded" => SolverChoice::Embedded,
                other => bail!("--solver: `{other}` is not one of clarabel, embedded"),
            };
            continue;
        }
        let n: u64 = value
            .parse()
            .with_context(|| format!("argument `{flag}`: `{value}` is not a whole number"))?;
        match flag.as_str() {
            "--speed-runs" => o.speed_runs = n,
            "--aero-runs" => o.aero_runs = n,
            "--all-runs" => o.all_runs = n,
            "--seed" => o.seed = n,
            other => bail!(
                "unknown argument `{other}`: expected --speed-runs, --aero-runs, --all-runs, --seed, --solver"
            ),
        }
    }
    if o.speed_runs == 0 {
        bail!("--speed-runs must be at least 1");
    }
    Ok(o)
}

struct Measured {
    rows: Vec<RunRow>,
    wall_s: f64,
    cpu_s: f64,
    summary: Summary,
}

/// CPU time (user + system) of this process so far, s, from `/proc/self/stat` (fields 14 and
/// 15, in clock ticks of 1/100 s); NaN where it cannot be read. On a machine shared with other
/// work the wall time depends on the load, the CPU time much less.
fn cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // The command name (field 2) is in parentheses and may hold spaces: split after it.
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // `rest` starts at field 3, so fields 14 and 15 are at indices 11 and 12.
    let tick = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    match (tick(11), tick(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

fn campaign(
    runs: u64,
    seed: u64,
    groups: &str,
    jobs: usize,
    b: &base::Base,
    fly: &Arc<FlyFn>,
) -> anyhow::Result<Measured> {
    let groups = disperse::parse_list(groups).map_err(anyhow::Error::msg)?;
    let mut spec = CampaignSpec::new(runs, seed, groups, "default", &b.setup);
    spec.dispersions = b.dispersions.clone();
    let setup = Arc::new(b.setup.clone());
    let (t0, c0) = (Instant::now(), cpu_s());
    let r = runner::run(
        &spec,
        setup,
        fly.clone(),
        jobs,
        Shard::ALL,
        None,
        &mut |_| {},
    );
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = cpu_s() - c0;
    let summary = Summary::compute(&spec, &r.rows, wall_s, jobs as u64);
    Ok(Measured {
        rows: r.rows,
        wall_s,
        cpu_s,
        summary,
    })
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn line(what: &str, m: &Measured, jobs: usize) {
    let n = m.rows.len() as f64;
    let busy: f64 = m.rows.iter().map(|r| r.wall_s).sum();
    println!(
        "| {what} | {jobs} | {} | {:.1} s | {:.3} | {:.2} s | {:.2} s | {:.0} % ({} errors) |",
        m.rows.len(),
        m.wall_s,
        n / m.wall_s,
        busy / n,
        m.cpu_s / n,
        100.0 * m.summary.success_rate,
        m.summary.errors,
    );
}

fn main() -> anyhow::Result<()> {
    let o = parse_args()?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "mc_bench: {cores} cores, load average at start {}, seed {}, solver {:?}",
        loadavg(),
        o.seed,
        o.solver
    );
    let mut b = base::build("default", None, &[])?;
    b.solver = o.solver;
    let fly = runner::fly_scvx_base(&b);
    println!();
    println!(
        "| campaign | jobs | runs | wall | runs/s | mean run (wall) | CPU per run | success |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let one = campaign(o.speed_runs, o.seed, "none", 1, &b, &fly)?;
    line("default scenario, no dispersion", &one, 1);
    let two = campaign(o.speed_runs, o.seed, "none", 2, &b, &fly)?;
    line("default scenario, no dispersion", &two, 2);
    let same = one.rows.len() == two.rows.len()
        && one
            .rows
            .iter()
            .zip(&two.rows)
            .all(|(a, b)| a.same_result(b));
    if !same {
        bail!("the 1-job and 2-job campaigns differ outside the wall_ columns");
    }
    let mut aero = None;
    if o.aero_runs > 0 {
        let m = campaign(o.aero_runs, o.seed, "aero", 2, &b, &fly)?;
        line("aero (C_D, C_L +-20 %)", &m, 2);
        aero = Some((m.wall_s, m.cpu_s / 2.0));
    }
    let mut all = None;
    if o.all_runs > 0 {
        let m = campaign(o.all_runs, o.seed, "all", 2, &b, &fly)?;
        line("all", &m, 2);
        all = Some((
            m.wall_s * 1000.0 / o.all_runs as f64,
            m.cpu_s * 1000.0 / o.all_runs as f64 / 2.0,
        ));
    }
    println!();
    println!(
        "speed-up 1 -> 2 jobs: {:.2} wall (identical rows: {same}); CPU per run {:.2} s with 1 job, {:.2} s with 2; load average at the end {}",
        one.wall_s / two.wall_s,
        one.cpu_s / one.rows.len() as f64,
        two.cpu_s / two.rows.len() as f64,
        loadavg()
    );
    if let Some((w, ideal)) = aero {
        println!(
            "{}-run aero campaign: {w:.1} s wall on 2 jobs, {ideal:.1} s on 2 idle cores (CPU time / 2) (target: 100 runs in 60 s)",
            o.aero_runs
        );
    }
    if let Some((w, ideal)) = all {
        println!(
            "1000-run all campaign: {w:.0} s wall on 2 jobs, {ideal:.0} s on 2 idle cores (CPU time / 2) ({} from {} runs; target 600 s)",
            if o.all_runs == 1000 {
                "measured"
            } else {
                "extrapolated"
            },
            o.all_runs
        );
    }
    Ok(())
}
