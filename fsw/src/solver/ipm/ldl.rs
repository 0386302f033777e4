//! Sparse LDLᵀ of a quasi-definite matrix (upper triangle, CSC, already permuted).
//!
//! `L` (unit lower triangular) has two index structures, both built once at setup: its row
//! patterns ([`row_pattern`], from the elimination tree; row `k` holds the columns `j < k` of
//! its nonzeros in ascending order), which schedule the numeric work, so it needs no tree, no
//! marks and no stacks; and its columns ([`col_pattern`]; column `c` holds its rows
//! ascending), in whose order the values are stored. [`factor_in_place`] is the up-looking
//! (row-by-row) factorisation in column form: row `k` is the triangular solve of column `k`
//! of `K` with the columns computed so far, each column `c` of row `k`'s pattern scattering
//! `L[r, c] y_c` into the rows below it and receiving `L[k, c]` at its end (issue 9 part 17;
//! until then the values were stored by rows and each entry was a gather-dot over row `c`,
//! about 7 % slower per solve on the guidance SOCPs). Dynamic regularisation replaces a
//! pivot whose sign is wrong or whose magnitude is below `eps` by `sign · delta`, as
//! quasi-definite solvers do.
//!
//! The triangular solves read the right-hand side through the ordering and write the
//! solution back through it ([`solve_perm`]), so no separate gather/scatter pass is needed:
//! forward is a scatter per column, backward a dot product per column.

#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

const NONE: u32 = u32::MAX;

/// Storage of a row index or a permutation entry. The solver's workspace holds them as
/// `u16` (problems with `n + m ≤ 65 535`, checked at setup); the setup's scratch and the
/// tests use `u32`. The generic kernels compile to the same code for both, so the results
/// do not depend on the width.
pub(crate) trait Idx: Copy + Ord {
    /// The index.
    fn at(self) -> usize;
    /// `v` stored (the caller has checked that it fits).
    fn of(v: usize) -> Self;
}

macro_rules! impl_idx {
    ($($t:ty),*) => {$(
        impl Idx for $t {
            #[inline(always)]
            fn at(self) -> usize {
                self as usize
            }
            #[inline(always)]
            fn of(v: usize) -> Self {
                v as $t
            }
        }
    )*};
}

impl_idx!(u16, u32);

/// `Σ_t val[t] · y[idx[t]]` with four independent accumulators (the sums of the factor and
/// the forward solve are short and latency-bound with one). Fixed order, so deterministic.
#[inline(always)]
fn sparse_dot<X: Idx>(idx: &[X], val: &[f64], y: &[f64]) -> f64 {
    let n = idx.len().min(val.len());
    let (idx, val) = (&idx[..n], &val[..n]);
    let mut acc = [0.0f64; 4];
    let mut ic = idx.chunks_exact(4);
    let mut vc = val.chunks_exact(4);
    for (i, v) in (&mut ic).zip(&mut vc) {
        acc[0] += v[0] * y[i[0].at()];
        acc[1] += v[1] * y[i[1].at()];
        acc[2] += v[2] * y[i[2].at()];
        acc[3] += v[3] * y[i[3].at()];
    }
    for (&i, &v) in ic.remainder().iter().zip(vc.remainder()) {
        acc[0] += v * y[i.at()];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Entry `j` of an interleaved two-column vector (`y[2j]`, `y[2j + 1]`).
#[inline(always)]
fn at2(y: &[f64], j: usize) -> [f64; 2] {
    let j = 2 * j;
    let p = &y[j..j + 2];
    [p[0], p[1]]
}

/// `y[2j..2j + 2]` (one bounds check; the pair then vectorises).
#[inline(always)]
fn pair(y: &mut [f64], j: usize) -> &mut [f64] {
    let j = 2 * j;
    &mut y[j..j + 2]
}

/// [`sparse_dot`] of two interleaved vectors at once (`y[2j]` column 0, `y[2j + 1]`
/// column 1): each index and value of `L` is loaded once for both columns. Per column, the
/// operations and their order are exactly those of [`sparse_dot`], so the results are
/// bit-identical to two single calls.
#[inline(always)]
fn sparse_dot2<X: Idx>(idx: &[X], val: &[f64], y: &[f64]) -> [f64; 2] {
    let n = idx.len().min(val.len());
    let (idx, val) = (&idx[..n], &val[..n]);
    let mut a0 = [0.0f64; 4];
    let mut a1 = [0.0f64; 4];
    let mut ic = idx.chunks_exact(4);
    let mut vc = val.chunks_exact(4);
    for (i, v) in (&mut ic).zip(&mut vc) {
        let (y0, y1, y2, y3) = (
            at2(y, i[0].at()),
            at2(y, i[1].at()),
            at2(y, i[2].at()),
            at2(y, i[3].at()),
        );
        a0[0] += v[0] * y0[0];
        a1[0] += v[0] * y0[1];
        a0[1] += v[1] * y1[0];
        a1[1] += v[1] * y1[1];
        a0[2] += v[2] * y2[0];
        a1[2] += v[2] * y2[1];
        a0[3] += v[3] * y3[0];
        a1[3] += v[3] * y3[1];
    }
    for (&i, &v) in ic.remainder().iter().zip(vc.remainder()) {
        let yi = at2(y, i.at());
        a0[0] += v * yi[0];
        a1[0] += v * yi[1];
    }
    [
        (a0[0] + a0[1]) + (a0[2] + a0[3]),
        (a1[0] + a1[1]) + (a1[2] + a1[3]),
    ]
}

/// Elimination tree of the permuted upper pattern. Returns false if the pattern is not upper
/// triangular.
pub(crate) fn etree<X: Idx>(
    dim: usize,
    colptr: &[X],
    rowidx: &[X],
    work: &mut [u32],
    parent: &mut [u32],
) -> bool {
    for i in 0..dim {
        work[i] = NONE;
        parent[i] = NONE;
    }
    for j in 0..dim {
        work[j] = j as u32;
        for &i in &rowidx[colptr[j].at()..colptr[j + 1].at()] {
            let mut i = i.at();
            if i > j {
                return false;
            }
            while work[i] != j as u32 {
                if parent[i] == NONE {
                    parent[i] = j as u32;
                }
                work[i] = j as u32;
                i = parent[i] as usize;
            }
        }
    }
    true
}

/// Row counts of `L` into `lp[1..]` and their prefix sums (`lp[0] = 0`), from the etree.
/// Returns `nnz(L)`.
pub(crate) fn row_counts<X: Idx>(
    dim: usize,
    colptr: &[X],
    rowidx: &[X],
    parent: &[u32],
    work: &mut [u32],
    lp: &mut [u32],
) -> usize {
    work[..dim].fill(NONE);
    lp[0] = 0;
    for k in 0..dim {
        work[k] = k as u32;
        let mut cnt = 0u32;
        for &i in &rowidx[colptr[k].at()..colptr[k + 1].at()] {
            let mut i = i.at();
            while i < k && work[i] != k as u32 {
                work[i] = k as u32;
                cnt += 1;
                i = parent[i] as usize;
            }
        }
        lp[k + 1] = lp[k] + cnt;
    }
    lp[dim] as usize
}

/// Fills `li` with the row patterns of `L` (ascending within each row); `lp` from
/// [`row_counts`].
pub(crate) fn row_pattern<X: Idx, Y: Idx>(
    dim: usize,
    colptr: &[X],
    rowidx: &[X],
    parent: &[u32],
    work: &mut [u32],
    lp: &[u32],
    li: &mut [Y],
) {
    work[..dim].fill(NONE);
    for k in 0..dim {
        work[k] = k as u32;
        let (a, b) = (lp[k] as usize, lp[k + 1] as usize);
        let mut q = a;
        for &i in &rowidx[colptr[k].at()..colptr[k + 1].at()] {
            let mut i = i.at();
            while i < k && work[i] != k as u32 && q < b {
                work[i] = k as u32;
                li[q] = Y::of(i);
                q += 1;
                i = parent[i] as usize;
            }
        }
        li[a..b].sort_unstable();
    }
}

/// The column structure of `L` from its rows (`lp`, `li`, sorted rows): column pointers
/// `cp` (dim + 1) and the rows of each column in `ci` (ascending, the order in which
/// [`factor_in_place`] appends them). `cnt` is a scratch of dim entries. The values of `L`
/// are stored in this column order.
pub(crate) fn col_pattern<X: Idx>(
    dim: usize,
    lp: &[u32],
    li: &[X],
    cp: &mut [u32],
    ci: &mut [X],
    cnt: &mut [u32],
) {
    cnt[..dim].fill(0);
    let nnz = lp[dim] as usize;
    for &c in &li[..nnz] {
        cnt[c.at()] += 1;
    }
    cp[0] = 0;
    for c in 0..dim {
        cp[c + 1] = cp[c] + cnt[c];
        cnt[c] = cp[c];
    }
    for k in 0..dim {
        for &c in &li[lp[k] as usize..lp[k + 1] as usize] {
            let c = c.at();
            ci[cnt[c] as usize] = X::of(k);
            cnt[c] += 1;
        }
    }
}

/// The second-order-cone blocks of the KKT matrix, for [`factor_in_place`]: a block whose rows
/// are eliminated before any other column touches them is factored in closed form from its
/// scaling point instead of by elimination. Near the optimum the block `−W² − εI` has a
/// condition number beyond 1/u, and elimination leaves the pivot that carries its small
/// eigenvalue as rounding noise, often of the wrong sign (docs/solver.md, "Robustness",
/// part 11).
pub(crate) struct SocBlocks<'a> {
    /// Primal dimension: KKT index `o ≥ n` is constraint row `o − n`.
    pub n: usize,
    /// The cone table (kind, first row, dimension per cone; sorted by first row).
    pub table: &'a [u32],
    /// Cones in the table.
    pub ncones: usize,
    /// Nesterov–Todd scaling points, by constraint row (`w₀² − ‖w₁‖² = 1` per cone).
    pub w: &'a [f64],
    /// Nesterov–Todd scale factor `η` per cone.
    pub eta: &'a [f64],
    /// Static regularisation on the dual diagonal.
    pub reg: f64,
    /// Out: pivots the closed form gave where elimination lost their sign.
    pub rescued: &'a core::cell::Cell<usize>,
    /// Out: rows factored in closed form.
    pub taken: core::cell::Cell<usize>,
    /// The cone found last (index), tried first: a block's rows are usually eliminated
    /// one after the other.
    pub last: core::cell::Cell<usize>,
    /// Bit `k` (bit `k % 32` of word `k / 32`): row `k` may take the closed form in this
    /// factorisation ([`SocBlocks::active_rows`] of the setup's [`mark_closed_rows`]). Every
    /// other row skips the cone look-up.
    pub rows: &'a [u32],
}

impl SocBlocks<'_> {
    /// Writes to `out` (`⌈dim/32⌉` words, cleared first) the rows of `closed` (the setup's
    /// [`mark_closed_rows`]) whose cone also meets the closed form's numeric conditions for
    /// this factorisation (`w₀² ≥` [`SOC_CLOSED_MIN_W0SQ`], `η²` finite and above `4ε`), so
    /// that [`factor_in_place`] looks up a cone only for rows that take its closed form.
    /// One pass over the cones; `iperm[o]` is the permuted row of KKT index `o`.
    pub(crate) fn active_rows<X: Idx>(&self, iperm: &[X], closed: &[u32], out: &mut [u32]) {
        out.fill(0);
        for k in 0..self.ncones.min(self.table.len() / 3) {
            let c = super::cone_at(self.table, k);
            let (Some(&eta), Some(&w0)) = (self.eta.get(k), self.w.get(c.start)) else {
                continue;
            };
            if c.kind != super::Kind::Soc
                || c.dim > SOC_CLOSED_MAX
                || !closed_form_in_range(w0, eta * eta, self.reg)
            {
                continue;
            }
            for o in self.n + c.start..self.n + c.start + c.dim {
                let Some(p) = iperm.get(o).map(|p| p.at()) else {
                    break;
                };
                if let (true, Some(w)) = (bit(closed, p), out.get_mut(p / 32)) {
                    *w |= 1 << (p % 32);
                }
            }
        }
    }
}

/// The closed form's numeric conditions on a cone (scaling point's first entry `w0`,
/// `e2 = η²`, static regularisation `reg`): `w₀² ≥` [`SOC_CLOSED_MIN_W0SQ`] and `η²` finite
/// and above `4ε`. [`SocBlocks::active_rows`] and [`soc_row`] both test exactly this.
fn closed_form_in_range(w0: f64, e2: f64, reg: f64) -> bool {
    w0 * w0 >= SOC_CLOSED_MIN_W0SQ && e2 > 4.0 * reg && e2.is_finite()
}

/// Whether bit `k` of the bitset `bits` is set (false beyond its end).
fn bit(bits: &[u32], k: usize) -> bool {
    bits.get(k / 32).is_some_and(|&w| w >> (k % 32) & 1 != 0)
}

/// The cone holding constraint row `r` (index and span) when it is a second-order cone the
/// closed form handles (at most [`SOC_CLOSED_MAX`] rows), else `None`. `last` is the cone
/// found last, tried first (a block's rows are usually eliminated one after the other).
fn closed_cone_of(
    table: &[u32],
    ncones: usize,
    last: &core::cell::Cell<usize>,
    r: usize,
) -> Option<(usize, super::ConeSpan)> {
    if ncones == 0 || table.len() < 3 * ncones {
        return None;
    }
    // `cone_at` decodes the table (every index below is < ncones).
    let cone = |k: usize| super::cone_at(table, k);
    let mut lo = last.get().min(ncones - 1);
    if !cone(lo).rows().contains(&r) {
        // Last cone starting at or before r.
        let mut hi = ncones;
        lo = 0;
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if cone(mid).start <= r {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        last.set(lo);
    }
    let c = cone(lo);
    if c.kind != super::Kind::Soc || !c.rows().contains(&r) || c.dim > SOC_CLOSED_MAX {
        return None;
    }
    Some((lo, c))
}

/// The rows of a cone block (KKT indices `first..first + q`) eliminated before permuted row
/// `p` (its pattern in `L`), as a mask of their positions in the block; `None` if a column
/// outside the block is there.
fn block_mask<X: Idx>(
    first: usize,
    q: usize,
    perm: &[X],
    lp: &[u32],
    li: &[X],
    p: usize,
) -> Option<u64> {
    let mut m = 0u64;
    for &g in li.get(*lp.get(p)? as usize..*lp.get(p + 1)? as usize)? {
        m |= 1u64 << block_pos(first, q, perm, g.at())?;
    }
    Some(m)
}

/// Position in the block (KKT indices `first..first + q`) of permuted row `p`, if it is one
/// of the block's rows.
fn block_pos<X: Idx>(first: usize, q: usize, perm: &[X], p: usize) -> Option<usize> {
    let l = perm.get(p)?.at().checked_sub(first)?;
    (l < q).then_some(l)
}

/// Marks in `out` (bit `k % 32` of word `k / 32`, `⌈dim/32⌉` words, cleared first) the
/// permuted rows whose closed form [`factor_in_place`] may take: the rows of second-order
/// cones of at most [`SOC_CLOSED_MAX`] rows whose own pattern in `L`, and each of whose
/// pattern's rows' patterns, hold only rows of the same block. This depends only on the
/// cone table, the ordering and the symbolic factorisation, so the setup computes it once;
/// the numeric conditions (`w₀²`, `η`) are checked at each factorisation. `n` is the
/// primal dimension (KKT index `o ≥ n` is constraint row `o − n`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn mark_closed_rows<X: Idx>(
    dim: usize,
    n: usize,
    table: &[u32],
    ncones: usize,
    perm: &[X],
    lp: &[u32],
    li: &[X],
    out: &mut [u32],
) {
    out.fill(0);
    let last = core::cell::Cell::new(0);
    for k in 0..dim {
        let isolated = || -> Option<()> {
            let r = perm.get(k)?.at().checked_sub(n)?;
            let (_, c) = closed_cone_of(table, ncones, &last, r)?;
            let first = n + c.start;
            block_mask(first, c.dim, perm, lp, li, k)?;
            for &g in li.get(*lp.get(k)? as usize..*lp.get(k + 1)? as usize)? {
                block_mask(first, c.dim, perm, lp, li, g.at())?;
            }
            Some(())
        };
        if isolated().is_some() {
            if let Some(w) = out.get_mut(k / 32) {
                *w |= 1 << (k % 32);
            }
        }
    }
}

/// Largest cone the closed form handles (sibling sets are 64-bit masks).
const SOC_CLOSED_MAX: usize = 64;

/// Blocks with `w₀²` below this are left to elimination: their condition number, about
/// `16 w₀⁴`, is below 1.6e7, so elimination loses at most `u·16w₀⁴` ≈ 4e-9 of a pivot, and
/// the factorisation stays the same as without the closed form.
const SOC_CLOSED_MIN_W0SQ: f64 = 1e3;

impl SocBlocks<'_> {
    /// The second-order cone holding KKT index `o`: (its first KKT index, dimension, `η`,
    /// scaling point), or `None` for a primal index, another cone kind or a cone too large.
    fn find(&self, o: usize) -> Option<(usize, usize, f64, &[f64])> {
        let r = o.checked_sub(self.n)?;
        let (lo, c) = closed_cone_of(self.table, self.ncones, &self.last, r)?;
        Some((
            self.n + c.start,
            c.dim,
            *self.eta.get(lo)?,
            self.w.get(c.rows())?,
        ))
    }
}

/// `s(F)·T(F)` of a cone block `D + σwwᵀ` (`D₀ = η² − ε`, `D_i = −(η² + ε)`, `σ = −2η²`)
/// for the set `F` of its rows (bit `i` = row `i`): `det(D_F + σ w_F w_Fᵀ) = det(D_F)·s·T`,
/// with `T` a sum of positive terms (no cancellation). `a = η²/(η² − ε)`, `b = η²/(η² + ε)`.
fn soc_st(w: &[f64], f: u64, a: f64, b: f64) -> f64 {
    let (mut inside, mut outside) = (0.0, 0.0);
    for (i, wi) in w.iter().enumerate().skip(1) {
        if f & (1u64 << i) != 0 {
            inside += wi * wi;
        } else {
            outside += wi * wi;
        }
    }
    if f & 1 == 0 {
        1.0 + 2.0 * b * inside
    } else {
        -((2.0 * a - 1.0) + 2.0 * a * outside + 2.0 * (a - b) * inside)
    }
}

/// The closed form of row `k` of `L` and its pivot when `k` is a row of a second-order cone
/// block none of whose rows so far was touched by a column outside the block; `None`
/// otherwise (the eliminated values stand). Writes row `k`'s multipliers, in the order of
/// its pattern, to `row` and returns the pivot. (Called only for the rows of
/// [`SocBlocks::rows`], so it stays out of the factor's loop.)
#[inline(never)]
fn soc_row<X: Idx>(
    sb: &SocBlocks<'_>,
    k: usize,
    perm: &[X],
    lp: &[u32],
    li: &[X],
    dinv: &[f64],
    row: &mut [f64],
) -> Option<f64> {
    let (first, q, eta, w) = sb.find(perm.get(k)?.at())?;
    let e2 = eta * eta;
    if !closed_form_in_range(*w.first()?, e2, sb.reg) {
        return None;
    }
    let local = |p: usize| block_pos(first, q, perm, p);
    let pattern =
        |p: usize| -> Option<&[X]> { li.get(*lp.get(p)? as usize..*lp.get(p + 1)? as usize) };
    // The siblings eliminated before row p, as a mask; None if an outside column is there.
    let mask = |p: usize| block_mask(first, q, perm, lp, li, p);
    let lk = local(k)?;
    let ek = mask(k)?;
    let (a, b) = (e2 / (e2 - sb.reg), e2 / (e2 + sb.reg));
    let pk = pattern(k)?;
    // Every earlier sibling must itself have been isolated (then it got the closed form).
    // The multipliers are all formed before `row` is written, so a `None` leaves it intact.
    let mut mult = [0.0f64; SOC_CLOSED_MAX];
    let wk = *w.get(lk)?;
    for (t, &c) in pk.iter().enumerate() {
        let c = c.at();
        let sigma = -2.0 * e2 / soc_st(w, mask(c)?, a, b);
        let d_c = 1.0 / *dinv.get(c)?;
        *mult.get_mut(t)? = sigma * wk * *w.get(local(c)?)? / d_c;
    }
    row.get_mut(..pk.len())?
        .copy_from_slice(mult.get(..pk.len())?);
    let dk = if lk == 0 { e2 - sb.reg } else { -(e2 + sb.reg) };
    Some(dk * soc_st(w, ek | (1u64 << lk), a, b) / soc_st(w, ek, a, b))
}

/// Numeric factorisation `K = L D Lᵀ` in place (`L` by columns in `cp`/`ci`/`lx`, its row
/// patterns in `lp`/`li`, `dinv = D⁻¹`).
///
/// On entry `lx` holds the strict upper triangle of the permuted `K` where `L` will be:
/// `K[c, k]` (`c < k`) at the position of row `k` in column `c` of `L`, which contains every
/// such entry, and 0 at the fill positions; `dinv[k]` holds `K[k, k]` (the tests'
/// `scatter_kkt` writes that layout from a CSC `K`; the solver's value maps write it
/// directly). Row `k` of `L` only needs column `k` of `K`, which sits in row `k`'s own
/// slots, so the factor overwrites the values as it goes and no separate copy of `K` is
/// kept (docs/solver.md, "Workspace", part 12).
///
/// Row `k` is the triangular solve `L₀ D₀ l = K[0..k, k]` by columns (issue 9 part 17):
/// for each column `c` of row `k`'s pattern in increasing order, `y_c` (`K[c, k]` plus the
/// scatters that reached it) is final, then
/// `y_r −= L[r, c] y_c` for the entries of column `c` so far (rows `r < k`, all in row `k`'s
/// pattern), and `L[k, c] = y_c / d_c` is appended to column `c`. The scatters of one entry
/// are independent, so no chain of additions closes each entry (docs/solver.md, item 12).
///
/// Row `k` is primal (sign +1) when `perm[k] < n`, else dual (sign −1). `y` is a zeroed
/// scratch vector of length `dim` and is left zeroed; `cnext` (length `dim`) is scratch.
/// Isolated second-order cone blocks take their closed form when `soc` is given, on the
/// rows of its bitset [`SocBlocks::rows`] (see [`SocBlocks`]; every other row is eliminated
/// without a cone look-up). Returns the number of dynamically regularised pivots, or `None` if a
/// pivot is not finite.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn factor_in_place<X: Idx>(
    dim: usize,
    lp: &[u32],
    li: &[X],
    cp: &[u32],
    ci: &[X],
    lx: &mut [f64],
    dinv: &mut [f64],
    perm: &[X],
    n: usize,
    eps: f64,
    delta: f64,
    y: &mut [f64],
    cnext: &mut [u32],
    soc: Option<&SocBlocks<'_>>,
) -> Option<usize> {
    let mut nreg = 0usize;
    let dim = dim
        .min(dinv.len())
        .min(y.len())
        .min(cnext.len())
        .min(lp.len().saturating_sub(1))
        .min(cp.len().saturating_sub(1));
    y[..dim].fill(0.0);
    cnext[..dim].copy_from_slice(&cp[..dim]);
    let mut closed = [0.0f64; SOC_CLOSED_MAX];
    for k in 0..dim {
        // `K[k, k]`, the value the pivot starts from.
        let mut dk = dinv[k];
        let pattern = &li[lp[k] as usize..lp[k + 1] as usize];
        for &c in pattern {
            let c = c.at();
            let (a, e) = (cp[c] as usize, cnext[c] as usize);
            let (col, rest) = lx.split_at_mut(e);
            // `y_c` is final once `K[c, k]` (0 at a fill position), read from row k's slot in
            // column c, is added to the scatters' sum: scatter it down column c's entries so
            // far (rows < k, all in row k's pattern), then append `L[k, c]` to the column.
            // (One pass over the pattern; the two-pass form, which gathered `K[c, k]` into `y`
            // first, was 5 % slower per solve: docs/solver.md, part 21.)
            let yc = rest[0] + y[c];
            y[c] = 0.0;
            for (&r, &l) in ci[a..e].iter().zip(&col[a..]) {
                y[r.at()] -= l * yc;
            }
            let l = yc * dinv[c];
            rest[0] = l;
            cnext[c] += 1;
            dk -= yc * l;
        }
        let sg = if perm[k].at() < n { 1.0 } else { -1.0 };
        if let Some(sb) = soc.filter(|sb| bit(sb.rows, k)) {
            if let Some(d) = soc_row(sb, k, perm, lp, li, dinv, &mut closed) {
                // Counted when elimination would have lost the pivot's sign: the solver
                // then checks its refinement and watches the step, as after dynamic
                // regularisation (but does not raise the static regularisation).
                if !(dk * sg > eps) {
                    sb.rescued.set(sb.rescued.get() + 1);
                }
                sb.taken.set(sb.taken.get() + 1);
                for (&c, &v) in pattern.iter().zip(&closed) {
                    lx[cnext[c.at()] as usize - 1] = v;
                }
                dk = d;
            }
        }
        if !(dk * sg > eps) {
            if !dk.is_finite() {
                return None;
            }
            dk = sg * delta;
            nreg += 1;
        }
        dinv[k] = 1.0 / dk;
    }
    Some(nreg)
}

/// Writes the upper triangle of a permuted `K` (CSC `kp`/`ki`/`kx`) into the layout
/// [`factor_in_place`] takes: `lx` zeroed, then `K[c, k]` at row `k`'s position in column
/// `c` of `L` (`cp`/`ci`, sorted columns), and `dinv[k] = K[k, k]`. Returns false if an entry
/// has no position (the pattern is not that of `L`).
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn scatter_kkt<X: Idx, Y: Idx>(
    dim: usize,
    kp: &[X],
    ki: &[X],
    kx: &[f64],
    cp: &[u32],
    ci: &[Y],
    lx: &mut [f64],
    dinv: &mut [f64],
) -> bool {
    lx.fill(0.0);
    dinv[..dim].fill(0.0);
    for k in 0..dim {
        for t in kp[k].at()..kp[k + 1].at() {
            let r = ki[t].at();
            if r == k {
                dinv[k] += kx[t];
                continue;
            }
            let (a, b) = (cp[r] as usize, cp[r + 1] as usize);
            match ci[a..b].binary_search_by(|c| c.at().cmp(&k)) {
                Ok(q) => lx[a + q] += kx[t],
                Err(_) => return false,
            }
        }
    }
    true
}

/// `x ← L⁻¹ x` with `L` by columns: each `x_c`, once final, is scattered down its column.
fn forward<X: Idx>(dim: usize, cp: &[u32], ci: &[X], lx: &[f64], x: &mut [f64]) {
    for c in 0..dim {
        let (a, b) = (cp[c] as usize, cp[c + 1] as usize);
        let xc = x[c];
        for (&r, &l) in ci[a..b].iter().zip(&lx[a..b]) {
            x[r.at()] -= l * xc;
        }
    }
}

/// `x ← L⁻ᵀ D⁻¹ x` with `L` by columns: a dot product per column, last to first.
fn backward<X: Idx>(dim: usize, cp: &[u32], ci: &[X], lx: &[f64], dinv: &[f64], x: &mut [f64]) {
    for (v, d) in x[..dim].iter_mut().zip(&dinv[..dim]) {
        *v *= d;
    }
    for c in (0..dim).rev() {
        let (a, b) = (cp[c] as usize, cp[c + 1] as usize);
        x[c] -= sparse_dot(&ci[a..b], &lx[a..b], x);
    }
}

/// Solves `L D Lᵀ x = b` in place (permuted order; `L` by columns).
pub(crate) fn solve<X: Idx>(
    dim: usize,
    cp: &[u32],
    ci: &[X],
    lx: &[f64],
    dinv: &[f64],
    x: &mut [f64],
) {
    let dim = dim
        .min(x.len())
        .min(dinv.len())
        .min(cp.len().saturating_sub(1));
    forward(dim, cp, ci, lx, x);
    backward(dim, cp, ci, lx, dinv, x);
}

/// Solves `L D Lᵀ x = P b` with `(P b)[k] = b[perm[k]]`: `b` in the original order, `x`
/// (length `dim`) in the permuted order (`L` by columns).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_perm<X: Idx>(
    dim: usize,
    cp: &[u32],
    ci: &[X],
    lx: &[f64],
    dinv: &[f64],
    perm: &[X],
    b: &[f64],
    x: &mut [f64],
) {
    let dim = dim
        .min(x.len())
        .min(dinv.len())
        .min(perm.len())
        .min(cp.len().saturating_sub(1));
    for (xi, p) in x[..dim].iter_mut().zip(&perm[..dim]) {
        *xi = b.get(p.at()).copied().unwrap_or(0.0);
    }
    forward(dim, cp, ci, lx, x);
    backward(dim, cp, ci, lx, dinv, x);
}

/// Two right-hand sides at once: solves `L D Lᵀ x = P b` for `b = b0` and `b = b1` (original
/// order) into the interleaved `x` (length 2 dim: `x[2k]` column 0, `x[2k + 1]` column 1,
/// permuted order). Each column gets exactly the operations of [`solve_perm`], so the
/// results are bit-identical to two calls.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_perm2<X: Idx>(
    dim: usize,
    cp: &[u32],
    ci: &[X],
    lx: &[f64],
    dinv: &[f64],
    perm: &[X],
    b0: &[f64],
    b1: &[f64],
    x: &mut [f64],
) {
    let dim = dim
        .min(x.len() / 2)
        .min(dinv.len())
        .min(perm.len())
        .min(cp.len().saturating_sub(1));
    for (xi, p) in x[..2 * dim].chunks_exact_mut(2).zip(&perm[..dim]) {
        let p = p.at();
        xi[0] = b0.get(p).copied().unwrap_or(0.0);
        xi[1] = b1.get(p).copied().unwrap_or(0.0);
    }
    for c in 0..dim {
        let (a, b) = (cp[c] as usize, cp[c + 1] as usize);
        let xc = at2(x, c);
        for (&r, &l) in ci[a..b].iter().zip(&lx[a..b]) {
            let xr = pair(x, r.at());
            xr[0] -= l * xc[0];
            xr[1] -= l * xc[1];
        }
    }
    for (v, &d) in x[..2 * dim].chunks_exact_mut(2).zip(&dinv[..dim]) {
        v[0] *= d;
        v[1] *= d;
    }
    for c in (0..dim).rev() {
        let (a, b) = (cp[c] as usize, cp[c + 1] as usize);
        let d = sparse_dot2(&ci[a..b], &lx[a..b], x);
        let xc = pair(x, c);
        xc[0] -= d[0];
        xc[1] -= d[1];
    }
}

/// `y = K x` for symmetric `K` given by its upper triangle.
#[cfg(test)]
pub(crate) fn sym_mul<X: Idx>(
    dim: usize,
    kp: &[X],
    ki: &[X],
    kx: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    y[..dim].fill(0.0);
    for j in 0..dim {
        let (a, b) = (kp[j].at(), kp[j + 1].at());
        let xj = x[j];
        let mut acc = 0.0;
        // No branch on the diagonal (its position in the column is data-dependent, so
        // the branch mispredicts once per column): every entry is scattered and gathered.
        // The diagonal's gather is v·x[j], as before; its scatter lands in y[j], which
        // is still exactly 0 here (earlier columns only reach rows < j), and is then
        // overwritten by 0 + acc, the value `y[j] += acc` gave. Bit-identical.
        for (&i, &v) in ki[a..b].iter().zip(&kx[a..b]) {
            let i = i.at();
            y[i] += v * xj;
            acc += v * x[i];
        }
        y[j] = acc + 0.0;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    extern crate std;
    use super::super::testgen::{random_kkt, random_perm, uniform};
    use super::*;
    use std::{vec, vec::Vec};

    /// The symbolic factorisation of an upper CSC pattern: `L`'s row patterns (`lp`, `li`)
    /// and columns (`cp`, `ci`).
    fn symbolic(kp: &[u32], ki: &[u32]) -> (Vec<u32>, Vec<u32>, Vec<u32>, Vec<u32>) {
        let dim = kp.len() - 1;
        let (mut work, mut parent) = (vec![0u32; dim], vec![0u32; dim]);
        assert!(etree(dim, kp, ki, &mut work, &mut parent));
        let mut lp = vec![0u32; dim + 1];
        let nnzl = row_counts(dim, kp, ki, &parent, &mut work, &mut lp);
        let mut li = vec![0u32; nnzl];
        row_pattern(dim, kp, ki, &parent, &mut work, &lp, &mut li);
        let (mut cp, mut ci) = (vec![0u32; dim + 1], vec![0u32; nnzl]);
        col_pattern(dim, &lp, &li, &mut cp, &mut ci, &mut work);
        (lp, li, cp, ci)
    }

    /// Symbolic + numeric factorisation of an upper CSC pattern; returns the columns of `L`
    /// (`cp`, `ci`), its values by columns and `dinv`.
    fn ldl(
        kp: &[u32],
        ki: &[u32],
        kx: &[f64],
        perm: &[u32],
        n: usize,
    ) -> (Vec<u32>, Vec<u32>, Vec<f64>, Vec<f64>) {
        let dim = kp.len() - 1;
        let (lp, li, cp, ci) = symbolic(kp, ki);
        let nnzl = li.len();
        let mut work = vec![0u32; dim];
        let (mut lx, mut dinv, mut y) = (vec![0.0; nnzl], vec![0.0; dim], vec![0.0; dim]);
        assert!(scatter_kkt(dim, kp, ki, kx, &cp, &ci, &mut lx, &mut dinv));
        let nreg = factor_in_place(
            dim, &lp, &li, &cp, &ci, &mut lx, &mut dinv, perm, n, 1e-13, 1e-7, &mut y, &mut work,
            None,
        )
        .unwrap();
        assert_eq!(nreg, 0);
        assert!(y.iter().all(|&v| v == 0.0));
        (cp, ci, lx, dinv)
    }

    #[test]
    fn regularised_solve_leaves_exactly_the_static_residual() {
        // The premise of the solver's refinement skip (`IR_SKIP_REL`): solving with
        // K + εS (S = +1 on primal, −1 on dual pivots) leaves b − K x̃ = εS x̃ up to the
        // factorisation's rounding, so ε‖x̃‖∞ is the residual without a product with K.
        // ε = 1e-3 makes the static residual 1e6 times the rounding level.
        let eps = 1e-3;
        for seed in 1..=20u64 {
            let mut rnd = uniform(seed);
            let dim = 30 + (seed as usize % 5) * 10;
            let (kp, ki, kx, perm, np) = random_kkt(&mut rnd, dim, 0.15);
            let sign = |j: usize| if (perm[j] as usize) < np { 1.0 } else { -1.0 };
            let mut kreg = kx.clone();
            for j in 0..dim {
                let d = kp[j + 1] as usize - 1;
                kreg[d] += eps * sign(j);
            }
            let (lp, li, lx, dinv) = ldl(&kp, &ki, &kreg, &perm, np);
            let b: Vec<f64> = (0..dim).map(|_| rnd() - 0.5).collect();
            let mut x = b.clone();
            solve(dim, &lp, &li, &lx, &dinv, &mut x);
            let mut k_x = vec![0.0; dim];
            sym_mul(dim, &kp, &ki, &kx, &x, &mut k_x);
            let (mut gap, mut stat) = (0.0f64, 0.0f64);
            for j in 0..dim {
                let r = b[j] - k_x[j];
                stat = stat.max((eps * sign(j) * x[j]).abs());
                gap = gap.max((r - eps * sign(j) * x[j]).abs());
            }
            assert!(
                stat > 1e-7,
                "seed {seed}: static residual {stat} measurable"
            );
            assert!(
                gap <= 1e-12 * stat.max(1.0),
                "seed {seed}: {gap} against {stat}"
            );
        }
    }

    #[test]
    fn factors_quasi_definite_matrix() {
        // K = [4 1 2; 1 3 0; 2 0 -5] (upper CSC).
        let kp = [0u32, 1, 3, 5];
        let ki = [0u32, 0, 1, 0, 2];
        let kx = [4.0, 1.0, 3.0, 2.0, -5.0];
        let perm = [0u32, 1, 2];
        let (lp, li, lx, dinv) = ldl(&kp, &ki, &kx, &perm, 2);
        // Hand-checked: l10 = 1/4, d1 = 3 − 1/4 = 11/4; l20 = 1/2, l21 = (0 − ½·1)/(11/4)·…
        // `L` by columns: column 0 holds rows 1 and 2, column 1 row 2.
        assert_eq!(lp, vec![0, 2, 3, 3]);
        assert_eq!(li, vec![1, 2, 2]);
        assert!((lx[0] - 0.25).abs() < 1e-15);
        assert!((lx[1] - 0.5).abs() < 1e-15);
        assert!((1.0 / dinv[1] - 2.75).abs() < 1e-15);
        let l21 = (0.0 - 0.5 * 4.0 * 0.25) / 2.75;
        assert!((lx[2] - l21).abs() < 1e-15);
        let d2 = -5.0 - 0.25 * 4.0 - l21 * l21 * 2.75;
        assert!((1.0 / dinv[2] - d2).abs() < 1e-13);
        let b = [1.0, 2.0, 3.0];
        let mut x = b;
        solve(3, &lp, &li, &lx, &dinv, &mut x);
        let mut kx_ = [0.0; 3];
        sym_mul(3, &kp, &ki, &kx, &x, &mut kx_);
        for i in 0..3 {
            assert!((kx_[i] - b[i]).abs() < 1e-12, "{kx_:?}");
        }
    }

    #[test]
    fn permuted_solve_matches_plain_solve_on_arrow_matrix() {
        // Arrow matrix: diagonal 4..., last row/column all ones; dual last pivot.
        let dim = 6;
        let mut kp = vec![0u32];
        let (mut ki, mut kx) = (Vec::new(), Vec::new());
        for j in 0..dim {
            if j == dim - 1 {
                for i in 0..dim - 1 {
                    ki.push(i as u32);
                    kx.push(1.0);
                }
                ki.push(j as u32);
                kx.push(-3.0);
            } else {
                ki.push(j as u32);
                kx.push(4.0 + j as f64);
            }
            kp.push(ki.len() as u32);
        }
        let perm: Vec<u32> = vec![3, 0, 4, 1, 2, 5];
        let (lp, li, lx, dinv) = ldl(&kp, &ki, &kx, &perm, 5);
        assert_eq!(lp[dim] as usize, dim - 1);
        let b = [1.0, -2.0, 0.5, 3.0, 0.0, 7.0];
        let mut x = vec![0.0; dim];
        solve_perm(dim, &lp, &li, &lx, &dinv, &perm, &b, &mut x);
        let mut pb: Vec<f64> = perm.iter().map(|&p| b[p as usize]).collect();
        solve(dim, &lp, &li, &lx, &dinv, &mut pb);
        assert_eq!(x, pb);
        let mut kx_ = vec![0.0; dim];
        sym_mul(dim, &kp, &ki, &kx, &x, &mut kx_);
        for k in 0..dim {
            assert!((kx_[k] - b[perm[k] as usize]).abs() < 1e-12);
        }
    }

    /// The two-column kernels give, per column, exactly (bit for bit) what the single-column
    /// ones give, on seeded random quasi-definite matrices with a random ordering.
    #[test]
    fn two_column_solves_are_bit_identical_to_single_ones() {
        let mut rnd = uniform(0x9e37_79b9_7f4a_7c15);
        for case in 0..30 {
            let dim = 4 + case % 23;
            // Primal and dual pivots mixed through a seeded permutation.
            let (kp, ki, kx, perm, np) = random_kkt(&mut rnd, dim, 0.3);
            let (lp, li, lx, dinv) = ldl(&kp, &ki, &kx, &perm, np);
            let b0: Vec<f64> = (0..dim).map(|_| rnd() - 0.5).collect();
            let b1: Vec<f64> = (0..dim).map(|_| 1e3 * (rnd() - 0.5)).collect();
            let (mut x0, mut x1) = (vec![0.0; dim], vec![0.0; dim]);
            solve_perm(dim, &lp, &li, &lx, &dinv, &perm, &b0, &mut x0);
            solve_perm(dim, &lp, &li, &lx, &dinv, &perm, &b1, &mut x1);
            let mut x2 = vec![0.0; 2 * dim];
            solve_perm2(dim, &lp, &li, &lx, &dinv, &perm, &b0, &b1, &mut x2);
            for k in 0..dim {
                assert_eq!(x2[2 * k].to_bits(), x0[k].to_bits(), "case {case}");
                assert_eq!(x2[2 * k + 1].to_bits(), x1[k].to_bits(), "case {case}");
            }
            let (mut y0, mut y1) = (vec![0.0; dim], vec![0.0; dim]);
            sym_mul(dim, &kp, &ki, &kx, &x0, &mut y0);
            sym_mul(dim, &kp, &ki, &kx, &x1, &mut y1);
            solve(dim, &lp, &li, &lx, &dinv, &mut y0);
            solve(dim, &lp, &li, &lx, &dinv, &mut y1);
            for k in 0..dim {
                // And the solve is a solve: (L D Lᵀ)⁻¹ K x = x for both columns.
                assert!(
                    (x0[k] - y0[k]).abs() < 1e-9 * (1.0 + x0[k].abs()),
                    "case {case}"
                );
                assert!(
                    (x1[k] - y1[k]).abs() < 1e-9 * (1.0 + x1[k].abs()),
                    "case {case}"
                );
            }
        }
    }

    /// Column patterns and values against a dense elimination, on seeded random
    /// quasi-definite matrices (first half positive definite block, second half negative).
    #[test]
    fn matches_dense_elimination_on_random_quasi_definite_matrices() {
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        for case in 0..40 {
            let dim = 3 + case % 17;
            let np = dim / 2;
            // Dense symmetric K with random sparsity, quasi-definite by diagonal dominance.
            let mut k = vec![vec![0.0; dim]; dim];
            for j in 0..dim {
                for i in 0..j {
                    if rnd() < 0.25 {
                        let v = rnd() - 0.5;
                        k[i][j] = v;
                        k[j][i] = v;
                    }
                }
            }
            for j in 0..dim {
                let off: f64 = (0..dim).filter(|&i| i != j).map(|i| k[i][j].abs()).sum();
                k[j][j] = if j < np { 1.0 + off } else { -1.0 - off };
            }
            let (mut kp, mut ki, mut kx) = (vec![0u32], Vec::new(), Vec::new());
            for j in 0..dim {
                for i in 0..=j {
                    if k[i][j] != 0.0 {
                        ki.push(i as u32);
                        kx.push(k[i][j]);
                    }
                }
                kp.push(ki.len() as u32);
            }
            let perm: Vec<u32> = (0..dim as u32).collect();
            let (lp, li, lx, dinv) = ldl(&kp, &ki, &kx, &perm, np);
            // Dense LDLᵀ without pivoting, and its structural pattern.
            let mut a = k.clone();
            let mut d = vec![0.0; dim];
            let mut l = vec![vec![0.0; dim]; dim];
            let mut nz = vec![vec![false; dim]; dim];
            for i in 0..dim {
                for j in 0..dim {
                    nz[i][j] = k[i][j] != 0.0;
                }
            }
            for c in 0..dim {
                d[c] = a[c][c];
                for r in c + 1..dim {
                    l[r][c] = a[r][c] / d[c];
                    if nz[r][c] {
                        for t in c + 1..dim {
                            if nz[t][c] {
                                nz[r][t] = true;
                            }
                        }
                    }
                }
                for r in c + 1..dim {
                    for t in c + 1..dim {
                        a[r][t] -= l[r][c] * d[c] * l[t][c];
                    }
                }
            }
            // `ldl` returns `L` by columns (`cp`, `ci`).
            let (cp, ci) = (lp, li);
            for c in 0..dim {
                let col: Vec<u32> = ci[cp[c] as usize..cp[c + 1] as usize].to_vec();
                let want: Vec<u32> = (c as u32 + 1..dim as u32)
                    .filter(|&r| nz[r as usize][c])
                    .collect();
                assert_eq!(col, want, "case {case}, column {c}");
                for (q, &r) in col.iter().enumerate() {
                    let got = lx[cp[c] as usize + q];
                    assert!(
                        (got - l[r as usize][c]).abs() < 1e-12,
                        "case {case} L[{r},{c}]"
                    );
                }
                assert!((1.0 / dinv[c] - d[c]).abs() < 1e-10 * d[c].abs().max(1.0));
            }
        }
    }

    /// Entry `(r, c)` of a cone block `−η²(2wwᵀ − J) − εI`, the solver's own entry
    /// (`cones::soc_neg_h_entry`) minus the static regularisation.
    fn soc_entry(w: &[f64], eta: f64, eps: f64, r: usize, c: usize) -> f64 {
        super::super::cones::soc_neg_h_entry(w, eta * eta, r, c) - if r == c { eps } else { 0.0 }
    }

    /// A dense second-order-cone block `−η²(2wwᵀ − J) − εI` (one cone of dimension `q`, no
    /// primal rows) in the permutation `perm`: the upper CSC of the permuted matrix.
    fn soc_block(w: &[f64], eta: f64, eps: f64, perm: &[u32]) -> (Vec<u32>, Vec<u32>, Vec<f64>) {
        let q = w.len();
        let m = |r: usize, c: usize| soc_entry(w, eta, eps, r, c);
        let (mut kp, mut ki, mut kx) = (vec![0u32], Vec::new(), Vec::new());
        for c in 0..q {
            for r in 0..=c {
                ki.push(r as u32);
                kx.push(m(perm[r] as usize, perm[c] as usize));
            }
            kp.push(ki.len() as u32);
        }
        (kp, ki, kx)
    }

    /// The closed form of an isolated cone block (`SocBlocks`) equals elimination where the
    /// block is well conditioned, and keeps every pivot negative where elimination loses
    /// one to rounding (counted in `rescued`), while `L D Lᵀ` still reproduces the block.
    #[test]
    fn cone_blocks_take_the_closed_form_in_any_order() {
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        let mut lost = 0;
        for case in 0..60 {
            let q = 2 + case % 5;
            let big = case % 2 == 1;
            let scale = if big { 3e4 } else { 2.0 };
            let mut w: Vec<f64> = (0..q).map(|_| scale * (2.0 * rnd() - 1.0)).collect();
            w[0] = libm::sqrt(1.0 + w[1..].iter().map(|v| v * v).sum::<f64>());
            let eta = 0.5 + rnd();
            let eps = 1e-8;
            // A random elimination order of the block's rows.
            let mut perm: Vec<u32> = (0..q as u32).collect();
            for i in (1..q).rev() {
                let j = (rnd() * (i + 1) as f64) as usize;
                perm.swap(i, j.min(i));
            }
            let (kp, ki, kx) = soc_block(&w, eta, eps, &perm);
            let dim = q;
            let (lp, li, cp, ci) = symbolic(&kp, &ki);
            let nnzl = li.len();
            let table = [2u32, 0, q as u32];
            let rescued = core::cell::Cell::new(0);
            let sb = SocBlocks {
                n: 0,
                table: &table,
                ncones: 1,
                w: &w,
                eta: &[eta],
                reg: eps,
                rescued: &rescued,
                last: core::cell::Cell::new(0),
                rows: &[],
                taken: core::cell::Cell::new(0),
            };
            // An isolated block: every row may take the closed form.
            let mut rows = vec![0u32; dim.div_ceil(32)];
            mark_closed_rows(dim, 0, &table, 1, &perm, &lp, &li, &mut rows);
            assert_eq!(rows, [(1u32 << q) - 1], "case {case}");
            let sb = SocBlocks { rows: &rows, ..sb };
            let run = |soc: Option<&SocBlocks<'_>>| {
                let (mut lx, mut dinv, mut y) = (vec![0.0; nnzl], vec![0.0; dim], vec![0.0; dim]);
                let mut cur = vec![0u32; dim];
                assert!(scatter_kkt(
                    dim, &kp, &ki, &kx, &cp, &ci, &mut lx, &mut dinv
                ));
                let nreg = factor_in_place(
                    dim, &lp, &li, &cp, &ci, &mut lx, &mut dinv, &perm, 0, 1e-13, 2e-7, &mut y,
                    &mut cur, soc,
                )
                .unwrap();
                (nreg, lx, dinv)
            };
            let (nreg_e, lx_e, dinv_e) = run(None);
            let (nreg_c, lx_c, dinv_c) = run(Some(&sb));
            assert_eq!(
                nreg_c, 0,
                "case {case}: the closed form needs no regularisation"
            );
            assert!(dinv_c.iter().all(|&d| d < 0.0), "case {case}: {dinv_c:?}");
            // L D Lᵀ against the block, relative to its largest entry.
            let kmax = kx.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut dense_l = vec![vec![0.0; dim]; dim];
            for c in 0..dim {
                dense_l[c][c] = 1.0;
                for t in cp[c] as usize..cp[c + 1] as usize {
                    dense_l[ci[t] as usize][c] = lx_c[t];
                }
            }
            for c in 0..dim {
                for r in 0..=c {
                    let v: f64 = (0..dim)
                        .map(|t| dense_l[r][t] * dense_l[c][t] / dinv_c[t])
                        .sum();
                    let want = kx[kp[c] as usize + r];
                    assert!(
                        (v - want).abs() <= 1e-12 * kmax,
                        "case {case}: ({r}, {c}) {v} vs {want}"
                    );
                }
            }
            if big {
                lost += usize::from(nreg_e > 0);
            } else {
                assert_eq!(nreg_e, 0);
                assert_eq!(rescued.get(), 0);
                for (a, b) in dinv_e.iter().zip(&dinv_c) {
                    assert!((a - b).abs() <= 1e-9 * a.abs(), "case {case}: {a} vs {b}");
                }
                for (a, b) in lx_e.iter().zip(&lx_c) {
                    assert!(
                        (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                        "case {case}: {a} vs {b}"
                    );
                }
            }
        }
        // The ill-conditioned blocks do defeat elimination (the test is not vacuous).
        assert!(lost >= 5, "elimination lost a pivot in {lost} of 30 blocks");
    }

    /// The setup's bitset of closed-form rows (`mark_closed_rows`) and each factorisation's
    /// (`SocBlocks::active_rows`) lose none: on KKT matrices with several second-order cone
    /// blocks coupled to primal variables, in random orders, the factor with either bitset
    /// is bit for bit the factor that tries every row, and a row is marked exactly when it
    /// and the rows of its pattern see only their own block (checked on a dense copy of
    /// `L`'s pattern).
    #[test]
    fn closed_form_rows_marked_at_setup_are_exactly_those_the_factor_can_take() {
        let mut rnd = uniform(0x6a09_e667_f3bc_c909);
        let (mut marked, mut unmarked_soc, mut differs, mut inactive) = (0, 0, 0, 0);
        let mut taken = 0;
        for case in 0..40 {
            let n = 3 + case % 4;
            let dims: Vec<usize> = (0..2 + case % 3).map(|t| 2 + (case + t) % 5).collect();
            // Cone table: a nonnegative row first, then the second-order cones.
            let mut table = vec![1u32, 0, 1];
            let mut row = 1usize;
            for &q in &dims {
                table.extend_from_slice(&[2, row as u32, q as u32]);
                row += q;
            }
            let (m, ncones) = (row, 1 + dims.len());
            let dim = n + m;
            // Scaling points with w₀² ≥ 1e3 (the closed form's range) and `η` per cone.
            let mut w = vec![1.0; m];
            let mut eta = vec![1.0; ncones];
            let mut kd = vec![vec![0.0; dim]; dim];
            for j in 0..n {
                kd[j][j] = 2.0 + rnd();
            }
            kd[n][n] = -1.0 - rnd();
            let mut start = 1;
            for (t, &q) in dims.iter().enumerate() {
                let wb = &mut w[start..start + q];
                for v in wb.iter_mut().skip(1) {
                    *v = 60.0 * (2.0 * rnd() - 1.0);
                }
                wb[0] = libm::sqrt(1.0 + wb[1..].iter().map(|v| v * v).sum::<f64>());
                eta[t + 1] = 0.5 + rnd();
                for r in 0..q {
                    for c in 0..q {
                        kd[n + start + r][n + start + c] = soc_entry(wb, eta[t + 1], 1e-8, r, c);
                    }
                }
                // Some blocks' rows are coupled to the primal variables, some cones not at all
                // (their rows are then isolated in any order).
                if rnd() < 0.7 {
                    for r in 0..q {
                        if rnd() < 0.5 {
                            let j = (rnd() * n as f64) as usize % n;
                            let a = rnd() - 0.5;
                            kd[n + start + r][j] = a;
                            kd[j][n + start + r] = a;
                        }
                    }
                }
                start += q;
            }
            let perm = random_perm(&mut rnd, dim);
            let (mut kp, mut ki, mut kx) = (vec![0u32], Vec::new(), Vec::new());
            for c in 0..dim {
                for r in 0..=c {
                    let v = kd[perm[r] as usize][perm[c] as usize];
                    if v != 0.0 || r == c {
                        ki.push(r as u32);
                        kx.push(v);
                    }
                }
                kp.push(ki.len() as u32);
            }
            let (lp, li, cp, ci) = symbolic(&kp, &ki);
            let nnzl = li.len();
            let mut rows = vec![0u32; dim.div_ceil(32)];
            mark_closed_rows(dim, n, &table, ncones, &perm, &lp, &li, &mut rows);
            // The definition, on the pattern: the block of a permuted row (first KKT index and
            // size) if it is a second-order cone row.
            let block = |k: usize| -> Option<(usize, usize)> {
                let r = (perm[k] as usize).checked_sub(n + 1)?;
                let mut first = 0;
                for &q in &dims {
                    if r < first + q {
                        return Some((n + 1 + first, q));
                    }
                    first += q;
                }
                None
            };
            let pattern = |k: usize| &li[lp[k] as usize..lp[k + 1] as usize];
            for k in 0..dim {
                let inside = |p: usize, (f, q): (usize, usize)| {
                    pattern(p)
                        .iter()
                        .all(|&g| (f..f + q).contains(&(perm[g as usize] as usize)))
                };
                let want = block(k).is_some_and(|b| {
                    inside(k, b) && pattern(k).iter().all(|&g| inside(g as usize, b))
                });
                assert_eq!(bit(&rows, k), want, "case {case}, row {k}");
                if want {
                    marked += 1;
                } else if block(k).is_some() {
                    unmarked_soc += 1;
                }
            }
            // The factor with the bitset against the factor that tries every row, and
            // against elimination alone (`None`).
            let all = vec![u32::MAX; dim.div_ceil(32)];
            let no_rescue = core::cell::Cell::new(0);
            let base = SocBlocks {
                n,
                table: &table,
                ncones,
                w: &w,
                eta: &eta,
                reg: 1e-8,
                rescued: &no_rescue,
                last: core::cell::Cell::new(0),
                rows: &[],
                taken: core::cell::Cell::new(0),
            };
            let run = |bits: Option<&[u32]>| {
                let rescued = core::cell::Cell::new(0);
                let sb = SocBlocks {
                    rescued: &rescued,
                    last: core::cell::Cell::new(0),
                    rows: bits.unwrap_or(&[]),
                    taken: core::cell::Cell::new(0),
                    ..base
                };
                let (mut lx, mut dinv, mut y) = (vec![0.0; nnzl], vec![0.0; dim], vec![0.0; dim]);
                let mut cur = vec![0u32; dim];
                assert!(scatter_kkt(
                    dim, &kp, &ki, &kx, &cp, &ci, &mut lx, &mut dinv
                ));
                let nreg = factor_in_place(
                    dim,
                    &lp,
                    &li,
                    &cp,
                    &ci,
                    &mut lx,
                    &mut dinv,
                    &perm,
                    n,
                    1e-13,
                    2e-7,
                    &mut y,
                    &mut cur,
                    bits.map(|_| &sb),
                );
                (nreg, lx, dinv, rescued.get(), sb.taken.get())
            };
            let with_bits = run(Some(&rows));
            taken += with_bits.4;
            assert_eq!(with_bits, run(Some(&all)), "case {case}");
            // The factorisation's own rows: the marked rows whose cone meets the numeric
            // conditions (here `w₀² ≥ 1e3`, which some of the cones miss).
            let mut iperm = vec![0u32; dim];
            for (k, &o) in perm.iter().enumerate() {
                iperm[o as usize] = k as u32;
            }
            let mut active = vec![0u32; dim.div_ceil(32)];
            base.active_rows(&iperm, &rows, &mut active);
            assert_eq!(with_bits, run(Some(&active)), "case {case}");
            for k in 0..dim {
                assert!(!bit(&active, k) || bit(&rows, k), "case {case}, row {k}");
                inactive += usize::from(bit(&rows, k) && !bit(&active, k));
            }
            // The closed form was taken (elimination alone gives other values).
            let elim = run(None);
            differs += usize::from(elim.2 != with_bits.2 || elim.1 != with_bits.1);
        }
        // Both kinds of cone rows occur, and the closed form changes most factors.
        assert!(
            marked >= 100 && unmarked_soc >= 100,
            "{marked} marked, {unmarked_soc} not"
        );
        assert!(
            differs >= 20,
            "the closed form changed {differs} of 40 factors"
        );
        assert!(taken >= 100, "{taken} rows took the closed form");
        // Some marked rows' cones are outside the closed form's range.
        assert!(inactive >= 20, "{inactive} marked rows inactive");
    }
}
