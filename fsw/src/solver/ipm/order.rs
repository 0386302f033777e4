//! Fill-reducing ordering: exact minimum degree on the elimination graph.
//!
//! The graph is kept as one adjacency list per live node in a caller-provided pool of
//! `u32`s (blocks `[header, capacity, entries…]`). Eliminating node `p` turns its neighbours
//! into a clique; lists that outgrow their block move to the end of the pool, and the pool is
//! compacted when full. Ties go to the highest index, so the ordering is deterministic.
//! (Issue 9 part 10: on the guidance KKT systems the highest index gives 5 % fewer entries
//! in `L` and 16 % fewer multiply-adds than the lowest, and a factorisation that stays
//! accurate to the end where the lowest index left 21 large-K SOCPs `AlmostSolved`;
//! `docs/solver.md`, "Robustness at large K".)
//! The node of minimum degree is found from the minima of blocks of 64 consecutive nodes;
//! only blocks whose degrees changed are rescanned, so the selection costs
//! O(dim/64 + changed blocks · 64) per step instead of O(dim) and picks the same node.
//! The clique updates cost O(Σ deg²) over the elimination, which for the KKT systems of
//! guidance (a few thousand rows, degrees of tens) is a few milliseconds, paid once at setup.

#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

const LIVE: u32 = 0x8000_0000;
const DEAD: u32 = 0x4000_0000;

/// Why the ordering failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OrderError {
    /// The pool is too small; at least this many `u32` are needed.
    PoolTooSmall(usize),
}

/// Computes a minimum-degree permutation of the symmetric pattern given by its upper
/// triangle in CSC (`colptr`, `rowidx`, dimension `dim`; diagonal entries are ignored).
///
/// `perm[k]` receives the original index eliminated k-th. `work` needs `4·dim + blocks(dim)`
/// entries plus the adjacency pool (at least `2·nnz + 2·dim`; more avoids compactions and absorbs fill).
/// Returns the number of `work` entries used at the peak (a pool of that size suffices).
pub(crate) fn min_degree<X: super::ldl::Idx>(
    dim: usize,
    colptr: &[u32],
    rowidx: &[u32],
    perm: &mut [X],
    work: &mut [u32],
) -> Result<usize, OrderError> {
    if dim == 0 {
        return Ok(0);
    }
    let nnz = colptr[dim] as usize;
    let nblk = blocks(dim);
    let fixed = 4 * dim + nblk;
    let min_pool = 2 * nnz + 2 * dim + fixed;
    if work.len() < min_pool {
        return Err(OrderError::PoolTooSmall(min_pool));
    }
    let (head, rest) = work.split_at_mut(dim);
    let (len, rest) = rest.split_at_mut(dim);
    let (mark, rest) = rest.split_at_mut(dim);
    let (scratch, rest) = rest.split_at_mut(dim);
    // Minimum-degree node of each block of `BLOCK` consecutive nodes (`DIRTY` when it must
    // be recomputed), so the selection scans block minima instead of every node.
    let (blkmin, pool) = rest.split_at_mut(nblk);
    blkmin.fill(DIRTY);

    // Degrees (off-diagonal, both directions).
    len.fill(0);
    for j in 0..dim {
        for &i in &rowidx[colptr[j] as usize..colptr[j + 1] as usize] {
            let i = i as usize;
            if i != j {
                len[i] += 1;
                len[j] += 1;
            }
        }
    }
    // Lay out blocks: [LIVE|node, cap, entries...].
    let mut end = 0usize;
    for v in 0..dim {
        pool[end] = LIVE | v as u32;
        pool[end + 1] = len[v];
        head[v] = (end + 2) as u32;
        end += 2 + len[v] as usize;
        len[v] = 0;
    }
    for j in 0..dim {
        for &i in &rowidx[colptr[j] as usize..colptr[j + 1] as usize] {
            let i = i as usize;
            if i != j {
                pool[head[i] as usize + len[i] as usize] = j as u32;
                len[i] += 1;
                pool[head[j] as usize + len[j] as usize] = i as u32;
                len[j] += 1;
            }
        }
    }
    // Duplicate entries (i, j) and (j, i) both in the upper pattern cannot happen (CSC upper),
    // but a list may still hold duplicates if the input did; dedupe each list once.
    mark.fill(u32::MAX);
    for v in 0..dim {
        let h = head[v] as usize;
        let mut k = 0;
        for t in 0..len[v] as usize {
            let u = pool[h + t];
            if mark[u as usize] != v as u32 {
                mark[u as usize] = v as u32;
                pool[h + k] = u;
                k += 1;
            }
        }
        len[v] = k as u32;
    }
    mark.fill(u32::MAX);
    let mut stamp: u32 = 0;
    // Pool entries held by live blocks, and its peak plus the largest block requested: a
    // pool of that size suffices (compaction reclaims everything else).
    let mut live = end;
    let mut high = end;
    const ELIMINATED: u32 = u32::MAX;

    for step in 0..dim {
        // Pick the live node of minimum degree (highest index on ties): blocks in index
        // order, `<=` comparisons, so the choice equals a scan over all nodes.
        let mut p = usize::MAX;
        let mut best = u32::MAX;
        for b in 0..nblk {
            if blkmin[b] & DIRTY != 0 {
                let (lo, hi) = (b * BLOCK, ((b + 1) * BLOCK).min(dim));
                let (mut bp, mut bb) = (NO_NODE, u32::MAX);
                for v in lo..hi {
                    if head[v] != ELIMINATED && len[v] <= bb {
                        bb = len[v];
                        bp = v as u32;
                    }
                }
                blkmin[b] = bp;
            }
            let v = blkmin[b];
            if v != NO_NODE && len[v as usize] <= best {
                best = len[v as usize];
                p = v as usize;
            }
        }
        if p == usize::MAX {
            break;
        }
        blkmin[p / BLOCK] |= DIRTY;
        perm[step] = X::of(p);
        let ph = head[p] as usize;
        let plen = len[p] as usize;
        // Free p's block.
        pool[ph - 2] = DEAD;
        live -= 2 + pool[ph - 1] as usize;
        head[p] = ELIMINATED;
        // Copy N(p) to scratch (p's block may move during compaction).
        scratch[..plen].copy_from_slice(&pool[ph..ph + plen]);
        for t in 0..plen {
            let u = scratch[t] as usize;
            stamp = stamp.wrapping_add(1);
            if stamp == u32::MAX {
                mark.fill(0);
                stamp = 1;
            }
            // New list of u: adj(u) \ {p} ∪ N(p) \ {u}.
            let uh = head[u] as usize;
            let ulen = len[u] as usize;
            let mut k = 0usize;
            // Count first to know the size.
            mark[p] = stamp;
            mark[u] = stamp;
            for r in 0..ulen {
                let v = pool[uh + r] as usize;
                if mark[v] != stamp {
                    mark[v] = stamp;
                    k += 1;
                }
            }
            let mut extra = 0usize;
            for &v in &scratch[..plen] {
                if mark[v as usize] != stamp {
                    extra += 1;
                }
            }
            let newlen = k + extra;
            let cap = pool[uh - 1] as usize;
            let dest = if newlen <= cap {
                // In place: compact the existing entries, then append.
                let mut w = 0usize;
                for r in 0..ulen {
                    let v = pool[uh + r];
                    if v as usize != p {
                        pool[uh + w] = v;
                        w += 1;
                    }
                }
                uh
            } else {
                let want = newlen + newlen / 2 + 2;
                if end + want > pool.len() {
                    end = compact(pool, end, head);
                    if end + want > pool.len() {
                        return Err(OrderError::PoolTooSmall(4 * dim + end + want));
                    }
                }
                let uh = head[u] as usize; // may have moved in compaction
                let nh = end + 2;
                pool[end] = LIVE | u as u32;
                pool[end + 1] = (want - 2) as u32;
                let mut w = 0usize;
                for r in 0..ulen {
                    let v = pool[uh + r];
                    if v as usize != p {
                        pool[nh + w] = v;
                        w += 1;
                    }
                }
                pool[uh - 2] = DEAD;
                live -= 2 + pool[uh - 1] as usize;
                head[u] = nh as u32;
                end += want;
                live += want;
                high = high.max(live + want);
                nh
            };
            // Append the clique entries not yet present.
            let mut w = k;
            for &v in &scratch[..plen] {
                if mark[v as usize] != stamp {
                    mark[v as usize] = stamp;
                    pool[dest + w] = v;
                    w += 1;
                }
            }
            len[u] = newlen as u32;
            blkmin[u / BLOCK] |= DIRTY;
        }
    }
    Ok(fixed + high)
}

/// Nodes per selection block (see `min_degree`).
const BLOCK: usize = 64;
/// Block minimum to be recomputed.
const DIRTY: u32 = 0x8000_0000;
/// No live node in the block.
const NO_NODE: u32 = 0x7fff_ffff;

/// Selection blocks for `dim` nodes (`work` entries beyond `4·dim` that
/// [`min_degree`] needs).
pub(crate) const fn blocks(dim: usize) -> usize {
    dim.div_ceil(BLOCK)
}

/// Moves live blocks to the front of the pool; returns the new end.
fn compact(pool: &mut [u32], end: usize, head: &mut [u32]) -> usize {
    let mut read = 0usize;
    let mut write = 0usize;
    while read < end {
        let hdr = pool[read];
        let cap = pool[read + 1] as usize;
        let size = 2 + cap;
        if hdr & LIVE != 0 {
            let node = (hdr & !LIVE) as usize;
            if write != read {
                pool.copy_within(read..read + size, write);
            }
            head[node] = (write + 2) as u32;
            write += size;
        }
        read += size;
    }
    write
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn arrow_matrix_puts_hub_last() {
        // Node 0 connected to all others (upper CSC: column j has rows 0 and j).
        let dim = 6;
        let mut colptr = [0u32; 7];
        let mut rowidx = [0u32; 11];
        let mut k = 0;
        for j in 0..dim {
            if j > 0 {
                rowidx[k] = 0;
                k += 1;
            }
            rowidx[k] = j as u32;
            k += 1;
            colptr[j + 1] = k as u32;
        }
        let mut perm = [0u32; 6];
        let mut work = [0u32; 200];
        min_degree(dim, &colptr, &rowidx, &mut perm, &mut work).unwrap();
        // The hub keeps the highest degree until only it and one leaf remain.
        assert!(perm[dim - 2..].contains(&0), "{perm:?}");
        // Ties go to the highest index.
        assert_eq!(&perm[..4], &[5, 4, 3, 2]);
        let mut seen = [false; 6];
        for &p in &perm {
            seen[p as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
