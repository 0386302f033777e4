//! The `sil mc` command: run (a shard of) a campaign, merge shards, replay one run.
//!
//! ```text
//! sil mc --runs 100 --disperse aero --seed 1 [--scenario FILE] [--set KEY=VALUE]...
//!        [--base default|paper] [--aerodb FILE] [--dispersions FILE.toml] [--t-max-s T]
//!        [--jobs J] [--shard i/n] [--out DIR] [--json] [--no-plots] [--no-nominal]
//! sil mc merge DIR... --out DIR [--json] [--no-plots]
//! sil mc --replay DIR --run K
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use serde::{Deserialize, Serialize};

use super::output::{self, CampaignData, CampaignFile};
use super::runner::{self, RunRow};
use super::{CampaignSpec, Shard, base, disperse};
use crate::flight::FlightSetup;

/// `sil mc` arguments.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct McArgs {
    /// `merge`.
    #[command(subcommand)]
    pub command: Option<McCommand>,
    /// Campaign options.
    #[command(flatten)]
    pub run: RunArgs,
}

/// `sil mc` subcommands.
#[derive(Subcommand, Debug)]
pub enum McCommand {
    /// Merge shard directories of one campaign into a complete campaign directory.
    Merge {
        /// Shard directories (each written by `sil mc --shard i/n`).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Print summary.json on stdout (the human summary goes to stderr).
        #[arg(long)]
        json: bool,
        /// Do not draw the PNG plots.
        #[arg(long)]
        no_plots: bool,
    },
}

/// How the base setup was built (recorded in `base.json` so `--replay` rebuilds it).
#[derive(Args, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaseOptions {
    /// Guidance-and-control mode of the base: `default` (this project's design) or `paper`
    /// (the paper's choices: no tracking loop, guidance every 10 s).
    #[arg(long = "base", default_value = "default")]
    pub name: String,
    /// Scenario file (TOML, as for `sil fly --scenario`) to use as the base instead of the
    /// built-in default scenario; its `[dispersions]` table sets the dispersion ranges.
    #[arg(long)]
    #[serde(default)]
    pub scenario: Option<PathBuf>,
    /// Override a scenario key, e.g. `--set initial.mass_kg=11500` (as `sil fly --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    #[serde(default)]
    pub set: Vec<String>,
    /// Fly the plant with this aero database (C_D, C_L, x_CP interpolated), e.g.
    /// data/aero/booster_reference.csv.
    #[arg(long)]
    pub aerodb: Option<PathBuf>,
    /// Override the flight time limit of the base, s (short campaigns for tests and demos).
    #[arg(long)]
    pub t_max_s: Option<f64>,
    /// Conic solver of the flight software in every run [default: the base scenario's
    /// `guidance.solver`, itself `embedded` by default].
    #[arg(long, value_enum)]
    #[serde(default = "legacy_solver")]
    pub solver: Option<crate::fly_cmd::SolverChoice>,
}

/// The solver of a `base.json` written before the solver was recorded: those campaigns were
/// all flown with Clarabel, the default then.
fn legacy_solver() -> Option<crate::fly_cmd::SolverChoice> {
    Some(crate::fly_cmd::SolverChoice::Clarabel)
}

impl BaseOptions {
    /// Builds the base (setup, planner settings, the scenario's dispersion ranges).
    pub fn build_base(&self) -> anyhow::Result<base::Base> {
        let mut b = base::build(&self.name, self.scenario.as_deref(), &self.set)?;
        if let Some(solver) = self.solver {
            b.solver = solver;
        }
        if let Some(p) = &self.aerodb {
            b.setup = base::with_database(b.setup, p)?;
        }
        if let Some(t) = self.t_max_s {
            if !(t.is_finite() && t > 0.0) {
                bail!("--t-max-s must be a positive number of seconds, got {t}");
            }
            b.setup.sim.t_max_s = t;
        }
        b.setup
            .plant
            .validate()
            .with_context(|| format!("base setup `{}`", self.label()))?;
        Ok(b)
    }

    /// Builds the base setup alone.
    pub fn build(&self) -> anyhow::Result<FlightSetup> {
        Ok(self.build_base()?.setup)
    }

    /// The base's label in summaries.
    pub fn label(&self) -> String {
        let mut s = self.name.clone();
        if let Some(p) = &self.scenario {
            s += &format!(" scenario={}", p.display());
        }
        for o in &self.set {
            s += &format!(" set {o}");
        }
        if let Some(p) = &self.aerodb {
            s += &format!(" aerodb={}", p.display());
        }
        if let Some(t) = self.t_max_s {
            s += &format!(" t_max_s={t}");
        }
        if let Some(solver) = self.solver {
            s += &format!(" solver={}", solver.name());
        }
        s
    }
}

/// Options of a campaign run (or a replay).
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Number of runs of the whole campaign.
    #[arg(long, default_value_t = 100)]
    pub runs: u64,
    /// Dispersions: comma-separated from aero, cp, wind, gust, turbulence, mass, engine,
    /// sensors, bus, initial; or all; or none.
    #[arg(long, default_value = "aero")]
    pub disperse: String,
    /// Master seed (run k uses a seed derived from (seed, k) only).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Base setup.
    #[command(flatten)]
    pub base: BaseOptions,
    /// TOML file overriding the dispersion ranges (keys of `DispersionConfig`, e.g.
    /// `cd_rel = [-0.1, 0.1]`; see docs/montecarlo.md); replaces the scenario's
    /// `[dispersions]` table.
    #[arg(long)]
    pub dispersions: Option<PathBuf>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only shard i of n (0-based): runs k with k % n == i.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output directory.
    #[arg(long, default_value = "mc-out")]
    pub out: PathBuf,
    /// Print summary.json on stdout (the human summary goes to stderr).
    #[arg(long)]
    pub json: bool,
    /// Do not draw the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Do not fly the nominal (undispersed) run.
    #[arg(long)]
    pub no_nominal: bool,
    /// Re-fly one run of the campaign in DIR with full telemetry (with --run).
    #[arg(long, requires = "run_index")]
    pub replay: Option<PathBuf>,
    /// The run to replay.
    #[arg(long = "run", requires = "replay")]
    pub run_index: Option<u64>,
}

/// `campaign.json` extension written by the CLI: the base options.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct BaseFile {
    base: BaseOptions,
}

/// Runs `sil mc`; writes reports to `out` (stdout). The work runs on a thread with a large
/// stack (flight setups are big), whatever the caller's stack.
pub fn run(args: McArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let text = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("sil mc".into())
            .stack_size(256 << 20)
            .spawn_scoped(scope, move || {
                let mut buf = Vec::new();
                let r = run_inline(args, &mut buf);
                (buf, r)
            })
            .context("starting the sil mc thread")?
            .join()
            .map_err(|_| anyhow::anyhow!("the sil mc thread panicked"))
    })?;
    out.write_all(&text.0)?;
    text.1
}

fn run_inline(args: McArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    match args.command {
        Some(McCommand::Merge {
            dirs,
            out: dir,
            json,
            no_plots,
        }) => {
            let data = output::merge(&dirs)?;
            let wall: f64 = data.rows.iter().map(|r| r.wall_s).sum();
            let summary = output::summarise(&data, wall, 0);
            output::write_dir(&dir, &data, &summary)?;
            copy_base_file(&dirs[0], &dir)?;
            if !no_plots {
                super::plots::write_all(&dir, &data).map_err(anyhow::Error::msg)?;
            }
            report(out, &summary, json)
        }
        None => {
            if let (Some(dir), Some(k)) = (args.run.replay.clone(), args.run.run_index) {
                replay(&dir, k, out)
            } else {
                campaign(args.run, out)
            }
        }
    }
}

fn copy_base_file(from: &Path, to: &Path) -> anyhow::Result<()> {
    let src = from.join("base.json");
    if src.exists() {
        std::fs::copy(&src, to.join("base.json"))
            .with_context(|| format!("copying {}", src.display()))?;
    }
    Ok(())
}

fn report(out: &mut dyn Write, summary: &output::Summary, json: bool) -> anyhow::Result<()> {
    if json {
        eprint!("{}", summary.human());
        writeln!(out, "{}", serde_json::to_string_pretty(summary)?)?;
    } else {
        write!(out, "{}", summary.human())?;
    }
    Ok(())
}

/// Reads a dispersion-range file.
pub fn read_dispersions(path: &Path) -> anyhow::Result<disperse::DispersionConfig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let cfg: disperse::DispersionConfig =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    cfg.validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(cfg)
}

fn campaign(a: RunArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let groups = disperse::parse_list(&a.disperse).map_err(anyhow::Error::msg)?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(anyhow::Error::msg)?,
        None => Shard::ALL,
    };
    if a.runs == 0 {
        bail!("--runs must be at least 1");
    }
    let jobs = match a.jobs {
        Some(0) => bail!("--jobs must be at least 1"),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut a = a;
    if let Some(p) = &a.base.scenario {
        // Absolute, so `--replay` finds it from any directory.
        a.base.scenario = Some(
            std::fs::canonicalize(p).with_context(|| format!("scenario file {}", p.display()))?,
        );
    }
    let built = a.base.build_base()?;
    let mut spec = CampaignSpec::new(a.runs, a.seed, groups, &a.base.label(), &built.setup);
    spec.base_fingerprint = super::fingerprint_of(&built);
    spec.dispersions = built.dispersions.clone();
    if let Some(p) = &a.dispersions {
        spec.dispersions = read_dispersions(p)?;
    }
    // The handler is in place before the output directory appears (a test waits for it).
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        if let Err(e) = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)) {
            eprintln!(
                "sil mc: warning: Ctrl-C handler not installed ({e}); Ctrl-C will lose the campaign"
            );
        }
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let fly = runner::fly_scvx_base(&built);
    let base_setup = Arc::new(built.setup);
    let planned = (0..spec.runs).filter(|k| shard.contains(*k)).count() as u64;
    let bar = indicatif::ProgressBar::new(planned);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} runs, {msg}, ETA {eta}",
        )
        .map_err(|e| anyhow::anyhow!("progress style: {e}"))?
        .progress_chars("=> "),
    );
    let mut ok = 0u64;
    let result = runner::run(
        &spec,
        base_setup.clone(),
        fly.clone(),
        jobs,
        shard,
        Some(stop.clone()),
        &mut |r: &RunRow| {
            ok += u64::from(r.success);
            bar.inc(1);
            bar.set_message(format!("{ok} successes"));
        },
    );
    bar.finish_and_clear();
    let nominal = if a.no_nominal || shard.index != 0 || result.interrupted {
        None
    } else {
        Some(runner::run_nominal(&spec, &base_setup, &*fly))
    };
    let data = CampaignData {
        file: CampaignFile {
            format: output::FORMAT.into(),
            spec,
            shard,
            runs_done: result.rows.len() as u64,
            missing: result.missing.clone(),
            interrupted: result.interrupted,
        },
        rows: result.rows,
        nominal,
    };
    let summary = output::summarise(&data, result.wall_s, jobs as u64);
    output::write_dir(&a.out, &data, &summary)?;
    let base_file = serde_json::to_string_pretty(&BaseFile {
        base: a.base.clone(),
    })?;
    std::fs::write(a.out.join("base.json"), base_file + "\n")
        .with_context(|| format!("writing {}", a.out.join("base.json").display()))?;
    if !a.no_plots {
        super::plots::write_all(&a.out, &data).map_err(anyhow::Error::msg)?;
    }
    report(out, &summary, a.json)?;
    if result.interrupted {
        // A non-zero exit tells a batch scheduler the shard is incomplete.
        bail!(
            "interrupted: {} runs kept in {}, {} not run",
            data.rows.len(),
            a.out.display(),
            result.missing.len()
        );
    }
    Ok(())
}

fn replay(dir: &Path, k: u64, out: &mut dyn Write) -> anyhow::Result<()> {
    let data = output::read_dir(dir)?;
    let spec = &data.file.spec;
    let bpath = dir.join("base.json");
    let btext =
        std::fs::read_to_string(&bpath).with_context(|| format!("reading {}", bpath.display()))?;
    let bfile: BaseFile = serde_json::from_str(&btext).map_err(|e| {
        anyhow::anyhow!(
            "{}: line {}, column {}: {e}",
            bpath.display(),
            e.line(),
            e.column()
        )
    })?;
    let built = bfile.base.build_base()?;
    let fly = runner::fly_scvx_base(&built);
    let fp = super::fingerprint_of(&built);
    let base_setup = built.setup;
    if fp != spec.base_fingerprint {
        bail!(
            "the base setup `{}` rebuilt today has fingerprint {fp}, the campaign was flown on {}: the code or the data changed",
            spec.base,
            spec.base_fingerprint
        );
    }
    if k >= spec.runs {
        bail!("--run {k}: the campaign has runs 0..{}", spec.runs);
    }
    let (setup, seed, values) = spec.setup_for_run(&base_setup, k);
    let rec = fly(&setup)?;
    let row = RunRow::from_record(k, seed, values, &setup, &rec);
    let rdir = dir.join(format!("replay-{k}"));
    std::fs::create_dir_all(&rdir)?;
    write_telemetry(&rdir.join("telemetry.csv"), &rec)?;
    std::fs::write(
        rdir.join("summary.json"),
        serde_json::to_string_pretty(&rec.summary)? + "\n",
    )?;
    output::write_runs(&rdir.join("row.csv"), spec, std::slice::from_ref(&row))?;
    match data.rows.iter().find(|r| r.index == k) {
        Some(orig) => {
            let diffs = output::diff_rows(spec, orig, &row);
            if diffs.is_empty() {
                writeln!(
                    out,
                    "run {k} (seed {seed}): {} — identical to its campaign row; telemetry in {}",
                    row.outcome,
                    rdir.display()
                )?;
            } else {
                bail!(
                    "run {k} differs from its campaign row:\n  {}",
                    diffs.join("\n  ")
                );
            }
        }
        None => writeln!(
            out,
            "run {k} (seed {seed}): {} — not in this directory's runs.csv (another shard); telemetry in {}",
            row.outcome,
            rdir.display()
        )?,
    }
    Ok(())
}

/// Full telemetry of a replayed run (every recorded row).
fn write_telemetry(path: &Path, rec: &crate::flight::FlightRecord) -> anyhow::Result<()> {
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("creating {}", path.display()))?;
    w.write_record([
        "t_s",
        "mode",
        "x_m",
        "y_m",
        "z_m",
        "vx_mps",
        "vy_mps",
        "vz_mps",
        "q1",
        "q2",
        "q3",
        "q4",
        "wx_rps",
        "wy_rps",
        "wz_rps",
        "mass_kg",
        "thrust_n",
        "gimbal_y_rad",
        "gimbal_z_rad",
        "q_dyn_pa",
    ])?;
    for r in &rec.rows {
        let s = &r.state;
        let mut v = vec![format!("{}", r.t_s), format!("{:?}", r.mode)];
        v.extend(
            s.r_i_m
                .iter()
                .chain(s.v_i_mps.iter())
                .chain(s.q_bi.iter())
                .chain(s.omega_b_rps.iter())
                .map(|x| format!("{x}")),
        );
        v.extend(
            [
                s.mass_kg,
                s.thrust_n,
                s.gimbal_y_rad,
                s.gimbal_z_rad,
                r.diag.q_dyn_pa,
            ]
            .map(|x| format!("{x}")),
        );
        w.write_record(v)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fly_cmd::SolverChoice;

    #[test]
    fn base_json_solver_reads_legacy_default_and_recorded_values() {
        let read = |solver: &str| -> BaseOptions {
            serde_json::from_str(&format!(r#"{{"name": "default", "set": []{solver}}}"#)).unwrap()
        };
        // Written before the solver was recorded: flown with Clarabel.
        assert_eq!(read("").solver, Some(SolverChoice::Clarabel));
        // No --solver: the base scenario's `guidance.solver` (embedded by default).
        let none = read(r#", "solver": null"#);
        assert_eq!(none.solver, None);
        assert_eq!(none.build_base().unwrap().solver, SolverChoice::Embedded);
        let cla = read(r#", "solver": "clarabel""#);
        assert_eq!(cla.build_base().unwrap().solver, SolverChoice::Clarabel);
        assert!(cla.label().ends_with("solver=clarabel"), "{}", cla.label());
    }
}
