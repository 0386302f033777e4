//! The embedded interior-point SOCP solver: no heap, no `unsafe`, no panics on any input.
//!
//! [`IpmSolver<F, I>`] solves the shared [`ConicProblem`] (`min ½xᵀPx + cᵀx` s.t.
//! `Ax + s = b`, `s ∈ {0}ᵃ × ℝ₊ˡ × SOC…`) with the algorithm Clarabel uses, so that both
//! backends can be compared to the same tolerances:
//!
//! - the homogeneous embedding for quadratic objectives (variables `x, s, z, τ, κ`), which
//!   yields primal and dual infeasibility certificates when `τ → 0`;
//! - Nesterov–Todd scaling (`ipm/cones.rs`), Mehrotra predictor–corrector with `σ = (1 − α)³`;
//! - a quasi-definite KKT matrix `[P + εI, Aᵀ; A, −WᵀW − εI]` factored by a sparse LDLᵀ
//!   with a minimum-degree ordering (`ipm/order.rs`): the scalar row-by-row factor
//!   (`ipm/ldl.rs`), or the supernodal one (`ipm/sn.rs`, postordered elimination tree,
//!   relaxed amalgamation, dense panels) when the supernodes are wide enough to pay
//!   ([`Amalgamation`]); ordering, elimination tree and the structure of `L` are computed
//!   once per sparsity pattern (the first solve, or whenever the pattern changes) and
//!   reused for every iteration and every later solve;
//! - Ruiz equilibration of `P`, `A`, `c`, `b` (Clarabel's, without its cost scaling); the
//!   stopping quantities are measured in the original problem;
//! - static regularisation (ε = 1e-8), dynamic regularisation of tiny pivots and one step of
//!   iterative refinement against the unregularised matrix;
//! - second-order-cone blocks eliminated before their neighbours factored in closed form
//!   from their scaling point (`ipm/ldl.rs`, `SocBlocks`): near the optimum such a block's
//!   condition number exceeds 1/u and elimination would leave one of its pivots as rounding
//!   noise ([`IpmSolver::set_cone_closed_form`]; `docs/solver.md`, "Robustness"); after a
//!   solve, [`IpmSolver::numerics`] counts the rows that took it, the pivots it rescued and
//!   the dynamically regularised ones;
//! - Clarabel's stopping rules (relative feasibility, absolute or relative gap, κ/τ ratio,
//!   infeasibility certificates, "almost" tolerances on early exit), and its return to the
//!   previous iterate when a step wrecks the residuals, applied to steps computed on a
//!   dynamically regularised factorisation from an iterate that meets the "almost"
//!   tolerances (`docs/solver.md`, "Robustness at large K");
//! - a warm start from the `x`, `s`, `z` the caller passes in, when they are the solution of
//!   a nearby problem (their dual residual on this one at most 1e-3), as the previous SCvx
//!   subproblem's is once the iterates settle; any other hint starts cold, and a warm
//!   attempt that ends short of `Solved` is repeated cold ([`IpmSolver::set_warm_start`]).
//!
//! ## Memory
//! All memory is two arrays inside the solver, `F` doubles and `I` 32-bit integers, fixed at
//! compile time. `IpmSolver::new` is a `const fn`, so the solver can live in a `static`
//! or inside the flight-software state; host code should box it (`Box::new` of a large
//! value may pass through the stack in debug builds). The sizes a problem family needs are
//! reported by [`IpmSolver::requirement`] after a successful setup, or in
//! [`ProblemError::WorkspaceTooSmall`] when it does not fit; [`workspace_f64_len`] and
//! [`workspace_u32_len`] give them as `const fn`s once `nnz(L)` is known (for example from
//! `tools socp`). The setup's scratch (pattern copies, the ordering's elimination graph)
//! borrows the float array, which holds nothing between solves, so the integer array needs
//! only the fixed part and the factor's structure. The scalar factor keeps no copy of the
//! KKT values: they are written into the slots of `L` before each factorisation, and the
//! refinement forms its products from the problem data. The row indices of `L`, the
//! ordering and its inverse are stored as `u16`, two per integer, so `n + m` is limited to
//! [`MAX_SIZE`] (a larger problem is refused with [`ProblemError::TooLarge`]).
//!
//! ## Usage
//! ```
//! use fsw::solver::{Cone, ConicProblem, ConicSolver, CscMatrix, IpmSolver, SolveStatus};
//! // min x + y  s.t.  ‖(x, y)‖ ≤ 1  (SOC rows s = [1, −x, −y]).
//! let a = CscMatrix { m: 3, n: 2, colptr: &[0, 1, 2], rowval: &[1, 2], nzval: &[1.0, 1.0] };
//! let problem = ConicProblem {
//!     p: None, c: &[1.0, 1.0], a, b: &[1.0, 0.0, 0.0], cones: &[Cone::SecondOrder(3)],
//! };
//! let mut solver = IpmSolver::<512, 512>::new();
//! let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
//! let info = solver.solve(&problem, &mut x, &mut s, &mut z).unwrap();
//! assert_eq!(info.status, SolveStatus::Solved);
//! assert!((info.objective + core::f64::consts::SQRT_2).abs() < 1e-7);
//! ```

// Index loops mirror the printed math (and walk several arrays with one index); negated
// comparisons (`!(x > 0.0)`) are deliberate: they are also true for NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub(crate) mod cones;
pub(crate) mod ldl;
pub(crate) mod order;
pub(crate) mod sn;
#[cfg(test)]
pub(crate) mod testgen;

pub use sn::Amalgamation;

use cones::{ConeSpan, Kind};
use ldl::Idx;

use super::{
    Cone, ConicProblem, ConicSolver, ProblemError, SolveInfo, SolveStatus, SolverSettings,
};

/// Static regularisation added to the primal diagonal and subtracted from the dual diagonal
/// (Clarabel's constant). It grows tenfold (up to [`STATIC_REG_MAX`]) for the rest of a
/// solve whenever a factorisation needs dynamic regularisation, which happens near the end
/// of degenerate problems where the KKT matrix is most ill-conditioned.
const STATIC_REG: f64 = 1e-8;
/// Largest static regularisation the adaptive rule may reach.
const STATIC_REG_MAX: f64 = 1e-6;
/// Pivots with `sign · d ≤ DYN_REG_EPS` are replaced by `sign · DYN_REG_DELTA`.
const DYN_REG_EPS: f64 = 1e-13;
/// Replacement magnitude for regularised pivots.
const DYN_REG_DELTA: f64 = 2e-7;
/// Iterative refinement: relative and absolute stopping tolerance, iteration cap, ratio.
/// Only a checked refinement (after rescued or regularised pivots) takes more than one
/// correction, and each further one only while the residual falls at least
/// `IR_STOP_RATIO`-fold; an unchecked one applies a single correction.
const IR_RELTOL: f64 = 1e-13;
const IR_ABSTOL: f64 = 1e-12;
const IR_MAX_ITER: usize = 3;
const IR_STOP_RATIO: f64 = 5.0;
/// The two-column solves (initial point; constant part with the affine predictor) skip
/// refinement when the residual the static regularisation leaves is already small: the
/// factor solves `(K + εS) x̃ = b` (`S = diag(±1)`), so `b − K x̃ = εS x̃` up to the
/// factorisation's rounding, of norm `ε‖x̃‖∞`, known without a product with `K`. The
/// solve is accepted when `ε‖x̃‖∞ ≤ IR_ABSTOL + IR_SKIP_REL · ‖b‖∞`, an inexact-Newton
/// forcing term far below what the predictor needs (on the K = 50 guidance SOCPs 0, 3 and
/// 7 the ratio is at most 3.3e-8 in every iteration, so these solves never refine). The
/// corrector, whose direction is the step taken, has its own rule, [`IR_FORCING`]: this one
/// on it fails the unbounded-problem detection and the Solved status of a powered-descent
/// QP in the tests.
const IR_SKIP_REL: f64 = 1e-6;
/// The corrector's solve is not refined while the iterate is still far from the optimum
/// (the reduced tolerances not met) and the residual the static regularisation leaves,
/// `ε‖x̃‖∞`, is at most `IR_FORCING` times the smaller of the current residuals `‖r_x‖∞`,
/// `‖r_z‖∞` (plus [`IR_ABSTOL`]): an inexact-Newton forcing term. The step then solves its
/// linearisation with a right-hand side off by at most 1 % of the residuals it reduces,
/// which perturbs the next residuals by at most `α` times that. Near the optimum, after
/// dynamic regularisation, and once an iterate passes the reduced infeasibility tests (the
/// same reduced check) the solve is refined as before. On the guidance SOCPs 83 % of the
/// corrector solves skip the refinement (docs/solver.md, "Performance", part 19).
const IR_FORCING: f64 = 1e-2;
/// The first watched step undone in a solve ([`State::run`]) does not end it: the static
/// regularisation is multiplied by this factor and the iteration is computed again from the
/// restored iterate (a second undo ends the solve as before). Such a step was computed on a
/// factorisation with rescued or regularised pivots near the optimum, where the constant
/// part's solve `K [x₁; z₁] = [−c; b]` keeps the static regularisation's residual `ε‖x̃₁‖∞`
/// (refinement cannot remove it along the directions of `K` below `ε`), and the step carries
/// it through `dτ`; a smaller `ε` shrinks it (docs/solver.md, "Performance", part 21).
const RETRY_REG_FACTOR: f64 = 0.01;
/// Fraction of the step to the boundary taken by the combined step.
const MAX_STEP_FRACTION: f64 = 0.99;
/// Steps shorter than this end the solve (insufficient progress).
const MIN_TERMINATE_STEP: f64 = 1e-4;
/// A warm-start hint ([`IpmSolver::set_warm_start`]) is used only when its relative dual
/// residual on the new problem, `‖P x + Aᵀz + c‖∞` over the data and hint norms (the
/// quantity the dual-feasibility test compares with `tol_feas`), is at most this. On the
/// dumped SOCPs of a guidance call (K = 30 and 50) the previous subproblem's solution has a
/// dual residual of 4e-2 to 1e-1 while the SCvx iterates still move (in experiments, taking
/// such hints slowed those solves: up to 44 iterations against 17 to 27 from the cold
/// start) and of 8e-7 to 2.2e-4 once they settle (11 to 15 iterations against 19 to 24,
/// docs/solver.md, "Warm start").
const WARM_MAX_RES_DUAL: f64 = 1e-3;
/// Complementarity each primal-dual pair of an accepted hint is raised to (in the
/// equilibrated problem), and the initial `κ` (`τ = 1`): the hint's active pairs have
/// products near zero, which would block the first steps.
const WARM_MU: f64 = 0.1;
/// κ/τ above `1/TOL_KTRATIO · 1000` enables the infeasibility tests (Clarabel's rule).
const TOL_KTRATIO: f64 = 1e-6;
/// Clarabel's "reduced" tolerances used when the solve ends early.
const REDUCED_TOL_GAP: f64 = 5e-5;
const REDUCED_TOL_FEAS: f64 = 1e-4;
const REDUCED_TOL_INFEAS_ABS: f64 = 5e-12;
const REDUCED_TOL_INFEAS_REL: f64 = 5e-5;
/// Clarabel's `reduced_tol_ktratio`: with the reduced tolerances, κ/τ above
/// `1/REDUCED_TOL_KTRATIO · 1000` enables the infeasibility tests.
const REDUCED_TOL_KTRATIO: f64 = 1e-4;

/// The largest `n + m` the solver takes: the row indices of `L`, the ordering and its
/// inverse are stored as `u16` (a guidance SOCP at K = 50 has n + m = 4171). Larger
/// problems are refused at setup with [`ProblemError::TooLarge`]. The number of KKT entries
/// is not limited by the index width (the KKT pattern, the value maps and `L`'s row
/// pointers are `u32`), only by the workspace.
pub const MAX_SIZE: usize = u16::MAX as usize;

/// Doubles needed by a problem with `n` variables, `m` rows, `ncones` cones, `nnz_a` entries
/// in `A`, `nnz_p` in `P`'s upper triangle and `nnz_l` entries in `L`. `nnz_kkt` is the
/// number of KKT values kept beside `L`: the stored entries of the upper KKT triangle for
/// the supernodal factor, 0 for the scalar one, which assembles them in place in `L`
/// ([`Requirement::nnz_kkt`] counts those entries).
pub const fn workspace_f64_len(
    n: usize,
    m: usize,
    ncones: usize,
    nnz_a: usize,
    nnz_p: usize,
    nnz_kkt: usize,
    nnz_l: usize,
) -> usize {
    let dim = n + m;
    // The equilibration: D, E and the scaled P. (`A`, `c` and `b` are scaled on the fly:
    // `nnz_a` stays in the signature for the family's sake.)
    let _ = nnz_a;
    let scaled = n + m + nnz_p;
    // (`t1` lives in the KKT-solve scratch, `tx` and `P ξ` in `dx`, `t2` in `ds`, the
    // checked solve's candidate in `[dx; dz]` and the Newton step's `d_s` in `rhs[n..]`:
    // never live at the same time as their hosts.)
    // 5 dim: `dinv`, `rhs`, the 2-dim KKT-solve scratch and `[x1; z1]`.
    nnz_kkt + nnz_l + 5 * dim + 3 * n + 7 * m + ncones + scaled
}

/// 32-bit integers needed (after setup) by a problem with `nnz_a` entries in `A`, `nnz_p` in
/// `P`'s upper triangle, `nh` entries in the cone blocks of the KKT matrix (a nonnegative or
/// zero row counts 1, a second-order cone of dimension q counts q(q+1)/2), value maps stored
/// as `u16` when `narrow_maps` ([`Requirement::narrow_maps`], [`maps_fit_u16`]) and
/// `factor_u32` integers of the factor's structure ([`Requirement::factor_u32_len`]:
/// `2(n + m + 1 + ⌈nnz(L)/2⌉) + ⌈(n + m)/32⌉` for the scalar factor, whose row patterns and
/// columns are stored as `u16` beside their `u32` pointers, with a bitset of the rows that
/// may take a cone block's closed form; the supernodal structure otherwise). The fixed part holds the ordering and its inverse as
/// `u16`, two per integer, the value maps (where each entry of `P`, `A`, the primal
/// diagonal and the cone blocks goes: `nnz_a + nnz_p + n + nh` positions, `u16` two per
/// integer when `narrow_maps`, else `u32`) and the cone table. The KKT pattern and the setup's
/// other scratch live in the float array ([`Requirement::f64_setup_len`]); the supernodal
/// analysis may need a little more here ([`Requirement::u32_setup_len`]).
#[allow(clippy::too_many_arguments)]
pub const fn workspace_u32_len(
    n: usize,
    m: usize,
    ncones: usize,
    nnz_a: usize,
    nnz_p: usize,
    nh: usize,
    factor_u32: usize,
    narrow_maps: bool,
) -> usize {
    fixed_u32(n, m, ncones, nnz_a, nnz_p, nh, narrow_maps) + factor_u32
}

/// Whether the value maps fit `u16` (two per `u32`): every position they hold, and the
/// `u16::MAX` that marks an entry without one, must be below 2¹⁶. They point into the KKT
/// values, `nnz_kkt` of them, while the setup builds the pattern, then into `[L | D]`
/// (`nnz_l + n + m` slots) for the scalar factor, or again into the `nnz_kkt` KKT values
/// for the supernodal one. Every guidance SOCP of the planner's range fits (K = 64: 35 806
/// slots).
pub const fn maps_fit_u16(dim: usize, nnz_kkt: usize, nnz_l: usize, supernodal: bool) -> bool {
    let max = u16::MAX as usize;
    nnz_kkt <= max && (supernodal || nnz_l + dim <= max)
}

#[allow(clippy::too_many_arguments)]
const fn fixed_u32(
    n: usize,
    m: usize,
    ncones: usize,
    nnz_a: usize,
    nnz_p: usize,
    nh: usize,
    narrow_maps: bool,
) -> usize {
    let dim = n + m;
    // perm and iperm: dim u16 each, rounded up to whole u32; the maps: nnz_a + nnz_p + n + nh
    // positions, u16 when they fit (`maps_fit_u16`), else u32; cone table: 3 per cone. (The
    // KKT pattern, the elimination tree, markers and cursors of the setup live in its
    // scratch; the factor's structure follows the fixed part.)
    2 * dim.div_ceil(2) + maps_u32(nnz_a + nnz_p + n + nh, narrow_maps) + 3 * ncones
}

/// `u32`s holding `len` map positions (`u16`, two per `u32`, when `narrow`).
const fn maps_u32(len: usize, narrow: bool) -> usize {
    if narrow { len.div_ceil(2) } else { len }
}

/// Sizes of one set-up problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Layout {
    n: usize,
    m: usize,
    dim: usize,
    ncones: usize,
    nnz_a: usize,
    nnz_p: usize,
    nh: usize,
    nnz_k: usize,
    /// Stored entries of the supernodal panels (explicit zeros included).
    nnz_l: usize,
    /// Supernodes.
    ns: usize,
    /// Length of the supernodes' row lists.
    nrows: usize,
    /// Supernodal factor (else the scalar one, `L` by columns).
    supernodal: bool,
    /// The value maps are `u16` ([`maps_fit_u16`]).
    narrow_maps: bool,
    /// FNV-1a hash of the sparsity pattern and cones (with the sizes above it identifies the
    /// problem family whose symbolic factorisation is cached).
    hash: u64,
}

impl Layout {
    fn f64_lens(&self) -> [usize; F_SEGMENTS] {
        let (n, m, dim) = (self.n, self.m, self.dim);
        [
            self.nnz_kx(), // kx (supernodal only)
            self.nnz_l,    // lx
            dim,           // dinv
            dim,           // rhs
            2 * dim,       // kb
            n,             // x
            m,             // s
            m,             // z
            m,             // ds
            dim,           // dxz
            dim,           // xz1
            n,             // rx
            m,             // rz
            m,             // w
            m,             // lam
            self.ncones,   // eta
            n,             // dsc
            m,             // esc
            self.nnz_p,    // sp
        ]
    }

    fn f64_total(&self) -> usize {
        workspace_f64_len(
            self.n,
            self.m,
            self.ncones,
            self.nnz_a,
            self.nnz_p,
            self.nnz_kx(),
            self.nnz_l,
        )
    }

    /// KKT values kept beside `L`: the supernodal factor reads them from their own array;
    /// the scalar factor takes them in place in `L` and `D` (`ldl::factor_in_place`).
    fn nnz_kx(&self) -> usize {
        if self.supernodal { self.nnz_k } else { 0 }
    }

    fn shape(&self) -> sn::Shape {
        sn::Shape {
            dim: self.dim,
            nnz_k: self.nnz_k,
            ns: self.ns,
            nrows: self.nrows,
            nnz_l: self.nnz_l,
        }
    }

    /// `u32`s of the factor's structure: the rows (`lp`, `li`) and columns (`cp`, `ci`) of
    /// `L` (scalar) or the supernodal structure and its scratch.
    fn factor_u32(&self) -> usize {
        if self.supernodal {
            self.shape().len()
        } else {
            scalar_u32(self.dim, self.nnz_l)
        }
    }

    fn fixed_u32(&self) -> usize {
        fixed_u32(
            self.n,
            self.m,
            self.ncones,
            self.nnz_a,
            self.nnz_p,
            self.nh,
            self.narrow_maps,
        )
    }

    /// Positions in the value maps: `A`'s entries, `P`'s, the primal diagonal, the cone
    /// blocks' entries.
    fn map_lens(&self) -> [usize; 4] {
        [self.nnz_a, self.nnz_p, self.n, self.nh]
    }
}

const F_SEGMENTS: usize = 19;

/// `u32`s of one half of the scalar factor's structure: `dim + 1` pointers (`u32`) and
/// `nnz(L)` indices (`u16`, two per `u32`). The rows of `L` come first, then its columns.
const fn scalar_half(dim: usize, nnz_l: usize) -> usize {
    dim + 1 + nnz_l.div_ceil(2)
}

/// Integers of the scalar factor's structure: its rows and columns
/// (`2(dim + 1 + ⌈nnz(L)/2⌉)`) and the bitset of the rows that may take a cone block's
/// closed form (`⌈dim/32⌉`, [`ldl::mark_closed_rows`]).
const fn scalar_u32(dim: usize, nnz_l: usize) -> usize {
    2 * scalar_half(dim, nnz_l) + dim.div_ceil(32)
}

/// The scalar factor's structure in the `u32` tail `w`.
struct ScalarParts<'a> {
    /// Row pointers and row patterns of `L`.
    lp: &'a [u32],
    li: &'a [u16],
    /// Column pointers and columns of `L`.
    cp: &'a [u32],
    ci: &'a [u16],
    /// The rows that may take a cone block's closed form (a bitset, `ldl::SocBlocks::rows`).
    closed: &'a [u32],
}

fn scalar_parts(w: &[u32], dim: usize, nnz_l: usize) -> ScalarParts<'_> {
    let half = scalar_half(dim, nnz_l).min(w.len());
    let (rows, rest) = w.split_at(half);
    let (cols, closed) = rest.split_at(half.min(rest.len()));
    let (lp, li) = rows.split_at((dim + 1).min(rows.len()));
    let (cp, ci) = cols.split_at((dim + 1).min(cols.len()));
    ScalarParts {
        lp,
        li: narrow_ref(li, nnz_l),
        cp,
        ci: narrow_ref(ci, nnz_l),
        closed: closed.get(..dim.div_ceil(32)).unwrap_or(closed),
    }
}

/// Mutable views of the float workspace.
struct FWs<'a> {
    /// KKT values (supernodal factor only; empty for the scalar factor, whose values the
    /// maps write into `lx` and `dinv`).
    kx: &'a mut [f64],
    /// `L` (scalar factor: the strict upper KKT triangle before each factorisation).
    lx: &'a mut [f64],
    /// `D⁻¹` (scalar factor: the KKT diagonal before each factorisation).
    dinv: &'a mut [f64],
    rhs: &'a mut [f64],
    /// KKT-solve scratch (2 dim): the factorisation's zeroed accumulator, the single solve's
    /// solution and residual, or the two-column solve's interleaved solutions. (The checked
    /// single solve's candidate lives in `dxz`, which is free during every KKT solve.)
    /// Nothing in it lives from one use to the next, so between KKT solves its
    /// first m entries are the cone scratch `t1` (see [`FWs::t1`]).
    kb: &'a mut [f64],
    x: &'a mut [f64],
    s: &'a mut [f64],
    z: &'a mut [f64],
    ds: &'a mut [f64],
    /// The step's `[dx; dz]` (length n + m). From a step to the next iteration's undo
    /// check it holds the last step ([`State::run`]); during the KKT solves, which come
    /// after that check and before the next step is formed, it is free, and the checked
    /// single solve keeps its candidate there ([`kkt_solve`]).
    dxz: &'a mut [f64],
    /// `[x1; z1]`, the solution of `K [x1; z1] = [−c; b]` (also the second right-hand side
    /// of the initial point).
    xz1: &'a mut [f64],
    rx: &'a mut [f64],
    rz: &'a mut [f64],
    w: &'a mut [f64],
    lam: &'a mut [f64],
    eta: &'a mut [f64],
    /// Ruiz column scaling `D` (x = D x̂).
    dsc: &'a mut [f64],
    /// Ruiz row scaling `E` (uniform within each second-order cone).
    esc: &'a mut [f64],
    /// Scaled `P` values (`c·D P D`, pattern of `P`).
    sp: &'a mut [f64],
}

fn take<'a, T>(rest: &mut &'a mut [T], len: usize) -> &'a mut [T] {
    let all = core::mem::take(rest);
    if len <= all.len() {
        let (a, b) = all.split_at_mut(len);
        *rest = b;
        a
    } else {
        all
    }
}

impl<'a> FWs<'a> {
    fn carve(buf: &'a mut [f64], lay: &Layout) -> Self {
        let l = lay.f64_lens();
        let mut r = buf;
        Self {
            kx: take(&mut r, l[0]),
            lx: take(&mut r, l[1]),
            dinv: take(&mut r, l[2]),
            rhs: take(&mut r, l[3]),
            kb: take(&mut r, l[4]),
            x: take(&mut r, l[5]),
            s: take(&mut r, l[6]),
            z: take(&mut r, l[7]),
            ds: take(&mut r, l[8]),
            dxz: take(&mut r, l[9]),
            xz1: take(&mut r, l[10]),
            rx: take(&mut r, l[11]),
            rz: take(&mut r, l[12]),
            w: take(&mut r, l[13]),
            lam: take(&mut r, l[14]),
            eta: take(&mut r, l[15]),
            dsc: take(&mut r, l[16]),
            esc: take(&mut r, l[17]),
            sp: take(&mut r, l[18]),
        }
    }

    /// Cone scratch of length m (`λ \ d_s`, `W⁻¹Δs`, `WᵀW z1`), in the KKT-solve scratch:
    /// it is only used between KKT solves and factorisations, never across one.
    fn t1(kb: &mut [f64], m: usize) -> &mut [f64] {
        let m = m.min(kb.len());
        &mut kb[..m]
    }

    /// `t1` and a second cone scratch `t2`: the first two runs of m entries of `kb` (which
    /// holds 2 dim ≥ 2m), with the same lifetime rule as [`FWs::t1`].
    fn t12(kb: &mut [f64], m: usize) -> (&mut [f64], &mut [f64]) {
        let m = m.min(kb.len() / 2);
        let (t1, rest) = kb.split_at_mut(m);
        (t1, &mut rest[..m])
    }
}

/// Views of the integer workspace (persistent part, then `li`).
struct IWs<'a> {
    /// The ordering: `perm[k]` is the original index of permuted row `k` (`u16`:
    /// `n + m ≤ MAX_SIZE`).
    perm: &'a mut [u16],
    /// Its inverse: `iperm[o]` is the permuted row of original index `o`.
    iperm: &'a mut [u16],
    /// Where the values of `A`'s entries, `P`'s, the primal diagonal and the cone blocks go
    /// ([`Vals::at`]): positions in `[lx | dinv]` (scalar factor) or in the KKT values
    /// `kx` (supernodal).
    maps: Maps<'a>,
    cones: &'a mut [u32],
    /// The factor's structure after setup (`lp`, `li` or the supernodal structure and its
    /// scratch); scratch during setup.
    tail: &'a mut [u32],
}

impl<'a> IWs<'a> {
    fn carve(buf: &'a mut [u32], l: &Layout) -> Self {
        let dim = l.dim;
        let mut r = buf;
        Self {
            perm: narrow(take(&mut r, dim.div_ceil(2)), dim),
            iperm: narrow(take(&mut r, dim.div_ceil(2)), dim),
            maps: Maps {
                raw: take(&mut r, maps_u32(l.map_lens().iter().sum(), l.narrow_maps)),
                narrow: l.narrow_maps,
                lens: l.map_lens(),
            },
            cones: take(&mut r, 3 * l.ncones),
            tail: r,
        }
    }
}

/// The value maps: one array of positions in four sections (`A`'s entries, `P`'s, the
/// primal diagonal, the cone blocks' entries, [`Layout::map_lens`]), `u16` two per `u32`
/// when they fit ([`maps_fit_u16`]), else `u32`. The setup writes them ([`Maps::set`]);
/// each factorisation's load reads them through [`Maps::sections`], one instance of the
/// load per width.
struct Maps<'a> {
    raw: &'a mut [u32],
    narrow: bool,
    lens: [usize; 4],
}

/// A section of the value maps ([`Maps`]).
#[derive(Clone, Copy)]
enum MapSec {
    A = 0,
    P = 1,
    XDiag = 2,
    H = 3,
}

impl Maps<'_> {
    fn len(&self) -> usize {
        self.lens.iter().sum()
    }

    /// Index in the whole array of entry `k` of section `sec`.
    fn index(&self, sec: MapSec, k: usize) -> usize {
        self.lens.iter().take(sec as usize).sum::<usize>() + k
    }

    /// Position `i` of the whole array (`u32::MAX` beyond it).
    fn get(&self, i: usize) -> u32 {
        if self.narrow {
            let v: &[u16] = bytemuck::cast_slice(self.raw);
            v.get(i).map_or(u32::MAX, |&t| t as u32)
        } else {
            self.raw.get(i).copied().unwrap_or(u32::MAX)
        }
    }

    /// Sets position `i` of the whole array to `pos`, or to the width's "none" (its largest
    /// value) when `pos` does not fit it (the layout's [`maps_fit_u16`] rules that out for
    /// every real position).
    fn put(&mut self, i: usize, pos: u32) {
        if self.narrow {
            let v: &mut [u16] = bytemuck::cast_slice_mut(self.raw);
            if let Some(t) = v.get_mut(i) {
                *t = u16::try_from(pos).unwrap_or(u16::MAX);
            }
        } else if let Some(t) = self.raw.get_mut(i) {
            *t = pos;
        }
    }

    /// Sets entry `k` of section `sec` to `pos`.
    fn set(&mut self, sec: MapSec, k: usize, pos: u32) {
        self.put(self.index(sec, k), pos);
    }

    /// The four sections viewed as `X` (`u16` or `u32`, the maps' width).
    fn sections<X: bytemuck::Pod>(&self) -> [&[X]; 4] {
        let all: &[X] = bytemuck::cast_slice(self.raw);
        let mut rest = all.get(..self.len()).unwrap_or(all);
        self.lens.map(|l| {
            let (a, b) = rest.split_at(l.min(rest.len()));
            rest = b;
            a
        })
    }
}

/// The first `len` entries of `w` viewed as `u16` (two per `u32`; all of them if `w` is
/// shorter, which the setup's size checks rule out).
fn narrow(w: &mut [u32], len: usize) -> &mut [u16] {
    let all: &mut [u16] = bytemuck::cast_slice_mut(w);
    let len = len.min(all.len());
    &mut all[..len]
}

/// [`narrow`] for reading.
fn narrow_ref(w: &[u32], len: usize) -> &[u16] {
    let all: &[u16] = bytemuck::cast_slice(w);
    &all[..len.min(all.len())]
}

fn cone_at(table: &[u32], k: usize) -> ConeSpan {
    let kind = match table[3 * k] {
        0 => Kind::Zero,
        1 => Kind::Nonneg,
        _ => Kind::Soc,
    };
    ConeSpan {
        kind,
        start: table[3 * k + 1] as usize,
        dim: table[3 * k + 2] as usize,
    }
}

/// What the factorisations of the last solve needed beyond plain elimination
/// ([`IpmSolver::numerics`]): a health record of the solve, for tests and diagnostics.
/// Each count is a sum over the solve's factorisations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Numerics {
    /// Numeric factorisations, including those repeated after the static regularisation
    /// was raised.
    pub factorisations: u32,
    /// Pivots that needed dynamic regularisation (their sign was lost or they were tiny).
    pub regularised_pivots: u32,
    /// Rows of `L` factored in closed form from their cone block's scaling point
    /// ([`IpmSolver::set_cone_closed_form`]).
    pub closed_form_rows: u32,
    /// Of those rows, the pivots elimination would have lost (wrong sign or tiny): the
    /// closed form's rescues.
    pub rescued_pivots: u32,
    /// Watched steps (computed on a dynamically regularised or rescued factorisation from
    /// an iterate meeting the reduced tolerances) that made one relative residual more than
    /// 100× worse, and above `tol_feas`, while the other did not grow: the undo rule keeps
    /// them ([`IpmSolver::solve`], docs/solver.md "Stopping").
    pub mixed_steps_kept: u32,
    /// Watched steps undone because a residual grew 100× while the other did not improve.
    pub steps_undone: u32,
    /// The solve's answer comes from the caller's hint ([`IpmSolver::set_warm_start`]).
    pub warm_started: bool,
    /// A warm-started attempt ended short of `Solved` (without an infeasibility
    /// certificate) and was discarded: the answer comes from the cold start that followed
    /// (the other counts are that attempt's).
    pub warm_discarded: bool,
}

/// Workspace sizes of a set-up problem (see [`IpmSolver::requirement`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Requirement {
    /// Doubles used (`F` must be at least this).
    pub f64_len: usize,
    /// 32-bit integers used after setup.
    pub u32_len: usize,
    /// 32-bit integers the setup used at its peak (the factor's structure and, for the
    /// supernodal factor, its analysis); `I` must be at least this.
    pub u32_setup_len: usize,
    /// Doubles the setup used at its peak: its scratch (the ordering's elimination graph,
    /// the pattern copies) lives in the float buffer, two `u32` per `f64`, because that
    /// buffer holds nothing between solves. `F` must be at least this and [`Self::f64_len`].
    pub f64_setup_len: usize,
    /// Stored entries of the upper KKT triangle.
    pub nnz_kkt: usize,
    /// Stored entries of the factor `L`: its structural nonzeros for the scalar factor; for
    /// the supernodal one, its panels (explicit zeros of the relaxed amalgamation and the
    /// diagonal blocks' pivot slots included).
    pub nnz_l: usize,
    /// `u32`s of the factor's structure (an argument of [`workspace_u32_len`]).
    pub factor_u32_len: usize,
    /// The value maps are stored as `u16`, two per `u32` ([`maps_fit_u16`]; the last
    /// argument of [`workspace_u32_len`]).
    pub narrow_maps: bool,
    /// Multiply-adds of one numeric factorisation of the factor in use (scalar:
    /// `Σ_k Σ_{c ∈ row k} (|row c| + 1)`; supernodal: the dots of the updates and of the
    /// dense panel factorisations, explicit zeros included).
    pub factor_flops: usize,
    /// Longest row of `L` (structural).
    pub max_row_l: usize,
    /// Whether the supernodal factor is in use (see [`Amalgamation::min_flop_width`]).
    pub supernodal: bool,
    /// Supernodes of the supernodal partition (computed whether or not it is used).
    pub supernodes: usize,
    /// Widest supernode (columns).
    pub max_supernode: usize,
    /// Flop-weighted mean supernode width, rounded down (the quantity
    /// [`Amalgamation::min_flop_width`] is compared with).
    pub sn_flop_width: usize,
    /// Stored entries of the supernodal panels (explicit zeros included), used or not.
    pub sn_nnz_l: usize,
    /// Multiply-adds of one supernodal factorisation, used or not.
    pub sn_flops: usize,
}

impl Requirement {
    /// Bytes of workspace a solver sized exactly for this problem holds.
    pub const fn bytes(&self) -> usize {
        let i = if self.u32_setup_len > self.u32_len {
            self.u32_setup_len
        } else {
            self.u32_len
        };
        let f = if self.f64_setup_len > self.f64_len {
            self.f64_setup_len
        } else {
            self.f64_len
        };
        8 * f + 4 * i
    }
}

/// The allocation-free interior-point solver with `F` doubles and `I` integers of workspace.
pub struct IpmSolver<const F: usize, const I: usize> {
    /// Tolerances and limits (Clarabel's definitions).
    pub settings: SolverSettings,
    fbuf: [f64; F],
    ibuf: [u32; I],
    layout: Layout,
    ready: bool,
    req: Requirement,
    amalg: Amalgamation,
    /// Closed-form factorisation of isolated cone blocks ([`Self::set_cone_closed_form`]).
    closed_cones: bool,
    /// The last solve's factorisation record ([`Self::numerics`]).
    numerics: Numerics,
    /// Whether the incoming `x`, `s`, `z` are tried as a starting point
    /// ([`Self::set_warm_start`]).
    warm_start: bool,
}

impl<const F: usize, const I: usize> Default for IpmSolver<F, I> {
    fn default() -> Self {
        Self::new()
    }
}

/// Outcome of the iteration loop before solution extraction.
struct Outcome {
    status: SolveStatus,
    iterations: u32,
    tau: f64,
}

impl<const F: usize, const I: usize> IpmSolver<F, I> {
    /// An empty solver with default settings (`const`, so it can initialise a `static`).
    pub const fn new() -> Self {
        Self {
            settings: SolverSettings {
                max_iter: 200,
                tol_gap_abs: 1e-8,
                tol_gap_rel: 1e-8,
                tol_feas: 1e-8,
                tol_infeas_abs: 1e-8,
                tol_infeas_rel: 1e-8,
            },
            fbuf: [0.0; F],
            ibuf: [0; I],
            layout: Layout {
                n: 0,
                m: 0,
                dim: 0,
                ncones: 0,
                nnz_a: 0,
                nnz_p: 0,
                nh: 0,
                nnz_k: 0,
                nnz_l: 0,
                ns: 0,
                nrows: 0,
                supernodal: false,
                narrow_maps: false,
                hash: 0,
            },
            ready: false,
            req: Requirement {
                f64_len: 0,
                u32_len: 0,
                u32_setup_len: 0,
                f64_setup_len: 0,
                nnz_kkt: 0,
                nnz_l: 0,
                factor_u32_len: 0,
                narrow_maps: false,
                factor_flops: 0,
                max_row_l: 0,
                supernodal: false,
                supernodes: 0,
                max_supernode: 0,
                sn_flop_width: 0,
                sn_nnz_l: 0,
                sn_flops: 0,
            },
            amalg: Amalgamation::DEFAULT,
            closed_cones: true,
            numerics: Numerics {
                factorisations: 0,
                regularised_pivots: 0,
                closed_form_rows: 0,
                rescued_pivots: 0,
                mixed_steps_kept: 0,
                steps_undone: 0,
                warm_started: false,
                warm_discarded: false,
            },
            warm_start: true,
        }
    }

    /// Whether a solve tries the `x`, `s`, `z` it is given as its starting point (the
    /// default, `true`), or ignores them and starts from Clarabel's symmetric
    /// initialisation (`false`). A hint is used only when it is finite, has a nonzero `z`
    /// and its relative dual residual on the problem being solved is at most 1e-3 (the
    /// solution of a nearby problem, e.g. the previous SCvx subproblem once the iterates
    /// settle). Its conic pairs are then moved into the interior so that each has a
    /// complementarity of at least 0.1 in the equilibrated problem; anything else starts
    /// cold, exactly as with `false`. The answer is the problem's solution either way, to
    /// the tolerances; only the path, and so the iteration count, differs.
    /// A warm-started solve that ends `AlmostSolved`, `MaxIterations` or `NumericalError`
    /// is repeated from the cold start, whose answer is returned. [`Numerics::warm_started`]
    /// and [`Numerics::warm_discarded`] report which start a solve took.
    pub fn set_warm_start(&mut self, on: bool) {
        self.warm_start = on;
    }

    /// What the factorisations of the last solve needed beyond plain elimination:
    /// dynamically regularised pivots, rows factored in closed form and the pivots the
    /// closed form rescued (all zero before the first solve and after a refused one).
    pub fn numerics(&self) -> Numerics {
        self.numerics
    }

    /// Factors each second-order-cone block that is eliminated before its neighbours in
    /// closed form from its scaling point (the default, `true`), or by elimination like
    /// every other row (`false`, the behaviour before issue 9 part 11). Near the optimum a
    /// cone block's condition number exceeds 1/u and elimination leaves one of its pivots as
    /// rounding noise (docs/solver.md, "Robustness"). Only the scalar factor has the closed
    /// form; the supernodal one eliminates.
    pub fn set_cone_closed_form(&mut self, on: bool) {
        self.closed_cones = on;
    }

    /// Sets the supernode partition rule (postorder, relaxed amalgamation) used by the next
    /// setup, and forces that setup. The default is [`Amalgamation::DEFAULT`].
    pub fn set_amalgamation(&mut self, rule: Amalgamation) {
        self.amalg = rule;
        self.ready = false;
    }

    /// Widths (columns) of the supernodes of the problem set up last, when it uses the
    /// supernodal factor (empty otherwise).
    pub fn supernode_widths(&self) -> impl Iterator<Item = usize> + '_ {
        let lay = self.layout;
        let fixed = if self.ready { lay.fixed_u32() } else { 0 };
        let sh = lay.shape();
        let w = self.ibuf.get(fixed..).unwrap_or(&[]);
        let ns = if self.ready && lay.supernodal {
            lay.ns
        } else {
            0
        };
        let sup = sn::Sn::view(w, &sh).sup;
        sup.windows(2).map(|w| (w[1] - w[0]) as usize).take(ns)
    }

    /// Bytes of workspace this solver type holds (`8F + 4I`).
    pub const fn workspace_bytes() -> usize {
        8 * F + 4 * I
    }

    /// Sizes used by the problem set up last (zero before the first successful setup).
    pub fn requirement(&self) -> Requirement {
        self.req
    }

    /// Sets up `problem` (validation, KKT pattern, ordering, symbolic factorisation) unless
    /// its sparsity pattern and cones equal the previous one's. `solve` calls this itself.
    pub fn setup(&mut self, problem: &ConicProblem<'_>) -> Result<(), ProblemError> {
        problem.validate()?;
        if self.ready && self.same_pattern(problem) {
            return Ok(());
        }
        self.ready = false;
        let mut lay = layout_of(problem);
        // The value maps are `u16` when every position fits. Whether the scalar factor's do
        // depends on nnz(L), known only after the symbolic factorisation: when it is too
        // large, the setup runs again with `u32` maps (deterministic, so with the same
        // ordering and factor; guidance SOCPs always fit). The first try needs only the
        // positions the setup writes first, into the `nnz_k` KKT entries.
        lay.narrow_maps = lay.nnz_k <= usize::from(u16::MAX);
        let (sy, ifix) = loop {
            let (sy, ifix) = self.symbolic(problem, &lay)?;
            let nnz_l = if sy.supernodal {
                sy.shape.nnz_l
            } else {
                sy.stats.nnz_exact
            };
            if !lay.narrow_maps || maps_fit_u16(lay.dim, lay.nnz_k, nnz_l, sy.supernodal) {
                break (sy, ifix);
            }
            lay.narrow_maps = false;
        };
        lay.supernodal = sy.supernodal;
        if sy.supernodal {
            lay.nnz_l = sy.shape.nnz_l;
            lay.ns = sy.shape.ns;
            lay.nrows = sy.shape.nrows;
        } else {
            lay.nnz_l = sy.stats.nnz_exact;
        }
        let ftot = lay.f64_total();
        let ulen = ifix + lay.factor_u32();
        self.req = Requirement {
            f64_len: ftot,
            u32_len: ulen,
            u32_setup_len: ifix + sy.tail_peak,
            f64_setup_len: sy.scratch_peak.div_ceil(2),
            nnz_kkt: lay.nnz_k,
            nnz_l: lay.nnz_l,
            factor_u32_len: lay.factor_u32(),
            narrow_maps: lay.narrow_maps,
            factor_flops: if sy.supernodal {
                sy.stats.flops
            } else {
                sy.scalar_flops
            },
            max_row_l: sy.stats.max_row,
            supernodal: sy.supernodal,
            supernodes: sy.shape.ns,
            max_supernode: sy.stats.max_width,
            sn_flop_width: sy.stats.flop_width as usize,
            sn_nnz_l: sy.shape.nnz_l,
            sn_flops: sy.stats.flops,
        };
        if ulen > I {
            return Err(ProblemError::WorkspaceTooSmall {
                needed: 4 * ulen,
                available: 4 * I,
            });
        }
        if ftot > F {
            return Err(ProblemError::WorkspaceTooSmall {
                needed: 8 * ftot,
                available: 8 * F,
            });
        }
        self.layout = lay;
        self.ready = true;
        Ok(())
    }

    /// The setup's checks of the buffers against `lay` and its symbolic phase
    /// ([`build_symbolic`]); returns it with the `u32`s of the fixed part.
    fn symbolic(
        &mut self,
        problem: &ConicProblem<'_>,
        lay: &Layout,
    ) -> Result<(Symbolic, usize), ProblemError> {
        let ffix = lay.f64_total();
        let ifix = lay.fixed_u32();
        // Scratch: original KKT pattern (dim + 1 + nnz_k), then A by rows (m + 1 + nnz_a) or
        // the ordering (6 dim + pool ≥ 2 nnz_k + 2 dim) or the permutation map (nnz_k), the
        // permuted KKT pattern (dim + 1 + nnz_k) and the analysis' arrays (8 dim + 1). It
        // lives in the float buffer, which holds nothing between solves (every solve loads
        // its data, scaling and iterates afresh), two u32 per f64.
        let dim = lay.dim;
        if dim > MAX_SIZE {
            return Err(ProblemError::TooLarge { dim, max: MAX_SIZE });
        }
        let scratch_min = dim
            + 1
            + lay.nnz_k
            + (6 * dim + order::extra(dim) + 2 * lay.nnz_k)
                .max(2 * lay.m + 1 + 2 * lay.nnz_a)
                .max(2 * lay.nnz_k + 9 * dim + 2);
        let fmin = ffix.max(scratch_min.div_ceil(2));
        if fmin > F {
            return Err(ProblemError::WorkspaceTooSmall {
                needed: 8 * fmin,
                available: 8 * F,
            });
        }
        if ifix + dim + 1 > I {
            return Err(ProblemError::WorkspaceTooSmall {
                needed: 4 * (ifix + dim + 1),
                available: 4 * I,
            });
        }
        let mut iw = IWs::carve(&mut self.ibuf, lay);
        let scratch: &mut [u32] = bytemuck::cast_slice_mut(&mut self.fbuf[..]);
        let sy = build_symbolic(problem, lay, &mut iw, scratch, self.amalg)?;
        Ok((sy, ifix))
    }

    fn same_pattern(&mut self, p: &ConicProblem<'_>) -> bool {
        let lay = self.layout;
        let nnz_p = p.p.as_ref().map_or(0, |q| q.nnz());
        p.n() == lay.n
            && p.m() == lay.m
            && p.cones.len() == lay.ncones
            && p.a.nnz() == lay.nnz_a
            && nnz_p == lay.nnz_p
            && pattern_hash(p) == lay.hash
    }

    fn solve_impl(
        &mut self,
        problem: &ConicProblem<'_>,
        xo: &mut [f64],
        so: &mut [f64],
        zo: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        self.numerics = Numerics::default();
        self.setup(problem)?;
        let lay = self.layout;
        if xo.len() != lay.n || so.len() != lay.m || zo.len() != lay.m {
            return Err(ProblemError::OutputLength);
        }
        let settings = self.settings;
        let mut fw = FWs::carve(&mut self.fbuf, &lay);
        let mut iw = IWs::carve(&mut self.ibuf, &lay);
        let tail = core::mem::take(&mut iw.tail);
        let nl = lay.factor_u32().min(tail.len());
        let li = &mut tail[..nl];
        let cscale = equilibrate(problem, &lay, &mut fw, &iw);
        let (dsc, esc) = (core::mem::take(&mut fw.dsc), core::mem::take(&mut fw.esc));
        let sp = core::mem::take(&mut fw.sp);
        let scaled = ConicProblem {
            p: problem
                .p
                .as_ref()
                .map(|q| super::CscMatrix { nzval: &*sp, ..*q }),
            // `c`, `A` and `b` keep their original values; `c·D q`, `E A D` and `E b` are
            // formed on the fly (`State::put_neg_sc`, `State::d`, `State::put_sb`).
            c: problem.c,
            a: problem.a,
            b: problem.b,
            cones: problem.cones,
        };
        let closed_cones = self.closed_cones;
        let fresh = || State {
            lay,
            pr: &scaled,
            settings,
            info: Info::default(),
            reg: STATIC_REG,
            d: &*dsc,
            e: &*esc,
            cscale,
            normb: norm_inf(problem.b),
            normq: norm_inf(problem.c),
            nreg: 0,
            rescued: 0,
            closed_cones,
            identity: true,
            numerics: Numerics::default(),
        };
        let mut st = fresh();
        // A warm-start hint, in the equilibrated variables: x̂ = D⁻¹x, ŝ = E s, ẑ = c E⁻¹ z
        // (the inverse of the extraction below). [`State::run`] decides whether to use it.
        let hint = self.warm_start
            && xo
                .iter()
                .chain(so.iter())
                .chain(zo.iter())
                .all(|v| v.is_finite())
            && zo.iter().any(|&v| v != 0.0);
        if hint {
            for ((v, &h), d) in fw.x.iter_mut().zip(xo.iter()).zip(dsc.iter()) {
                *v = h / d;
            }
            for (((sv, zv), (&sh, &zh)), e) in
                fw.s.iter_mut()
                    .zip(fw.z.iter_mut())
                    .zip(so.iter().zip(zo.iter()))
                    .zip(esc.iter())
            {
                *sv = sh * e;
                *zv = zh * cscale / e;
            }
        }
        let mut out = st.run(&mut fw, &mut iw, li, hint);
        // A warm-started solve that ends short of `Solved` without a certificate is not
        // trusted: the solve is repeated from the cold start, whose answer is returned (the
        // iterations count both attempts). A warm start can cost time, never the status.
        if st.numerics.warm_started
            && matches!(
                out.status,
                SolveStatus::AlmostSolved
                    | SolveStatus::MaxIterations
                    | SolveStatus::NumericalError
            )
        {
            let warm_iterations = out.iterations;
            st = fresh();
            out = st.run(&mut fw, &mut iw, li, false);
            out.iterations = out.iterations.saturating_add(warm_iterations);
            st.numerics.warm_discarded = true;
        }
        self.numerics = st.numerics;
        // Back to the original variables: x = D x̂, s = E⁻¹ ŝ, z = E ẑ / c.
        for (v, d) in fw.x.iter_mut().zip(dsc.iter()) {
            *v *= d;
        }
        for ((sv, zv), e) in fw.s.iter_mut().zip(fw.z.iter_mut()).zip(esc.iter()) {
            *sv /= e;
            *zv *= e / cscale;
        }
        // Extract the solution.
        let inf = st.info;
        let scale = match out.status {
            SolveStatus::Solved
            | SolveStatus::AlmostSolved
            | SolveStatus::MaxIterations
            | SolveStatus::NumericalError => {
                if out.tau > 0.0 {
                    1.0 / out.tau
                } else {
                    1.0
                }
            }
            SolveStatus::PrimalInfeasible => {
                let bz = dot(problem.b, fw.z);
                if bz < 0.0 { -1.0 / bz } else { 1.0 }
            }
            SolveStatus::DualInfeasible => {
                let qx = dot(problem.c, fw.x);
                if qx < 0.0 { -1.0 / qx } else { 1.0 }
            }
        };
        for (o, v) in xo.iter_mut().zip(fw.x.iter()) {
            *o = v * scale;
        }
        for (o, v) in so.iter_mut().zip(fw.s.iter()) {
            *o = v * scale;
        }
        for (o, v) in zo.iter_mut().zip(fw.z.iter()) {
            *o = v * scale;
        }
        let objective = match out.status {
            SolveStatus::PrimalInfeasible => f64::INFINITY,
            SolveStatus::DualInfeasible => f64::NEG_INFINITY,
            _ => inf.cost_primal,
        };
        Ok(SolveInfo {
            status: out.status,
            iterations: out.iterations,
            objective,
            primal_residual: inf.abs_res_primal,
            dual_residual: inf.abs_res_dual,
        })
    }
}

impl<const F: usize, const I: usize> ConicSolver for IpmSolver<F, I> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        self.solve_impl(problem, x, s, z)
    }
}

fn span_of(c: &Cone, start: usize) -> ConeSpan {
    match *c {
        Cone::Zero(d) => ConeSpan {
            kind: Kind::Zero,
            start,
            dim: d,
        },
        Cone::Nonnegative(d) => ConeSpan {
            kind: Kind::Nonneg,
            start,
            dim: d,
        },
        Cone::SecondOrder(d) => ConeSpan {
            kind: Kind::Soc,
            start,
            dim: d,
        },
    }
}

fn layout_of(p: &ConicProblem<'_>) -> Layout {
    let (n, m) = (p.n(), p.m());
    let nnz_a = p.a.nnz();
    let (nnz_p, pdiag) = match &p.p {
        Some(q) => {
            let mut diag = 0;
            for j in 0..n {
                let (a, b) = (q.colptr[j], q.colptr[j + 1]);
                if b > a && q.rowval[b - 1] == j {
                    diag += 1;
                }
            }
            (q.nnz(), diag)
        }
        None => (0, 0),
    };
    let nh: usize = p.cones.iter().map(|c| span_of(c, 0).h_entries()).sum();
    let nnz_k = nnz_p + (n - pdiag) + nnz_a + nh;
    Layout {
        n,
        m,
        dim: n + m,
        ncones: p.cones.len(),
        nnz_a,
        nnz_p,
        nh,
        nnz_k,
        nnz_l: 0,
        ns: 0,
        nrows: 0,
        supernodal: false,
        narrow_maps: false,
        hash: pattern_hash(p),
    }
}

/// FNV-1a over the pattern of `A` and `P` and the cone list.
fn pattern_hash(p: &ConicProblem<'_>) -> u64 {
    // FNV-1a over whole 64-bit words (one multiply per index instead of eight; the byte-wise
    // version was 1 % of a guidance solve). Each step `h ← (h ⊕ v)·prime` is a bijection of
    // `h` for fixed `v` (the prime is odd), so changing any single index always changes the
    // hash; the sizes are compared separately.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: usize| {
        h ^= v as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    eat(p.n());
    eat(p.m());
    p.a.colptr.iter().chain(p.a.rowval).for_each(|&v| eat(v));
    match &p.p {
        Some(q) => {
            eat(1);
            q.colptr.iter().chain(q.rowval).for_each(|&v| eat(v));
        }
        None => eat(0),
    }
    for c in p.cones {
        let (kind, d) = match *c {
            Cone::Zero(d) => (0, d),
            Cone::Nonnegative(d) => (1, d),
            Cone::SecondOrder(d) => (2, d),
        };
        eat(kind);
        eat(d);
    }
    h
}

/// Builds the permuted KKT pattern, the value maps, the ordering (minimum degree, then the
/// postorder of the elimination tree when the supernodal factor is used) and the symbolic
/// factor (supernodal, or the scalar factor's `lp` and row patterns).
fn build_symbolic(
    p: &ConicProblem<'_>,
    lay: &Layout,
    iw: &mut IWs<'_>,
    scratch: &mut [u32],
    relax: Amalgamation,
) -> Result<Symbolic, ProblemError> {
    let (n, m, dim) = (lay.n, lay.m, lay.dim);
    // Cone table and pattern copies.
    let mut row = 0usize;
    for (k, c) in p.cones.iter().enumerate() {
        let sp = span_of(c, row);
        iw.cones[3 * k] = match sp.kind {
            Kind::Zero => 0,
            Kind::Nonneg => 1,
            Kind::Soc => 2,
        };
        iw.cones[3 * k + 1] = row as u32;
        iw.cones[3 * k + 2] = sp.dim as u32;
        row += sp.dim;
    }

    // Scratch layout (in the float buffer, idle during setup; see `IpmSolver::setup`). The
    // u32 tail receives only the factor's structure, below.
    let tail = core::mem::take(&mut iw.tail);
    let (ocol, rest) = scratch.split_at_mut(dim + 1);
    let (orow, rest) = rest.split_at_mut(lay.nnz_k);
    // A by rows: rowptr (m + 1), then (col, nz index) pairs.
    {
        let (rptr, rest2) = rest.split_at_mut(m + 1);
        let (rent, rest3) = rest2.split_at_mut(2 * lay.nnz_a);
        let cursor = &mut rest3[..m];
        rptr.fill(0);
        for &r in p.a.rowval {
            rptr[r + 1] += 1;
        }
        for i in 0..m {
            rptr[i + 1] += rptr[i];
        }
        // Cursor per row.
        cursor.copy_from_slice(&rptr[..m]);
        for j in 0..n {
            for k in p.a.colptr[j]..p.a.colptr[j + 1] {
                let r = p.a.rowval[k];
                let pos = cursor[r] as usize;
                rent[2 * pos] = j as u32;
                rent[2 * pos + 1] = k as u32;
                cursor[r] += 1;
            }
        }
        // Original KKT pattern, upper triangle, column by column.
        let mut q = 0usize;
        ocol[0] = 0;
        for j in 0..n {
            let mut has_diag = false;
            if let Some(pm) = &p.p {
                for k in pm.colptr[j]..pm.colptr[j + 1] {
                    let r = pm.rowval[k];
                    orow[q] = r as u32;
                    iw.maps.set(MapSec::P, k, q as u32);
                    if r == j {
                        has_diag = true;
                        iw.maps.set(MapSec::XDiag, j, q as u32);
                    }
                    q += 1;
                }
            }
            if !has_diag {
                orow[q] = j as u32;
                iw.maps.set(MapSec::XDiag, j, q as u32);
                q += 1;
            }
            ocol[j + 1] = q as u32;
        }
        let mut h = 0usize;
        for k in 0..lay.ncones {
            let c = cone_at(iw.cones, k);
            for local in 0..c.dim {
                let i = c.start + local;
                for e in rptr[i] as usize..rptr[i + 1] as usize {
                    orow[q] = rent[2 * e];
                    iw.maps.set(MapSec::A, rent[2 * e + 1] as usize, q as u32);
                    q += 1;
                }
                match c.kind {
                    Kind::Zero | Kind::Nonneg => {
                        orow[q] = (n + i) as u32;
                        iw.maps.set(MapSec::H, h, q as u32);
                        h += 1;
                        q += 1;
                    }
                    Kind::Soc => {
                        for r in 0..=local {
                            orow[q] = (n + c.start + r) as u32;
                            iw.maps.set(MapSec::H, h, q as u32);
                            h += 1;
                            q += 1;
                        }
                    }
                }
                ocol[n + i + 1] = q as u32;
            }
        }
        if q != lay.nnz_k || h != lay.nh {
            return Err(ProblemError::Backend);
        }
    }
    // Ordering on the original pattern; the pool is everything left.
    let pool_len = rest.len();
    let md_used = order::min_degree(dim, ocol, orow, iw.perm, rest).map_err(|e| match e {
        order::OrderError::PoolTooSmall(need) => ProblemError::WorkspaceTooSmall {
            needed: 8 * lay
                .f64_total()
                .max((need + dim + 1 + lay.nnz_k).div_ceil(2)),
            available: 8 * (pool_len + dim + 1 + lay.nnz_k) / 2,
        },
    })?;
    // After the ordering: the map of each pattern entry, the inverse permutation, a column
    // cursor, the minimum-degree order, and for the postorder and the supernode analysis
    // the elimination tree and four more work arrays (plus one).
    // The permuted KKT pattern (`kp`, `ki`) is only needed by the setup: the factor finds
    // the values in place and the refinement forms its products from the problem data.
    if rest.len() < 2 * lay.nnz_k + 9 * dim + 2 {
        return Err(ProblemError::Backend);
    }
    let (qmap, rest2) = rest.split_at_mut(lay.nnz_k);
    let (iperm, rest2) = rest2.split_at_mut(dim);
    let (next, rest2) = rest2.split_at_mut(dim);
    let (mdperm, rest2) = rest2.split_at_mut(dim);
    let (awork, rest2) = rest2.split_at_mut(5 * dim + 1);
    let (kp, rest2) = rest2.split_at_mut(dim + 1);
    let ki = &mut rest2[..lay.nnz_k];
    let scratch_peak = dim + 1 + lay.nnz_k + md_used.max(2 * lay.nnz_k + 9 * dim + 2);
    permute_pattern(dim, ocol, orow, iw.perm, iperm, next, kp, ki, qmap);
    let try_sn = relax.min_flop_width.is_finite();
    let mut supernodal = false;
    let mut analysed = (sn::Shape::default(), sn::Stats::default());
    if try_sn {
        if relax.postorder {
            // Postorder of the elimination tree of the ordered pattern: the same fill and
            // flops, but every supernode becomes a run of consecutive columns.
            let (parent, r) = awork.split_at_mut(dim);
            let (w1, r) = r.split_at_mut(dim);
            let (w2, r) = r.split_at_mut(dim);
            let (w3, r) = r.split_at_mut(dim);
            let post = &mut r[..dim];
            if !ldl::etree(dim, kp, ki, w1, parent) {
                return Err(ProblemError::Backend);
            }
            sn::postorder(dim, parent, w1, w2, w3, post);
            for (d, &s) in mdperm.iter_mut().zip(iw.perm.iter()) {
                *d = u32::from(s);
            }
            for k in 0..dim {
                iw.perm[k] = mdperm[post[k] as usize] as u16;
            }
            permute_pattern(dim, ocol, orow, iw.perm, iperm, next, kp, ki, qmap);
        }
        analysed = sn::analyse(dim, kp, ki, awork, relax).map_err(|_| ProblemError::Backend)?;
        supernodal = analysed.1.flop_width >= relax.min_flop_width;
        if !supernodal && relax.postorder {
            for (d, &s) in iw.perm.iter_mut().zip(mdperm.iter()) {
                *d = s as u16;
            }
            permute_pattern(dim, ocol, orow, iw.perm, iperm, next, kp, ki, qmap);
        }
    }
    for k in 0..dim {
        iw.iperm[iw.perm[k] as usize] = k as u16;
    }
    // The factor's structure, at the start of the tail (the scratch above is dead now).
    let fixed = lay.fixed_u32();
    let tl = tail.len();
    let (shape, stats) = if supernodal {
        sn::symbolic(dim, kp, ki, tail, relax).map_err(|e| match e {
            sn::SymError::TooSmall(need) => ProblemError::WorkspaceTooSmall {
                needed: 4 * (fixed + need),
                available: 4 * (fixed + tl),
            },
            sn::SymError::Pattern => ProblemError::Backend,
        })?
    } else {
        analysed
    };
    if supernodal {
        if shape.len() > tl {
            return Err(ProblemError::WorkspaceTooSmall {
                needed: 4 * (fixed + shape.len()),
                available: 4 * (fixed + tl),
            });
        }
        // The maps point into the KKT values.
        compose_maps(iw, qmap);
        return Ok(Symbolic {
            tail_peak: stats.peak.max(shape.len()),
            scratch_peak,
            shape,
            stats,
            supernodal,
            scalar_flops: 0,
        });
    }
    // Scalar factor: the elimination tree, then the row patterns of `L`. `lp` and the
    // pattern of `L` go to the start of the tail, the tree and a marker to the (dead)
    // original pattern's scratch (`ocol` has dim + 1 entries, `orow` nnz_k ≥ dim: every
    // column has its diagonal).
    if tl < dim + 1 || orow.len() < dim {
        return Err(ProblemError::Backend);
    }
    let (lp, head) = tail.split_at_mut(dim + 1);
    let (mark, parent) = (&mut ocol[..dim], &mut orow[..dim]);
    if !ldl::etree(dim, kp, ki, mark, parent) {
        return Err(ProblemError::Backend);
    }
    let nnz_l = ldl::row_counts(dim, kp, ki, parent, mark, lp);
    // The rows of `L` and then its columns, indices as u16, two per u32.
    let li_u32 = nnz_l.div_ceil(2);
    let nbits = dim.div_ceil(32);
    if 2 * li_u32 + dim + 1 + nbits > head.len() {
        // The fixed part this factor needs: with `u32` maps when its positions do not fit
        // `u16` (the setup would run again with those).
        let final_lay = Layout {
            narrow_maps: lay.narrow_maps && maps_fit_u16(dim, lay.nnz_k, nnz_l, false),
            ..*lay
        };
        return Err(ProblemError::WorkspaceTooSmall {
            needed: 4 * (final_lay.fixed_u32() + scalar_u32(dim, nnz_l)),
            available: 4 * (fixed + tl),
        });
    }
    let (li_w, head) = head.split_at_mut(li_u32);
    let (cp, head) = head.split_at_mut(dim + 1);
    let (ci_w, head) = head.split_at_mut(li_u32);
    let li = narrow(li_w, nnz_l);
    ldl::row_pattern(dim, kp, ki, parent, mark, lp, li);
    let li = &*li;
    let ci = narrow(ci_w, nnz_l);
    ldl::col_pattern(dim, lp, li, cp, ci, next);
    let ci = &*ci;
    ldl::mark_closed_rows(
        dim,
        lay.n,
        iw.cones,
        lay.ncones,
        iw.perm,
        lp,
        li,
        &mut head[..nbits],
    );
    // Each KKT entry's place for the in-place factor: `K[r, k]` (r < k) at row k's position
    // in column r of `L`, which holds it (the row pattern starts from column k of `K`), and
    // `K[k, k]` at `dinv[k]`, after `L` (position nnz_l + k). `ki` is overwritten with the
    // places; `next` is each column's cursor and `mark` holds row k's slot in each column
    // of its pattern.
    next[..dim].copy_from_slice(&cp[..dim]);
    for k in 0..dim {
        for &c in &li[lp[k] as usize..lp[k + 1] as usize] {
            let c = c as usize;
            mark[c] = next[c];
            next[c] += 1;
        }
        for t in kp[k] as usize..kp[k + 1] as usize {
            let r = ki[t] as usize;
            ki[t] = if r == k {
                (nnz_l + k) as u32
            } else {
                let q = mark[r] as usize;
                if q < cp[r] as usize || q >= cp[r + 1] as usize || ci[q] as usize != k {
                    return Err(ProblemError::Backend);
                }
                q as u32
            };
        }
    }
    for t in qmap.iter_mut() {
        *t = ki[*t as usize];
    }
    compose_maps(iw, qmap);
    let (mut flops, mut max_row) = (0usize, 0usize);
    for k in 0..dim {
        let (a, b) = (lp[k] as usize, lp[k + 1] as usize);
        max_row = max_row.max(b - a);
        for &c in &li[a..b] {
            let c = c as usize;
            flops += 1 + (lp[c + 1] - lp[c]) as usize;
        }
    }
    let stats = sn::Stats {
        nnz_exact: nnz_l,
        max_row,
        ..stats
    };
    Ok(Symbolic {
        tail_peak: scalar_u32(dim, nnz_l),
        scratch_peak: scratch_peak.max(2 * dim),
        shape,
        stats,
        supernodal,
        scalar_flops: flops,
    })
}

/// The value maps, which hold positions in the original KKT pattern after the pattern is
/// built, composed with `qmap` (original position → where the value goes).
fn compose_maps(iw: &mut IWs<'_>, qmap: &[u32]) {
    for i in 0..iw.maps.len() {
        let v = iw.maps.get(i);
        iw.maps
            .put(i, qmap.get(v as usize).copied().unwrap_or(u32::MAX));
    }
}

/// What [`build_symbolic`] found.
struct Symbolic {
    /// Peak use of the u32 tail (entries past the fixed part): the factor's structure and,
    /// for the supernodal one, its analysis.
    tail_peak: usize,
    /// Peak use of the setup scratch (u32 entries, in the float buffer).
    scratch_peak: usize,
    /// The supernodal partition's shape (used or not, after the postorder; zero when not
    /// analysed).
    shape: sn::Shape,
    /// Its statistics; `nnz_exact` and `max_row` are those of `L` in the order used.
    stats: sn::Stats,
    /// Whether the supernodal factor is used.
    supernodal: bool,
    /// Multiply-adds of the scalar factorisation (when used).
    scalar_flops: usize,
}

/// The permuted upper pattern `kp`/`ki` of the original one (`ocol`/`orow`) under `perm`;
/// `qmap[t]` is where original entry `t` went. `iperm` and `next` are scratch.
#[allow(clippy::too_many_arguments)]
fn permute_pattern(
    dim: usize,
    ocol: &[u32],
    orow: &[u32],
    perm: &[u16],
    iperm: &mut [u32],
    next: &mut [u32],
    kp: &mut [u32],
    ki: &mut [u32],
    qmap: &mut [u32],
) {
    for k in 0..dim {
        iperm[perm[k] as usize] = k as u32;
    }
    // Count, cumulate, fill; remember where each entry went.
    kp.fill(0);
    for j in 0..dim {
        for t in ocol[j] as usize..ocol[j + 1] as usize {
            let i = orow[t] as usize;
            let (pi, pj) = (iperm[i], iperm[j]);
            let col = pi.max(pj) as usize;
            kp[col + 1] += 1;
        }
    }
    for j in 0..dim {
        kp[j + 1] += kp[j];
    }
    next[..dim].copy_from_slice(&kp[..dim]);
    for j in 0..dim {
        for t in ocol[j] as usize..ocol[j + 1] as usize {
            let i = orow[t] as usize;
            let (pi, pj) = (iperm[i], iperm[j]);
            let (r, col) = (pi.min(pj), pi.max(pj) as usize);
            let pos = next[col] as usize;
            ki[pos] = r;
            qmap[t] = pos as u32;
            next[col] += 1;
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The cost scale `c` of the equilibration. Clarabel divides P and q by
/// max(mean ‖P col‖∞, ‖q‖∞); measured on the synthetic powered-descent LPs, that made the
/// solve stop at an iterate whose objective is 1.5e-6 from the optimum, so the cost is not
/// scaled. The stopping rules still take a cost scale, so it stays a parameter; being a
/// constant, the products with it in the scaled cost formed on the fly (`State::put_neg_sc`) fold
/// away.
const COST_SCALE: f64 = 1.0;

/// Ruiz equilibration bounds (Clarabel's defaults) and passes: Clarabel takes 10; 5 take
/// 2.3 % fewer iterations over the paper cases' flights, once the constant column is refined
/// near the optimum ([`State::kkt_solve2`]; docs/solver.md, parts 26 and 27).
const EQUIL_MIN: f64 = 1e-4;
const EQUIL_MAX: f64 = 1e4;
const EQUIL_ITERS: usize = 5;

/// Clarabel's limit on a norm before its inverse square root is taken: tiny norms (empty
/// rows or columns) are not scaled, large ones are capped.
fn limit_scaling(x: f64) -> f64 {
    if !(x >= EQUIL_MIN) {
        1.0
    } else if x > EQUIL_MAX {
        EQUIL_MAX
    } else {
        x
    }
}

/// `1/√x` of a row's or column's limited norm ([`limit_scaling`]). Where `libm::sqrt` is a
/// software routine (targets without SSE2 or AArch64's FPU: the Cortex-M7, RISC-V), an
/// exact 1 skips the square root and the division; the result is 1 bit for bit either way,
/// so every target computes the same factors. On `guidance_k50_03` the limited norm is 1 in
/// each of the last eight passes for 687 of the 1187 columns and 1133 of the 2984 rows. The
/// test costs the x86 host 1 % of a solve in mispredicted branches, where the hardware
/// square root is cheap, so it is left out there (docs/solver.md, part 22).
fn inv_sqrt_scaling(norm: f64) -> f64 {
    let x = limit_scaling(norm);
    if SOFT_SQRT && x == 1.0 {
        return 1.0;
    }
    1.0 / libm::sqrt(x)
}

/// Whether `libm::sqrt` is a software routine on this target (`libm` takes the hardware
/// instruction with SSE2 and on AArch64 with NEON).
const SOFT_SQRT: bool = !cfg!(any(
    target_feature = "sse2",
    all(target_arch = "aarch64", target_feature = "neon")
));

/// Ruiz equilibration of the KKT data, as Clarabel does it but for two points:
/// `EQUIL_ITERS` passes of `D ← D/√‖col‖∞`, `E ← E/√‖row‖∞` over `[P Aᵀ; A 0]`, cumulative
/// factors kept in `[EQUIL_MIN, EQUIL_MAX]`. The row factor is averaged within each
/// second-order cone in every pass, so that the cone is preserved (Clarabel averages the
/// cumulative `E` once, after the passes), and the cost is not scaled (`c = 1`, see the end
/// of the function). Clarabel's exact form saves iterations on guidance but loses `Solved`
/// statuses in flight (docs/solver.md, "Against the issue's targets", item 8).
/// Fills `dsc`, `esc`, `sp` (the scaled `c` and `b` are formed on the fly,
/// `State::put_neg_sc`, `State::put_sb`); uses `dx` and `t1` as scratch. Returns `c`.
fn equilibrate(p: &ConicProblem<'_>, lay: &Layout, fw: &mut FWs<'_>, iw: &IWs<'_>) -> f64 {
    let (n, m) = (lay.n, lay.m);
    fw.dsc.fill(1.0);
    fw.esc.fill(1.0);
    if let Some(q) = &p.p {
        fw.sp.copy_from_slice(q.nzval);
    }
    let a = &p.a;
    for _ in 0..EQUIL_ITERS {
        // Column norms in `dx` (`dxz`), row norms in the KKT scratch (both free before the solve).
        let (dw, ew) = (&mut fw.dxz[..n], FWs::t1(fw.kb, m));
        dw.fill(0.0);
        ew.fill(0.0);
        if let Some(q) = &p.p {
            for j in 0..n {
                for k in q.colptr[j]..q.colptr[j + 1] {
                    let (i, v) = (q.rowval[k], fw.sp[k].abs());
                    dw[j] = dw[j].max(v);
                    dw[i] = dw[i].max(v);
                }
            }
        }
        for j in 0..n {
            // The column's norm in a register (not reloaded after every row's store); the
            // data are finite (checked at setup), so a compare replaces `f64::max`'s NaN test.
            let (dj, mut col) = (fw.dsc[j], dw[j]);
            let (lo, hi) = (a.colptr[j], a.colptr[j + 1]);
            for (&i, &av) in a.rowval[lo..hi].iter().zip(&a.nzval[lo..hi]) {
                let v = (av * fw.esc[i] * dj).abs();
                if v > col {
                    col = v;
                }
                if v > ew[i] {
                    ew[i] = v;
                }
            }
            dw[j] = col;
        }
        for j in 0..n {
            let f = inv_sqrt_scaling(dw[j]);
            let dn = (fw.dsc[j] * f).clamp(EQUIL_MIN, EQUIL_MAX);
            dw[j] = dn / fw.dsc[j];
        }
        for i in 0..m {
            let f = inv_sqrt_scaling(ew[i]);
            let en = (fw.esc[i] * f).clamp(EQUIL_MIN, EQUIL_MAX);
            ew[i] = en / fw.esc[i];
        }
        for k in 0..lay.ncones {
            let c = cone_at(iw.cones, k);
            if c.kind == Kind::Soc && c.dim > 0 {
                let rows = c.start..c.start + c.dim;
                let mean = ew[rows.clone()].iter().sum::<f64>() / c.dim as f64;
                ew[rows].fill(mean);
            }
        }
        if let Some(q) = &p.p {
            for j in 0..n {
                for k in q.colptr[j]..q.colptr[j + 1] {
                    fw.sp[k] *= dw[q.rowval[k]] * dw[j];
                }
            }
        }
        for j in 0..n {
            fw.dsc[j] *= dw[j];
        }
        for i in 0..m {
            fw.esc[i] *= ew[i];
        }
    }
    // No cost scaling (see [`COST_SCALE`]).
    let cscale = COST_SCALE;
    for v in fw.sp.iter_mut() {
        *v *= cscale;
    }
    cscale
}

/// `y += P x` for symmetric `P` given by its upper triangle (`y` must be initialised).
fn p_mul_add(p: &Option<super::CscMatrix<'_>>, x: &[f64], y: &mut [f64]) {
    if let Some(p) = p {
        for j in 0..p.n {
            for k in p.colptr[j]..p.colptr[j + 1] {
                let i = p.rowval[k];
                let v = p.nzval[k];
                y[i] += v * x[j];
                if i != j {
                    y[j] += v * x[i];
                }
            }
        }
    }
}

/// `vᵀ P v` for symmetric `P` given by its upper triangle.
fn p_quad(p: &super::CscMatrix<'_>, v: &[f64]) -> f64 {
    let mut acc = 0.0;
    for j in 0..p.n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            let i = p.rowval[k];
            let w = p.nzval[k] * v[i] * v[j];
            acc += if i == j { w } else { 2.0 * w };
        }
    }
    acc
}

/// `y += Â x` with `Â = E A D` (the equilibrated `A`, formed on the fly).
fn a_mul_add(a: &super::CscMatrix<'_>, d: &[f64], e: &[f64], x: &[f64], y: &mut [f64]) {
    for j in 0..a.n {
        let xj = x[j] * d[j];
        for k in a.colptr[j]..a.colptr[j + 1] {
            let i = a.rowval[k];
            y[i] += e[i] * a.nzval[k] * xj;
        }
    }
}

/// `y += Âᵀ z` with `Â = E A D`.
fn at_mul_add(a: &super::CscMatrix<'_>, d: &[f64], e: &[f64], z: &[f64], y: &mut [f64]) {
    for j in 0..a.n {
        let mut acc = 0.0;
        for k in a.colptr[j]..a.colptr[j + 1] {
            let i = a.rowval[k];
            acc += a.nzval[k] * e[i] * z[i];
        }
        y[j] += d[j] * acc;
    }
}

/// Convergence information of one iterate (Clarabel's definitions).
#[derive(Clone, Copy, Debug, Default)]
struct Info {
    cost_primal: f64,
    cost_dual: f64,
    res_primal: f64,
    res_dual: f64,
    abs_res_primal: f64,
    abs_res_dual: f64,
    res_primal_inf: f64,
    res_dual_inf: f64,
    gap_abs: f64,
    gap_rel: f64,
    ktratio: f64,
    dot_bz: f64,
    dot_qx: f64,
}

struct State<'p, 'd> {
    lay: Layout,
    pr: &'p ConicProblem<'d>,
    settings: SolverSettings,
    info: Info,
    /// Current static regularisation.
    reg: f64,
    /// Column scaling `D` of the equilibration (`pr` holds the scaled `P` and the original
    /// `c`, `A` and `b`).
    d: &'p [f64],
    /// Row scaling `E`.
    e: &'p [f64],
    /// Cost scaling `c`.
    cscale: f64,
    /// ‖b‖∞ of the original problem.
    normb: f64,
    /// ‖q‖∞ of the original problem.
    normq: f64,
    /// Dynamically regularised pivots of the last factorisation.
    nreg: usize,
    /// Pivots of the last factorisation that elimination would have lost (wrong sign) and
    /// the closed form of their cone block gave instead (`ldl::SocBlocks`).
    rescued: usize,
    /// Whether isolated cone blocks take the closed form.
    closed_cones: bool,
    /// The solve's factorisation record so far.
    numerics: Numerics,
    /// The cone blocks of the last loaded KKT matrix are `−I` (initial point), not `−W²`.
    identity: bool,
}

impl State<'_, '_> {
    /// `out = −c·D q`, the scaled cost formed on the fly (`(d_j q_j) c`, the product
    /// [`equilibrate`] used to store: bit-identical).
    fn put_neg_sc(&self, out: &mut [f64]) {
        for ((o, &d), &c) in out.iter_mut().zip(self.d).zip(self.pr.c) {
            *o = -(d * c * COST_SCALE);
        }
    }

    /// `out = E b`, the scaled right-hand side formed on the fly.
    fn put_sb(&self, out: &mut [f64]) {
        for ((o, &e), &b) in out.iter_mut().zip(self.e).zip(self.pr.b) {
            *o = e * b;
        }
    }

    fn cones<'t>(&self, table: &'t [u32]) -> impl Iterator<Item = ConeSpan> + 't {
        let nc = self.lay.ncones;
        (0..nc).map(move |k| cone_at(table, k))
    }

    /// Writes the KKT matrix for the next factorisation: `P`, `A`, the static
    /// regularisation of the primal block and the cone blocks (`−WᵀW`, or `−I` when
    /// `identity`) minus the static regularisation. The scalar factor overwrites its values,
    /// so this runs before every factorisation; it is a scatter of `nnz(KKT)` values.
    fn load_kkt(&mut self, fw: &mut FWs<'_>, iw: &IWs<'_>, identity: bool) {
        if iw.maps.narrow {
            self.load_kkt_with::<u16>(fw, iw.maps.sections(), iw.cones, identity);
        } else {
            self.load_kkt_with::<u32>(fw, iw.maps.sections(), iw.cones, identity);
        }
    }

    /// [`State::load_kkt`] with the value maps of width `X` (`[A, P, primal diagonal, cone
    /// blocks]`, [`Maps::sections`]).
    fn load_kkt_with<X: Idx>(
        &mut self,
        fw: &mut FWs<'_>,
        [map_a, map_p, map_xdiag, map_h]: [&[X]; 4],
        table: &[u32],
        identity: bool,
    ) {
        self.identity = identity;
        let mut v = Vals {
            kx: &mut *fw.kx,
            lx: &mut *fw.lx,
            dinv: &mut *fw.dinv,
            supernodal: self.lay.supernodal,
        };
        v.zero();
        if let Some(p) = &self.pr.p {
            for (&t, &pv) in map_p.iter().zip(p.nzval) {
                if let Some(slot) = v.at(t.at()) {
                    *slot += pv;
                }
            }
        }
        for &t in map_xdiag {
            if let Some(slot) = v.at(t.at()) {
                *slot += self.reg;
            }
        }
        let a = &self.pr.a;
        for j in 0..a.n {
            let dj = self.d[j];
            let (lo, hi) = (a.colptr[j], a.colptr[j + 1]);
            let (rows, vals) = (&a.rowval[lo..hi], &a.nzval[lo..hi]);
            for ((&i, &av), &t) in rows.iter().zip(vals).zip(map_a.get(lo..hi).unwrap_or(&[])) {
                if let Some(slot) = v.at(t.at()) {
                    *slot = self.e[i] * av * dj;
                }
            }
        }
        let mut h = 0usize;
        let reg = self.reg;
        for (k, c) in self.cones(table).enumerate() {
            let map = map_h.get(h..h + c.h_entries()).unwrap_or(&[]);
            let mut put = |t: usize, diag: bool, val: f64| {
                if let Some(slot) = map.get(t).and_then(|&t| v.at(t.at())) {
                    *slot = if diag { val - reg } else { val };
                }
            };
            if identity {
                cones::write_neg_identity(&c, &mut put);
            } else {
                cones::write_neg_h(&c, fw.w, fw.eta[k], &mut put);
            }
            h += c.h_entries();
        }
    }

    /// Loads and factors the KKT matrix; if pivots needed dynamic regularisation, raises
    /// the static regularisation and loads and refactors once. Returns false on a
    /// non-finite factor.
    fn factor(
        &mut self,
        fw: &mut FWs<'_>,
        iw: &mut IWs<'_>,
        li: &mut [u32],
        identity: bool,
    ) -> bool {
        self.load_kkt(fw, iw, identity);
        match self.factor_once(fw, iw, li, !identity) {
            None => false,
            Some(0) => true,
            Some(_) if self.reg >= STATIC_REG_MAX => true,
            Some(_) => {
                self.reg = (10.0 * self.reg).min(STATIC_REG_MAX);
                self.load_kkt(fw, iw, identity);
                self.factor_once(fw, iw, li, !identity).is_some()
            }
        }
    }

    /// One numeric factorisation; `scaled`: the cone blocks hold `−W²` of the current
    /// scaling (not the initial `−I`), so isolated cone blocks take the closed form.
    fn factor_once(
        &mut self,
        fw: &mut FWs<'_>,
        iw: &mut IWs<'_>,
        li: &mut [u32],
        scaled: bool,
    ) -> Option<usize> {
        let lay = &self.lay;
        let rescued = core::cell::Cell::new(0);
        let mut taken = 0;
        let r = if lay.supernodal {
            let (sy, mut scr) = sn::Sn::split(li, &lay.shape());
            sn::factor(
                &sy,
                &mut scr,
                fw.kx,
                fw.lx,
                fw.dinv,
                iw.perm,
                lay.n,
                DYN_REG_EPS,
                DYN_REG_DELTA,
                fw.kb,
            )
        } else {
            let ScalarParts {
                lp,
                li,
                cp,
                ci,
                closed,
            } = scalar_parts(li, lay.dim, lay.nnz_l);
            // The accumulator and the columns' cursors share the KKT-solve scratch.
            // (`dim` doubles each; the cursors take half of theirs, the rows that take a
            // cone block's closed form in this factorisation the rest.)
            let (y, cur) = fw.kb.split_at_mut(lay.dim.min(fw.kb.len()));
            let cur: &mut [u32] = bytemuck::cast_slice_mut(cur);
            let (cnext, active) = cur.split_at_mut(lay.dim.min(cur.len()));
            let soc = ldl::SocBlocks {
                n: lay.n,
                table: iw.cones,
                ncones: lay.ncones,
                w: fw.w,
                eta: fw.eta,
                reg: self.reg,
                rescued: &rescued,
                last: core::cell::Cell::new(0),
                rows: &[],
                taken: core::cell::Cell::new(0),
            };
            let active = active.get_mut(..lay.dim.div_ceil(32)).unwrap_or_default();
            if scaled && self.closed_cones {
                soc.active_rows(iw.iperm, closed, active);
            }
            let soc = ldl::SocBlocks {
                rows: &*active,
                ..soc
            };
            let r = ldl::factor_in_place(
                lay.dim,
                lp,
                li,
                cp,
                ci,
                fw.lx,
                fw.dinv,
                iw.perm,
                lay.n,
                DYN_REG_EPS,
                DYN_REG_DELTA,
                y,
                cnext,
                if scaled && self.closed_cones {
                    Some(&soc)
                } else {
                    None
                },
            );
            taken = soc.taken.get();
            r
        };
        self.nreg = r.unwrap_or(1);
        self.rescued = rescued.get();
        let count = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
        let nm = &mut self.numerics;
        nm.factorisations = nm.factorisations.saturating_add(1);
        nm.regularised_pivots = nm.regularised_pivots.saturating_add(count(r.unwrap_or(0)));
        nm.closed_form_rows = nm.closed_form_rows.saturating_add(count(taken));
        nm.rescued_pivots = nm.rescued_pivots.saturating_add(count(rescued.get()));
        r
    }

    /// Solves `K sol = rhs` for `fw.rhs` (original ordering; the solution overwrites it); see
    /// [`kkt_solve`] (`checked`: after dynamic regularisation; `forcing`: the residual an
    /// unrefined solution may leave).
    fn kkt_solve(
        &self,
        fw: &mut FWs<'_>,
        iw: &IWs<'_>,
        li: &[u32],
        checked: bool,
        forcing: Option<f64>,
    ) -> bool {
        let k = Kkt::of(self, [fw.lx, fw.dinv, fw.w, fw.eta], iw, li);
        kkt_solve(&k, fw.kb, fw.rhs, checked.then_some(&mut *fw.dxz), forcing)
    }

    /// Solves `K sol = rhs` for the two right-hand sides `fw.rhs` and `fw.xz1` (each
    /// overwritten by its solution); see [`kkt_solve2`].
    ///
    /// `near` (the iterate meets the reduced tolerances): the constant column `fw.xz1`
    /// (`K [x₁; z₁] = [−c; b]`, which sets `dτ`) is always refined and the affine column
    /// `fw.rhs` never. Near the optimum the factor's rounding, not the static ε, dominates
    /// the constant column's residual, so `ε‖x̃‖∞` no longer bounds it and the two-column
    /// skip of [`kkt_solve2`] can return a `dτ` too poor to finish (docs/solver.md, part
    /// 27); the affine column only predicts, and the refined corrector repairs it.
    fn kkt_solve2(
        &self,
        fw: &mut FWs<'_>,
        iw: &IWs<'_>,
        li: &[u32],
        checked: bool,
        near: bool,
    ) -> bool {
        let k = Kkt::of(self, [fw.lx, fw.dinv, fw.w, fw.eta], iw, li);
        if checked {
            // After dynamic regularisation: the measured rule, one column at a time.
            kkt_solve(&k, fw.kb, fw.rhs, Some(&mut *fw.dxz), None)
                && kkt_solve(&k, fw.kb, fw.xz1, Some(&mut *fw.dxz), None)
        } else if near {
            kkt_solve2_near(&k, fw.kb, fw.rhs, fw.xz1)
        } else {
            kkt_solve2(&k, fw.kb, fw.rhs, fw.xz1)
        }
    }

    /// The last factorisation may be far from `K`: pivots were regularised dynamically, or
    /// rescued by the closed form of their cone block. The KKT solves then check their
    /// refinement, and the step is watched ([`State::run`]).
    fn unsure(&self) -> bool {
        self.nreg > 0 || self.rescued > 0
    }

    fn degree(&self, table: &[u32]) -> f64 {
        self.cones(table).map(|c| c.degree()).sum::<usize>() as f64
    }

    /// Residuals `rx = Px + Aᵀz + cτ`, `rz = Ax + s − bτ`, returns `(rτ, xᵀPx)` and fills
    /// the convergence information.
    fn residuals(&mut self, fw: &mut FWs<'_>, tau: f64, kappa: f64) -> f64 {
        let pr = self.pr;
        // Px into tx (the KKT-solve scratch, free between solves; `dx` keeps the last
        // step so that [`State::run`] can undo it).
        let n = self.lay.n.min(fw.kb.len());
        let tx = &mut fw.kb[..n];
        tx.fill(0.0);
        p_mul_add(&pr.p, fw.x, tx);
        // rx = Px + Aᵀz + cτ, and the infeasibility residual Aᵀz.
        for i in 0..self.lay.n {
            fw.rx[i] = 0.0;
        }
        at_mul_add(&pr.a, self.d, self.e, fw.z, fw.rx);
        // The unscaled norms `‖D⁻¹ Âᵀz‖∞`, `‖D⁻¹ P̂x‖∞` and `‖D⁻¹ r̂x‖∞` in the loop that
        // completes `rx`, each in the order a separate pass would take (the maximum is exact,
        // so the results are the same); likewise `‖E⁻¹ ŝ‖∞`, `‖E⁻¹(Âx + ŝ)‖∞` and
        // `‖E⁻¹ r̂z‖∞` below. One pass over each vector instead of four. The same loops take
        // `xᵀP̂x`, `(D q)ᵀx` and `‖D x‖∞`, and `(E b)ᵀz` and `‖E z‖∞`: each sum in the order
        // of [`dot`] from the neutral element of `Iterator::sum` (−0), so bit for bit what
        // separate passes return.
        let (mut atz_norm, mut px_norm, mut rx_norm) = (0.0f64, 0.0f64, 0.0f64);
        let (mut xpx, mut dot_qx, mut normx) = (-0.0f64, -0.0f64, 0.0f64);
        let rx_in = fw
            .rx
            .iter_mut()
            .zip(tx.iter())
            .zip(self.d)
            .zip(pr.c)
            .zip(fw.x.iter());
        for ((((r, &t), &d), &c), &x) in rx_in {
            xpx += x * t;
            dot_qx += d * c * COST_SCALE * x;
            normx = normx.max((x * d).abs());
            atz_norm = atz_norm.max((*r / d).abs());
            px_norm = px_norm.max((t / d).abs());
            // tx + (c·D q)_i τ, the scaled cost formed as in `State::put_neg_sc`.
            *r += t + d * c * COST_SCALE * tau;
            rx_norm = rx_norm.max((*r / d).abs());
        }
        // rz = Ax + s − bτ; Ax + s norm for the dual infeasibility test.
        let (mut norms, mut dot_bz, mut normz) = (0.0f64, -0.0f64, 0.0f64);
        let rz_in = fw
            .rz
            .iter_mut()
            .zip(fw.s.iter())
            .zip(self.e)
            .zip(pr.b)
            .zip(fw.z.iter());
        for ((((r, &sv), &e), &b), &z) in rz_in {
            *r = sv;
            norms = norms.max((sv / e).abs());
            dot_bz += e * b * z;
            normz = normz.max((z * e).abs());
        }
        a_mul_add(&pr.a, self.d, self.e, fw.x, fw.rz);
        let (mut axs_norm, mut rz_norm) = (0.0f64, 0.0f64);
        for ((r, &e), &b) in fw.rz.iter_mut().zip(self.e).zip(pr.b) {
            axs_norm = axs_norm.max((*r / e).abs());
            *r -= e * b * tau;
            rz_norm = rz_norm.max((*r / e).abs());
        }
        let rtau = dot_qx + dot_bz + kappa + xpx / tau;

        // Convergence measures in the original (unscaled) problem: x = D x̂, s = E⁻¹ ŝ,
        // z = E ẑ / c, residuals rx = D⁻¹ r̂x / c, rz = E⁻¹ r̂z, costs / c.
        let tinv = 1.0 / tau;
        let cinv = 1.0 / self.cscale;
        let normz = normz * cinv;
        let (normb, normq) = (self.normb, self.normq);
        let inf = &mut self.info;
        inf.cost_primal = (0.5 * xpx * tinv + dot_qx) * tinv * cinv;
        inf.cost_dual = (-0.5 * xpx * tinv - dot_bz) * tinv * cinv;
        inf.dot_bz = dot_bz * cinv;
        inf.dot_qx = dot_qx * cinv;
        inf.res_primal_inf = atz_norm * cinv / normz.max(1.0);
        inf.res_dual_inf =
            (px_norm * cinv / normx.max(1.0)).max(axs_norm / (normx + norms).max(1.0));
        inf.abs_res_primal = rz_norm * tinv;
        inf.abs_res_dual = rx_norm * tinv * cinv;
        inf.res_primal = inf.abs_res_primal / (normb + (normx + norms) * tinv).max(1.0);
        inf.res_dual = inf.abs_res_dual / (normq + (normx + normz) * tinv).max(1.0);
        inf.gap_abs = (inf.cost_primal - inf.cost_dual).abs();
        inf.gap_rel = inf.gap_abs / inf.cost_primal.abs().min(inf.cost_dual.abs()).max(1.0);
        inf.ktratio = kappa * tinv;
        rtau
    }

    fn check(
        &self,
        (gap_abs, gap_rel): (f64, f64),
        feas: f64,
        infeas_abs: f64,
        infeas_rel: f64,
        almost: bool,
    ) -> Option<SolveStatus> {
        let i = &self.info;
        let solved = (i.gap_abs < gap_abs || i.gap_rel < gap_rel)
            && i.res_primal < feas
            && i.res_dual < feas;
        if i.ktratio <= 1.0 && solved {
            return Some(if almost {
                SolveStatus::AlmostSolved
            } else {
                SolveStatus::Solved
            });
        }
        let tol_ktratio = if almost {
            REDUCED_TOL_KTRATIO
        } else {
            TOL_KTRATIO
        };
        if i.ktratio > 1000.0 / tol_ktratio {
            if i.dot_bz < -infeas_abs && i.res_primal_inf < -infeas_rel * i.dot_bz {
                return Some(SolveStatus::PrimalInfeasible);
            }
            if i.dot_qx < -infeas_abs && i.res_dual_inf < -infeas_rel * i.dot_qx {
                return Some(SolveStatus::DualInfeasible);
            }
        }
        None
    }

    /// Solves the Newton system for right-hand sides `(d_x = rx·η, d_z = rz·η, d_s, d_τ,
    /// d_κ)`, with `d_s` in `rhs[n..]`; writes `dx, dz, ds` and returns `(dτ, dκ)`. `near`:
    /// the iterate meets the reduced tolerances, so the KKT solve is refined ([`IR_FORCING`]).
    #[allow(clippy::too_many_arguments)]
    fn newton(
        &self,
        fw: &mut FWs<'_>,
        iw: &IWs<'_>,
        li: &[u32],
        eta_r: f64,
        d_tau: f64,
        d_kappa: f64,
        tau: f64,
        kappa: f64,
        near: bool,
    ) -> Option<(f64, f64)> {
        self.newton_rhs(fw, iw, eta_r);
        // Far from the optimum the step needs no more accuracy than a fraction of the
        // residuals it reduces ([`IR_FORCING`]); near it, it is refined.
        let forcing =
            (!near).then(|| IR_ABSTOL + IR_FORCING * norm_inf(fw.rx).min(norm_inf(fw.rz)));
        if !self.kkt_solve(fw, iw, li, self.unsure(), forcing) {
            return None;
        }
        self.newton_finish(fw, iw, d_tau, d_kappa, tau, kappa)
    }

    /// The Newton step's KKT right-hand side into `fw.rhs` (and `t1 = λ \ d_s`,
    /// `t2 = W t1`), from `d_s` in `rhs[n..]`, which it overwrites (issue 9 part 17: `d_s`
    /// has no vector of its own). `t2` is kept in `ds` until [`Self::newton_finish`] turns it into the
    /// step's `ds`: nothing reads the previous `ds` after the step length and the
    /// corrector's right-hand side, so it needs no vector of its own.
    fn newton_rhs(&self, fw: &mut FWs<'_>, iw: &IWs<'_>, eta_r: f64) {
        let (n, m) = (self.lay.n, self.lay.m);
        // t1 = λ \ d_s ; t2 = W t1 (into ds).
        for (k, c) in self.cones(iw.cones).enumerate() {
            let t1 = FWs::t1(fw.kb, m);
            cones::inv_circ(&c, fw.lam, &fw.rhs[n..], t1);
            let e = fw.eta[k];
            cones::w_mul(&c, fw.w, e, t1, fw.ds, false);
        }
        for i in 0..n {
            fw.rhs[i] = -eta_r * fw.rx[i];
        }
        for i in 0..m {
            fw.rhs[n + i] = -eta_r * fw.rz[i] + fw.ds[i];
        }
    }

    /// The rest of the Newton step once `fw.rhs` holds the KKT solution `[x2; z2]`.
    fn newton_finish(
        &self,
        fw: &mut FWs<'_>,
        iw: &IWs<'_>,
        d_tau: f64,
        d_kappa: f64,
        tau: f64,
        kappa: f64,
    ) -> Option<(f64, f64)> {
        let (n, m) = (self.lay.n, self.lay.m);
        let (x2, z2) = fw.rhs.split_at(n);
        let (x1, z1) = fw.xz1.split_at(n);
        let pr = self.pr;
        // ξ = x/τ; P ξ into `dx`, which is free until the step's dx is formed below (the
        // affine step's dx is dead once its step length is known).
        let (dx, dz) = fw.dxz.split_at_mut(n);
        dx.fill(0.0);
        p_mul_add(&pr.p, fw.x, dx);
        // The scaling by 1/τ and the seven inner products in one pass over `n` and one over
        // `m`: each sum in the order of [`dot`] from the neutral element of `Iterator::sum`
        // (−0), so bit for bit what separate passes return. (`(c·D q)ᵀu` and `(E b)ᵀv`, the
        // scaled costs, are formed as in `State::put_neg_sc`.)
        let (mut xi_p_x2, mut xi_p_x1, mut xi_p_xi) = (-0.0f64, -0.0f64, -0.0f64);
        let (mut sc_x2, mut sc_x1) = (-0.0f64, -0.0f64);
        let over_n = dx
            .iter_mut()
            .zip(x2)
            .zip(x1)
            .zip(fw.x.iter())
            .zip(self.d)
            .zip(pr.c);
        for (((((v, &u2), &u1), &x), &d), &c) in over_n {
            *v /= tau;
            xi_p_x2 += *v * u2;
            xi_p_x1 += *v * u1;
            xi_p_xi += *v * x;
            let dc = d * c * COST_SCALE;
            sc_x2 += dc * u2;
            sc_x1 += dc * u1;
        }
        let xi_p_xi = xi_p_xi / tau;
        let (mut sb_z2, mut sb_z1) = (-0.0f64, -0.0f64);
        for (((&v2, &v1), &e), &b) in z2.iter().zip(z1).zip(self.e).zip(pr.b) {
            sb_z2 += e * b * v2;
            sb_z1 += e * b * v1;
        }
        let num = -d_tau + d_kappa / tau - sc_x2 - sb_z2 - 2.0 * xi_p_x2;
        // den = cᵀx1 + bᵀz1 − κ/τ + 2ξᵀPx1 − ξᵀPξ. With K [x1; z1] = [−c; b] exactly it equals
        // −(x1 − ξ)ᵀP(x1 − ξ) − z1ᵀWᵀWz1 − κ/τ < 0; when an ill-conditioned KKT solve makes
        // the direct form non-negative, the second form is used instead.
        let den_direct = sc_x1 + sb_z1 - kappa / tau + 2.0 * xi_p_x1 - xi_p_xi;
        let den = if den_direct < 0.0 {
            den_direct
        } else {
            // The second form, only computed when it is needed.
            let mut quad = 0.0;
            for (k, c) in self.cones(iw.cones).enumerate() {
                let e = fw.eta[k];
                cones::h_mul(&c, fw.w, e, z1, FWs::t1(fw.kb, m));
            }
            quad += dot(z1, FWs::t1(fw.kb, m));
            if let Some(p) = &pr.p {
                // (x1 − ξ) into `dx` (computed only below), then its P-norm.
                for i in 0..n {
                    dx[i] = x1[i] - fw.x[i] / tau;
                }
                quad += p_quad(p, dx);
            }
            -(quad + kappa / tau)
        };
        if !(den < 0.0) || !num.is_finite() {
            return None;
        }
        let dtau = num / den;
        for i in 0..n {
            dx[i] = x2[i] + dtau * x1[i];
        }
        for i in 0..m {
            dz[i] = z2[i] + dtau * z1[i];
        }
        // ds = −W(λ \ d_s) − WᵀW dz, with t2 = W(λ \ d_s) in ds (`newton_rhs`) and WᵀW dz
        // in the cone scratch.
        for (k, c) in self.cones(iw.cones).enumerate() {
            let e = fw.eta[k];
            let h = FWs::t1(fw.kb, m);
            cones::h_mul(&c, fw.w, e, dz, h);
            for i in c.rows() {
                fw.ds[i] = -fw.ds[i] - h[i];
            }
            if c.kind == Kind::Zero {
                fw.ds[c.rows()].fill(0.0);
            }
        }
        let dkappa = -(d_kappa + kappa * dtau) / tau;
        if !(dtau.is_finite() && dkappa.is_finite()) {
            return None;
        }
        Some((dtau, dkappa))
    }

    fn step_length(
        &self,
        fw: &FWs<'_>,
        iw: &IWs<'_>,
        tau: f64,
        kappa: f64,
        dtau: f64,
        dkappa: f64,
    ) -> f64 {
        let mut a: f64 = 1.0;
        if dtau < 0.0 {
            a = a.min(-tau / dtau);
        }
        if dkappa < 0.0 {
            a = a.min(-kappa / dkappa);
        }
        for c in self.cones(iw.cones) {
            a = cones::step_length(&c, fw.s, fw.ds, a);
            a = cones::step_length(&c, fw.z, &fw.dxz[self.lay.n..], a);
        }
        a
    }

    /// The interior-point method: the initial point (the caller's hint when `hint` and its
    /// dual residual allow, else the cold start), then the iterations.
    fn run(&mut self, fw: &mut FWs<'_>, iw: &mut IWs<'_>, li: &mut [u32], hint: bool) -> Outcome {
        let fail = |it: u32, tau: f64| Outcome {
            status: SolveStatus::NumericalError,
            iterations: it,
            tau,
        };
        let nu = self.degree(iw.cones);
        let warm = hint && {
            let _ = self.residuals(fw, 1.0, 1.0);
            self.info.res_dual <= WARM_MAX_RES_DUAL
        };
        self.numerics.warm_started = warm;
        let (tau, kappa) = if warm {
            for c in self.cones(iw.cones) {
                cones::warm_interior(&c, fw.s, fw.z, WARM_MU);
            }
            (1.0f64, WARM_MU)
        } else {
            if !self.cold_start(fw, iw, li, nu) {
                return fail(0, 1.0);
            }
            (1.0f64, 1.0f64)
        };
        self.iterate(fw, iw, li, nu, tau, kappa)
    }

    /// Clarabel's symmetric initialisation: identity scaling, two solves. False on a failed
    /// factorisation or solve.
    fn cold_start(&mut self, fw: &mut FWs<'_>, iw: &mut IWs<'_>, li: &mut [u32], nu: f64) -> bool {
        let (n, m) = (self.lay.n, self.lay.m);
        if !self.factor(fw, iw, li, true) {
            return false;
        }
        // K [x; −s] = [0; b] and K [·; z] = [−c; 0], as one two-column solve.
        fw.rhs[..n].fill(0.0);
        self.put_sb(&mut fw.rhs[n..]);
        self.put_neg_sc(&mut fw.xz1[..n]);
        fw.xz1[n..].fill(0.0);
        if !self.kkt_solve2(fw, iw, li, self.unsure(), false) {
            return false;
        }
        fw.x.copy_from_slice(&fw.rhs[..n]);
        for i in 0..m {
            fw.s[i] = -fw.rhs[n + i];
        }
        fw.z.copy_from_slice(&fw.xz1[n..]);
        shift_to_interior(self, iw.cones, fw.s, nu);
        shift_to_interior(self, iw.cones, fw.z, nu);
        true
    }

    /// The interior-point iterations from the initial point in `fw` and `(τ, κ)`.
    fn iterate(
        &mut self,
        fw: &mut FWs<'_>,
        iw: &mut IWs<'_>,
        li: &mut [u32],
        nu: f64,
        mut tau: f64,
        mut kappa: f64,
    ) -> Outcome {
        let (n, m) = (self.lay.n, self.lay.m);
        let st = self.settings;
        let mut iter: u32 = 0;
        let mut status: Option<SolveStatus>;
        // The last step, when it was computed on a factorisation that still needed dynamic
        // regularisation after the static one was raised, from an iterate meeting the
        // reduced tolerances. Near the optimum such a factor can have pivots of the wrong
        // sign far from zero, and the step can wreck an iterate that was nearly converged
        // (docs/solver.md, "Robustness at large K"). If it made a residual 100× worse (and
        // above `tol_feas`) while the other did not improve, it is undone (`dx`, `ds`, `dz`
        // still hold it). The first time, the iteration is computed again with a smaller
        // static regularisation ([`RETRY_REG_FACTOR`]); the second time the solve ends on the
        // reduced tolerances at the iterate before it: Clarabel's return to the previous
        // iterate on insufficient progress, for the steps where it is needed.
        let mut risky: Option<WatchedStep> = None;
        // Whether a watched step was undone already in this solve ([`RETRY_REG_FACTOR`]).
        let mut retried = false;
        loop {
            let rtau = self.residuals(fw, tau, kappa);
            if let Some(w) = risky.take() {
                let (ip, id) = (self.info.res_primal, self.info.res_dual);
                // 100× worse and above `tol_feas`, while the other residual did not improve
                // (a NaN counts as both).
                let worse = |r: f64, prev: f64| !(r <= st.tol_feas || r <= 100.0 * prev);
                let grew = |r: f64, prev: f64| !(r <= prev);
                let (pp, pd) = (w.res_primal, w.res_dual);
                if (worse(ip, pp) && grew(id, pd)) || (worse(id, pd) && grew(ip, pp)) {
                    self.numerics.steps_undone += 1;
                    let (dx, dz) = fw.dxz.split_at(n);
                    for i in 0..n {
                        fw.x[i] -= w.alpha * dx[i];
                    }
                    for i in 0..m {
                        fw.s[i] -= w.alpha * fw.ds[i];
                        fw.z[i] -= w.alpha * dz[i];
                    }
                    tau -= w.alpha * w.dtau;
                    kappa -= w.alpha * w.dkappa;
                    iter = iter.saturating_sub(1);
                    if !retried {
                        retried = true;
                        // Once per solve, from at least `STATIC_REG`: at least 1e-10.
                        self.reg *= RETRY_REG_FACTOR;
                        continue;
                    }
                    status = Some(SolveStatus::NumericalError);
                    break;
                }
                if worse(ip, pp) || worse(id, pd) {
                    self.numerics.mixed_steps_kept += 1;
                }
            }
            status = self.check(
                (st.tol_gap_abs, st.tol_gap_rel),
                st.tol_feas,
                st.tol_infeas_abs,
                st.tol_infeas_rel,
                false,
            );
            if status.is_some() {
                break;
            }
            if iter >= st.max_iter {
                status = Some(SolveStatus::MaxIterations);
                break;
            }

            let mu = (dot(fw.s, fw.z) + tau * kappa) / (nu + 1.0);
            // Scaling.
            let mut ok = true;
            for (k, c) in self.cones(iw.cones).enumerate() {
                match cones::update_scaling(&c, fw.s, fw.z, fw.w, fw.lam) {
                    Some(e) => fw.eta[k] = e,
                    None => ok = false,
                }
            }
            if !ok {
                status = Some(SolveStatus::NumericalError);
                break;
            }
            if !self.factor(fw, iw, li, false) {
                status = Some(SolveStatus::NumericalError);
                break;
            }
            let near = self
                .check(
                    (REDUCED_TOL_GAP, REDUCED_TOL_GAP),
                    REDUCED_TOL_FEAS,
                    REDUCED_TOL_INFEAS_ABS,
                    REDUCED_TOL_INFEAS_REL,
                    true,
                )
                .is_some();
            let guard = self.unsure() && near;
            let (rp_now, rd_now) = (self.info.res_primal, self.info.res_dual);
            // Constant part K [x1; z1] = [−c; b] and the affine step's solve (d_s = λ∘λ,
            // d_κ = τκ), as one two-column solve.
            let (x1, z1) = fw.xz1.split_at_mut(n);
            self.put_neg_sc(x1);
            self.put_sb(z1);
            for c in self.cones(iw.cones) {
                cones::circ(&c, fw.lam, fw.lam, &mut fw.rhs[n..]);
            }
            self.newton_rhs(fw, iw, 1.0);
            if !self.kkt_solve2(fw, iw, li, self.unsure(), near) {
                status = Some(SolveStatus::NumericalError);
                break;
            }
            let Some((dtau_a, dkappa_a)) =
                self.newton_finish(fw, iw, rtau, tau * kappa, tau, kappa)
            else {
                status = Some(SolveStatus::NumericalError);
                break;
            };
            let alpha_a = self.step_length(fw, iw, tau, kappa, dtau_a, dkappa_a);
            let one_minus = 1.0 - alpha_a;
            let sigma = one_minus * one_minus * one_minus;
            let corr = if iter >= 1 { 1.0 } else { alpha_a };
            // Combined: d_s = λ∘λ + (W⁻¹Δs_a)∘(WΔz_a)·corr − σμe.
            for (k, c) in self.cones(iw.cones).enumerate() {
                let e = fw.eta[k];
                let (t1, t2) = FWs::t12(fw.kb, m);
                cones::w_mul(&c, fw.w, e, fw.ds, t1, true);
                cones::w_mul(&c, fw.w, e, &fw.dxz[n..], t2, false);
                // t1 ∘ t2 into ds (ds is free now), then assemble `d_s` in `rhs[n..]`, which
                // is free since the affine step's KKT solution was used: λ∘λ again (the
                // affine right-hand side that held it was overwritten by its solution).
                cones::circ(&c, t1, t2, fw.ds);
                let dsv = &mut fw.rhs[n..];
                cones::circ(&c, fw.lam, fw.lam, dsv);
                for i in c.rows() {
                    dsv[i] += corr * fw.ds[i];
                }
                cones::add_identity(&c, -sigma * mu, dsv);
                if c.kind == Kind::Zero {
                    dsv[c.rows()].fill(0.0);
                }
            }
            let d_kappa = tau * kappa + corr * dtau_a * dkappa_a - sigma * mu;
            let Some((dtau, dkappa)) = self.newton(
                fw,
                iw,
                li,
                1.0 - sigma,
                (1.0 - sigma) * rtau,
                d_kappa,
                tau,
                kappa,
                near,
            ) else {
                status = Some(SolveStatus::NumericalError);
                break;
            };
            let alpha = MAX_STEP_FRACTION * self.step_length(fw, iw, tau, kappa, dtau, dkappa);
            if alpha < MIN_TERMINATE_STEP {
                status = Some(SolveStatus::NumericalError);
                break;
            }
            let (dx, dz) = fw.dxz.split_at(n);
            for i in 0..n {
                fw.x[i] += alpha * dx[i];
            }
            for i in 0..m {
                fw.s[i] += alpha * fw.ds[i];
                fw.z[i] += alpha * dz[i];
            }
            tau += alpha * dtau;
            kappa += alpha * dkappa;
            iter += 1;
            if guard {
                risky = Some(WatchedStep {
                    alpha,
                    dtau,
                    dkappa,
                    res_primal: rp_now,
                    res_dual: rd_now,
                });
            }
            if !(tau > 0.0 && kappa > 0.0 && tau.is_finite() && kappa.is_finite()) {
                status = Some(SolveStatus::NumericalError);
                break;
            }
        }
        let mut status = status.unwrap_or(SolveStatus::NumericalError);
        if matches!(
            status,
            SolveStatus::MaxIterations | SolveStatus::NumericalError
        ) {
            let _ = self.residuals(fw, tau, kappa);
            if let Some(s) = self.check(
                (REDUCED_TOL_GAP, REDUCED_TOL_GAP),
                REDUCED_TOL_FEAS,
                REDUCED_TOL_INFEAS_ABS,
                REDUCED_TOL_INFEAS_REL,
                true,
            ) {
                status = s;
            }
        }
        Outcome {
            status,
            iterations: iter,
            tau,
        }
    }
}

/// A step [`State::run`] may have to undo: its length, its `τ` and `κ` components (`dx`,
/// `ds`, `dz` stay in the workspace) and the relative residuals of the iterate before it.
#[derive(Clone, Copy)]
struct WatchedStep {
    alpha: f64,
    dtau: f64,
    dkappa: f64,
    res_primal: f64,
    res_dual: f64,
}

/// The structure of the factor in use.
#[derive(Clone, Copy)]
enum Fac<'a> {
    /// Scalar factor (`ipm/ldl.rs`): `L` by columns (`cp`, `ci`; the solves) and its row
    /// patterns (`lp`, `li`; the factorisation).
    Rows { cp: &'a [u32], ci: &'a [u16] },
    /// Supernodal factor (`ipm/sn.rs`).
    Sn(sn::Sn<'a>),
}

/// Where [`State::load_kkt`] writes the KKT values: the maps' positions index `[lx | dinv]`
/// for the scalar factor (which takes `K` in place) and `kx` for the supernodal one.
struct Vals<'a> {
    kx: &'a mut [f64],
    lx: &'a mut [f64],
    dinv: &'a mut [f64],
    supernodal: bool,
}

impl Vals<'_> {
    fn zero(&mut self) {
        if self.supernodal {
            self.kx.fill(0.0);
        } else {
            self.lx.fill(0.0);
            self.dinv.fill(0.0);
        }
    }

    #[inline(always)]
    fn at(&mut self, t: usize) -> Option<&mut f64> {
        if self.supernodal {
            self.kx.get_mut(t)
        } else if t < self.lx.len() {
            self.lx.get_mut(t)
        } else {
            self.dinv.get_mut(t - self.lx.len())
        }
    }
}

/// The factored KKT system, borrowed for the solves, with what its refinement products need
/// (the scaled problem data and the cone blocks' scaling: the KKT values themselves are
/// consumed by the in-place factor).
struct Kkt<'a> {
    dim: usize,
    n: usize,
    reg: f64,
    fac: Fac<'a>,
    lx: &'a [f64],
    dinv: &'a [f64],
    perm: &'a [u16],
    iperm: &'a [u16],
    /// The scaled `P` (upper triangle) and the original `A`, scaled on the fly (`E A D`).
    p: Option<super::CscMatrix<'a>>,
    a: super::CscMatrix<'a>,
    d: &'a [f64],
    e: &'a [f64],
    cones: &'a [u32],
    ncones: usize,
    w: &'a [f64],
    eta: &'a [f64],
    /// The cone blocks are `−I` (initial point), else `−W²`.
    identity: bool,
}

impl<'a> Kkt<'a> {
    /// `[lx, dinv, w, eta]` are the factor, the inverse pivots and the cones' scaling.
    fn of(st: &'a State<'_, '_>, f: [&'a [f64]; 4], iw: &'a IWs<'_>, li: &'a [u32]) -> Self {
        let [lx, dinv, w, eta] = f;
        let lay = &st.lay;
        Self {
            dim: lay.dim,
            n: lay.n,
            reg: st.reg,
            fac: if lay.supernodal {
                Fac::Sn(sn::Sn::view(li, &lay.shape()))
            } else {
                let ScalarParts { cp, ci, .. } = scalar_parts(li, lay.dim, lay.nnz_l);
                Fac::Rows { cp, ci }
            },
            lx,
            dinv,
            perm: iw.perm,
            iperm: iw.iperm,
            p: st.pr.p,
            a: st.pr.a,
            d: st.d,
            e: st.e,
            cones: iw.cones,
            ncones: lay.ncones,
            w,
            eta,
            identity: st.identity,
        }
    }

    /// `x = (L D Lᵀ)⁻¹ P b` (see `ldl::solve_perm`, `sn::solve_perm`).
    fn solve_perm(&self, b: &[f64], x: &mut [f64]) {
        let (dim, dinv, perm) = (self.dim, self.dinv, self.perm);
        match self.fac {
            Fac::Rows { cp, ci } => ldl::solve_perm(dim, cp, ci, self.lx, dinv, perm, b, x),
            Fac::Sn(f) => sn::solve_perm(&f, self.lx, &dinv[..dim], &perm[..dim], b, x),
        }
    }

    /// `x ← (L D Lᵀ)⁻¹ x` (permuted order).
    fn solve(&self, x: &mut [f64]) {
        let (dim, dinv) = (self.dim, self.dinv);
        match self.fac {
            Fac::Rows { cp, ci } => ldl::solve(dim, cp, ci, self.lx, dinv, x),
            Fac::Sn(f) => sn::solve(&f, self.lx, &dinv[..dim], x),
        }
    }

    /// [`Self::solve_perm`] of two right-hand sides into the interleaved `x`.
    fn solve_perm2(&self, b0: &[f64], b1: &[f64], x: &mut [f64]) {
        let (dim, dinv, perm) = (self.dim, self.dinv, self.perm);
        match self.fac {
            Fac::Rows { cp, ci } => {
                ldl::solve_perm2(dim, cp, ci, self.lx, dinv, perm, b0, b1, x);
            }
            Fac::Sn(f) => sn::solve_perm2(&f, self.lx, &dinv[..dim], &perm[..dim], b0, b1, x),
        }
    }
}

/// `out = K src` in the permuted order (`src`, `out` of length `dim`), `K` without its
/// static regularisation: `[P Âᵀ; Â −H]` with `Â = E A D` and `H` the cone blocks (`W²`, or
/// `I` at the initial point), formed from the problem data and the scaling as
/// [`State::load_kkt`] writes them (the KKT values are consumed by the in-place factor).
fn kkt_mul(k: &Kkt<'_>, src: &[f64], out: &mut [f64]) {
    let (n, dim) = (k.n, k.dim.min(src.len()).min(out.len()).min(k.iperm.len()));
    let (ip, src, out) = (&k.iperm[..dim], &src[..dim], &mut out[..dim]);
    out.fill(0.0);
    if let Some(p) = &k.p {
        for j in 0..p.n.min(n) {
            let pj = ip[j] as usize;
            let xj = src[pj];
            let mut acc = 0.0;
            for t in p.colptr[j]..p.colptr[j + 1] {
                let (i, v) = (p.rowval[t], p.nzval[t]);
                if i == j {
                    acc += v * xj;
                } else {
                    let pi = ip[i] as usize;
                    out[pi] += v * xj;
                    acc += v * src[pi];
                }
            }
            out[pj] += acc;
        }
    }
    let a = &k.a;
    let ipd = &ip[n.min(dim)..];
    for j in 0..a.n.min(n) {
        let pj = ip[j] as usize;
        let dj = k.d[j];
        let xj = src[pj] * dj;
        let mut acc = 0.0;
        let (lo, hi) = (a.colptr[j], a.colptr[j + 1]);
        for (&i, &av) in a.rowval[lo..hi].iter().zip(&a.nzval[lo..hi]) {
            let q = ipd[i] as usize;
            let ae = k.e[i] * av;
            out[q] += ae * xj;
            acc += ae * src[q];
        }
        out[pj] += dj * acc;
    }
    for c in (0..k.ncones).map(|t| (t, cone_at(k.cones, t))) {
        let (t, c) = c;
        let rows = c.rows();
        match c.kind {
            Kind::Zero => {}
            Kind::Nonneg => {
                for i in rows {
                    let q = ip[n + i] as usize;
                    let h = if k.identity { 1.0 } else { k.w[i] * k.w[i] };
                    out[q] -= h * src[q];
                }
            }
            Kind::Soc if k.identity => {
                for i in rows {
                    let q = ip[n + i] as usize;
                    out[q] -= src[q];
                }
            }
            Kind::Soc => {
                // −H v from the upper triangle, each entry as the KKT values hold it
                // (`cones::soc_neg_h_entry`, shared with `cones::write_neg_h`).
                let e2 = k.eta[t] * k.eta[t];
                let w = k.w.get(rows.clone()).unwrap_or(&[]);
                let base = n + c.start;
                for col in 0..w.len() {
                    let qc = ip[base + col] as usize;
                    let xc = src[qc];
                    let mut acc = 0.0;
                    for row in 0..col {
                        let qr = ip[base + row] as usize;
                        let v = cones::soc_neg_h_entry(w, e2, row, col);
                        out[qr] += v * xc;
                        acc += v * src[qr];
                    }
                    acc += cones::soc_neg_h_entry(w, e2, col, col) * xc;
                    out[qc] += acc;
                }
            }
        }
    }
}

/// Solves `K sol = rhs` (original ordering; the solution overwrites `rhs`, length `dim`)
/// with one step of iterative refinement against the unregularised matrix, using `kb`
/// (length ≥ 2 dim) as scratch. Returns false on a non-finite result.
///
/// The residual of the first solution is measured (one product with K) unless `forcing`
/// allows the unrefined solution: with `forcing = Some(f)` and no dynamic regularisation
/// (`checked = None`), the factor solves `(K + εS) x̃ = b` up to rounding, so the residual
/// `b − K x̃ = εS x̃` has norm `ε‖x̃‖∞`, known without a product; a solution with
/// `ε‖x̃‖∞ ≤ f` is returned as it is ([`IR_FORCING`]). When the residual is measured and
/// the last factorisation needed no dynamic regularisation, `L D Lᵀ` is K with the static
/// ε on its diagonal up to rounding, the correction is expected to reduce the error and is
/// applied without measuring the corrected residual. After dynamic regularisation
/// (`checked = Some(candidate)`, a scratch of length ≥ dim for the corrected solution,
/// `FWs::dxz`) the factor can be far from K, so the corrected residual is measured and the
/// correction kept only if it reduced the residual (Clarabel's rule). Measured: a solve with
/// the check costs two products with K, one without it; the statuses, iteration counts and
/// flights stay those of the checked version (docs/solver.md).
fn kkt_solve(
    k: &Kkt<'_>,
    kb: &mut [f64],
    rhs: &mut [f64],
    checked: Option<&mut [f64]>,
    forcing: Option<f64>,
) -> bool {
    let dim = k.dim.min(rhs.len()).min(kb.len() / 2);
    let (px, rest) = kb.split_at_mut(dim);
    let pr = &mut rest[..dim];
    k.solve_perm(rhs, px);
    let accept = match (&checked, forcing) {
        (None, Some(f)) => k.reg * norm_inf(px) <= f,
        _ => false,
    };
    if !accept {
        refine(k, px, pr, rhs, checked);
    }
    for (&pk, &x) in k.perm[..dim].iter().zip(px.iter()) {
        if let Some(r) = rhs.get_mut(pk as usize) {
            *r = x;
        }
    }
    rhs.iter().all(|v| v.is_finite())
}

/// The refinement of [`kkt_solve`]: `px` (permuted order) solves `K px = P rhs` better on
/// return; `pr` (length `dim`) is scratch, `checked` as there.
fn refine(
    k: &Kkt<'_>,
    px: &mut [f64],
    pr: &mut [f64],
    rhs: &[f64],
    mut checked: Option<&mut [f64]>,
) {
    let dim = px.len();
    let normb = norm_inf(rhs);
    let tol = IR_ABSTOL + IR_RELTOL * normb;
    let residual = |src: &[f64], pr: &mut [f64], rhs: &[f64]| -> f64 {
        // The product with K itself, without the static regularisation.
        kkt_mul(k, src, pr);
        let mut nr = 0.0f64;
        for (p, &pk) in pr.iter_mut().zip(&k.perm[..dim]) {
            let r = rhs.get(pk as usize).copied().unwrap_or(0.0) - *p;
            *p = r;
            nr = nr.max(r.abs());
        }
        nr
    };
    let mut norme = residual(px, pr, rhs);
    for _ in 0..IR_MAX_ITER {
        if !(norme > tol) {
            break;
        }
        let last = norme;
        // Correction e = K⁻¹ r, candidate pe = px + e.
        k.solve(pr);
        let Some(pe) = checked.as_deref_mut().and_then(|c| c.get_mut(..dim)) else {
            for (x, &e) in px.iter_mut().zip(pr.iter()) {
                *x += e;
            }
            break;
        };
        for ((c, &x), &e) in pe.iter_mut().zip(px.iter()).zip(pr.iter()) {
            *c = x + e;
        }
        norme = residual(pe, pr, rhs);
        let ratio = last / norme;
        if ratio < IR_STOP_RATIO {
            if ratio > 1.0 {
                px.copy_from_slice(pe);
            }
            break;
        }
        px.copy_from_slice(pe);
    }
}

/// [`kkt_solve`] (unchecked rule) of two right-hand sides `rhs0` and `rhs1` with the same
/// factor, as one two-column block: each entry of `L` is loaded once for both columns. When
/// both columns pass the [`IR_SKIP_REL`] test the unrefined solutions are returned (on the
/// guidance SOCPs that is every such solve, and 98 % of them over the paper cases' flights);
/// otherwise each column is solved again by [`kkt_solve`], which gives it exactly the
/// operations a two-column refinement would, so the solutions are bit-identical to two
/// single solves either way. `kb` (length ≥ 2 dim, as [`kkt_solve`] needs) holds the
/// interleaved solutions; a two-column refinement would need a third `dim` for the
/// residuals, and is not worth it for the few solves that refine.
fn kkt_solve2(k: &Kkt<'_>, kb: &mut [f64], rhs0: &mut [f64], rhs1: &mut [f64]) -> bool {
    let dim = k.dim.min(rhs0.len()).min(rhs1.len()).min(kb.len() / 2);
    let px = &mut kb[..2 * dim];
    k.solve_perm2(rhs0, rhs1, px);
    let (nb0, nb1) = (norm_inf(rhs0), norm_inf(rhs1));
    let (mut nx0, mut nx1) = (0.0f64, 0.0f64);
    for x in px.chunks_exact(2) {
        nx0 = nx0.max(x[0].abs());
        nx1 = nx1.max(x[1].abs());
    }
    if k.reg * nx0 <= IR_ABSTOL + IR_SKIP_REL * nb0 && k.reg * nx1 <= IR_ABSTOL + IR_SKIP_REL * nb1
    {
        unpermute2(k, px, rhs0, rhs1);
        return rhs0.iter().chain(rhs1.iter()).all(|v| v.is_finite());
    }
    // Both columns, each with its refinement (both solved whatever the first one gives).
    let ok0 = kkt_solve(k, kb, rhs0, None, None);
    let ok1 = kkt_solve(k, kb, rhs1, None, None);
    ok0 && ok1
}

/// The two-column solve near the optimum ([`State::kkt_solve2`]): `rhs0` (the affine
/// predictor) unrefined, `rhs1` (the constant part) with [`kkt_solve`]'s unchecked
/// refinement, from one two-column pass over `L`. Bit-identical to those two single solves
/// (`kkt_solve` with forcing `∞`, then with none), which load `L` twice; `kb` as there.
fn kkt_solve2_near(k: &Kkt<'_>, kb: &mut [f64], rhs0: &mut [f64], rhs1: &mut [f64]) -> bool {
    let dim = k.dim.min(rhs0.len()).min(rhs1.len()).min(kb.len() / 2);
    let px = &mut kb[..2 * dim];
    k.solve_perm2(rhs0, rhs1, px);
    for (&pk, x) in k.perm[..dim].iter().zip(px.chunks_exact(2)) {
        if let Some(r) = rhs0.get_mut(pk as usize) {
            *r = x[0];
        }
    }
    // The constant column to the front, in permuted order (entry 2i + 1 is read before
    // entry i is written: 2i + 1 ≥ i), the back half free as the residual's scratch.
    for i in 0..dim {
        px[i] = px[2 * i + 1];
    }
    let (x1, pr) = px.split_at_mut(dim);
    refine(k, x1, pr, rhs1, None);
    for (&pk, &x) in k.perm[..dim].iter().zip(x1.iter()) {
        if let Some(r) = rhs1.get_mut(pk as usize) {
            *r = x;
        }
    }
    rhs0.iter().chain(rhs1.iter()).all(|v| v.is_finite())
}

/// Writes the interleaved permuted solutions `px` back to `rhs0` and `rhs1` (original order).
fn unpermute2(k: &Kkt<'_>, px: &[f64], rhs0: &mut [f64], rhs1: &mut [f64]) {
    for (&pk, x) in k.perm[..k.dim].iter().zip(px.chunks_exact(2)) {
        let pk = pk as usize;
        if let Some(r) = rhs0.get_mut(pk) {
            *r = x[0];
        }
        if let Some(r) = rhs1.get_mut(pk) {
            *r = x[1];
        }
    }
}

/// Clarabel's shift of an initial `s` or `z` into the cone interior.
fn shift_to_interior(st: &State<'_, '_>, table: &[u32], v: &mut [f64], nu: f64) {
    let mut min_margin = f64::INFINITY;
    let mut pos_margin = 0.0;
    for c in st.cones(table) {
        let (a, b) = cones::margins(&c, v);
        min_margin = min_margin.min(a);
        pos_margin += b;
    }
    let target = (0.1 * pos_margin / nu.max(1.0)).max(1.0);
    for c in st.cones(table) {
        if min_margin <= 0.0 {
            cones::add_identity(&c, -min_margin, v);
            cones::add_identity(&c, target, v);
        } else if min_margin < target {
            cones::add_identity(&c, target - min_margin, v);
        }
        cones::zero_if_zero_cone(&c, v);
    }
}

#[cfg(test)]
mod tests;
