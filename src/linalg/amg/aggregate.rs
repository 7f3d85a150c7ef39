//! Greedy aggregation of the strength graph, the three passes of Vaněk, Mandel & Brezina
//! (1996), as in pyamg's `standard_aggregation`:
//! 1. every node whose strong neighbours are all free becomes a root: aggregate = root + them;
//! 2. each remaining node with a strong neighbour joins the pass-1 aggregate of one such
//!    neighbour (the most strongly coupled one);
//! 3. whatever is left forms aggregates with its still-free neighbours.
//!
//! Isolated nodes (no strong neighbour: Dirichlet rows) are left unaggregated.
//! Sequential and O(nnz) — a small part of the setup.

use crate::linalg::CsrMatrix;

/// Marker for an unaggregated (isolated) node.
pub(crate) const NONE: u32 = u32::MAX;

/// Returns the aggregate of every node (`NONE` for isolated ones) and the aggregate count.
pub(crate) fn aggregate(s: &CsrMatrix) -> (Vec<u32>, usize) {
    let n = s.nrows();
    let mut agg = vec![NONE; n];
    let mut count: u32 = 0;
    // pass 1
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let (nb, _) = s.row(i);
        if nb.is_empty() || nb.iter().any(|&j| agg[j as usize] != NONE) {
            continue;
        }
        agg[i] = count;
        for &j in nb {
            agg[j as usize] = count;
        }
        count += 1;
    }
    let pass1 = count;
    // pass 2: join the most strongly coupled pass-1 aggregate (decided on the pass-1 state)
    let mut joined = agg.clone();
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let (nb, w) = s.row(i);
        let mut best = (NONE, -1.0);
        for (&j, &wij) in nb.iter().zip(w) {
            let a = agg[j as usize];
            if a != NONE && a < pass1 && wij > best.1 {
                best = (a, wij);
            }
        }
        joined[i] = best.0;
    }
    agg = joined;
    // pass 3
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let (nb, _) = s.row(i);
        if nb.is_empty() {
            continue; // isolated
        }
        agg[i] = count;
        for &j in nb {
            if agg[j as usize] == NONE {
                agg[j as usize] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}
