//! `sil fly`: one closed-loop flight of a scenario, with its outputs.

use std::path::{Path, PathBuf};

use fsw::guidance::scvx::Scvx;
use fsw::solver::{ClarabelSolver, IpmSolver};

use crate::flight::{FlightRecord, fly_built};
use crate::perturb::{CostPerturbation, PerturbedCost};
use crate::scenario::Scenario;
use crate::setup::from_scenario;

/// Which conic solver the flight software uses.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum SolverChoice {
    /// Clarabel (std, heap): the reference backend.
    Clarabel,
    /// The allocation-free interior-point solver that flies on the target (the default).
    #[default]
    Embedded,
}

impl SolverChoice {
    /// The name used on the command line, in scenario files and in summaries.
    pub const fn name(self) -> &'static str {
        match self {
            SolverChoice::Clarabel => "clarabel",
            SolverChoice::Embedded => "embedded",
        }
    }
}

/// Workspace of the embedded solver in SIL: doubles. Sized for the planner's largest node
/// count (`fsw::traj::MAX_NODES` = 64), whose guidance SOCP needs 95 028 (`requirement()`;
/// its setup peaks at 61 207), plus 10 %, so every `guidance.nodes` a scenario may set fits.
/// K = 50 needs 74 098, K = 30 44 198 (the scalar factor takes the KKT values in place in
/// `L`, and the checked solve's candidate lives in `[dx; dz]`: issue 9 part 12; the Newton
/// step's `d_s` lives in the right-hand side: part 17).
pub const EMBEDDED_F: usize = 104_600;
/// Workspace of the embedded solver in SIL: 32-bit integers. K = 64 guidance needs 60 012
/// (the ordering and its inverse as `u16`, the value maps as `u16` since issue 9 part 28,
/// the cone table and the factor's structure, `L`'s rows and columns since part 17; the KKT
/// pattern and the setup's other scratch live in the float buffer); this is that plus 10 %.
/// K = 50 needs 46 773, K = 30 27 860.
pub const EMBEDDED_I: usize = 66_100;
/// The embedded solver as the flight software holds it in SIL.
pub type EmbeddedSolver = IpmSolver<EMBEDDED_F, EMBEDDED_I>;

/// Options of `sil fly`.
#[derive(Clone, Debug)]
pub struct FlyOptions {
    /// Scenario file; the built-in default when `None`.
    pub scenario: Option<PathBuf>,
    /// `--set key=value` overrides.
    pub overrides: Vec<String>,
    /// Output directory.
    pub out: PathBuf,
    /// JSON summary on stdout.
    pub json: bool,
    /// Solver backend; `None`: the scenario's `guidance.solver`.
    pub solver: Option<SolverChoice>,
    /// Numerical-sensitivity probe: perturb every SOCP's cost vector (`None`: off).
    pub cost_perturbation: Option<CostPerturbation>,
}

/// Loads the scenario of `opts` (file or built-in, with overrides).
pub fn load_scenario(file: Option<&Path>, overrides: &[String]) -> anyhow::Result<Scenario> {
    Ok(match file {
        Some(path) => Scenario::load(path, overrides)?,
        None => Scenario::parse("", "built-in default scenario", overrides)?,
    })
}

/// Flies a scenario with the chosen solver.
pub fn fly_scenario(sc: &Scenario, solver: SolverChoice) -> anyhow::Result<FlightRecord> {
    fly_scenario_perturbed(sc, solver, None)
}

/// Flies a scenario with the chosen solver, optionally behind the cost-perturbation probe
/// ([`crate::perturb`]).
pub fn fly_scenario_perturbed(
    sc: &Scenario,
    solver: SolverChoice,
    perturbation: Option<CostPerturbation>,
) -> anyhow::Result<FlightRecord> {
    let flight = from_scenario(sc)?;
    let g = flight.guidance;
    let p = perturbation;
    let mut record = match solver {
        SolverChoice::Clarabel => fly_built(&flight.setup, move || {
            (
                Scvx::new(g),
                PerturbedCost::new(ClarabelSolver::default(), p),
            )
        }),
        SolverChoice::Embedded => fly_built(&flight.setup, move || {
            (Scvx::new(g), PerturbedCost::new(EmbeddedSolver::new(), p))
        }),
    }?;
    record.summary.solver = Some(solver.name().into());
    record.summary.cost_perturbation = perturbation;
    Ok(record)
}

/// A flight's bus trace (`fsw::replay` format): the header (the planner's settings and the
/// solver backend, which the flight software gets as construction arguments) followed by
/// the recorded steps ([`FlightRecord::trace_steps`], recorded when `sim.capture`).
/// `sil bus replay` and `xtarget/` replay it.
pub fn bus_trace(
    settings: &fsw::guidance::GuidanceSettings,
    solver: SolverChoice,
    steps: &[u8],
) -> anyhow::Result<Vec<u8>> {
    use fsw::replay::{HEADER_BYTES, MAX_SETTINGS_BYTES, TraceSolver, write_header};
    let mut out = vec![0u8; HEADER_BYTES + MAX_SETTINGS_BYTES];
    let backend = match solver {
        SolverChoice::Embedded => TraceSolver::Embedded,
        SolverChoice::Clarabel => TraceSolver::Clarabel,
    };
    let n = write_header(settings, backend, &mut out)
        .map_err(|e| anyhow::anyhow!("bus trace header: {e}"))?;
    out.truncate(n);
    out.extend_from_slice(steps);
    Ok(out)
}

/// Runs the command.
pub fn run(opts: &FlyOptions) -> anyhow::Result<()> {
    let sc = load_scenario(opts.scenario.as_deref(), &opts.overrides)?;
    let solver = opts.solver.unwrap_or(sc.guidance.solver);
    match opts.cost_perturbation {
        None => eprintln!("sil fly: scenario `{}` ({solver:?} solver)", sc.name),
        Some(p) => eprintln!(
            "sil fly: scenario `{}` ({solver:?} solver, SOCP costs perturbed by {:e} of |c|, seed {})",
            sc.name, p.rel, p.seed
        ),
    }
    let record = fly_scenario_perturbed(&sc, solver, opts.cost_perturbation)?;
    let flight = from_scenario(&sc)?;
    let settings = flight.guidance;
    let report = crate::report::ReportOptions {
        guidance_aero: Some(crate::report::GuidanceAero::from_settings(&settings)),
        ..Default::default()
    };
    let mut written = crate::report::write_outputs(&record, &opts.out, &report)?;
    if !record.trace_steps.is_empty() {
        // A flight the replay cannot reproduce gets no trace: host-clock cycle counts and
        // perturbed SOCP costs are not in the trace.
        if flight.setup.sim.host_cycle_counter || opts.cost_perturbation.is_some() {
            eprintln!(
                "sil fly: no trace.bin: flights with sim.host_cycle_counter or --cost-perturbation do not replay"
            );
        } else {
            let path = opts.out.join("trace.bin");
            let trace = bus_trace(&settings, solver, &record.trace_steps)?;
            std::fs::write(&path, trace)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
            written.files.push(path);
        }
    }
    eprint!("{}", crate::report::human_summary(&record.summary));
    if let Some(r) = &record.summary.refusal {
        eprintln!("{r}");
    }
    eprintln!(
        "{} files written to {}",
        written.files.len(),
        opts.out.display()
    );
    if opts.json {
        println!("{}", serde_json::to_string(&record.summary)?);
    }
    Ok(())
}
