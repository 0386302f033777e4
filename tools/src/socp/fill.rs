//! Fill of the KKT factorisation under a given ordering, and AMD as the reference ordering.
//!
//! The embedded solver orders its KKT matrix with its own exact minimum degree
//! (`fsw::solver::ipm`, `order.rs`); Clarabel orders its matrix with AMD (the `amd` crate, a
//! port of SuiteSparse's). This module builds the same upper-triangle pattern the embedded
//! solver factors (`P`'s upper triangle with the primal diagonal, `Aᵀ` in the constraint
//! columns with their diagonal, and each second-order cone's block dense), orders it with
//! AMD, and counts what the factor `L` of an ordering stores and costs, so the two orderings
//! can be compared on the same problem (`tests/socp_guidance.rs`,
//! `examples/ordering_compare.rs`).

use fsw::solver::{Cone, ConicProblem};

/// Strict upper triangle of the KKT pattern, one list of row indices per column
/// (dimension `n + m`; columns `0..n` are the variables, `n..n + m` the constraint rows in
/// cone order).
pub fn kkt_upper_pattern(p: &ConicProblem<'_>) -> Vec<Vec<usize>> {
    let (n, m) = (p.n(), p.m());
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n + m];
    if let Some(q) = &p.p {
        for (j, col) in cols.iter_mut().enumerate().take(n) {
            col.extend(
                q.rowval[q.colptr[j]..q.colptr[j + 1]]
                    .iter()
                    .filter(|&&i| i < j),
            );
        }
    }
    for j in 0..n {
        for &i in &p.a.rowval[p.a.colptr[j]..p.a.colptr[j + 1]] {
            cols[n + i].push(j);
        }
    }
    let mut r0 = n;
    for c in p.cones {
        let d = c.dim();
        if let Cone::SecondOrder(_) = c {
            for jj in 1..d {
                cols[r0 + jj].extend(r0..r0 + jj);
            }
        }
        r0 += d;
    }
    for c in &mut cols {
        c.sort_unstable();
        c.dedup();
    }
    cols
}

/// AMD ordering of the pattern (`perm[k]` = the original index eliminated k-th), with or
/// without aggressive absorption (Clarabel uses AMD's defaults: aggressive).
pub fn amd_order(cols: &[Vec<usize>], aggressive: bool) -> anyhow::Result<Vec<usize>> {
    let dim = cols.len();
    // AMD takes both triangles (the diagonal is ignored).
    let mut full: Vec<Vec<usize>> = vec![Vec::new(); dim];
    for (j, col) in cols.iter().enumerate() {
        for &i in col {
            full[j].push(i);
            full[i].push(j);
        }
    }
    let mut ap = vec![0i64];
    let mut ai = Vec::new();
    for c in &mut full {
        c.sort_unstable();
        ai.extend(c.iter().map(|&i| i as i64));
        ap.push(ai.len() as i64);
    }
    let control = amd::Control {
        aggressive,
        ..amd::Control::default()
    };
    let (perm, _, _) = amd::order::<i64>(dim as i64, &ap, &ai, &control)
        .map_err(|s| anyhow::anyhow!("AMD failed: {s:?}"))?;
    Ok(perm.iter().map(|&q| q as usize).collect())
}

/// What the factor `L` of one ordering stores and costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fill {
    /// Structural entries of `L` below the diagonal.
    pub nnz_l: usize,
    /// Multiply-adds of one up-looking factorisation, `Σ_k Σ_{c ∈ row k} (|row c| + 1)`
    /// (the definition of the embedded solver's `Requirement::factor_flops`).
    pub flops: usize,
}

/// The fill of the pattern `cols` (from [`kkt_upper_pattern`]) eliminated in the order
/// `perm`, from the elimination tree and the row patterns of `L`.
pub fn fill(cols: &[Vec<usize>], perm: &[usize]) -> Fill {
    let dim = cols.len();
    let mut pinv = vec![0; dim];
    for (k, &p) in perm.iter().enumerate() {
        pinv[p] = k;
    }
    let mut up = vec![Vec::new(); dim];
    for (j, col) in cols.iter().enumerate() {
        for &i in col {
            let (a, b) = (pinv[i], pinv[j]);
            up[a.max(b)].push(a.min(b));
        }
    }
    // Elimination tree (with path compression through `anc`).
    const NONE: usize = usize::MAX;
    let (mut parent, mut anc) = (vec![NONE; dim], vec![NONE; dim]);
    for (k, col) in up.iter().enumerate() {
        for &i0 in col {
            let mut i = i0;
            while i != NONE && i < k {
                let next = anc[i];
                anc[i] = k;
                if next == NONE {
                    parent[i] = k;
                }
                i = next;
            }
        }
    }
    // Row k of L: the nodes on the tree paths from the entries of column k up to k.
    let mut mark = vec![NONE; dim];
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); dim];
    for (k, col) in up.iter().enumerate() {
        mark[k] = k;
        for &i0 in col {
            let mut i = i0;
            while mark[i] != k {
                rows[k].push(i);
                mark[i] = k;
                i = parent[i];
            }
        }
    }
    Fill {
        nnz_l: rows.iter().map(Vec::len).sum(),
        flops: rows
            .iter()
            .map(|r| r.iter().map(|&c| rows[c].len() + 1).sum::<usize>())
            .sum(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// An arrow: node 0 coupled to every other node.
    fn arrow(dim: usize) -> Vec<Vec<usize>> {
        (0..dim)
            .map(|j| if j > 0 { vec![0] } else { vec![] })
            .collect()
    }

    #[test]
    fn arrow_fills_completely_hub_first_and_not_at_all_hub_last() {
        let cols = arrow(5);
        // Hub first: L is a full lower triangle, 4·3/2 = 6 entries below the diagonal
        // beyond the 4 of the arrow, 10 in all; row k holds every column before it.
        let hub_first = fill(&cols, &[0, 1, 2, 3, 4]);
        assert_eq!(hub_first.nnz_l, 10);
        // Rows have 0, 1, 2, 3, 4 entries: Σ_k Σ_{c<k} (c + 1) = 0 + 1 + 3 + 6 + 10 = 20.
        assert_eq!(hub_first.flops, 20);
        // Hub last: only the arrow's 4 entries, each on a leaf row of length 0.
        let hub_last = fill(&cols, &[1, 2, 3, 4, 0]);
        assert_eq!(hub_last, Fill { nnz_l: 4, flops: 4 });
        // AMD finds the no-fill order.
        assert_eq!(fill(&cols, &amd_order(&cols, true).unwrap()).nnz_l, 4);
    }

    #[test]
    fn a_cone_block_is_dense_in_the_pattern() {
        // One variable in a 3-dimensional cone: rows 1..3 couple to x and to each other.
        let (colptr, rowval, nzval) = ([0usize, 3], [0usize, 1, 2], [1.0, 1.0, 1.0]);
        let a = fsw::solver::CscMatrix {
            m: 3,
            n: 1,
            colptr: &colptr,
            rowval: &rowval,
            nzval: &nzval,
        };
        let p = ConicProblem {
            p: None,
            c: &[1.0],
            a,
            b: &[0.0; 3],
            cones: &[Cone::SecondOrder(3)],
        };
        let cols = kkt_upper_pattern(&p);
        assert_eq!(cols, vec![vec![], vec![0], vec![0, 1], vec![0, 1, 2]]);
    }
}
