//! The real guidance SOCPs: one nominal SCvx guidance call recorded problem by problem.
//!
//! [`Recording`] is a [`ConicSolver`] that keeps a copy ([`OwnedProblem`]) of every problem
//! it is given and delegates the solve to another backend (Clarabel here). [`nominal_call`]
//! runs one guidance call of the built-in default scenario (its initial state and guidance
//! settings, as `sil guide` does) with `K` nodes through it, so the SOCPs are exactly those
//! the flight software solves. `tools socp --dump-guidance DIR` writes them as CBF; the
//! benchmark (`tools socp --bench`) and `tools/tests/socp_guidance.rs` use them directly.

use anyhow::{Context, Result, bail};
use fsw::guidance::Scvx;
use fsw::solver::{
    ClarabelSolver, ConicProblem, ConicSolver, ProblemError, SolveInfo, SolverSettings,
};
use fsw::traj::{PlanReport, PlannerState, Trajectory, TrajectoryPlanner};

use super::cbf::OwnedProblem;

/// Copies a borrowed problem into an owned one.
pub fn to_owned(p: &ConicProblem<'_>) -> OwnedProblem {
    OwnedProblem {
        n: p.n(),
        m: p.m(),
        colptr: p.a.colptr.to_vec(),
        rowval: p.a.rowval.to_vec(),
        nzval: p.a.nzval.to_vec(),
        p: p.p
            .as_ref()
            .map(|q| (q.colptr.to_vec(), q.rowval.to_vec(), q.nzval.to_vec())),
        c: p.c.to_vec(),
        b: p.b.to_vec(),
        cones: p.cones.to_vec(),
        objective_offset: 0.0,
        maximise: false,
    }
}

/// A backend that records every problem (and the inner backend's answer) before returning it.
pub struct Recording<S> {
    /// The backend that actually solves.
    pub inner: S,
    /// Every problem solved, in call order.
    pub problems: Vec<OwnedProblem>,
    /// The inner backend's result for each problem (`Err` kept as its text).
    pub infos: Vec<Result<SolveInfo, ProblemError>>,
}

impl<S> Recording<S> {
    /// Wraps `inner`.
    pub fn new(inner: S) -> Self {
        Self {
            inner,
            problems: Vec::new(),
            infos: Vec::new(),
        }
    }
}

impl<S: ConicSolver> ConicSolver for Recording<S> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        self.problems.push(to_owned(problem));
        let r = self.inner.solve(problem, x, s, z);
        self.infos.push(r);
        r
    }
}

/// One recorded guidance call.
pub struct GuidanceCall {
    /// Node count.
    pub nodes: usize,
    /// The SOCPs in the order SCvx solved them.
    pub problems: Vec<OwnedProblem>,
    /// Clarabel's result for each.
    pub infos: Vec<Result<SolveInfo, ProblemError>>,
    /// The planner's report.
    pub report: PlanReport,
}

/// The built-in default scenario's initial state and guidance settings with `nodes` nodes.
pub fn nominal_inputs(nodes: usize) -> Result<(PlannerState, fsw::guidance::GuidanceSettings)> {
    let sc = sil::scenario::Scenario::parse(
        "",
        "built-in default scenario",
        &[format!("guidance.nodes={nodes}")],
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    let settings = sc
        .guidance_settings()
        .map_err(|(k, m)| anyhow::anyhow!("`{k}`: {m}"))?;
    Ok((sc.initial_state(), settings))
}

/// Runs `f` on a thread with a stack large enough for the planner's inline buffers.
pub fn with_big_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T> {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(f)
        .context("cannot spawn the guidance thread")?
        .join()
        .map_err(|_| anyhow::anyhow!("the guidance thread panicked"))
}

/// Records one cold guidance call of the default scenario with `nodes` nodes (Clarabel at
/// the default 1e-8 tolerances answers each SOCP). The call need not converge (its SOCPs are
/// real guidance SOCPs either way, infeasible ones included); `report` says whether it did.
/// Fails only if no SOCP was solved.
pub fn nominal_call(nodes: usize) -> Result<GuidanceCall> {
    let (state, settings) = nominal_inputs(nodes)?;
    let call = with_big_stack(move || {
        let mut planner = Box::new(Scvx::new(settings));
        let mut rec = Recording::new(ClarabelSolver::new(SolverSettings::default()));
        let mut traj = Trajectory::new();
        let report = planner.plan(&state, &mut rec, &mut traj);
        GuidanceCall {
            nodes,
            problems: rec.problems,
            infos: rec.infos,
            report,
        }
    })?;
    if call.problems.is_empty() {
        bail!(
            "the nominal guidance call (K = {nodes}) solved no SOCP (status {})",
            call.report.status_code
        );
    }
    Ok(call)
}

/// Runs one whole cold guidance call of the default scenario with `nodes` nodes on
/// `solver` (boxed by the caller) and returns its report and wall time in seconds.
pub fn timed_call<S: ConicSolver + Send + 'static>(
    nodes: usize,
    mut solver: Box<S>,
) -> Result<(PlanReport, f64, Box<S>)> {
    let (state, settings) = nominal_inputs(nodes)?;
    with_big_stack(move || {
        let mut planner = Box::new(Scvx::new(settings));
        let mut traj = Trajectory::new();
        let t0 = std::time::Instant::now();
        let report = planner.plan(&state, &mut *solver, &mut traj);
        (report, t0.elapsed().as_secs_f64(), solver)
    })
}
