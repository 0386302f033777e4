//! The SCvx planner: successive convexification with virtual control, a hard trust region
//! and the accept/reject ratio test of Mao, Szmuk and Açıkmeşe (2016).
//!
//! Each iteration linearises the dynamics about the reference iterate (exact FOH
//! discretisation, [`super::discretize`]), solves the convex subproblem, evaluates the
//! nonlinear merit `J = objective + w_vc * sum |defect|_1` at the candidate and accepts it
//! when the ratio of actual to predicted decrease is at least `rho0`; the radius shrinks
//! below `rho1` and grows above `rho2`. The call converges when the step is below
//! `step_tol` and the nonlinear dynamics defect (what virtual control must absorb) is below
//! `vc_tol`; it reports the target unreachable when the iterates stop moving while virtual
//! control remains.
//!
//! Subproblem (nondimensional, `K` nodes, `tau_k = k / (K - 1)`, `sigma` = time of flight):
//!
//! ```text
//! min   -m_{K-1} (MinFuel) or sigma (MinTime)  +  w_vc sum_k |nu_k|_1
//! s.t.  x_0 = x_init;  x_{k+1} = Phi_k x_k + B-_k u_k + B+_k u_{k+1} + S_k sigma + z_k + nu_k
//!       r_{K-1} = r_target, v_{K-1} = v_target   [T_{K-1,y} = T_{K-1,z} = 0]
//!       m_k >= m_dry;  d^_k . T_k >= T_min  (d^_k = T^_k / |T^_k|: lower bound linearised)
//!       |T_k| <= T_max;  |T_k| <= T_{k,x} / cos(theta_max)
//!       |r_{k,yz} - r_t,yz| <= cot(gamma_gs) (r_{k,x} - r_t,x)                 [k >= 1]
//!       |T_{k+1} / |T^_{k+1}| - T_k / |T^_k|| <= omega_max sigma / (K - 1)       [rate]
//!       |T_{k+1} - T_k| <= Tdot_max sigma / (K - 1)                              [slew]
//!       sigma_min <= sigma <= sigma_max,  |sigma - sigma^| <= r
//!       |(x_k, u_k) - (x^_k, u^_k)|_2 <= r                                       [trust region]
//! ```

use super::discretize::{self, IntervalMatrices};
use super::model::{DragModel, NU, NX, Scales, Vehicle};
use super::settings::{CAeroMode, GuidanceSettings, MAX_SCVX_ITERATIONS, Objective, SettingsError};
use super::socp::{Emitter, MAX_ROWS, MAX_VARS, Socp};
use crate::atmos;
use crate::solver::{Cone, ConicSolver, SolveStatus};
use crate::traj::{MAX_NODES, Node, PlanReport, PlannerState, Trajectory, TrajectoryPlanner};

/// Outcome of a guidance call (`PlanReport::status_code` is `status as u8`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum GuidanceStatus {
    /// Converged; the trajectory was written.
    Converged = 0,
    /// The iteration cap was reached before convergence; nothing written.
    IterationLimit = 1,
    /// The iterates stopped moving while virtual control remained: the target is not
    /// reachable under the constraints (e.g. too little propellant); nothing written.
    Infeasible = 2,
    /// The conic solver failed repeatedly; nothing written.
    SolverFailure = 3,
    /// The state or the settings were refused; nothing written.
    InvalidInput = 4,
    /// The subproblem did not fit the fixed buffers or was malformed; nothing written.
    ProblemError = 5,
    /// No call made yet.
    NotRun = 255,
}

/// One SCvx iteration, for telemetry and the `sil guide` report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationRecord {
    /// Conic solver outcome.
    pub solver_status: SolveStatus,
    /// Interior-point iterations.
    pub solver_iterations: u32,
    /// Trust radius used.
    pub radius: f64,
    /// Ratio of actual to predicted merit decrease (NaN when not evaluated).
    pub rho: f64,
    /// Largest step component (nondimensional).
    pub step: f64,
    /// Largest virtual-control component of the subproblem solution (nondimensional).
    pub virtual_control: f64,
    /// Largest nonlinear defect at the candidate (nondimensional).
    pub defect: f64,
    /// Objective of the candidate (nondimensional: `-m_f / m_0` or `t_f / t_scale`).
    pub objective: f64,
    /// Candidate accepted as the new reference.
    pub accepted: bool,
    /// The solution left the subproblem's trust region (by more than 1e-4 of the radius):
    /// not a solution, counted as a failed subproblem whatever `solver_status` says.
    pub outside_trust_region: bool,
}

impl IterationRecord {
    const EMPTY: Self = Self {
        solver_status: SolveStatus::NumericalError,
        solver_iterations: 0,
        radius: 0.0,
        rho: f64::NAN,
        step: 0.0,
        virtual_control: 0.0,
        defect: 0.0,
        objective: 0.0,
        accepted: false,
        outside_trust_region: false,
    };
}

/// Statistics of the last call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CallStats {
    /// Outcome.
    pub status: GuidanceStatus,
    /// The call started from the previous solution.
    pub warm_started: bool,
    /// SCvx iterations.
    pub iterations: usize,
    /// Rejected candidate steps.
    pub rejected: usize,
    /// The call ended on a failed subproblem around an accepted, dynamically feasible
    /// iterate, which was returned as converged (see `docs/guidance.md`).
    pub stalled: bool,
    /// Per-iteration log (first `iterations` entries).
    pub log: [IterationRecord; MAX_SCVX_ITERATIONS],
    /// Time of flight of the final iterate, s.
    pub tf_s: f64,
    /// Final mass of the final iterate, kg.
    pub final_mass_kg: f64,
    /// Largest virtual-control component of the last subproblem (nondimensional).
    pub max_virtual_control: f64,
    /// Largest nonlinear defect of the final iterate (nondimensional).
    pub max_defect: f64,
    /// Drag model used.
    pub drag: DragModel,
    /// Variables, rows and nonzeros of the subproblem.
    pub problem_size: (usize, usize, usize),
    /// The settings refusal, for [`GuidanceStatus::InvalidInput`].
    pub settings_error: Option<SettingsError>,
}

impl CallStats {
    const EMPTY: Self = Self {
        status: GuidanceStatus::NotRun,
        warm_started: false,
        iterations: 0,
        rejected: 0,
        stalled: false,
        log: [IterationRecord::EMPTY; MAX_SCVX_ITERATIONS],
        tf_s: 0.0,
        final_mass_kg: 0.0,
        max_virtual_control: 0.0,
        max_defect: 0.0,
        drag: DragModel::Constant(0.0),
        problem_size: (0, 0, 0),
        settings_error: None,
    };

    /// The records of the iterations run.
    pub fn records(&self) -> &[IterationRecord] {
        &self.log[..self.iterations.min(MAX_SCVX_ITERATIONS)]
    }
}

/// One reference or candidate iterate (nondimensional) with its discretisation.
struct Iterate {
    x: [[f64; NX]; MAX_NODES],
    u: [[f64; NU]; MAX_NODES],
    sigma: f64,
    mats: [IntervalMatrices; MAX_NODES - 1],
    merit: f64,
    objective: f64,
    max_defect: f64,
}

impl Iterate {
    const fn new() -> Self {
        Self {
            x: [[0.0; NX]; MAX_NODES],
            u: [[0.0; NU]; MAX_NODES],
            sigma: 1.0,
            mats: [IntervalMatrices::ZERO; MAX_NODES - 1],
            merit: 0.0,
            objective: 0.0,
            max_defect: 0.0,
        }
    }
}

/// Nondimensional constants of one call.
#[derive(Clone, Copy)]
struct Nd {
    k: usize,
    x_init: [f64; NX],
    r_t: [f64; 3],
    v_t: [f64; 3],
    m_dry: f64,
    t_min: f64,
    t_max: f64,
    sec_point: f64,
    cot_glide: f64,
    rate_coef: f64,
    slew_coef: f64,
    slew: bool,
    sigma_min: f64,
    sigma_max: f64,
    glide: bool,
    rate: bool,
    vertical: bool,
    objective: Objective,
    w_vc: f64,
    aero: Option<AeroCone>,
    /// Approach funnel `|v_yz - v_t,yz| <= c0 + c1 (h - h_t)` (nondimensional `c0`, `c1`).
    funnel: Option<(f64, f64)>,
}

/// The aerodynamic cone's constants (see `GuidanceSettings::aero_cone_enabled`).
#[derive(Clone, Copy)]
struct AeroCone {
    /// Length scale, m (altitude from the nondimensional state).
    length_m: f64,
    /// Velocity scale, m/s.
    speed_mps: f64,
    /// Angle times dynamic pressure, rad Pa.
    rad_pa: f64,
    /// Wind forecast (the cone's axis is the anti-airspeed direction).
    wind: super::settings::WindTable,
    /// Angle bounds, rad.
    min_rad: f64,
    /// Upper angle bound, rad.
    max_rad: f64,
}

impl AeroCone {
    /// Unit anti-airspeed direction and the secant of the allowed angle at a node.
    fn at(&self, x: &[f64; NX]) -> ([f64; 3], f64) {
        let (w, _) = self.wind.at(x[1] * self.length_m);
        let v = [
            x[4] - w[0] / self.speed_mps,
            x[5] - w[1] / self.speed_mps,
            x[6] - w[2] / self.speed_mps,
        ];
        let n = norm3(&v);
        if !(n > 1e-9) {
            return ([1.0, 0.0, 0.0], 1.0 / libm::cos(self.max_rad));
        }
        let d = [-v[0] / n, -v[1] / n, -v[2] / n];
        let speed = n * self.speed_mps;
        let rho = crate::atmos::sample(x[1] * self.length_m).density_kgpm3;
        let q = 0.5 * rho * speed * speed;
        let angle = if q > 0.0 {
            self.rad_pa / q
        } else {
            self.max_rad
        };
        let angle = angle.clamp(self.min_rad, self.max_rad);
        (d, 1.0 / libm::cos(angle))
    }
}

/// A candidate whose largest defect is below this multiple of `vc_tol` and whose objective
/// improves is accepted by the filter test.
const FILTER_DEFECT_FACTOR: f64 = 100.0;

/// A call whose subproblem fails around an accepted iterate with a nonlinear defect below
/// this multiple of `vc_tol` returns that iterate as converged (the defect is relative to the
/// distance to the target: 10 x 1e-6 is 0.3 m at 30 km).
const STALL_DEFECT_FACTOR: f64 = 10.0;

/// A subproblem solution is checked against its own trust region, a hard constraint of the
/// subproblem (`‖(x_j, u_j) − ref_j‖ ≤ radius` at every node): one that leaves it by more
/// than this fraction of the radius (plus [`TRUST_CHECK_ABS`]) is not a solution, whatever
/// the solver's status says, and counts as a failed subproblem. A solver that declares
/// `Solved` from a diverged iterate (relative residuals and gap small because the iterate's
/// norm is huge) is caught here. The solvers' feasibility tolerance (1e-8, relative) is
/// far inside it.
const TRUST_CHECK_REL: f64 = 1e-4;
/// See [`TRUST_CHECK_REL`] (nondimensional units).
const TRUST_CHECK_ABS: f64 = 1e-6;

/// Stagnation exit: a call whose subproblems have needed virtual control above
/// `STAGNATION_VC_FACTOR * vc_tol` for `STAGNATION_WINDOW` solved subproblems without the
/// smallest one shrinking by `STAGNATION_RATIO` ends as `Infeasible` (after at least
/// `STAGNATION_MIN_ITERATIONS`). Such a call is linearly infeasible far from the tolerance
/// (the wind has carried the vehicle beyond its crossrange, too little propellant): the
/// remaining iterations of the limit only halve and double the trust region around it.
const STAGNATION_VC_FACTOR: f64 = 100.0;
/// See [`STAGNATION_VC_FACTOR`].
const STAGNATION_WINDOW: usize = 6;
/// See [`STAGNATION_VC_FACTOR`].
const STAGNATION_RATIO: f64 = 0.9;
/// See [`STAGNATION_VC_FACTOR`].
const STAGNATION_MIN_ITERATIONS: usize = 8;

/// A call ends in `SolverFailure` after this many consecutive failed subproblems (each
/// failure halves the trust radius first). In the logged 100-run `all` campaign no call that
/// converged ever had two failures in a row, while every `SolverFailure` call had three.
pub(super) const SUBPROBLEM_FAILURE_LIMIT: usize = 2;

/// The aerodynamic cones stop following the iterates once an accepted iterate's nonlinear
/// defect is below this multiple of `vc_tol` (or after the first rejected step).
const CONE_FREEZE_DEFECT_FACTOR: f64 = 100.0;

const fn col_x(k: usize) -> usize {
    10 * k
}
const fn col_u(k: usize) -> usize {
    10 * k + 7
}
const fn col_nu(kn: usize, k: usize) -> usize {
    10 * kn + 14 * k
}
const fn col_mu(kn: usize, k: usize) -> usize {
    10 * kn + 14 * k + 7
}
const fn col_sigma(kn: usize) -> usize {
    10 * kn + 14 * (kn - 1)
}

fn norm3(v: &[f64]) -> f64 {
    let s: f64 = v.iter().take(3).map(|a| a * a).sum();
    libm::sqrt(s)
}

/// Writes every row of the subproblem (same sequence in pattern and value passes).
fn emit(
    em: &mut Emitter<'_>,
    nd: &Nd,
    it: &Iterate,
    cone: &[ConeNode; MAX_NODES],
    radius: f64,
    pattern: bool,
) {
    let k = nd.k;
    let sig = col_sigma(k);
    let mut n_zero = 0;
    // Initial state.
    for i in 0..NX {
        em.e(col_x(0) + i, 1.0);
        em.end_row(nd.x_init[i]);
        n_zero += 1;
    }
    // Dynamics.
    for j in 0..k - 1 {
        let m = &it.mats[j];
        for i in 0..NX {
            for l in 0..NX {
                em.e(col_x(j) + l, -m.phi[i][l]);
            }
            for l in 0..NU {
                em.e(col_u(j) + l, -m.b_minus[i][l]);
            }
            em.e(col_x(j + 1) + i, 1.0);
            for l in 0..NU {
                em.e(col_u(j + 1) + l, -m.b_plus[i][l]);
            }
            em.e(sig, -m.s[i]);
            em.e(col_nu(k, j) + i, -1.0);
            em.end_row(m.z[i]);
            n_zero += 1;
        }
    }
    // Terminal position and velocity.
    for i in 0..6 {
        em.e(col_x(k - 1) + 1 + i, 1.0);
        em.end_row(if i < 3 { nd.r_t[i] } else { nd.v_t[i - 3] });
        n_zero += 1;
    }
    if nd.vertical {
        for i in 1..3 {
            em.e(col_u(k - 1) + i, 1.0);
            em.end_row(0.0);
            n_zero += 1;
        }
    }
    if pattern {
        em.cone(Cone::Zero(n_zero));
    }
    // Nonnegative rows.
    let mut n_pos = 0;
    for j in 0..k {
        em.e(col_x(j), -1.0);
        em.end_row(-nd.m_dry);
        n_pos += 1;
    }
    for j in 0..k {
        let u = &it.u[j];
        let n = norm3(u);
        let d = if n > 1e-9 {
            [u[0] / n, u[1] / n, u[2] / n]
        } else {
            [1.0, 0.0, 0.0]
        };
        for l in 0..NU {
            em.e(col_u(j) + l, -d[l]);
        }
        em.end_row(-nd.t_min);
        n_pos += 1;
    }
    for j in 0..k - 1 {
        for i in 0..NX {
            em.e(col_nu(k, j) + i, 1.0);
            em.e(col_mu(k, j) + i, -1.0);
            em.end_row(0.0);
            em.e(col_nu(k, j) + i, -1.0);
            em.e(col_mu(k, j) + i, -1.0);
            em.end_row(0.0);
            n_pos += 2;
        }
    }
    em.e(sig, 1.0);
    em.end_row(nd.sigma_max);
    em.e(sig, -1.0);
    em.end_row(-nd.sigma_min);
    em.e(sig, 1.0);
    em.end_row(it.sigma + radius);
    em.e(sig, -1.0);
    em.end_row(radius - it.sigma);
    n_pos += 4;
    if pattern {
        em.cone(Cone::Nonnegative(n_pos));
    }
    // Thrust magnitude and pointing.
    for j in 0..k {
        em.end_row(nd.t_max);
        for l in 0..NU {
            em.e(col_u(j) + l, -1.0);
            em.end_row(0.0);
        }
        if pattern {
            em.cone(Cone::SecondOrder(4));
        }
        em.e(col_u(j), -nd.sec_point);
        em.end_row(0.0);
        for l in 0..NU {
            em.e(col_u(j) + l, -1.0);
            em.end_row(0.0);
        }
        if pattern {
            em.cone(Cone::SecondOrder(4));
        }
    }
    // Aerodynamic cone: sec(angle) (d . u) >= |u| with d = -v / |v| of the previous iterate.
    if nd.aero.is_some() {
        for (j, &(d, sec)) in cone.iter().enumerate().take(k) {
            for l in 0..NU {
                em.e(col_u(j) + l, -sec * d[l]);
            }
            em.end_row(0.0);
            for l in 0..NU {
                em.e(col_u(j) + l, -1.0);
                em.end_row(0.0);
            }
            if pattern {
                em.cone(Cone::SecondOrder(4));
            }
        }
    }
    // Glide slope.
    if nd.glide {
        for j in 1..k {
            em.e(col_x(j) + 1, -nd.cot_glide);
            em.end_row(-nd.cot_glide * nd.r_t[0]);
            em.e(col_x(j) + 2, -1.0);
            em.end_row(-nd.r_t[1]);
            em.e(col_x(j) + 3, -1.0);
            em.end_row(-nd.r_t[2]);
            if pattern {
                em.cone(Cone::SecondOrder(3));
            }
        }
    }
    // Approach funnel.
    if let Some((c0, c1)) = nd.funnel {
        for j in 1..k {
            em.e(col_x(j) + 1, -c1);
            em.end_row(c0 - c1 * nd.r_t[0]);
            em.e(col_x(j) + 5, -1.0);
            em.end_row(-nd.v_t[1]);
            em.e(col_x(j) + 6, -1.0);
            em.end_row(-nd.v_t[2]);
            if pattern {
                em.cone(Cone::SecondOrder(3));
            }
        }
    }
    // Thrust-direction rate.
    if nd.rate {
        // The cone bounds the chord |d_{k+1} - d_k| = 2 sin(angle / 2); scaling the
        // coefficient by sin(x) / x with x = omega dt^ / 2 makes the bound exact on the
        // angle at the reference time of flight.
        let x = 0.5 * nd.rate_coef * it.sigma;
        let sinc = if x > 1e-8 { libm::sin(x) / x } else { 1.0 };
        let rate_coef = nd.rate_coef * sinc;
        for j in 0..k - 1 {
            let n0 = norm3(&it.u[j]).max(nd.t_min);
            let n1 = norm3(&it.u[j + 1]).max(nd.t_min);
            em.e(sig, -rate_coef);
            em.end_row(0.0);
            for l in 0..NU {
                em.e(col_u(j) + l, 1.0 / n0);
                em.e(col_u(j + 1) + l, -1.0 / n1);
                em.end_row(0.0);
            }
            if pattern {
                em.cone(Cone::SecondOrder(4));
            }
        }
    }
    // Thrust-vector slew rate.
    if nd.slew {
        for j in 0..k - 1 {
            em.e(sig, -nd.slew_coef);
            em.end_row(0.0);
            for l in 0..NU {
                em.e(col_u(j) + l, 1.0);
                em.e(col_u(j + 1) + l, -1.0);
                em.end_row(0.0);
            }
            if pattern {
                em.cone(Cone::SecondOrder(4));
            }
        }
    }
    // Trust region.
    for j in 0..k {
        em.end_row(radius);
        for i in 0..NX {
            em.e(col_x(j) + i, -1.0);
            em.end_row(-it.x[j][i]);
        }
        for l in 0..NU {
            em.e(col_u(j) + l, -1.0);
            em.end_row(-it.u[j][l]);
        }
        if pattern {
            em.cone(Cone::SecondOrder(11));
        }
    }
    if pattern {
        for j in 0..k - 1 {
            for i in 0..NX {
                em.cost(col_mu(k, j) + i, nd.w_vc);
            }
        }
        match nd.objective {
            Objective::MinFuel => em.cost(col_x(k - 1), -1.0),
            Objective::MinTime => em.cost(sig, 1.0),
        }
    }
}

/// The SCvx guidance law with all its buffers (large: keep it in a static, a box or a
/// big-stack thread; construct with [`Scvx::new`]).
pub struct Scvx {
    settings: GuidanceSettings,
    socp: Socp,
    xs: [f64; MAX_VARS],
    ss: [f64; MAX_ROWS],
    zs: [f64; MAX_ROWS],
    iter: [Iterate; 2],
    cur: usize,
    prev: Trajectory,
    prev_valid: bool,
    scratch: Trajectory,
    stats: CallStats,
    c_base: [f64; MAX_VARS],
    cone: [ConeNode; MAX_NODES],
    /// The cones with which the current reference was computed.
    cone_ref: [ConeNode; MAX_NODES],
}

/// Axis (unit anti-airspeed direction) and secant of the half-angle of the aerodynamic cone
/// at one node.
type ConeNode = ([f64; 3], f64);

impl Scvx {
    /// A planner with the given settings (validated at each call).
    pub const fn new(settings: GuidanceSettings) -> Self {
        Self {
            settings,
            socp: Socp::new(),
            xs: [0.0; MAX_VARS],
            ss: [0.0; MAX_ROWS],
            zs: [0.0; MAX_ROWS],
            iter: [Iterate::new(), Iterate::new()],
            cur: 0,
            prev: Trajectory::new(),
            prev_valid: false,
            scratch: Trajectory::new(),
            stats: CallStats::EMPTY,
            c_base: [0.0; MAX_VARS],
            cone: [([1.0, 0.0, 0.0], 1.0); MAX_NODES],
            cone_ref: [([1.0, 0.0, 0.0], 1.0); MAX_NODES],
        }
    }

    /// Replaces the settings after validating them; the warm-start memory is dropped.
    pub fn configure(&mut self, settings: GuidanceSettings) -> Result<(), SettingsError> {
        settings.validate()?;
        self.settings = settings;
        self.prev_valid = false;
        Ok(())
    }

    /// The settings in use.
    pub fn settings(&self) -> &GuidanceSettings {
        &self.settings
    }

    /// Statistics of the last call.
    pub fn last_call(&self) -> &CallStats {
        &self.stats
    }

    /// Forgets the previous solution: the next call starts from a fresh guess and its first
    /// subproblem offers the solver no starting point.
    pub fn reset_warm_start(&mut self) {
        self.prev_valid = false;
    }

    /// The drag model a call from `state` would use.
    pub fn drag_model(settings: &GuidanceSettings, state: &PlannerState) -> Option<DragModel> {
        match settings.c_aero {
            CAeroMode::Fixed(c) => Some(DragModel::Constant(c)),
            CAeroMode::MachSwitched {
                supersonic,
                subsonic,
                width,
            } => Some(DragModel::MachSwitched {
                supersonic,
                subsonic,
                width,
            }),
            CAeroMode::Adapted => {
                let a = atmos::sample(state.r_i_m[0]).sound_speed_mps;
                let mach = norm3(&state.v_i_mps) / a;
                settings.cd_table.eval(mach).map(DragModel::Constant)
            }
        }
    }

    /// The vehicle model for `settings` with drag model `drag`.
    pub fn vehicle(settings: &GuidanceSettings, drag: DragModel) -> Vehicle {
        Vehicle {
            inv_exhaust_speed: 1.0 / (settings.isp_s * settings.g0_mps2),
            nozzle_area_m2: settings.nozzle_area_m2,
            s_ref_m2: settings.s_ref_m2,
            gravity_mps2: settings.gravity_mps2,
            drag,
            wind: settings.wind,
        }
    }

    fn fail(&mut self, status: GuidanceStatus) -> PlanReport {
        self.report(status, false)
    }

    /// Records `status` and reports the call from the statistics.
    fn report(&mut self, status: GuidanceStatus, converged: bool) -> PlanReport {
        self.stats.status = status;
        PlanReport {
            converged,
            iterations: self.stats.iterations as u16,
            solver_iterations: self
                .stats
                .records()
                .iter()
                .map(|r| r.solver_iterations)
                .sum(),
            tf_s: self.stats.tf_s,
            final_mass_kg: self.stats.final_mass_kg,
            max_virtual_control: self.stats.max_virtual_control,
            status_code: status as u8,
        }
    }

    fn state_ok(&self, s: &PlannerState) -> bool {
        let finite = s.t_s.is_finite()
            && s.mass_kg.is_finite()
            && s.r_i_m.iter().chain(&s.v_i_mps).all(|v| v.is_finite());
        finite
            && s.mass_kg > self.settings.dry_mass_kg
            && s.r_i_m[0] > self.settings.target_r_i_m[0]
    }

    /// Fills the reference iterate with the cold (straight-line) or warm (shifted) guess.
    fn initial_guess(
        &mut self,
        state: &PlannerState,
        sc: &Scales,
        nd: &Nd,
        x0si: &[f64; NX],
    ) -> bool {
        let st = self.settings;
        let k = nd.k;
        let warm = st.warm_start
            && self.prev_valid
            && self
                .prev
                .end_time_s()
                .is_some_and(|end| end - state.t_s >= st.tf_min_s);
        let it = &mut self.iter[self.cur];
        let mut sample_ok = true;
        if warm {
            let end = self.prev.end_time_s().unwrap_or(state.t_s);
            let tf = (end - state.t_s).clamp(st.tf_min_s, st.tf_max_s);
            it.sigma = tf / sc.time_s;
            for j in 0..k {
                let t = state.t_s + tf * j as f64 / (k - 1) as f64;
                match self.prev.sample(t) {
                    Some(n) => {
                        let xs = [
                            n.mass_kg.max(st.dry_mass_kg),
                            n.r_i_m[0],
                            n.r_i_m[1],
                            n.r_i_m[2],
                            n.v_i_mps[0],
                            n.v_i_mps[1],
                            n.v_i_mps[2],
                        ];
                        it.x[j] = sc.state_nd(&xs);
                        it.u[j] = sc.control_nd(&n.thrust_i_n);
                    }
                    None => sample_ok = false,
                }
            }
        } else {
            it.sigma = st.tf_guess_s / sc.time_s;
            let m_end = 0.5 * (state.mass_kg + st.dry_mass_kg);
            for j in 0..k {
                let w = j as f64 / (k - 1) as f64;
                let mut xs = [0.0; NX];
                xs[0] = state.mass_kg + w * (m_end - state.mass_kg);
                for i in 0..3 {
                    xs[1 + i] = state.r_i_m[i] + w * (st.target_r_i_m[i] - state.r_i_m[i]);
                    xs[4 + i] = state.v_i_mps[i] + w * (st.target_v_i_mps[i] - state.v_i_mps[i]);
                }
                it.x[j] = sc.state_nd(&xs);
                let hover = (xs[0] * st.gravity_mps2).clamp(st.thrust_min_n, st.thrust_max_n);
                it.u[j] = sc.control_nd(&[hover, 0.0, 0.0]);
            }
        }
        // The guess starts exactly at the current state and ends at the target.
        it.x[0] = sc.state_nd(x0si);
        if let Some(last) = it.x.get_mut(k - 1) {
            last[1..4].copy_from_slice(&nd.r_t);
            last[4..7].copy_from_slice(&nd.v_t);
        }
        // Thrust magnitudes inside the bounds keep the first subproblem feasible.
        for u in it.u.iter_mut().take(k) {
            let n = norm3(u);
            if n < nd.t_min || n > nd.t_max || !n.is_finite() {
                let target = if n.is_finite() {
                    n.clamp(nd.t_min, nd.t_max)
                } else {
                    nd.t_min
                };
                if n > 1e-12 && n.is_finite() {
                    for c in u.iter_mut() {
                        *c *= target / n;
                    }
                } else {
                    *u = [target, 0.0, 0.0];
                }
            }
        }
        // A cold guess thrusts against the guessed airspeed when the aerodynamic cone is on,
        // so the first subproblem starts inside the cone (its trust region is centred on
        // the guess).
        if let (false, Some(aero)) = (warm, &nd.aero) {
            for j in 0..k {
                let (d, _) = aero.at(&it.x[j]);
                let n = norm3(&it.u[j]);
                it.u[j] = [n * d[0], n * d[1], n * d[2]];
            }
        }
        it.sigma = it.sigma.clamp(nd.sigma_min, nd.sigma_max);
        self.stats.warm_started = warm && sample_ok;
        sample_ok
    }

    /// The largest distance `‖(x_j, u_j) − ref_j‖` over the nodes between the subproblem's
    /// solution (in `xs`) and iterate `which` (its reference): what the trust region bounds.
    /// NaN when the solution holds one.
    fn largest_node_step(&self, k: usize, which: usize) -> f64 {
        let refi = &self.iter[which];
        let mut largest: f64 = 0.0;
        for j in 0..k {
            let mut sq = 0.0;
            for i in 0..NX {
                let d = self.xs[col_x(j) + i] - refi.x[j][i];
                sq += d * d;
            }
            for i in 0..NU {
                let d = self.xs[col_u(j) + i] - refi.u[j][i];
                sq += d * d;
            }
            let n = libm::sqrt(sq);
            largest = if n > largest || n.is_nan() {
                n
            } else {
                largest
            };
        }
        largest
    }

    /// Re-centres the aerodynamic cones on the airspeed of iterate `which`.
    fn update_cone(&mut self, nd: &Nd, which: usize) {
        if let Some(aero) = &nd.aero {
            for (c, x) in self.cone.iter_mut().zip(&self.iter[which].x).take(nd.k) {
                *c = aero.at(x);
            }
        }
    }

    /// Discretises iterate `which` and evaluates its merit; `false` on non-finite values.
    fn discretise(&mut self, which: usize, veh: &Vehicle, sc: &Scales, nd: &Nd) -> bool {
        let st = self.settings;
        let k = nd.k;
        let dtau = 1.0 / (k - 1) as f64;
        let it = &mut self.iter[which];
        let mut defect_l1 = 0.0;
        let mut defect_max: f64 = 0.0;
        let dead_zone = 0.5 * st.vc_tol;
        for j in 0..k - 1 {
            let m = discretize::interval(
                veh,
                sc,
                &it.x[j],
                &it.u[j],
                &it.u[j + 1],
                it.sigma,
                dtau,
                st.substeps,
            );
            for i in 0..NX {
                let d = (it.x[j + 1][i] - m.x_end[i]).abs();
                // Defects below the dead zone count as zero in the merit, so that near
                // convergence the ratio test follows the objective instead of the
                // integration-level noise of a dynamically feasible iterate.
                defect_l1 += (d - dead_zone).max(0.0);
                defect_max = defect_max.max(d);
            }
            it.mats[j] = m;
        }
        let obj = match nd.objective {
            Objective::MinFuel => -it.x[k - 1][0],
            Objective::MinTime => it.sigma,
        };
        it.merit = obj + nd.w_vc * defect_l1;
        it.objective = obj;
        it.max_defect = defect_max;
        it.merit.is_finite()
    }

    fn write_output(
        &mut self,
        state: &PlannerState,
        sc: &Scales,
        k: usize,
        out: &mut Trajectory,
    ) -> bool {
        let it = &self.iter[self.cur];
        self.scratch.clear();
        let tf = it.sigma * sc.time_s;
        for j in 0..k {
            let x = sc.state_si(&it.x[j]);
            let u = sc.control_si(&it.u[j]);
            let node = Node {
                t_s: state.t_s + tf * j as f64 / (k - 1) as f64,
                r_i_m: [x[1], x[2], x[3]],
                v_i_mps: [x[4], x[5], x[6]],
                mass_kg: x[0],
                thrust_i_n: u,
            };
            if self.scratch.push(node).is_err() {
                return false;
            }
        }
        out.clone_from(&self.scratch);
        self.prev.clone_from(&self.scratch);
        self.prev_valid = true;
        true
    }

    /// Runs one guidance call (see [`TrajectoryPlanner::plan`]).
    pub fn solve<S: ConicSolver>(
        &mut self,
        state: &PlannerState,
        solver: &mut S,
        out: &mut Trajectory,
    ) -> PlanReport {
        let st = self.settings;
        self.stats = CallStats::EMPTY;
        if let Err(e) = st.validate() {
            self.stats.settings_error = Some(e);
            return self.fail(GuidanceStatus::InvalidInput);
        }
        if !self.state_ok(state) {
            return self.fail(GuidanceStatus::InvalidInput);
        }
        let Some(drag) = Self::drag_model(&st, state) else {
            return self.fail(GuidanceStatus::InvalidInput);
        };
        self.stats.drag = drag;
        let veh = Self::vehicle(&st, drag);
        let k = st.nodes;
        let dist = norm3(&[
            state.r_i_m[0] - st.target_r_i_m[0],
            state.r_i_m[1] - st.target_r_i_m[1],
            state.r_i_m[2] - st.target_r_i_m[2],
        ]);
        let sc = Scales::new(dist, state.mass_kg, st.gravity_mps2);
        let x0si = [
            state.mass_kg,
            state.r_i_m[0],
            state.r_i_m[1],
            state.r_i_m[2],
            state.v_i_mps[0],
            state.v_i_mps[1],
            state.v_i_mps[2],
        ];
        let l = sc.dx[1];
        let v = sc.dx[4];
        let f = sc.du[0];
        let nd = Nd {
            k,
            x_init: sc.state_nd(&x0si),
            r_t: core::array::from_fn(|i| st.target_r_i_m[i] / l),
            v_t: core::array::from_fn(|i| st.target_v_i_mps[i] / v),
            m_dry: st.dry_mass_kg / sc.dx[0],
            t_min: st.thrust_min_n / f,
            t_max: (1.0 - st.thrust_margin) * st.thrust_max_n / f,
            sec_point: 1.0 / libm::cos(st.pointing_max_rad),
            cot_glide: 1.0 / libm::tan(st.glide_slope_rad),
            rate_coef: st.thrust_rate_max_rps * sc.time_s / (k - 1) as f64,
            sigma_min: st.tf_min_s / sc.time_s,
            sigma_max: st.tf_max_s / sc.time_s,
            glide: st.glide_slope_enabled,
            rate: st.thrust_rate_limit_enabled,
            slew_coef: st.thrust_slew_max_nps / f * sc.time_s / (k - 1) as f64,
            slew: st.thrust_slew_limit_enabled,
            vertical: st.terminal_vertical_thrust,
            objective: st.objective,
            w_vc: st.w_virtual_control,
            aero: if st.aero_cone_enabled {
                Some(AeroCone {
                    length_m: l,
                    speed_mps: v,
                    rad_pa: st.aero_cone_deg_kpa * (core::f64::consts::PI / 180.0) * 1000.0,
                    wind: st.wind,
                    min_rad: st.aero_cone_min_deg * (core::f64::consts::PI / 180.0),
                    max_rad: st.aero_cone_max_deg * (core::f64::consts::PI / 180.0),
                })
            } else {
                None
            },
            funnel: if st.funnel_enabled {
                Some((st.funnel_speed_mps / v, st.funnel_rate_hz * l / v))
            } else {
                None
            },
        };
        self.cur = 0;
        if !self.initial_guess(state, &sc, &nd, &x0si) {
            return self.fail(GuidanceStatus::InvalidInput);
        }
        // The solver is offered the previous subproblem's solution as its starting point
        // (`x`, `s`, `z` below, kept between solves). Across calls that is right only when
        // this call continues the previous plan: a call from a fresh guess (the first one,
        // after `reset_warm_start` or `configure`, with `warm_start` off, or once the
        // previous plan is too short) offers no solution, so its first subproblem starts
        // cold, as it would in a new planner.
        if !self.stats.warm_started {
            self.xs.fill(0.0);
            self.ss.fill(0.0);
            self.zs.fill(0.0);
        }
        // Sparsity pattern (once per call), then the reference discretisation.
        let n = super::socp::vars(k);
        self.update_cone(&nd, self.cur);
        self.cone_ref = self.cone;
        // The cones follow the airspeed of each new reference until the iterates settle, then
        // stay fixed for the rest of the call: with a fixed cone the subproblems are the
        // usual SCvx convexification (the reference is always feasible for its cone, so small
        // trust regions cannot make a subproblem infeasible), and the final thrust is off
        // its own airspeed cone only by the last steps' change of the velocity direction.
        let mut cone_frozen = false;
        {
            let mut em = self.socp.begin_pattern(n);
            emit(
                &mut em,
                &nd,
                &self.iter[self.cur],
                &self.cone,
                st.trust_radius0,
                true,
            );
            if !em.finish() {
                return self.fail(GuidanceStatus::ProblemError);
            }
        }
        let quad = st.w_trust > 0.0;
        self.socp
            .set_p_pattern(|j| quad && j < col_sigma(k) - 14 * (k - 1));
        self.socp.set_p_values(2.0 * st.w_trust);
        self.c_base[..n].copy_from_slice(&self.socp.c[..n]);
        self.stats.problem_size = (self.socp.n, self.socp.m, self.socp.nnz);
        if !self.discretise(self.cur, &veh, &sc, &nd) {
            return self.fail(GuidanceStatus::InvalidInput);
        }
        let mut radius = st.trust_radius0;
        let mut solver_failures = 0usize;
        let mut last_rejected = false;
        let mut accepted_any = false;
        let mut status = GuidanceStatus::IterationLimit;
        // Smallest virtual control so far that improved on the previous best by the
        // stagnation ratio, and the number of solved subproblems since.
        let mut vc_best = f64::INFINITY;
        let mut vc_since = 0usize;
        for iter_no in 0..st.max_iterations {
            self.stats.iterations = iter_no + 1;
            let cur = self.cur;
            let cand = 1 - cur;
            if !cone_frozen {
                self.update_cone(&nd, cur);
            }
            {
                let mut em = self.socp.begin_values();
                emit(&mut em, &nd, &self.iter[cur], &self.cone, radius, false);
                if !em.finish() {
                    return self.fail(GuidanceStatus::ProblemError);
                }
            }
            // Proximal term w_tr |z - z^|^2 = w_tr z'z - 2 w_tr z^'z + const.
            self.socp.c[..n].copy_from_slice(&self.c_base[..n]);
            if quad {
                let refi = &self.iter[cur];
                for j in 0..k {
                    for i in 0..NX {
                        self.socp.c[col_x(j) + i] -= 2.0 * st.w_trust * refi.x[j][i];
                    }
                    for i in 0..NU {
                        self.socp.c[col_u(j) + i] -= 2.0 * st.w_trust * refi.u[j][i];
                    }
                }
            }
            let (m_rows, n_vars) = (self.socp.m, self.socp.n);
            let problem = self.socp.problem();
            let info = match solver.solve(
                &problem,
                &mut self.xs[..n_vars],
                &mut self.ss[..m_rows],
                &mut self.zs[..m_rows],
            ) {
                Ok(info) => info,
                Err(_) => return self.fail(GuidanceStatus::ProblemError),
            };
            let mut rec = IterationRecord {
                solver_status: info.status,
                solver_iterations: info.iterations,
                radius,
                ..IterationRecord::EMPTY
            };
            let usable = info.status.is_usable() && self.xs[..n_vars].iter().all(|v| v.is_finite());
            let node_step = if usable {
                self.largest_node_step(k, cur)
            } else {
                f64::NAN
            };
            let outside =
                usable && !(node_step <= radius * (1.0 + TRUST_CHECK_REL) + TRUST_CHECK_ABS);
            rec.outside_trust_region = outside;
            if !usable || outside {
                solver_failures += 1;
                self.stats.log[iter_no] = rec;
                // A subproblem that fails around an accepted, dynamically feasible iterate
                // (typically primal infeasible once a rejection has shrunk the trust region,
                // because the re-linearised aerodynamic cone moved) ends the call with that
                // iterate: it meets the dynamics to `STALL_DEFECT_FACTOR * vc_tol` and its own
                // convex constraints, it is only not optimal to `objective_tol`.
                if accepted_any && self.iter[cur].max_defect <= STALL_DEFECT_FACTOR * st.vc_tol {
                    status = GuidanceStatus::Converged;
                    self.stats.stalled = true;
                    break;
                }
                if solver_failures >= SUBPROBLEM_FAILURE_LIMIT {
                    status = GuidanceStatus::SolverFailure;
                    break;
                }
                radius = (radius / st.trust_shrink).max(st.trust_radius_min);
                continue;
            }
            solver_failures = 0;
            // Candidate from the solution vector.
            let mut step: f64 = 0.0;
            let step_node2 = node_step;
            let mut vc: f64 = 0.0;
            let mut lin_cost = 0.0;
            for (cj, xj) in self.c_base[..n_vars].iter().zip(&self.xs[..n_vars]) {
                lin_cost += cj * xj;
            }
            {
                let (a, b) = self.iter.split_at_mut(1);
                let (refi, candi) = if cur == 0 {
                    (&a[0], &mut b[0])
                } else {
                    (&b[0], &mut a[0])
                };
                for j in 0..k {
                    for i in 0..NX {
                        let v = self.xs[col_x(j) + i];
                        step = step.max((v - refi.x[j][i]).abs());
                        candi.x[j][i] = v;
                    }
                    for i in 0..NU {
                        let v = self.xs[col_u(j) + i];
                        step = step.max((v - refi.u[j][i]).abs());
                        candi.u[j][i] = v;
                    }
                }
                let s = self.xs[col_sigma(k)];
                step = step.max((s - refi.sigma).abs());
                candi.sigma = s;
                for j in 0..k - 1 {
                    for i in 0..NX {
                        vc = vc.max(self.xs[col_nu(k, j) + i].abs());
                    }
                }
            }
            rec.step = step;
            rec.virtual_control = vc;
            self.stats.max_virtual_control = vc;
            if vc < STAGNATION_RATIO * vc_best {
                vc_best = vc;
                vc_since = 0;
            } else {
                vc_since += 1;
            }
            if vc_since >= STAGNATION_WINDOW
                && iter_no + 1 >= STAGNATION_MIN_ITERATIONS
                && vc_best > STAGNATION_VC_FACTOR * st.vc_tol
            {
                rec.accepted = false;
                self.stats.log[iter_no] = rec;
                status = GuidanceStatus::Infeasible;
                break;
            }
            if !self.discretise(cand, &veh, &sc, &nd) {
                rec.accepted = false;
                self.stats.rejected += 1;
                self.stats.log[iter_no] = rec;
                radius = (radius / st.trust_shrink).max(st.trust_radius_min);
                continue;
            }
            let j_ref = self.iter[cur].merit;
            let j_cand = self.iter[cand].merit;
            rec.defect = self.iter[cand].max_defect;
            rec.objective = self.iter[cand].objective;
            let predicted = j_ref - lin_cost;
            let actual = j_ref - j_cand;
            let obj_change = (self.iter[cand].objective - self.iter[cur].objective).abs();
            let feasible = self.iter[cand].max_defect <= st.vc_tol;
            let converged_step =
                step <= st.step_tol || (feasible && obj_change <= st.objective_tol);
            if converged_step {
                rec.accepted = true;
                rec.rho = if predicted.abs() > 1e-12 {
                    actual / predicted
                } else {
                    1.0
                };
                self.stats.log[iter_no] = rec;
                self.cur = cand;
                status = if self.iter[cand].max_defect <= st.vc_tol {
                    GuidanceStatus::Converged
                } else {
                    GuidanceStatus::Infeasible
                };
                break;
            }
            let rho = if predicted > 1e-12 * (1.0 + j_ref.abs()) {
                actual / predicted
            } else {
                1.0
            };
            rec.rho = rho;
            // Filter-style acceptance against the Maratos effect: a step that improves the
            // objective while keeping the nonlinear defect small is taken even when the
            // exact-penalty merit rejects it (the next linearisation removes the defect).
            let filter_ok = self.iter[cand].objective < self.iter[cur].objective
                && self.iter[cand].max_defect <= FILTER_DEFECT_FACTOR * st.vc_tol;
            if rho < st.rho0 && !filter_ok {
                rec.accepted = false;
                if accepted_any && !cone_frozen {
                    // Freeze on the cones the reference was computed with, which it meets.
                    cone_frozen = true;
                    self.cone = self.cone_ref;
                }
                self.stats.rejected += 1;
                // Shrink from the step actually taken (the radius may not have been active).
                radius = (radius.min(step_node2) / st.trust_shrink).max(st.trust_radius_min);
            } else {
                rec.accepted = true;
                accepted_any = true;
                cone_frozen |= self.iter[cand].max_defect <= CONE_FREEZE_DEFECT_FACTOR * st.vc_tol;
                self.cone_ref = self.cone;
                self.cur = cand;
                if rho < st.rho1 {
                    radius = (radius / st.trust_shrink).max(st.trust_radius_min);
                } else if rho >= st.rho2 && !last_rejected {
                    // No growth right after a rejection: growing back to the radius that
                    // just failed would only repeat the rejection.
                    radius = (radius * st.trust_grow).min(st.trust_radius_max);
                }
            }
            last_rejected = !rec.accepted;
            self.stats.log[iter_no] = rec;
        }
        let it = &self.iter[self.cur];
        self.stats.tf_s = it.sigma * sc.time_s;
        self.stats.final_mass_kg = it.x[k - 1][0] * sc.dx[0];
        self.stats.max_defect = it.max_defect;
        if status != GuidanceStatus::Converged {
            return self.fail(status);
        }
        if !self.write_output(state, &sc, k, out) {
            return self.fail(GuidanceStatus::ProblemError);
        }
        self.report(status, true)
    }
}

impl TrajectoryPlanner for Scvx {
    fn configure(&mut self, config: &crate::cfg::GuidanceConfig) -> Result<(), u16> {
        let settings = super::bind::settings_from_config(self.settings(), config)?;
        self.configure(settings)
            .map_err(|_| crate::cfg::ids::C_AERO_MODE)
    }

    fn plan<S: ConicSolver>(
        &mut self,
        state: &PlannerState,
        solver: &mut S,
        out: &mut Trajectory,
    ) -> PlanReport {
        self.solve(state, solver, out)
    }
}
