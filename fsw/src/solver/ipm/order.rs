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
//! The node of minimum degree is found by a tournament tree over the nodes' (degree, index)
//! keys, O(log dim) per changed degree. A node whose list would need as many words as a
//! bitset over all nodes is kept as that bitset, so a neighbour's elimination updates it in
//! O(that neighbour's degree) instead of O(its own). The clique updates of the list nodes
//! cost O(Σ deg²) over the elimination. On the guidance KKT systems the whole ordering takes
//! about 2 ms at K = 50 (4171 nodes), paid once per pattern. (Issue 9 part 20 brought the
//! tree and the bitsets in, which left the ordering unchanged and halved the setup: the
//! time-dilation variable σ is adjacent to most of the trajectory, and rescanning its list
//! and the selection blocks of 64 nodes had been most of the work; `docs/solver.md`.)

#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

const LIVE: u32 = 0x8000_0000;
const DEAD: u32 = 0x4000_0000;
/// Header flag of a block that holds its node's neighbours as a bitset of `⌈dim/32⌉` words
/// rather than a list: a node whose list would need a block at least that large (the
/// time-dilation variable σ of guidance, adjacent to most of the trajectory) is then updated
/// in O(|N(p)|) per eliminated neighbour p instead of O(its degree). Node sets, hence the
/// degrees and the ordering, are the same either way.
const DENSE: u32 = 0x2000_0000;

/// Why the ordering failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OrderError {
    /// The pool is too small; at least this many `u32` are needed.
    PoolTooSmall(usize),
}

/// Computes a minimum-degree permutation of the symmetric pattern given by its upper
/// triangle in CSC (`colptr`, `rowidx`, dimension `dim`; diagonal entries are ignored).
///
/// `perm[k]` receives the original index eliminated k-th. `work` needs `4·dim + extra(dim)`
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
    let fixed = 4 * dim + extra(dim);
    let min_pool = 2 * nnz + 2 * dim + fixed;
    if work.len() < min_pool {
        return Err(OrderError::PoolTooSmall(min_pool));
    }
    let (head, rest) = work.split_at_mut(dim);
    let (len, rest) = rest.split_at_mut(dim);
    let (mark, rest) = rest.split_at_mut(dim);
    let (scratch, rest) = rest.split_at_mut(dim);
    // The tournament tree that selects the next node (see `Tree`).
    let (tree, pool) = rest.split_at_mut(extra(dim));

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
    // Lists whose block holds a bitset of every node become bitsets now (see `DENSE`).
    let words = dim.div_ceil(32);
    for v in 0..dim {
        let h = head[v] as usize;
        if pool[h - 1] as usize >= words {
            let l = len[v] as usize;
            scratch[..l].copy_from_slice(&pool[h..h + l]);
            to_bitset(pool, h, words, v, &scratch[..l]);
        }
    }
    let mut stamp: u32 = 0;
    // Pool entries held by live blocks, and its peak plus the largest block requested: a
    // pool of that size suffices (compaction reclaims everything else).
    let mut live = end;
    let mut high = end;
    Tree::build(dim, tree, len);

    for step in 0..dim {
        // The live node of minimum degree, highest index on ties.
        let p = match Tree::first(tree) {
            Some(p) => p,
            None => break,
        };
        perm[step] = X::of(p);
        let ph = head[p] as usize;
        let plen = len[p] as usize;
        // Copy N(p) to scratch (p's block may move during compaction), then free the block.
        if pool[ph - 2] & DENSE != 0 {
            let mut t = 0usize;
            for (w, &bits) in pool[ph..ph + words].iter().enumerate() {
                let mut b = bits;
                while b != 0 && t < plen {
                    scratch[t] = 32 * w as u32 + b.trailing_zeros();
                    b &= b - 1;
                    t += 1;
                }
            }
        } else {
            scratch[..plen].copy_from_slice(&pool[ph..ph + plen]);
        }
        pool[ph - 2] = DEAD;
        live -= 2 + pool[ph - 1] as usize;
        head[p] = ELIMINATED;
        Tree::set(p, u32::MAX, dim, tree);
        for t in 0..plen {
            let u = scratch[t] as usize;
            // New adjacency of u: adj(u) \ {p} ∪ N(p) \ {u}.
            let uh = head[u] as usize;
            if pool[uh - 2] & DENSE != 0 {
                let bits = &mut pool[uh..uh + words];
                let mut deg = (len[u] as usize).saturating_sub(1);
                bits[p / 32] &= !(1 << (p % 32));
                for &v in &scratch[..plen] {
                    let v = v as usize;
                    let bit = 1u32 << (v % 32);
                    if v != u && bits[v / 32] & bit == 0 {
                        bits[v / 32] |= bit;
                        deg += 1;
                    }
                }
                len[u] = deg as u32;
                Tree::set(u, Tree::key(u, len[u]), dim, tree);
                continue;
            }
            stamp = stamp.wrapping_add(1);
            if stamp == u32::MAX {
                mark.fill(0);
                stamp = 1;
            }
            // One pass over u's list: mark its entries and drop p, in place.
            mark[p] = stamp;
            mark[u] = stamp;
            let ulen = len[u] as usize;
            let mut k = 0usize;
            for r in 0..ulen {
                let v = pool[uh + r];
                if mark[v as usize] != stamp {
                    mark[v as usize] = stamp;
                    pool[uh + k] = v;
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
            len[u] = newlen as u32;
            Tree::set(u, Tree::key(u, len[u]), dim, tree);
            let cap = pool[uh - 1] as usize;
            let dest = if newlen <= cap {
                uh
            } else {
                // A new block: a list with room to grow, or a bitset when that is no larger.
                let list_want = newlen + newlen / 2 + 2;
                let dense = list_want >= words + 2;
                let want = if dense { words + 2 } else { list_want };
                if end + want > pool.len() {
                    end = compact(pool, end, head);
                    if end + want > pool.len() {
                        return Err(OrderError::PoolTooSmall(fixed + end + want));
                    }
                }
                let uh = head[u] as usize; // may have moved in compaction
                let nh = end + 2;
                pool[uh - 2] = DEAD;
                live -= 2 + pool[uh - 1] as usize;
                end += want;
                live += want;
                high = high.max(live + want);
                head[u] = nh as u32;
                if dense {
                    // The kept entries (still in the old block, before `end`), then the
                    // clique's new ones, as bits.
                    pool[nh - 2] = LIVE | DENSE | u as u32;
                    pool[nh - 1] = words as u32;
                    pool[nh..nh + words].fill(0);
                    for r in 0..k {
                        let v = pool[uh + r] as usize;
                        pool[nh + v / 32] |= 1 << (v % 32);
                    }
                    for &v in &scratch[..plen] {
                        let v = v as usize;
                        if mark[v] != stamp {
                            mark[v] = stamp;
                            pool[nh + v / 32] |= 1 << (v % 32);
                        }
                    }
                    continue;
                }
                pool[nh - 2] = LIVE | u as u32;
                pool[nh - 1] = (want - 2) as u32;
                pool.copy_within(uh..uh + k, nh);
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
        }
    }
    Ok(fixed + high)
}

/// Writes the set `entries` of node `v` as a bitset over `words` words into the block at
/// `h` (capacity at least `words`), and marks the block's header.
fn to_bitset(pool: &mut [u32], h: usize, words: usize, v: usize, entries: &[u32]) {
    pool[h - 2] = LIVE | DENSE | v as u32;
    pool[h..h + words].fill(0);
    for &u in entries {
        let u = u as usize;
        pool[h + u / 32] |= 1 << (u % 32);
    }
}

/// The node-selection structure of [`min_degree`]: a tournament tree over the nodes' keys.
/// Node `v`'s key is `65536·degree + (65535 − v)` (`u32::MAX` once eliminated; indices and
/// degrees are below 2¹⁶, `MAX_SIZE`), so the smallest key is the live node of minimum
/// degree with the highest index among ties. Leaf `v` is tree entry `dim + v`; internal
/// entry `i` (`1 ≤ i < dim`, children `2i` and `2i + 1`) holds the smaller key of its
/// children, so entry 1 holds the smallest of all, whatever the tree's shape. A change of one
/// key updates its path in at most log₂ dim steps, stopping where the minimum does not
/// change. (It replaced blocks of 64 nodes whose minima were rescanned whenever one of
/// their nodes changed: issue 9 part 20.)
struct Tree;

impl Tree {
    /// The key of a live node of degree `deg`.
    fn key(v: usize, deg: u32) -> u32 {
        deg.min(0xffff) << 16 | (0xffff - (v as u32 & 0xffff))
    }

    /// Fills the leaves from the degrees, then every internal entry.
    fn build(dim: usize, tree: &mut [u32], len: &[u32]) {
        for (v, &d) in len.iter().enumerate().take(dim) {
            tree[dim + v] = Self::key(v, d);
        }
        for i in (1..dim).rev() {
            tree[i] = tree[2 * i].min(tree[2 * i + 1]);
        }
    }

    /// The live node of smallest key, if any.
    fn first(tree: &[u32]) -> Option<usize> {
        // Entry 1 is the root, or leaf 0 when `dim` is 1.
        let k = *tree.get(1)?;
        (k != u32::MAX).then_some(0xffff - (k & 0xffff) as usize)
    }

    /// Sets node `v`'s key and updates its path towards the root.
    fn set(v: usize, key: u32, dim: usize, tree: &mut [u32]) {
        let mut i = dim + v;
        tree[i] = key;
        while i > 1 {
            let up = i / 2;
            let m = tree[2 * up].min(tree[2 * up + 1]);
            if tree[up] == m {
                break;
            }
            tree[up] = m;
            i = up;
        }
    }
}

/// Node eliminated (`head` entry).
const ELIMINATED: u32 = u32::MAX;

/// Work entries beyond `4·dim` that [`min_degree`] needs: the tournament tree.
pub(crate) const fn extra(dim: usize) -> usize {
    2 * dim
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
            let node = (hdr & !(LIVE | DENSE)) as usize;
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
    extern crate std;
    use std::{vec, vec::Vec};

    /// Minimum degree by the definition: a dense adjacency matrix, the live node of minimum
    /// degree (highest index on ties) eliminated by joining its neighbours into a clique.
    fn reference_order(dim: usize, colptr: &[u32], rowidx: &[u32]) -> Vec<u32> {
        let mut adj = vec![vec![false; dim]; dim];
        for j in 0..dim {
            for &i in &rowidx[colptr[j] as usize..colptr[j + 1] as usize] {
                let i = i as usize;
                if i != j {
                    adj[i][j] = true;
                    adj[j][i] = true;
                }
            }
        }
        let mut live = vec![true; dim];
        let mut order = Vec::new();
        for _ in 0..dim {
            let deg = |v: usize, adj: &Vec<Vec<bool>>| (0..dim).filter(|&u| adj[v][u]).count();
            let p = (0..dim)
                .filter(|&v| live[v])
                .min_by_key(|&v| (deg(v, &adj), usize::MAX - v))
                .unwrap();
            let nb: Vec<usize> = (0..dim).filter(|&u| adj[p][u]).collect();
            for &a in &nb {
                adj[a][p] = false;
                for &b in &nb {
                    if a != b {
                        adj[a][b] = true;
                    }
                }
            }
            adj[p].fill(false);
            live[p] = false;
            order.push(p as u32);
        }
        order
    }

    /// A random symmetric pattern (upper CSC) whose first `hubs` nodes are adjacent to a
    /// fraction `hub_density` of all nodes, the others to a fraction `density`.
    fn random_pattern(
        seed: u64,
        dim: usize,
        density: f64,
        hubs: usize,
        hub_density: f64,
    ) -> (Vec<u32>, Vec<u32>) {
        let mut rnd = super::super::testgen::uniform(seed);
        let (mut colptr, mut rowidx) = (vec![0u32], Vec::new());
        for j in 0..dim {
            for i in 0..j {
                let d = if i < hubs || j < hubs {
                    hub_density
                } else {
                    density
                };
                if rnd() < d {
                    rowidx.push(i as u32);
                }
            }
            rowidx.push(j as u32);
            colptr.push(rowidx.len() as u32);
        }
        (colptr, rowidx)
    }

    #[test]
    fn ordering_equals_minimum_degree_by_definition() {
        // Sizes on both sides of a power of two (the selection tree's shape), sparse graphs
        // whose fill outgrows the lists' blocks, and hubs whose adjacency is kept as a
        // bitset from the start or becomes one during the elimination.
        let cases = [
            (1, 0.0, 0, 0.0),
            (2, 1.0, 0, 0.0),
            (3, 0.5, 0, 0.0),
            (31, 0.1, 0, 0.0),
            (64, 0.05, 1, 0.9),
            (65, 0.03, 2, 0.5),
            (97, 0.02, 3, 0.3),
            (128, 0.015, 1, 1.0),
            (200, 0.01, 4, 0.2),
            (257, 0.008, 2, 0.6),
        ];
        let mut dense_cases = 0;
        for (seed, &(dim, density, hubs, hub_density)) in cases.iter().enumerate() {
            for rep in 0..4u64 {
                let (colptr, rowidx) =
                    random_pattern(1 + 10 * seed as u64 + rep, dim, density, hubs, hub_density);
                let nnz = rowidx.len();
                // The smallest pool allowed, so that blocks are moved and compacted.
                let mut work = vec![0u32; 4 * dim + extra(dim) + 2 * nnz + 2 * dim];
                let mut perm = vec![0u32; dim];
                min_degree(dim, &colptr, &rowidx, &mut perm, &mut work).unwrap();
                assert_eq!(
                    perm,
                    reference_order(dim, &colptr, &rowidx),
                    "dim {dim}, seed {seed}, rep {rep}"
                );
                if hubs > 0 && hub_density * dim as f64 >= dim.div_ceil(32) as f64 {
                    dense_cases += 1;
                }
            }
        }
        assert!(dense_cases >= 20, "{dense_cases}");
    }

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
