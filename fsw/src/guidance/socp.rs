//! Fixed-capacity storage of one SCvx subproblem in the conic standard form, with a sparsity
//! pattern built once per guidance call and values rewritten in place every iteration.
//!
//! Assembly code emits entries row by row (rows in cone order) through an [`Emitter`]. The
//! first pass records the pattern (row, column) of every entry and builds the CSC structure
//! with a stable counting sort by column; later passes must emit exactly the same sequence and
//! only write values, so the pattern, explicit zeros included, is identical across iterations
//! (what a parametric-update backend needs).

use crate::solver::{Cone, ConicProblem, CscMatrix};
use crate::traj::MAX_NODES;

/// Variables of a problem with `k` nodes: `x_k, u_k` (10 per node), `nu, mu` (14 per
/// interval) and `sigma`.
pub const fn vars(k: usize) -> usize {
    10 * k + 14 * (k - 1) + 1
}

/// Constraint rows of a problem with `k` nodes and every optional constraint enabled.
pub const fn rows(k: usize) -> usize {
    let zero = 7 + 7 * (k - 1) + 6 + 2;
    let nonneg = 2 * k + 14 * (k - 1) + 4;
    let soc =
        4 * k + 4 * k + 3 * (k - 1) + 4 * (k - 1) + 4 * (k - 1) + 11 * k + 4 * k + 3 * (k - 1);
    zero + nonneg + soc
}

/// Stored entries of `A` for `k` nodes and every optional constraint enabled.
pub const fn nonzeros(k: usize) -> usize {
    let zero = 7 + 112 * (k - 1) + 6 + 2;
    let nonneg = k + 3 * k + 28 * (k - 1) + 4;
    let soc =
        3 * k + 4 * k + 3 * (k - 1) + 7 * (k - 1) + 7 * (k - 1) + 10 * k + 6 * k + 3 * (k - 1);
    zero + nonneg + soc
}

/// Cones for `k` nodes and every optional constraint enabled.
pub const fn cones(k: usize) -> usize {
    2 + 3 * k + 3 * (k - 1) + k + (k - 1)
}

/// Capacity: variables.
pub const MAX_VARS: usize = vars(MAX_NODES);
/// Capacity: rows.
pub const MAX_ROWS: usize = rows(MAX_NODES);
/// Capacity: nonzeros.
pub const MAX_NNZ: usize = nonzeros(MAX_NODES);
/// Capacity: cones.
pub const MAX_CONES: usize = cones(MAX_NODES);

const _: () = assert!(MAX_NNZ < u32::MAX as usize);
const _: () = assert!(MAX_ROWS < u32::MAX as usize);

/// The subproblem data.
pub struct Socp {
    /// Variables.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Stored entries.
    pub nnz: usize,
    colptr: [usize; MAX_VARS + 1],
    rowval: [usize; MAX_NNZ],
    nzval: [f64; MAX_NNZ],
    trip_row: [u32; MAX_NNZ],
    trip_col: [u32; MAX_NNZ],
    trip_pos: [u32; MAX_NNZ],
    work: [usize; MAX_VARS],
    /// Right-hand side.
    pub b: [f64; MAX_ROWS],
    /// Linear cost.
    pub c: [f64; MAX_VARS],
    cone_list: [Cone; MAX_CONES],
    ncones: usize,
    p_colptr: [usize; MAX_VARS + 1],
    p_rowval: [usize; MAX_VARS],
    /// Diagonal quadratic cost: `P[j][j] = p_diag[j]` for the variables marked by
    /// [`Socp::set_p_pattern`] (explicit zeros kept).
    p_nzval: [f64; MAX_VARS],
    p_nnz: usize,
}

impl Socp {
    /// Empty storage.
    pub const fn new() -> Self {
        Self {
            n: 0,
            m: 0,
            nnz: 0,
            colptr: [0; MAX_VARS + 1],
            rowval: [0; MAX_NNZ],
            nzval: [0.0; MAX_NNZ],
            trip_row: [0; MAX_NNZ],
            trip_col: [0; MAX_NNZ],
            trip_pos: [0; MAX_NNZ],
            work: [0; MAX_VARS],
            b: [0.0; MAX_ROWS],
            c: [0.0; MAX_VARS],
            cone_list: [Cone::Zero(1); MAX_CONES],
            ncones: 0,
            p_colptr: [0; MAX_VARS + 1],
            p_rowval: [0; MAX_VARS],
            p_nzval: [0.0; MAX_VARS],
            p_nnz: 0,
        }
    }

    /// Starts a pattern pass for `n` variables (clears the cone list and the cost).
    pub fn begin_pattern(&mut self, n: usize) -> Emitter<'_> {
        self.n = n.min(MAX_VARS);
        self.ncones = 0;
        self.c = [0.0; MAX_VARS];
        let ok = n <= MAX_VARS;
        Emitter {
            p: self,
            pattern: true,
            row: 0,
            t: 0,
            ok,
        }
    }

    /// Starts a value pass over the recorded pattern.
    pub fn begin_values(&mut self) -> Emitter<'_> {
        Emitter {
            p: self,
            pattern: false,
            row: 0,
            t: 0,
            ok: true,
        }
    }

    /// Appends a cone; `false` when the list is full.
    pub fn push_cone(&mut self, cone: Cone) -> bool {
        match self.cone_list.get_mut(self.ncones) {
            Some(slot) => {
                *slot = cone;
                self.ncones += 1;
                true
            }
            None => false,
        }
    }

    /// Builds the CSC structure from the recorded triplets.
    fn finish_pattern(&mut self, rows: usize, entries: usize) -> bool {
        if rows > MAX_ROWS || entries > MAX_NNZ || self.n > MAX_VARS {
            return false;
        }
        self.m = rows;
        self.nnz = entries;
        let n = self.n;
        self.work[..n].fill(0);
        for t in 0..entries {
            let col = self.trip_col[t] as usize;
            match self.work.get_mut(col) {
                Some(w) if col < n => *w += 1,
                _ => return false,
            }
        }
        self.colptr[0] = 0;
        for j in 0..n {
            self.colptr[j + 1] = self.colptr[j] + self.work[j];
            self.work[j] = self.colptr[j];
        }
        for t in 0..entries {
            let col = self.trip_col[t] as usize;
            let pos = self.work[col];
            self.work[col] += 1;
            self.trip_pos[t] = pos as u32;
            self.rowval[pos] = self.trip_row[t] as usize;
        }
        true
    }

    /// The problem as the solver trait sees it.
    pub fn problem(&self) -> ConicProblem<'_> {
        let (n, m, nnz) = (self.n, self.m, self.nnz);
        let p = if self.p_nnz > 0 {
            Some(CscMatrix {
                m: n,
                n,
                colptr: &self.p_colptr[..n + 1],
                rowval: &self.p_rowval[..self.p_nnz],
                nzval: &self.p_nzval[..self.p_nnz],
            })
        } else {
            None
        };
        ConicProblem {
            p,
            c: &self.c[..n],
            a: CscMatrix {
                m,
                n,
                colptr: &self.colptr[..n + 1],
                rowval: &self.rowval[..nnz],
                nzval: &self.nzval[..nnz],
            },
            b: &self.b[..m],
            cones: &self.cone_list[..self.ncones],
        }
    }

    /// Declares which variables carry a diagonal quadratic cost (`P` pattern); call after
    /// the pattern pass. An empty selection means a linear objective.
    pub fn set_p_pattern(&mut self, has_quadratic: impl Fn(usize) -> bool) {
        let mut nnz = 0;
        self.p_colptr[0] = 0;
        for j in 0..self.n {
            if has_quadratic(j) {
                self.p_rowval[nnz] = j;
                self.p_nzval[nnz] = 0.0;
                nnz += 1;
            }
            self.p_colptr[j + 1] = nnz;
        }
        self.p_nnz = nnz;
    }

    /// Sets every diagonal entry of `P` to `value`.
    pub fn set_p_values(&mut self, value: f64) {
        self.p_nzval[..self.p_nnz].fill(value);
    }

    /// Cones recorded.
    pub fn cone_count(&self) -> usize {
        self.ncones
    }
}

impl Default for Socp {
    fn default() -> Self {
        Self::new()
    }
}

/// Writes entries of `A` and `b` row by row (see the module documentation).
pub struct Emitter<'a> {
    p: &'a mut Socp,
    pattern: bool,
    row: usize,
    t: usize,
    ok: bool,
}

impl Emitter<'_> {
    /// Entry `(current row, col) = val`.
    pub fn e(&mut self, col: usize, val: f64) {
        if !self.ok || self.t >= MAX_NNZ || col >= self.p.n {
            self.ok = false;
            return;
        }
        let t = self.t;
        if self.pattern {
            self.p.trip_row[t] = self.row as u32;
            self.p.trip_col[t] = col as u32;
        } else {
            let same = t < self.p.nnz
                && self.p.trip_row[t] as usize == self.row
                && self.p.trip_col[t] as usize == col;
            if !same {
                self.ok = false;
                return;
            }
            match self.p.nzval.get_mut(self.p.trip_pos[t] as usize) {
                Some(slot) => *slot = val,
                None => {
                    self.ok = false;
                    return;
                }
            }
        }
        self.t += 1;
    }

    /// Ends the current row with right-hand side `b`.
    pub fn end_row(&mut self, b: f64) {
        match self.p.b.get_mut(self.row) {
            Some(slot) if self.ok => {
                *slot = b;
                self.row += 1;
            }
            _ => self.ok = false,
        }
    }

    /// Sets the cost of variable `col` (pattern pass only; the cost is fixed per call).
    pub fn cost(&mut self, col: usize, val: f64) {
        match self.p.c.get_mut(col) {
            Some(slot) if col < self.p.n => *slot = val,
            _ => self.ok = false,
        }
    }

    /// Appends a cone (pattern pass only).
    pub fn cone(&mut self, cone: Cone) {
        if self.pattern && !self.p.push_cone(cone) {
            self.ok = false;
        }
    }

    /// Current row index.
    pub fn row(&self) -> usize {
        self.row
    }

    /// Closes the pass; `false` if anything overflowed or the value pass deviated from the
    /// pattern.
    pub fn finish(self) -> bool {
        if !self.ok {
            return false;
        }
        let (rows, entries) = (self.row, self.t);
        if self.pattern {
            self.p.finish_pattern(rows, entries)
        } else {
            rows == self.p.m && entries == self.p.nnz
        }
    }
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::approx_constant,
    clippy::field_reassign_with_default
)]
mod tests {
    use super::*;
    use std::boxed::Box;

    #[test]
    fn pattern_then_values_builds_sorted_csc() {
        let mut p = Box::new(Socp::new());
        let emit = |em: &mut Emitter<'_>, v: f64| {
            em.e(2, 1.0 * v);
            em.e(0, 2.0 * v);
            em.end_row(5.0);
            em.e(1, 0.0);
            em.end_row(6.0);
            em.e(0, 3.0 * v);
            em.e(2, 4.0 * v);
            em.end_row(7.0);
        };
        let mut em = p.begin_pattern(3);
        emit(&mut em, 1.0);
        em.cone(Cone::Nonnegative(3));
        assert!(em.finish());
        let mut em = p.begin_values();
        emit(&mut em, 10.0);
        assert!(em.finish());
        let prob = p.problem();
        assert_eq!(prob.validate(), Ok(()));
        assert_eq!(prob.a.colptr, &[0, 2, 3, 5]);
        assert_eq!(prob.a.rowval, &[0, 2, 1, 0, 2]);
        assert_eq!(prob.a.nzval, &[20.0, 30.0, 0.0, 10.0, 40.0]);
        assert_eq!(prob.b, &[5.0, 6.0, 7.0]);
        // A value pass that deviates from the pattern is refused.
        let mut em = p.begin_values();
        em.e(1, 1.0);
        assert!(!em.finish());
    }
}
