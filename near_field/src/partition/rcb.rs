//! Recursive coordinate bisection weighted by cost: the element centroids'
//! box is split across its longest side at the cost-weighted position that
//! gives each half its share of the ranks, and each half again, until every
//! part has one rank.
//!
//! Why beside the curve cuts ([`super::sfc_cuts`]): the Morton curve jumps
//! between octree boxes, so a range of it can be several pieces with more
//! surface than one box of the same volume, and the surface is the halo.
//! Bisection gives one compact box per rank at the price of ranges that are
//! not contiguous in the element order. Which one exchanges less on a given
//! mesh is measured by `cosim bench mpi`.
//!
//! Indivisible ranges (the impactor) enter as one item at the mean of their
//! centroids with their summed cost. Ties in a coordinate are broken by the
//! element index, so the result is deterministic.

use super::sfc_cuts::{Partition, PartitionError};
use std::ops::Range;

/// One item to place: an element, or an indivisible range of them.
#[derive(Clone, Debug)]
struct Item {
    at: [f64; 3],
    cost: f64,
    elems: Range<usize>,
}

/// Bisect `items` for `ranks` ranks numbered from `first`, writing owners.
fn bisect(items: &mut [Item], ranks: usize, first: usize, owner: &mut [u16]) {
    if ranks == 1 || items.len() <= 1 {
        for it in items.iter() {
            for e in it.elems.clone() {
                owner[e] = first as u16;
            }
        }
        return;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for it in items.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(it.at[k]);
            hi[k] = hi[k].max(it.at[k]);
        }
    }
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(0);
    items.sort_by(|a, b| {
        a.at[axis]
            .total_cmp(&b.at[axis])
            .then(a.elems.start.cmp(&b.elems.start))
    });
    let left_ranks = ranks / 2;
    let total: f64 = items.iter().map(|i| i.cost).sum();
    let target = total * left_ranks as f64 / ranks as f64;
    // The split: the first `cut` items go left; each side keeps at least as
    // many items as it has ranks.
    let mut acc = 0.0;
    let mut cut = items.len();
    for (i, it) in items.iter().enumerate() {
        if acc + 0.5 * it.cost >= target {
            cut = i;
            break;
        }
        acc += it.cost;
    }
    let cut = cut.clamp(left_ranks, items.len() - (ranks - left_ranks));
    let (l, r) = items.split_at_mut(cut);
    bisect(l, left_ranks, first, owner);
    bisect(r, ranks - left_ranks, first + left_ranks, owner);
}

/// Partition elements with centroids `centroid` and costs `costs` for
/// `ranks` ranks by recursive coordinate bisection; `indivisible` ranges
/// stay on one rank.
pub fn bisection(
    centroid: &[[f64; 3]],
    costs: &[f64],
    ranks: usize,
    indivisible: &[Range<usize>],
) -> Result<Partition, PartitionError> {
    let n = costs.len();
    if ranks == 0 {
        return Err(PartitionError::Empty { ranks, align: 1 });
    }
    let mut in_group = vec![false; n];
    let mut items: Vec<Item> = Vec::with_capacity(n);
    for g in indivisible.iter().filter(|g| !g.is_empty()) {
        let mut at = [0.0; 3];
        let mut cost = 0.0;
        for e in g.clone() {
            in_group[e] = true;
            cost += costs[e];
            for k in 0..3 {
                at[k] += centroid[e][k] / g.len() as f64;
            }
        }
        items.push(Item {
            at,
            cost,
            elems: g.clone(),
        });
    }
    items.extend((0..n).filter(|&e| !in_group[e]).map(|e| Item {
        at: centroid[e],
        cost: costs[e],
        elems: e..e + 1,
    }));
    if items.len() < ranks {
        return Err(PartitionError::TooManyRanks {
            ranks,
            elements: n,
            align: 1,
            places: items.len().saturating_sub(1),
        });
    }
    let mut owner = vec![0u16; n];
    bisect(&mut items, ranks, 0, &mut owner);
    let mut cost = vec![0.0; ranks];
    for e in 0..n {
        cost[owner[e] as usize] += costs[e];
    }
    Ok(Partition {
        ranks,
        owner,
        ranges: Vec::new(),
        cost,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<[f64; 3]> {
        let mut c = Vec::new();
        for i in 0..n {
            for j in 0..n {
                c.push([i as f64, j as f64, 0.0]);
            }
        }
        c
    }

    #[test]
    fn a_square_in_four_gives_four_quadrants() {
        let c = grid(8);
        let p = bisection(&c, &[1.0; 64], 4, &[]).unwrap();
        assert_eq!(p.cost, vec![16.0; 4]);
        // Each rank's elements form a 4 x 4 block.
        for r in 0..4u16 {
            let xs: Vec<f64> = (0..64)
                .filter(|&e| p.owner[e] == r)
                .map(|e| c[e][0])
                .collect();
            let ys: Vec<f64> = (0..64)
                .filter(|&e| p.owner[e] == r)
                .map(|e| c[e][1])
                .collect();
            let span = |v: &[f64]| {
                v.iter().cloned().fold(f64::MIN, f64::max)
                    - v.iter().cloned().fold(f64::MAX, f64::min)
            };
            assert_eq!((span(&xs), span(&ys)), (3.0, 3.0), "rank {r}");
        }
    }

    #[test]
    fn three_ranks_share_the_cost_not_the_count() {
        let c = grid(9);
        let mut w = vec![1.0; 81];
        w[..9].iter_mut().for_each(|x| *x = 10.0); // the column x = 0
        let p = bisection(&c, &w, 3, &[]).unwrap();
        let total: f64 = w.iter().sum();
        assert!(p.imbalance() < 1.2, "{:?} of {total}", p.cost);
    }

    #[test]
    fn the_impactor_stays_whole() {
        let c = grid(6);
        let bead = 10..20;
        let p = bisection(&c, &[1.0; 36], 4, std::slice::from_ref(&bead)).unwrap();
        assert!(bead.clone().all(|e| p.owner[e] == p.owner[10]));
    }
}
