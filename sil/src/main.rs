//! The `sil` command: see `sil --help`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// rlv software-in-the-loop bench.
#[derive(Parser, Debug)]
#[command(
    name = "sil",
    version,
    about = "rlv software-in-the-loop bench",
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fly one closed-loop flight (the built-in default scenario without --scenario).
    Fly {
        /// Scenario file (TOML).
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Override a scenario key, e.g. `--set initial.mass_kg=11500`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output directory.
        #[arg(long, default_value = "out/fly")]
        out: PathBuf,
        /// Machine-readable summary on stdout.
        #[arg(long)]
        json: bool,
        /// Conic solver of the flight software [default: the scenario's `guidance.solver`,
        /// itself `embedded` by default].
        #[arg(long, value_enum)]
        solver: Option<sil::fly_cmd::SolverChoice>,
        /// Numerical-sensitivity probe: perturb every guidance SOCP's cost vector by this
        /// fraction of its largest coefficient (uniform, seeded), e.g. 1e-10.
        #[arg(long, value_name = "REL")]
        cost_perturbation: Option<f64>,
        /// Seed of the `--cost-perturbation` stream.
        #[arg(long, default_value_t = 1, requires = "cost_perturbation")]
        perturbation_seed: u64,
    },
    /// Fly the paper's cases (Tab. 6, Tab. 7) in paper mode and in the rlv default mode.
    Cases {
        /// Output directory.
        #[arg(long, default_value = "out/cases")]
        out: PathBuf,
        /// Machine-readable results on stdout.
        #[arg(long)]
        json: bool,
        /// Conic solver of the flight software.
        #[arg(long, value_enum, default_value = "embedded")]
        solver: sil::fly_cmd::SolverChoice,
    },
    /// Memory and timing budget of the flight software (memory gated by --check).
    Budget {
        /// Limits file (`budgets.toml`); exit 1 when a memory figure exceeds its limit.
        #[arg(long)]
        check: Option<PathBuf>,
        /// Machine-readable report on stdout.
        #[arg(long)]
        json: bool,
    },
    /// One open-loop guidance solve from the scenario's initial state, with its figures.
    Guide {
        /// Scenario file (TOML); the built-in paper scenario when omitted.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Override a scenario key, e.g. `--set guidance.c_aero=mach_switched`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Machine-readable summary on stdout.
        #[arg(long)]
        json: bool,
        /// Output directory for `trajectory.csv` and `guide.json`.
        #[arg(long, default_value = "out/guide")]
        out: PathBuf,
        /// Time cold and warm guidance calls at K = 20, 30, 50 with every backend (use a
        /// release build).
        #[arg(long)]
        bench: bool,
        /// Repetitions per benchmark case.
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Conic solver of the solve [default: the scenario's `guidance.solver`, itself
        /// `embedded` by default]. `--bench` times every backend.
        #[arg(long, value_enum)]
        solver: Option<sil::fly_cmd::SolverChoice>,
    },
    /// Bus utilities.
    #[command(subcommand)]
    Bus(BusCommand),
    /// Monte-Carlo campaigns: run (a shard of) a campaign, `merge` shards, `--replay` a run.
    Mc(Box<sil::mc::cli::McArgs>),
}

#[derive(Subcommand, Debug)]
enum BusCommand {
    /// Decode a captured byte stream (raw bytes of one direction) into frames.
    Decode {
        /// The capture file.
        file: PathBuf,
        /// One JSON object per frame or error, then a summary object.
        #[arg(long)]
        json: bool,
    },
    /// Replay a bus trace (`trace.bin` of `sil fly --set sim.capture=true`) into a fresh
    /// flight software and check that it emits the recorded downlink byte for byte.
    Replay {
        /// The trace file.
        file: PathBuf,
        /// Replay only the steps up to this flight time, s.
        #[arg(long, value_name = "T")]
        until_s: Option<f64>,
        /// The summary as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Budget { check, json } => {
            match sil::budget_cmd::run(&sil::budget_cmd::BudgetOptions { check, json }) {
                Ok(true) => Ok(()),
                Ok(false) => return ExitCode::from(1),
                Err(e) => Err(e),
            }
        }
        Command::Cases { out, json, solver } => {
            sil::cases_cmd::run(&sil::cases_cmd::CasesOptions { out, json, solver })
        }
        Command::Fly {
            scenario,
            set,
            out,
            json,
            solver,
            cost_perturbation,
            perturbation_seed,
        } => cost_perturbation
            .map(|rel| sil::perturb::CostPerturbation::new(rel, perturbation_seed))
            .transpose()
            .and_then(|cost_perturbation| {
                sil::fly_cmd::run(&sil::fly_cmd::FlyOptions {
                    scenario,
                    overrides: set,
                    out,
                    json,
                    solver,
                    cost_perturbation,
                })
            }),
        Command::Guide {
            scenario,
            set,
            json,
            out,
            bench,
            runs,
            solver,
        } => sil::guide::run(&sil::guide::GuideOptions {
            scenario,
            overrides: set,
            json,
            out,
            bench,
            bench_runs: runs,
            solver,
        }),
        Command::Bus(BusCommand::Decode { file, json }) => {
            sil::busdecode::run(&file, json, &mut std::io::stdout().lock()).map(|_| ())
        }
        Command::Bus(BusCommand::Replay {
            file,
            until_s,
            json,
        }) => sil::busreplay::run(&file, until_s, json),
        Command::Mc(args) => sil::mc::cli::run(*args, &mut std::io::stdout().lock()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sil: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
