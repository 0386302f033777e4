//! Supernodal LDLᵀ of the quasi-definite KKT matrix (upper triangle, CSC, already permuted).
//!
//! A **supernode** is a run of consecutive columns `f..f + k` of `L` whose off-diagonal rows
//! (below the run) are one shared sorted list. Its part of `L` is stored as one dense,
//! row-major, *packed* panel: row `i < k` of the diagonal block holds columns `0..=i` (the
//! diagonal slot holds the pivot `d`), and each of the `r − k` off-diagonal rows holds all
//! `k` columns. Row `i` of a panel starts at [`roff`]`(i, k)`. One index list per supernode
//! (`rows`: the `k` columns, then the off-diagonal rows) replaces the per-entry indices of a
//! scalar factor, so the inner loops of the factorisation and of the solves are dense dots
//! and axpys over contiguous memory with one gather per row.
//!
//! Setup ([`symbolic`]):
//! - the elimination tree, the row patterns and the column counts of `L`;
//! - maximal supernodes: column `j + 1` continues `j`'s supernode when `parent(j) = j + 1`
//!   and `count(j) = count(j + 1) + 1`. A postorder of the elimination tree (applied by the
//!   caller, [`postorder`]) makes them long;
//! - **relaxed amalgamation** ([`Amalgamation`]): a supernode is merged into the next one
//!   when that one is its parent and the merged block stays small or its explicit zeros stay
//!   a small fraction of it. The merged panel stores those zeros; the factorisation then
//!   computes exact zeros there (every update into them is a product with zero);
//! - `kmap`: the position in the panels of each stored KKT entry, so loading the matrix is
//!   one scatter.
//!
//! Numeric factorisation ([`factor`]): left-looking by supernode. For supernode `s`, every
//! earlier supernode `d` with rows in `s`'s columns (kept in linked lists, as in CHOLMOD's
//! supernodal factorisation) subtracts its dense update `L_d[i,:] · D_d · L_d[c,:]ᵀ`, each
//! one a dense dot scattered once through a row map; then the panel is factored in place
//! by a dense left-looking LDLᵀ without pivoting (the same dynamic regularisation rule per
//! pivot as the scalar factor). Every sum has a fixed order, so results are deterministic
//! and identical on every target.
//!
//! Solves ([`solve`], [`solve_perm`], and the two-column interleaved [`solve2`],
//! [`solve_perm2`]): forward by supernode (dense dots of each panel row with the `k`
//! solved entries, scattered to the row), `D⁻¹`, backward by supernode (each off-diagonal
//! row gathered once and applied as an axpy over the `k` entries). The two-column kernels
//! perform per column exactly the operations of the single-column ones, in the same order.

#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use super::ldl;

const NONE: u32 = u32::MAX;

/// Relaxed-amalgamation rule of the supernode partition (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Amalgamation {
    /// Postorder the elimination tree after the fill-reducing ordering (no change in fill
    /// or flops in exact arithmetic; it makes supernodes consecutive columns).
    pub postorder: bool,
    /// Merge a supernode into its parent whenever the merged block has at most this many
    /// columns (0: only by the zero rule).
    pub merge_width: usize,
    /// Merge also when the merged block's explicit zeros are at most this fraction of its
    /// stored entries (0.0: never by this rule).
    pub zero_fraction: f64,
    /// The supernodal factor is used when the flop-weighted mean supernode width (each
    /// supernode's width weighted by the multiply-adds of its updates and of its panel
    /// factorisation, after amalgamation) is at least this; otherwise the scalar row-by-row
    /// factor (`ipm/ldl.rs`) is used, on the minimum-degree order without the postorder.
    /// 0.0 forces the supernodal factor, `f64::INFINITY` the scalar one.
    pub min_flop_width: f64,
}

impl Amalgamation {
    /// The flight default (measured in docs/solver.md). The guidance SOCPs have a
    /// flop-weighted width of about 7 and the supernodal factor is no faster there (and
    /// needs more memory), so they keep the scalar factor; problems with dense blocks (widths
    /// of 60 and more) are 20–40 % faster with it.
    pub const DEFAULT: Self = Self {
        postorder: true,
        merge_width: 4,
        zero_fraction: 0.1,
        min_flop_width: 16.0,
    };
}

impl Default for Amalgamation {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Sizes of a supernodal symbolic factor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Shape {
    /// Dimension of the matrix.
    pub dim: usize,
    /// Stored entries of the upper KKT triangle.
    pub nnz_k: usize,
    /// Number of supernodes.
    pub ns: usize,
    /// Total length of the supernodes' row lists.
    pub nrows: usize,
    /// Stored entries of the panels (with the explicit zeros of amalgamation).
    pub nnz_l: usize,
}

impl Shape {
    /// `u32`s of the structure written by [`symbolic`] (`sup`, `rp`, `xp`, `of`, `kmap`,
    /// `rows`).
    pub const fn structure_len(&self) -> usize {
        3 * (self.ns + 1) + self.dim + self.nnz_k + self.nrows
    }
    /// `u32`s of the structure plus the factorisation's scratch (row map, list heads, links,
    /// positions).
    pub const fn len(&self) -> usize {
        self.structure_len() + self.dim + 3 * self.ns
    }
}

/// Statistics of a supernodal symbolic factor (setup only).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Stats {
    /// Structural nonzeros of `L` (strictly lower part, without explicit zeros).
    pub nnz_exact: usize,
    /// Multiply-adds of one numeric factorisation (dots of the updates and of the dense
    /// panel factorisations, explicit zeros included).
    pub flops: usize,
    /// Longest row of `L` (structural).
    pub max_row: usize,
    /// Widest supernode (columns).
    pub max_width: usize,
    /// Flop-weighted mean supernode width (see [`Amalgamation::min_flop_width`]).
    pub flop_width: f64,
    /// Peak `u32` use of the scratch given to [`symbolic`].
    pub peak: usize,
}

/// Why [`symbolic`] failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SymError {
    /// The scratch is too small; at least this many `u32` are needed.
    TooSmall(usize),
    /// The pattern is not upper triangular, or an entry is outside the factor's structure.
    Pattern,
}

/// Start of row `i` in a packed panel of width `k`.
#[inline(always)]
pub(crate) fn roff(i: usize, k: usize) -> usize {
    if i < k {
        i * (i + 1) / 2
    } else {
        k * (k + 1) / 2 + (i - k) * k
    }
}

/// Entries of a packed panel with `k` columns and `r` rows.
#[inline(always)]
const fn panel_len(k: usize, r: usize) -> usize {
    k * (k + 1) / 2 + (r - k) * k
}

/// Postorder of the forest `parent` (`u32::MAX` marks a root): `post[k]` is the node at
/// position `k`. Children are visited in ascending order, roots too, so it is
/// deterministic. `head`, `next` and `stack` are scratch of length `dim`.
pub(crate) fn postorder(
    dim: usize,
    parent: &[u32],
    head: &mut [u32],
    next: &mut [u32],
    stack: &mut [u32],
    post: &mut [u32],
) {
    head[..dim].fill(NONE);
    for j in (0..dim).rev() {
        let p = parent[j];
        if let Some(h) = head.get_mut(p as usize) {
            next[j] = *h;
            *h = j as u32;
        }
    }
    let mut k = 0usize;
    for root in 0..dim {
        if parent[root] != NONE {
            continue;
        }
        let mut top = 0usize;
        stack[0] = root as u32;
        loop {
            let node = stack[top] as usize;
            let child = head[node];
            if child == NONE {
                if k < dim {
                    post[k] = node as u32;
                }
                k += 1;
                if top == 0 {
                    break;
                }
                top -= 1;
            } else {
                head[node] = next[child as usize];
                top += 1;
                if top >= dim {
                    return;
                }
                stack[top] = child;
            }
        }
    }
}

/// Supernodal symbolic factorisation of the upper pattern `kp`/`ki` (dimension `dim`).
///
/// On success, `work[..shape.structure_len()]` holds the structure (read it with
/// [`Sn::view`]); the rest of `work` was scratch. `work` needs the row patterns of `L`
/// (`nnz_exact`), the structure and `5 dim + 2` more at its peak (`Stats::peak`).
pub(crate) fn symbolic<X: ldl::Idx>(
    dim: usize,
    kp: &[X],
    ki: &[X],
    work: &mut [u32],
    relax: Amalgamation,
) -> Result<(Shape, Stats), SymError> {
    let nnz_k = kp.get(dim).map_or(0, |v| v.at());
    let tl = work.len();
    let endlen = 5 * dim + 2;
    if tl < endlen {
        return Err(SymError::TooSmall(endlen));
    }
    let (front, end) = work.split_at_mut(tl - endlen);
    let (lp, end) = end.split_at_mut(dim + 1);
    let (parent, end) = end.split_at_mut(dim);
    let (mark, end) = end.split_at_mut(dim);
    let (cc, gs) = end.split_at_mut(dim);
    if !ldl::etree(dim, kp, ki, mark, parent) {
        return Err(SymError::Pattern);
    }
    let nnz_l = ldl::row_counts(dim, kp, ki, parent, mark, lp);
    if nnz_l > front.len() {
        return Err(SymError::TooSmall(nnz_l + endlen));
    }
    let (li, out) = front.split_at_mut(nnz_l);
    ldl::row_pattern(dim, kp, ki, parent, mark, lp, li);
    // Column counts (diagonal included) and the longest row.
    cc.fill(1);
    let mut max_row = 0usize;
    for k in 0..dim {
        max_row = max_row.max((lp[k + 1] - lp[k]) as usize);
    }
    for &c in li.iter() {
        cc[c as usize] += 1;
    }
    let ns = partition(dim, parent, cc, gs, relax);
    let (shape, mut stats) = sizes(dim, nnz_k, ns, cc, gs);
    stats.nnz_exact = nnz_l;
    stats.max_row = max_row;
    let slen = shape.structure_len();
    if slen > out.len() || shape.nnz_l > u32::MAX as usize {
        return Err(SymError::TooSmall(nnz_l + slen + endlen));
    }
    let peak = nnz_l + slen + endlen;
    {
        let out = &mut out[..slen];
        let (sup, o) = out.split_at_mut(ns + 1);
        let (rp, o) = o.split_at_mut(ns + 1);
        let (xp, o) = o.split_at_mut(ns + 1);
        let (of, o) = o.split_at_mut(dim);
        let (kmap, rows) = o.split_at_mut(nnz_k);
        sup.copy_from_slice(&gs[..ns + 1]);
        rp[0] = 0;
        xp[0] = 0;
        // The parent array is dead: it becomes the row cursor of each supernode.
        let cursor = parent;
        for s in 0..ns {
            let (f, l) = (sup[s] as usize, sup[s + 1] as usize);
            let k = l - f;
            let r = k + cc[l - 1] as usize - 1;
            rp[s + 1] = rp[s] + r as u32;
            xp[s + 1] = xp[s] + panel_len(k, r) as u32;
            for j in f..l {
                of[j] = s as u32;
                rows[rp[s] as usize + j - f] = j as u32;
            }
            cursor[s] = rp[s] + k as u32;
        }
        // Off-diagonal rows: the structure of each supernode's last column, in ascending
        // row order.
        for kr in 0..dim {
            for &c in &li[lp[kr] as usize..lp[kr + 1] as usize] {
                let s = of[c as usize] as usize;
                if c + 1 == sup[s + 1] {
                    let q = cursor[s] as usize;
                    if q >= rp[s + 1] as usize {
                        return Err(SymError::Pattern);
                    }
                    rows[q] = kr as u32;
                    cursor[s] += 1;
                }
            }
        }
        // Where each KKT entry (row i ≤ column j) goes: row j, column i of L.
        for j in 0..dim {
            for t in kp[j].at()..kp[j + 1].at() {
                let i = ki[t].at();
                let s = of[i] as usize;
                let (f, l) = (sup[s] as usize, sup[s + 1] as usize);
                let k = l - f;
                let lrow = if j < l {
                    j - f
                } else {
                    let off = &rows[rp[s] as usize + k..rp[s + 1] as usize];
                    match off.binary_search(&(j as u32)) {
                        Ok(p) => k + p,
                        Err(_) => return Err(SymError::Pattern),
                    }
                };
                kmap[t] = xp[s] + (roff(lrow, k) + i - f) as u32;
            }
        }
    }
    work.copy_within(nnz_l..nnz_l + slen, 0);
    stats.peak = peak;
    Ok((shape, stats))
}

/// The supernode partition and its sizes without building the structure: the elimination
/// tree, the column counts (by the row-subtree walk, no row patterns stored) and the
/// partition of [`symbolic`]. `work` needs `4 dim + 1` entries. `Stats::peak` is that.
pub(crate) fn analyse<X: ldl::Idx>(
    dim: usize,
    kp: &[X],
    ki: &[X],
    work: &mut [u32],
    relax: Amalgamation,
) -> Result<(Shape, Stats), SymError> {
    let nnz_k = kp.get(dim).map_or(0, |v| v.at());
    if work.len() < 4 * dim + 1 {
        return Err(SymError::TooSmall(4 * dim + 1));
    }
    let (parent, r) = work.split_at_mut(dim);
    let (mark, r) = r.split_at_mut(dim);
    let (cc, gs) = r.split_at_mut(dim);
    if !ldl::etree(dim, kp, ki, mark, parent) {
        return Err(SymError::Pattern);
    }
    cc.fill(1);
    mark.fill(NONE);
    let (mut nnz, mut max_row) = (0usize, 0usize);
    for k in 0..dim {
        mark[k] = k as u32;
        let mut cnt = 0usize;
        for &i in &ki[kp[k].at()..kp[k + 1].at()] {
            let mut i = i.at();
            while i < k && mark[i] != k as u32 {
                mark[i] = k as u32;
                cc[i] += 1;
                cnt += 1;
                i = parent[i] as usize;
            }
        }
        nnz += cnt;
        max_row = max_row.max(cnt);
    }
    let ns = partition(dim, parent, cc, gs, relax);
    let (shape, mut stats) = sizes(dim, nnz_k, ns, cc, gs);
    stats.nnz_exact = nnz;
    stats.max_row = max_row;
    stats.peak = 4 * dim + 1;
    Ok((shape, stats))
}

/// Maximal supernodes, then relaxed amalgamation, written into `gs` (first column of each
/// supernode, `gs[ns] = dim`); returns `ns`. `cc` are the column counts (diagonal included).
fn partition(dim: usize, parent: &[u32], cc: &[u32], gs: &mut [u32], relax: Amalgamation) -> usize {
    let mut nf = 0usize;
    for j in 0..dim {
        let cont = j > 0 && parent[j - 1] == j as u32 && cc[j - 1] == cc[j] + 1;
        if !cont {
            gs[nf] = j as u32;
            nf += 1;
        }
    }
    gs[nf] = dim as u32;
    let mut ns = 0usize;
    if nf > 0 {
        let (mut g0, mut g1) = (gs[0] as usize, gs[1] as usize);
        let mut gnz: usize = cc[g0..g1].iter().map(|&c| c as usize).sum();
        for s in 1..nf {
            let (a, b) = (gs[s] as usize, gs[s + 1] as usize);
            let pnz: usize = cc[a..b].iter().map(|&c| c as usize).sum();
            let k = b - g0;
            let r = (a - g0) + (b - a) + cc[b - 1] as usize - 1;
            let stored = panel_len(k, r);
            let zeros = stored.saturating_sub(gnz + pnz);
            let merge = parent[g1 - 1] == a as u32
                && (k <= relax.merge_width
                    || (zeros as f64) <= relax.zero_fraction * stored as f64);
            if merge {
                g1 = b;
                gnz += pnz;
            } else {
                gs[ns] = g0 as u32;
                ns += 1;
                (g0, g1, gnz) = (a, b, pnz);
            }
        }
        let _ = g1;
        gs[ns] = g0 as u32;
        ns += 1;
    }
    gs[ns] = dim as u32;
    ns
}

/// Sizes of the partition `gs` (see [`partition`]).
fn sizes(dim: usize, nnz_k: usize, ns: usize, cc: &[u32], gs: &[u32]) -> (Shape, Stats) {
    let (mut nrows, mut nstored, mut max_width, mut flops) = (0usize, 0usize, 0usize, 0usize);
    let mut wsum = 0.0f64;
    for s in 0..ns {
        let (f, l) = (gs[s] as usize, gs[s + 1] as usize);
        let k = l - f;
        let r = k + cc[l - 1] as usize - 1;
        nrows += r;
        nstored += panel_len(k, r);
        max_width = max_width.max(k);
        let m = r - k;
        let mut fs = k * m * (m + 1) / 2;
        for j in 0..k {
            fs += j * (r - j);
        }
        flops += fs;
        wsum += (fs * k) as f64;
    }
    (
        Shape {
            dim,
            nnz_k,
            ns,
            nrows,
            nnz_l: nstored,
        },
        Stats {
            nnz_exact: 0,
            flops,
            max_row: 0,
            max_width,
            flop_width: if flops > 0 { wsum / flops as f64 } else { 0.0 },
            peak: 0,
        },
    )
}

/// The structure of a supernodal factor (borrowed from the integer workspace).
#[derive(Clone, Copy)]
pub(crate) struct Sn<'a> {
    /// Number of supernodes.
    pub ns: usize,
    /// First column of each supernode (`ns + 1`).
    pub sup: &'a [u32],
    /// Start of each supernode's row list in `rows` (`ns + 1`).
    pub rp: &'a [u32],
    /// Start of each supernode's panel in the values (`ns + 1`).
    pub xp: &'a [u32],
    /// Supernode of each column.
    pub of: &'a [u32],
    /// Panel position of each stored KKT entry.
    pub kmap: &'a [u32],
    /// Row lists.
    pub rows: &'a [u32],
}

/// The factorisation's integer scratch.
pub(crate) struct Scratch<'a> {
    map: &'a mut [u32],
    head: &'a mut [u32],
    next: &'a mut [u32],
    lpos: &'a mut [u32],
}

impl<'a> Sn<'a> {
    /// The structure at the start of `w` (as [`symbolic`] left it).
    pub fn view(w: &'a [u32], sh: &Shape) -> Self {
        let ns = sh.ns;
        let (sup, r) = w.split_at((ns + 1).min(w.len()));
        let (rp, r) = r.split_at((ns + 1).min(r.len()));
        let (xp, r) = r.split_at((ns + 1).min(r.len()));
        let (of, r) = r.split_at(sh.dim.min(r.len()));
        let (kmap, r) = r.split_at(sh.nnz_k.min(r.len()));
        let rows = &r[..sh.nrows.min(r.len())];
        Self {
            ns: ns.min(sup.len().saturating_sub(1)),
            sup,
            rp,
            xp,
            of,
            kmap,
            rows,
        }
    }

    /// The structure and the factorisation's scratch (`w` of length [`Shape::len`]).
    pub fn split(w: &'a mut [u32], sh: &Shape) -> (Self, Scratch<'a>) {
        let sl = sh.structure_len().min(w.len());
        let (a, b) = w.split_at_mut(sl);
        let (map, b) = b.split_at_mut(sh.dim.min(b.len()));
        let (head, b) = b.split_at_mut(sh.ns.min(b.len()));
        let (next, b) = b.split_at_mut(sh.ns.min(b.len()));
        let nl = sh.ns.min(b.len());
        let lpos = &mut b[..nl];
        (
            Self::view(a, sh),
            Scratch {
                map,
                head,
                next,
                lpos,
            },
        )
    }

    /// Columns `f..f + k`, row list and panel range of supernode `s`.
    #[inline(always)]
    fn node(&self, s: usize) -> (usize, usize, &'a [u32], usize, usize) {
        let f = self.sup[s] as usize;
        let k = self.sup[s + 1] as usize - f;
        let rows = &self.rows[self.rp[s] as usize..self.rp[s + 1] as usize];
        (f, k, rows, self.xp[s] as usize, self.xp[s + 1] as usize)
    }

    /// `L[i, j]` (`i > j`; 0 outside the structure), `d_j` for `i = j` (tests).
    #[cfg(test)]
    pub fn entry(&self, lx: &[f64], i: usize, j: usize) -> f64 {
        let s = self.of[j] as usize;
        let (f, k, rows, a, _) = self.node(s);
        match rows.iter().position(|&r| r as usize == i) {
            Some(p) => lx[a + roff(p, k) + j - f],
            None => 0.0,
        }
    }
}

/// `Σ a[t] · b[t]` with four independent accumulators in a fixed order.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let mut ac = a.chunks_exact(4);
    let mut bc = b.chunks_exact(4);
    for (x, y) in (&mut ac).zip(&mut bc) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    for (x, y) in ac.remainder().iter().zip(bc.remainder()) {
        acc[0] += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// [`dot`] of two rows `a` and `b` with the same `w` (each sum exactly as [`dot`]).
#[inline(always)]
fn dot_rows2(a: &[f64], b: &[f64], w: &[f64]) -> [f64; 2] {
    let n = a.len().min(b.len()).min(w.len());
    let (a, b, w) = (&a[..n], &b[..n], &w[..n]);
    let mut x = [0.0f64; 4];
    let mut y = [0.0f64; 4];
    let mut ac = a.chunks_exact(4);
    let mut bc = b.chunks_exact(4);
    let mut wc = w.chunks_exact(4);
    for ((p, q), v) in (&mut ac).zip(&mut bc).zip(&mut wc) {
        x[0] += p[0] * v[0];
        y[0] += q[0] * v[0];
        x[1] += p[1] * v[1];
        y[1] += q[1] * v[1];
        x[2] += p[2] * v[2];
        y[2] += q[2] * v[2];
        x[3] += p[3] * v[3];
        y[3] += q[3] * v[3];
    }
    for ((p, q), v) in ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .zip(wc.remainder())
    {
        x[0] += p * v;
        y[0] += q * v;
    }
    [(x[0] + x[1]) + (x[2] + x[3]), (y[0] + y[1]) + (y[2] + y[3])]
}

/// [`dot`] of `a` with both columns of an interleaved `y` (`y[2t]`, `y[2t + 1]`); per column
/// the same operations in the same order.
#[inline(always)]
fn dot2(a: &[f64], y: &[f64]) -> [f64; 2] {
    let n = a.len().min(y.len() / 2);
    let (a, y) = (&a[..n], &y[..2 * n]);
    let mut a0 = [0.0f64; 4];
    let mut a1 = [0.0f64; 4];
    let mut ac = a.chunks_exact(4);
    let mut yc = y.chunks_exact(8);
    for (x, y) in (&mut ac).zip(&mut yc) {
        a0[0] += x[0] * y[0];
        a1[0] += x[0] * y[1];
        a0[1] += x[1] * y[2];
        a1[1] += x[1] * y[3];
        a0[2] += x[2] * y[4];
        a1[2] += x[2] * y[5];
        a0[3] += x[3] * y[6];
        a1[3] += x[3] * y[7];
    }
    for (x, y) in ac.remainder().iter().zip(yc.remainder().chunks_exact(2)) {
        a0[0] += x * y[0];
        a1[0] += x * y[1];
    }
    [
        (a0[0] + a0[1]) + (a0[2] + a0[3]),
        (a1[0] + a1[1]) + (a1[2] + a1[3]),
    ]
}

/// `dst[cols[q] − f] −= li · W_q` for each `q` (`W_q = wb[q kd..(q + 1) kd]`), four columns
/// at a time; each entry is one sum over `t` in ascending order.
#[inline(always)]
fn update_row(li: &[f64], wb: &[f64], kd: usize, cols: &[u32], f: usize, dst: &mut [f64]) {
    let mut q = 0usize;
    let nc = cols.len();
    while q + 4 <= nc {
        let w4 = &wb[q * kd..(q + 4) * kd];
        let (w0, r) = w4.split_at(kd);
        let (w1, r) = r.split_at(kd);
        let (w2, w3) = r.split_at(kd);
        let mut a = [0.0f64; 4];
        for ((((&l, &x0), &x1), &x2), &x3) in li.iter().zip(w0).zip(w1).zip(w2).zip(w3) {
            a[0] += l * x0;
            a[1] += l * x1;
            a[2] += l * x2;
            a[3] += l * x3;
        }
        let c = &cols[q..q + 4];
        dst[c[0] as usize - f] -= a[0];
        dst[c[1] as usize - f] -= a[1];
        dst[c[2] as usize - f] -= a[2];
        dst[c[3] as usize - f] -= a[3];
        q += 4;
    }
    while q < nc {
        let wq = &wb[q * kd..(q + 1) * kd];
        let mut a = 0.0f64;
        for (&l, &x) in li.iter().zip(wq) {
            a += l * x;
        }
        dst[cols[q] as usize - f] -= a;
        q += 1;
    }
}

/// The update loop of [`factor`] for a descendant of width `K` (rows `c0..` of `pd`,
/// columns `c0..c1`, `W` in `wb`): per entry the same sum as [`update_row`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_k<const K: usize>(
    pd: &[f64],
    wb: &[f64],
    rows_d: &[u32],
    (c0, c1): (usize, usize),
    map: &[u32],
    k: usize,
    f: usize,
    ps: &mut [f64],
) {
    let off = &pd[K * (K + 1) / 2..];
    let nc = c1 - c0;
    let cols = &rows_d[c0..c1];
    for i in c0..rows_d.len() {
        let li = &off[(i - K) * K..(i - K + 1) * K];
        let mut l = [0.0f64; K];
        l.copy_from_slice(li);
        let ri = map[rows_d[i] as usize] as usize;
        let dst = &mut ps[roff(ri, k)..];
        let cend = nc.min(i + 1 - c0);
        for (w, &c) in wb.chunks_exact(K).zip(&cols[..cend]) {
            let mut a = 0.0f64;
            for t in 0..K {
                a += l[t] * w[t];
            }
            dst[c as usize - f] -= a;
        }
    }
}

/// The off-diagonal rows of a factored diagonal block `dg` (packed, pivots on its diagonal)
/// of width `K`: `L[i, j] = (A[i, j] − Σ_{t<j} L[i, t] d_t L[j, t]) / d_j`, row by row with
/// the block in registers (each sum over `t` ascending from 0, as the general loop's).
#[inline(always)]
fn off_rows_k<const K: usize>(dg: &[f64], off: &mut [f64]) {
    let mut w = [[0.0f64; K]; K];
    let mut di = [0.0f64; K];
    for j in 0..K {
        let rj = j * (j + 1) / 2;
        for t in 0..j {
            w[j][t] = dg[rj + t] * dg[t * (t + 1) / 2 + t];
        }
        di[j] = 1.0 / dg[rj + j];
    }
    for row in off.chunks_exact_mut(K) {
        for j in 0..K {
            let mut a = 0.0f64;
            for t in 0..j {
                a += row[t] * w[j][t];
            }
            row[j] = (row[j] - a) * di[j];
        }
    }
}

/// Numeric factorisation `K = L D Lᵀ` into the panels `lx` (`dinv = D⁻¹`).
///
/// Column `k` is primal (sign +1) when `perm[k] < n`, else dual (sign −1); a pivot with
/// `sign · d ≤ eps` becomes `sign · delta`. `w` is float scratch (at least the widest
/// supernode; more lets the updates work on wider blocks). Returns the number of
/// dynamically regularised pivots, or `None` if a pivot is not finite.
#[allow(clippy::too_many_arguments)]
pub(crate) fn factor<X: ldl::Idx>(
    sn: &Sn<'_>,
    scr: &mut Scratch<'_>,
    kx: &[f64],
    lx: &mut [f64],
    dinv: &mut [f64],
    perm: &[X],
    n: usize,
    eps: f64,
    delta: f64,
    w: &mut [f64],
) -> Option<usize> {
    let ns = sn.ns;
    let nl = sn.xp.get(ns).copied().unwrap_or(0) as usize;
    let nl = nl.min(lx.len());
    let lx = &mut lx[..nl];
    lx.fill(0.0);
    for (&p, &v) in sn.kmap.iter().zip(kx) {
        if let Some(d) = lx.get_mut(p as usize) {
            *d = v;
        }
    }
    scr.head[..ns].fill(NONE);
    let mut nreg = 0usize;
    for s in 0..ns {
        let (f, k, rows_s, a, b) = sn.node(s);
        let r = rows_s.len();
        for (i, &g) in rows_s.iter().enumerate() {
            scr.map[g as usize] = i as u32;
        }
        let (done, cur) = lx.split_at_mut(a);
        let ps = &mut cur[..b - a];
        // Updates from every earlier supernode with rows in f..f + k.
        let mut d = scr.head[s];
        while d != NONE {
            let du = d as usize;
            let dn = scr.next[du];
            let (_, kd, rows_d, da, db) = sn.node(du);
            let pd = &done[da..db];
            let rd = rows_d.len();
            let p1 = scr.lpos[du] as usize;
            let mut p2 = p1;
            while p2 < rd && (rows_d[p2] as usize) < f + k {
                p2 += 1;
            }
            // Columns c of the update in chunks whose W = L_d[c, :] D_d fits in w.
            let cw = (w.len() / kd.max(1)).max(1);
            let mut c0 = p1;
            while c0 < p2 {
                let c1 = p2.min(c0 + cw);
                for c in c0..c1 {
                    let lc = &pd[roff(c, kd)..roff(c, kd) + kd];
                    let wc = &mut w[(c - c0) * kd..(c - c0 + 1) * kd];
                    for t in 0..kd {
                        wc[t] = lc[t] * pd[roff(t, kd) + t];
                    }
                }
                let wb = &w[..(c1 - c0) * kd];
                if kd <= SMALL {
                    let (m, c) = (&*scr.map, (c0, c1));
                    match kd {
                        1 => update_k::<1>(pd, wb, rows_d, c, m, k, f, ps),
                        2 => update_k::<2>(pd, wb, rows_d, c, m, k, f, ps),
                        3 => update_k::<3>(pd, wb, rows_d, c, m, k, f, ps),
                        _ => update_k::<4>(pd, wb, rows_d, c, m, k, f, ps),
                    }
                    c0 = c1;
                    continue;
                }
                for i in c0..rd {
                    let ro_d = roff(i, kd);
                    let li = &pd[ro_d..ro_d + kd];
                    let ri = scr.map[rows_d[i] as usize] as usize;
                    let dst = &mut ps[roff(ri, k)..];
                    update_row(li, wb, kd, &rows_d[c0..c1.min(i + 1)], f, dst);
                }
                c0 = c1;
            }
            scr.lpos[du] = p2 as u32;
            if p2 < rd {
                let t = sn.of[rows_d[p2] as usize] as usize;
                scr.next[du] = scr.head[t];
                scr.head[t] = d;
            }
            d = dn;
        }
        // Dense left-looking LDLᵀ of the panel (of the diagonal block only when the
        // supernode is narrow: its off-diagonal rows then take the register kernel below).
        let r_all = r;
        let r = if k <= SMALL { k } else { r };
        for j in 0..k {
            let rj = roff(j, k);
            for t in 0..j {
                w[t] = ps[rj + t] * ps[roff(t, k) + t];
            }
            // Two rows at a time (each row's sum exactly as `dot`: w is loaded once for both).
            let wj = &w[..j];
            let mut i = j;
            while i + 2 <= r {
                let (ra, rb) = (roff(i, k), roff(i + 1, k));
                let (head, tail) = ps.split_at_mut(rb);
                let [va, vb] = dot_rows2(&head[ra..ra + j], &tail[..j], wj);
                head[ra + j] -= va;
                tail[j] -= vb;
                i += 2;
            }
            if i < r {
                let ro = roff(i, k);
                let v = dot(&ps[ro..ro + j], wj);
                ps[ro + j] -= v;
            }
            let mut dk = ps[rj + j];
            let sg = if perm[f + j].at() < n { 1.0 } else { -1.0 };
            if !(dk * sg > eps) {
                if !dk.is_finite() {
                    return None;
                }
                dk = sg * delta;
                nreg += 1;
            }
            ps[rj + j] = dk;
            let di = 1.0 / dk;
            dinv[f + j] = di;
            for i in j + 1..r {
                ps[roff(i, k) + j] *= di;
            }
        }
        if k <= SMALL && r_all > k {
            let (dg, off) = ps.split_at_mut(k * (k + 1) / 2);
            match k {
                1 => off_rows_k::<1>(dg, off),
                2 => off_rows_k::<2>(dg, off),
                3 => off_rows_k::<3>(dg, off),
                _ => off_rows_k::<4>(dg, off),
            }
        }
        let r = r_all;
        if r > k {
            scr.lpos[s] = k as u32;
            let t = sn.of[rows_s[k] as usize] as usize;
            scr.next[s] = scr.head[t];
            scr.head[t] = s as u32;
        }
    }
    Some(nreg)
}

/// Supernodes up to this width take the register kernels of the solves ([`forward_k`],
/// [`backward_k`] and their two-column forms): the `k` solved entries stay in registers.
const SMALL: usize = 4;

/// [`forward`] of one supernode of width `K` with its entries in registers; each sum runs
/// over `t` ascending from 0.
#[inline(always)]
fn forward_k<const K: usize>(ps: &[f64], rows: &[u32], f: usize, x: &mut [f64]) {
    let mut xs = [0.0f64; K];
    xs.copy_from_slice(&x[f..f + K]);
    for i in 1..K {
        let ro = i * (i + 1) / 2;
        let mut a = 0.0f64;
        for t in 0..i {
            a += ps[ro + t] * xs[t];
        }
        xs[i] -= a;
    }
    x[f..f + K].copy_from_slice(&xs);
    let off = &ps[K * (K + 1) / 2..];
    for (row, &g) in off.chunks_exact(K).zip(&rows[K..]) {
        let mut a = 0.0f64;
        for t in 0..K {
            a += row[t] * xs[t];
        }
        x[g as usize] -= a;
    }
}

/// [`forward_k`] for two interleaved columns (per column the same operations).
#[inline(always)]
fn forward2_k<const K: usize>(ps: &[f64], rows: &[u32], f: usize, x: &mut [f64]) {
    let mut xs = [[0.0f64; 2]; K];
    for (v, p) in xs.iter_mut().zip(x[2 * f..2 * (f + K)].chunks_exact(2)) {
        *v = [p[0], p[1]];
    }
    for i in 1..K {
        let ro = i * (i + 1) / 2;
        let mut a = [0.0f64; 2];
        for t in 0..i {
            a[0] += ps[ro + t] * xs[t][0];
            a[1] += ps[ro + t] * xs[t][1];
        }
        xs[i][0] -= a[0];
        xs[i][1] -= a[1];
    }
    for (v, p) in xs.iter().zip(x[2 * f..2 * (f + K)].chunks_exact_mut(2)) {
        p[0] = v[0];
        p[1] = v[1];
    }
    let off = &ps[K * (K + 1) / 2..];
    for (row, &g) in off.chunks_exact(K).zip(&rows[K..]) {
        let mut a = [0.0f64; 2];
        for t in 0..K {
            a[0] += row[t] * xs[t][0];
            a[1] += row[t] * xs[t][1];
        }
        let g = 2 * g as usize;
        let xg = &mut x[g..g + 2];
        xg[0] -= a[0];
        xg[1] -= a[1];
    }
}

/// [`backward`] of one supernode of width `K` (after the `D⁻¹` scaling) with its entries in
/// registers: the same operations in the same order as the general loop.
#[inline(always)]
fn backward_k<const K: usize>(ps: &[f64], rows: &[u32], f: usize, x: &mut [f64]) {
    let mut xs = [0.0f64; K];
    xs.copy_from_slice(&x[f..f + K]);
    let off = &ps[K * (K + 1) / 2..];
    for (row, &g) in off.chunks_exact(K).zip(&rows[K..]) {
        let xi = x[g as usize];
        for t in 0..K {
            xs[t] -= row[t] * xi;
        }
    }
    for i in (1..K).rev() {
        let ro = i * (i + 1) / 2;
        let xi = xs[i];
        for t in 0..i {
            xs[t] -= ps[ro + t] * xi;
        }
    }
    x[f..f + K].copy_from_slice(&xs);
}

/// [`backward_k`] for two interleaved columns.
#[inline(always)]
fn backward2_k<const K: usize>(ps: &[f64], rows: &[u32], f: usize, x: &mut [f64]) {
    let mut xs = [[0.0f64; 2]; K];
    for (v, p) in xs.iter_mut().zip(x[2 * f..2 * (f + K)].chunks_exact(2)) {
        *v = [p[0], p[1]];
    }
    let off = &ps[K * (K + 1) / 2..];
    for (row, &g) in off.chunks_exact(K).zip(&rows[K..]) {
        let g = 2 * g as usize;
        let xi = [x[g], x[g + 1]];
        for t in 0..K {
            xs[t][0] -= row[t] * xi[0];
            xs[t][1] -= row[t] * xi[1];
        }
    }
    for i in (1..K).rev() {
        let ro = i * (i + 1) / 2;
        let xi = xs[i];
        for t in 0..i {
            xs[t][0] -= ps[ro + t] * xi[0];
            xs[t][1] -= ps[ro + t] * xi[1];
        }
    }
    for (v, p) in xs.iter().zip(x[2 * f..2 * (f + K)].chunks_exact_mut(2)) {
        p[0] = v[0];
        p[1] = v[1];
    }
}

/// `x ← L⁻¹ x` (unit lower, permuted order).
fn forward(sn: &Sn<'_>, lx: &[f64], x: &mut [f64]) {
    for s in 0..sn.ns {
        let (f, k, rows, a, b) = sn.node(s);
        let ps = &lx[a..b];
        if k <= SMALL {
            match k {
                1 => forward_k::<1>(ps, rows, f, x),
                2 => forward_k::<2>(ps, rows, f, x),
                3 => forward_k::<3>(ps, rows, f, x),
                _ => forward_k::<4>(ps, rows, f, x),
            }
            continue;
        }
        for i in 1..k {
            let ro = roff(i, k);
            let v = dot(&ps[ro..ro + i], &x[f..f + i]);
            x[f + i] -= v;
        }
        for (i, &g) in rows.iter().enumerate().skip(k) {
            let ro = roff(i, k);
            let v = dot(&ps[ro..ro + k], &x[f..f + k]);
            x[g as usize] -= v;
        }
    }
}

/// `x ← L⁻ᵀ D⁻¹ x`.
fn backward(sn: &Sn<'_>, lx: &[f64], dinv: &[f64], x: &mut [f64]) {
    let dim = dinv.len().min(x.len());
    for (v, d) in x[..dim].iter_mut().zip(&dinv[..dim]) {
        *v *= d;
    }
    for s in (0..sn.ns).rev() {
        let (f, k, rows, a, b) = sn.node(s);
        let ps = &lx[a..b];
        if k <= SMALL {
            match k {
                1 => backward_k::<1>(ps, rows, f, x),
                2 => backward_k::<2>(ps, rows, f, x),
                3 => backward_k::<3>(ps, rows, f, x),
                _ => backward_k::<4>(ps, rows, f, x),
            }
            continue;
        }
        for (i, &g) in rows.iter().enumerate().skip(k) {
            let xi = x[g as usize];
            let ro = roff(i, k);
            for (v, &l) in x[f..f + k].iter_mut().zip(&ps[ro..ro + k]) {
                *v -= l * xi;
            }
        }
        for i in (1..k).rev() {
            let xi = x[f + i];
            let ro = roff(i, k);
            for (v, &l) in x[f..f + i].iter_mut().zip(&ps[ro..ro + i]) {
                *v -= l * xi;
            }
        }
    }
}

/// Solves `L D Lᵀ x = b` in place (permuted order, length `dim`).
pub(crate) fn solve(sn: &Sn<'_>, lx: &[f64], dinv: &[f64], x: &mut [f64]) {
    forward(sn, lx, x);
    backward(sn, lx, dinv, x);
}

/// Solves `L D Lᵀ x = P b` with `(P b)[k] = b[perm[k]]`: `b` in the original order, `x`
/// (length `dim`) in the permuted order.
pub(crate) fn solve_perm<X: ldl::Idx>(
    sn: &Sn<'_>,
    lx: &[f64],
    dinv: &[f64],
    perm: &[X],
    b: &[f64],
    x: &mut [f64],
) {
    for (v, &p) in x.iter_mut().zip(perm) {
        *v = b.get(p.at()).copied().unwrap_or(0.0);
    }
    solve(sn, lx, dinv, x);
}

/// [`forward`] for two interleaved columns.
fn forward2(sn: &Sn<'_>, lx: &[f64], x: &mut [f64]) {
    for s in 0..sn.ns {
        let (f, k, rows, a, b) = sn.node(s);
        let ps = &lx[a..b];
        if k <= SMALL {
            match k {
                1 => forward2_k::<1>(ps, rows, f, x),
                2 => forward2_k::<2>(ps, rows, f, x),
                3 => forward2_k::<3>(ps, rows, f, x),
                _ => forward2_k::<4>(ps, rows, f, x),
            }
            continue;
        }
        for i in 1..k {
            let ro = roff(i, k);
            let v = dot2(&ps[ro..ro + i], &x[2 * f..2 * (f + i)]);
            let xi = &mut x[2 * (f + i)..2 * (f + i) + 2];
            xi[0] -= v[0];
            xi[1] -= v[1];
        }
        for (i, &g) in rows.iter().enumerate().skip(k) {
            let ro = roff(i, k);
            let v = dot2(&ps[ro..ro + k], &x[2 * f..2 * (f + k)]);
            let g = 2 * g as usize;
            let xg = &mut x[g..g + 2];
            xg[0] -= v[0];
            xg[1] -= v[1];
        }
    }
}

/// [`backward`] for two interleaved columns.
fn backward2(sn: &Sn<'_>, lx: &[f64], dinv: &[f64], x: &mut [f64]) {
    let dim = dinv.len().min(x.len() / 2);
    for (v, &d) in x[..2 * dim].chunks_exact_mut(2).zip(&dinv[..dim]) {
        v[0] *= d;
        v[1] *= d;
    }
    for s in (0..sn.ns).rev() {
        let (f, k, rows, a, b) = sn.node(s);
        let ps = &lx[a..b];
        if k <= SMALL {
            match k {
                1 => backward2_k::<1>(ps, rows, f, x),
                2 => backward2_k::<2>(ps, rows, f, x),
                3 => backward2_k::<3>(ps, rows, f, x),
                _ => backward2_k::<4>(ps, rows, f, x),
            }
            continue;
        }
        for (i, &g) in rows.iter().enumerate().skip(k) {
            let g = 2 * g as usize;
            let xg = [x[g], x[g + 1]];
            let ro = roff(i, k);
            for (v, &l) in x[2 * f..2 * (f + k)]
                .chunks_exact_mut(2)
                .zip(&ps[ro..ro + k])
            {
                v[0] -= l * xg[0];
                v[1] -= l * xg[1];
            }
        }
        for i in (1..k).rev() {
            let xi = [x[2 * (f + i)], x[2 * (f + i) + 1]];
            let ro = roff(i, k);
            for (v, &l) in x[2 * f..2 * (f + i)]
                .chunks_exact_mut(2)
                .zip(&ps[ro..ro + i])
            {
                v[0] -= l * xi[0];
                v[1] -= l * xi[1];
            }
        }
    }
}

/// [`solve`] for two interleaved right-hand sides (in place, permuted order), bit-identical
/// per column.
pub(crate) fn solve2(sn: &Sn<'_>, lx: &[f64], dinv: &[f64], x: &mut [f64]) {
    forward2(sn, lx, x);
    backward2(sn, lx, dinv, x);
}

/// Two right-hand sides at once: [`solve_perm`] for `b0` and `b1` into the interleaved `x`
/// (length 2 dim), bit-identical per column.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_perm2<X: ldl::Idx>(
    sn: &Sn<'_>,
    lx: &[f64],
    dinv: &[f64],
    perm: &[X],
    b0: &[f64],
    b1: &[f64],
    x: &mut [f64],
) {
    for (v, &p) in x.chunks_exact_mut(2).zip(perm) {
        let p = p.at();
        v[0] = b0.get(p).copied().unwrap_or(0.0);
        v[1] = b1.get(p).copied().unwrap_or(0.0);
    }
    solve2(sn, lx, dinv, x);
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    extern crate std;
    use super::super::testgen::{random_kkt, uniform};
    use super::*;
    use std::{vec, vec::Vec};

    struct Sym {
        w: Vec<u32>,
        shape: Shape,
        stats: Stats,
    }

    fn build(kp: &[u32], ki: &[u32], relax: Amalgamation) -> Sym {
        let dim = kp.len() - 1;
        let mut w = vec![0u32; 64 * dim + 4 * ki.len() + 64];
        let (shape, stats) = symbolic(dim, kp, ki, &mut w, relax).unwrap();
        // The analysis without the structure gives the same partition.
        let mut a = vec![0u32; 4 * dim + 1];
        let (sa, ta) = analyse(dim, kp, ki, &mut a, relax).unwrap();
        assert_eq!(sa, shape);
        assert_eq!(
            (ta.flops, ta.nnz_exact, ta.max_row),
            (stats.flops, stats.nnz_exact, stats.max_row)
        );
        w.truncate(shape.len());
        Sym { w, shape, stats }
    }

    const RULES: [Amalgamation; 4] = [
        Amalgamation {
            postorder: false,
            merge_width: 0,
            zero_fraction: 0.0,
            min_flop_width: 0.0,
        },
        Amalgamation {
            postorder: false,
            merge_width: 4,
            zero_fraction: 0.1,
            min_flop_width: 0.0,
        },
        Amalgamation {
            postorder: false,
            merge_width: 16,
            zero_fraction: 0.3,
            min_flop_width: 0.0,
        },
        Amalgamation {
            postorder: false,
            merge_width: 1000,
            zero_fraction: 1.0,
            min_flop_width: 0.0,
        },
    ];

    /// `L` and `D` of the supernodal factor equal the scalar row-by-row factor's
    /// (`ldl::factor_in_place`, itself checked against a dense elimination) to rounding, for every
    /// amalgamation rule; entries of the supernodal structure outside `L`'s pattern (the
    /// explicit zeros of amalgamation) are exactly zero.
    #[test]
    fn matches_the_scalar_factor_for_every_amalgamation_rule() {
        let mut rnd = uniform(0x51ed_270b_0a3c_9e11);
        for case in 0..40 {
            let dim = 3 + case % 29;
            let (kp, ki, kx, perm, np) = random_kkt(&mut rnd, dim, 0.15 + 0.1 * (case % 3) as f64);
            // Scalar reference.
            let (mut work, mut parent) = (vec![0u32; dim], vec![0u32; dim]);
            assert!(ldl::etree(dim, &kp, &ki, &mut work, &mut parent));
            let mut lp = vec![0u32; dim + 1];
            let nnzl = ldl::row_counts(dim, &kp, &ki, &parent, &mut work, &mut lp);
            let mut li = vec![0u32; nnzl];
            ldl::row_pattern(dim, &kp, &ki, &parent, &mut work, &lp, &mut li);
            let (mut cp, mut ci) = (vec![0u32; dim + 1], vec![0u32; nnzl]);
            ldl::col_pattern(dim, &lp, &li, &mut cp, &mut ci, &mut work);
            let (mut lx, mut dinv, mut y) = (vec![0.0; nnzl], vec![0.0; dim], vec![0.0; dim]);
            assert!(ldl::scatter_kkt(
                dim, &kp, &ki, &kx, &cp, &ci, &mut lx, &mut dinv
            ));
            let nr = ldl::factor_in_place(
                dim, &lp, &li, &cp, &ci, &mut lx, &mut dinv, &perm, np, 1e-13, 2e-7, &mut y,
                &mut work, None,
            )
            .unwrap();
            let mut dense = vec![vec![0.0; dim]; dim];
            for c in 0..dim {
                for q in cp[c] as usize..cp[c + 1] as usize {
                    dense[ci[q] as usize][c] = lx[q];
                }
            }
            for rule in RULES {
                let mut s = build(&kp, &ki, rule);
                assert_eq!(s.stats.nnz_exact, nnzl);
                let (sn, mut scr) = Sn::split(&mut s.w, &s.shape);
                let (mut sx, mut sd) = (vec![0.0; s.shape.nnz_l], vec![0.0; dim]);
                let mut wf = vec![0.0; 4 * dim];
                let nr2 = factor(
                    &sn, &mut scr, &kx, &mut sx, &mut sd, &perm, np, 1e-13, 2e-7, &mut wf,
                )
                .unwrap();
                assert_eq!(nr, nr2);
                let sn = Sn::view(&s.w, &s.shape);
                for j in 0..dim {
                    let d = 1.0 / dinv[j];
                    assert!(
                        (sn.entry(&sx, j, j) - d).abs() <= 1e-12 * d.abs(),
                        "case {case} d{j}"
                    );
                    assert!((1.0 / sd[j] - d).abs() <= 1e-12 * d.abs());
                    for i in j + 1..dim {
                        let (got, want) = (sn.entry(&sx, i, j), dense[i][j]);
                        if want == 0.0
                            && !li[lp[i] as usize..lp[i + 1] as usize].contains(&(j as u32))
                        {
                            assert_eq!(got, 0.0, "case {case} explicit zero L[{i},{j}]");
                        } else {
                            assert!(
                                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                                "case {case} L[{i},{j}] {got} {want} {rule:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// The supernodal solves solve (`K x = P b`), and the two-column kernels give per column
    /// exactly the single-column results.
    #[test]
    fn solves_solve_and_two_column_solves_are_bit_identical() {
        let mut rnd = uniform(0x2f1b_77c4_9d0e_3a65);
        for case in 0..30 {
            let dim = 4 + case % 31;
            let (kp, ki, kx, perm, np) = random_kkt(&mut rnd, dim, 0.25);
            let rule = RULES[case % 4];
            let mut s = build(&kp, &ki, rule);
            let (mut sx, mut sd) = (vec![0.0; s.shape.nnz_l], vec![0.0; dim]);
            {
                let (sn, mut scr) = Sn::split(&mut s.w, &s.shape);
                let mut wf = vec![0.0; 4 * dim];
                factor(
                    &sn, &mut scr, &kx, &mut sx, &mut sd, &perm, np, 1e-13, 2e-7, &mut wf,
                )
                .unwrap();
            }
            let sn = Sn::view(&s.w, &s.shape);
            let b0: Vec<f64> = (0..dim).map(|_| rnd() - 0.5).collect();
            let b1: Vec<f64> = (0..dim).map(|_| 1e3 * (rnd() - 0.5)).collect();
            let (mut x0, mut x1, mut x2) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; 2 * dim]);
            solve_perm(&sn, &sx, &sd, &perm, &b0, &mut x0);
            solve_perm(&sn, &sx, &sd, &perm, &b1, &mut x1);
            solve_perm2(&sn, &sx, &sd, &perm, &b0, &b1, &mut x2);
            for k in 0..dim {
                assert_eq!(x2[2 * k].to_bits(), x0[k].to_bits(), "case {case}");
                assert_eq!(x2[2 * k + 1].to_bits(), x1[k].to_bits(), "case {case}");
            }
            // K x = P b.
            for (x, b) in [(&x0, &b0), (&x1, &b1)] {
                let mut kx_ = vec![0.0; dim];
                ldl::sym_mul(dim, &kp, &ki, &kx, x, &mut kx_);
                let nb = b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for k in 0..dim {
                    assert!(
                        (kx_[k] - b[perm[k] as usize]).abs() <= 1e-11 * (1.0 + nb),
                        "case {case}"
                    );
                }
            }
            let (mut y0, mut y1) = (x0.clone(), x1.clone());
            solve(&sn, &sx, &sd, &mut y0);
            solve(&sn, &sx, &sd, &mut y1);
            solve2(&sn, &sx, &sd, &mut x2);
            for k in 0..dim {
                assert_eq!(x2[2 * k].to_bits(), y0[k].to_bits(), "case {case}");
                assert_eq!(x2[2 * k + 1].to_bits(), y1[k].to_bits(), "case {case}");
            }
        }
    }

    /// The postorder is a permutation in which every node follows its descendants and each
    /// subtree is a run of consecutive positions.
    #[test]
    fn postorder_keeps_subtrees_contiguous() {
        let mut rnd = uniform(0x7c3d_a5e1_1b2f_4089);
        for case in 0..30 {
            let dim = 1 + case * 3;
            // A random forest: parent of j is some node > j, or none.
            let parent: Vec<u32> = (0..dim)
                .map(|j| {
                    if j + 1 == dim || rnd() < 0.15 {
                        NONE
                    } else {
                        (j + 1 + (rnd() * (dim - j - 1) as f64) as usize % (dim - j - 1)) as u32
                    }
                })
                .collect();
            let (mut h, mut nx, mut st, mut post) =
                (vec![0; dim], vec![0; dim], vec![0; dim], vec![NONE; dim]);
            postorder(dim, &parent, &mut h, &mut nx, &mut st, &mut post);
            let mut pos = vec![NONE; dim];
            for (k, &v) in post.iter().enumerate() {
                assert_eq!(pos[v as usize], NONE, "case {case}: not a permutation");
                pos[v as usize] = k as u32;
            }
            // Subtree sizes; a node's subtree occupies the positions just before it.
            let mut size = vec![1usize; dim];
            for j in 0..dim {
                if parent[j] != NONE {
                    let p = parent[j] as usize;
                    size[p] += size[j];
                }
            }
            for j in 0..dim {
                let mut a = j;
                while parent[a] != NONE {
                    let p = parent[a] as usize;
                    assert!(pos[j] < pos[p], "case {case}");
                    assert!(
                        pos[j] as usize + size[p] > pos[p] as usize,
                        "case {case}: subtree split"
                    );
                    a = p;
                }
            }
        }
    }
}
