//! The problem description shared by every conic backend.

use core::fmt;

/// One cone of `K`, in row order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cone {
    /// `n` equality rows: `s = 0`.
    Zero(usize),
    /// `n` inequality rows: `s ≥ 0`.
    Nonnegative(usize),
    /// A second-order cone of dimension `n ≥ 2`: `s₀ ≥ ‖s₁..‖₂` (first entry is `t`).
    SecondOrder(usize),
}

impl Cone {
    /// Number of rows of `A` this cone covers.
    pub const fn dim(self) -> usize {
        match self {
            Cone::Zero(n) | Cone::Nonnegative(n) | Cone::SecondOrder(n) => n,
        }
    }
}

/// A sparse matrix in compressed sparse column form (Clarabel's layout).
///
/// Column `j` holds entries `colptr[j]..colptr[j + 1]` of `rowval` and `nzval`; row indices
/// within a column are strictly increasing. Explicit zeros are allowed and kept: they hold
/// places in a sparsity pattern that is fixed across SCvx iterations.
#[derive(Clone, Copy, Debug)]
pub struct CscMatrix<'a> {
    /// Number of rows.
    pub m: usize,
    /// Number of columns.
    pub n: usize,
    /// Column pointers, length `n + 1`, starting at 0, non-decreasing.
    pub colptr: &'a [usize],
    /// Row index of each stored entry.
    pub rowval: &'a [usize],
    /// Value of each stored entry.
    pub nzval: &'a [f64],
}

impl CscMatrix<'_> {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.colptr.last().copied().unwrap_or(0)
    }

    /// Checks the structure; `upper_triangular` additionally requires `row ≤ col`.
    pub fn validate(&self, which: Matrix, upper_triangular: bool) -> Result<(), ProblemError> {
        if self.colptr.len() != self.n + 1 || self.colptr.first() != Some(&0) {
            return Err(ProblemError::BadColumnPointers(which));
        }
        let nnz = self.nnz();
        if self.rowval.len() != nnz || self.nzval.len() != nnz {
            return Err(ProblemError::BadColumnPointers(which));
        }
        for col in 0..self.n {
            let (start, end) = (self.colptr[col], self.colptr[col + 1]);
            if end < start || end > nnz {
                return Err(ProblemError::BadColumnPointers(which));
            }
            let mut prev: Option<usize> = None;
            for k in start..end {
                let row = self.rowval[k];
                if row >= self.m || prev.is_some_and(|p| row <= p) {
                    return Err(ProblemError::BadRowIndex { which, col });
                }
                if upper_triangular && row > col {
                    return Err(ProblemError::NotUpperTriangular);
                }
                if !self.nzval[k].is_finite() {
                    return Err(ProblemError::NonFinite(which));
                }
                prev = Some(row);
            }
        }
        Ok(())
    }
}

/// Names a piece of problem data in a [`ProblemError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Matrix {
    /// The quadratic cost `P`.
    P,
    /// The constraint matrix `A`.
    A,
    /// The linear cost `c`.
    C,
    /// The right-hand side `b`.
    B,
}

/// `min ½xᵀPx + cᵀx  s.t.  Ax + s = b, s ∈ K`.
#[derive(Clone, Copy, Debug)]
pub struct ConicProblem<'a> {
    /// Upper triangle of the quadratic cost, `n × n`, or `None` for a linear objective.
    pub p: Option<CscMatrix<'a>>,
    /// Linear cost, length `n`.
    pub c: &'a [f64],
    /// Constraint matrix, `m × n`.
    pub a: CscMatrix<'a>,
    /// Right-hand side, length `m`.
    pub b: &'a [f64],
    /// Cones in row order; their dimensions add up to `m`.
    pub cones: &'a [Cone],
}

impl ConicProblem<'_> {
    /// Number of variables.
    pub fn n(&self) -> usize {
        self.a.n
    }

    /// Number of constraint rows.
    pub fn m(&self) -> usize {
        self.a.m
    }

    /// Checks dimensions, CSC structure, cone sizes and finiteness of all data.
    pub fn validate(&self) -> Result<(), ProblemError> {
        let (m, n) = (self.a.m, self.a.n);
        if self.c.len() != n {
            return Err(ProblemError::DimensionMismatch(Matrix::C));
        }
        if self.b.len() != m {
            return Err(ProblemError::DimensionMismatch(Matrix::B));
        }
        self.a.validate(Matrix::A, false)?;
        if let Some(p) = &self.p {
            if p.m != n || p.n != n {
                return Err(ProblemError::DimensionMismatch(Matrix::P));
            }
            p.validate(Matrix::P, true)?;
        }
        if self.c.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::NonFinite(Matrix::C));
        }
        if self.b.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::NonFinite(Matrix::B));
        }
        let mut rows = 0usize;
        for (index, cone) in self.cones.iter().enumerate() {
            let ok = match *cone {
                Cone::Zero(d) | Cone::Nonnegative(d) => d >= 1,
                Cone::SecondOrder(d) => d >= 2,
            };
            if !ok {
                return Err(ProblemError::BadCone { index });
            }
            rows = rows.saturating_add(cone.dim());
        }
        if rows != m {
            return Err(ProblemError::ConeRowsMismatch { cone_rows: rows, m });
        }
        Ok(())
    }
}

/// Why a problem description was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemError {
    /// A vector or matrix does not have the problem's dimensions.
    DimensionMismatch(Matrix),
    /// Column pointers are not a valid CSC structure.
    BadColumnPointers(Matrix),
    /// A row index is out of range or not strictly increasing within column `col`.
    BadRowIndex {
        /// Which matrix.
        which: Matrix,
        /// Column where the fault was found.
        col: usize,
    },
    /// `P` has an entry below the diagonal.
    NotUpperTriangular,
    /// NaN or infinite data.
    NonFinite(Matrix),
    /// Cone number `index` has an invalid size (zero, or a second-order cone below 2).
    BadCone {
        /// Position in the cone list.
        index: usize,
    },
    /// The cone dimensions do not add up to the number of rows.
    ConeRowsMismatch {
        /// Sum of the cone dimensions.
        cone_rows: usize,
        /// Rows of `A`.
        m: usize,
    },
    /// The output slices passed to the solver have the wrong length.
    OutputLength,
    /// The problem is larger than the backend's fixed workspace.
    WorkspaceTooSmall {
        /// Bytes (or entries, backend-defined) the problem needs.
        needed: usize,
        /// What the workspace holds.
        available: usize,
    },
    /// The backend cannot index a KKT system this large (the embedded solver stores its
    /// row indices and ordering in 16 bits: `n + m` at most
    /// [`crate::solver::ipm::MAX_SIZE`]).
    TooLarge {
        /// `n + m` of the problem.
        dim: usize,
        /// The largest `n + m` the backend takes.
        max: usize,
    },
    /// The backend refused the data for a reason of its own.
    Backend,
}

impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProblemError::DimensionMismatch(w) => write!(f, "{w:?} has the wrong dimensions"),
            ProblemError::BadColumnPointers(w) => write!(f, "{w:?} has invalid column pointers"),
            ProblemError::BadRowIndex { which, col } => {
                write!(
                    f,
                    "{which:?} column {col}: row index out of range or not increasing"
                )
            }
            ProblemError::NotUpperTriangular => write!(f, "P has entries below the diagonal"),
            ProblemError::NonFinite(w) => write!(f, "{w:?} contains NaN or infinity"),
            ProblemError::BadCone { index } => write!(f, "cone {index} has an invalid size"),
            ProblemError::ConeRowsMismatch { cone_rows, m } => {
                write!(f, "cones cover {cone_rows} rows but A has {m}")
            }
            ProblemError::OutputLength => write!(f, "solution buffers have the wrong length"),
            ProblemError::WorkspaceTooSmall { needed, available } => {
                write!(
                    f,
                    "problem needs {needed} workspace units, {available} available"
                )
            }
            ProblemError::TooLarge { dim, max } => {
                write!(f, "n + m = {dim}: the backend takes at most {max}")
            }
            ProblemError::Backend => write!(f, "the backend refused the problem data"),
        }
    }
}

impl core::error::Error for ProblemError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_inconsistent_cones_and_nan() {
        let colptr = [0usize, 1, 2];
        let rowval = [0usize, 1];
        let nzval = [1.0, 1.0];
        let a = CscMatrix {
            m: 2,
            n: 2,
            colptr: &colptr,
            rowval: &rowval,
            nzval: &nzval,
        };
        let c = [1.0, 1.0];
        let b = [1.0, 1.0];
        let good = ConicProblem {
            p: None,
            c: &c,
            a,
            b: &b,
            cones: &[Cone::Nonnegative(2)],
        };
        assert_eq!(good.validate(), Ok(()));
        let bad_rows = ConicProblem {
            cones: &[Cone::Nonnegative(1)],
            ..good
        };
        assert_eq!(
            bad_rows.validate(),
            Err(ProblemError::ConeRowsMismatch { cone_rows: 1, m: 2 })
        );
        let bad_soc = ConicProblem {
            cones: &[Cone::SecondOrder(1), Cone::Zero(1)],
            ..good
        };
        assert_eq!(bad_soc.validate(), Err(ProblemError::BadCone { index: 0 }));
        let nan_b = [f64::NAN, 1.0];
        let bad_b = ConicProblem { b: &nan_b, ..good };
        assert_eq!(bad_b.validate(), Err(ProblemError::NonFinite(Matrix::B)));
        let bad_row = [1usize, 5];
        let bad_a = CscMatrix {
            rowval: &bad_row,
            ..a
        };
        let bad = ConicProblem { a: bad_a, ..good };
        assert_eq!(
            bad.validate(),
            Err(ProblemError::BadRowIndex {
                which: Matrix::A,
                col: 1
            })
        );
    }
}
