//! Space-filling-curve cuts: each rank owns one contiguous range of the
//! element order, chosen so that the ranks' costs ([`super::cost`]) are as
//! equal as the cut positions allow.
//!
//! Why contiguous ranges of the element order: the meshes are numbered along
//! a Morton curve of the element centroids ([`crate::mesh::space_filling`]),
//! so a range of indices is a compact region of space (a union of octree
//! boxes), and the solver's loops over a range stay the cache-friendly loops
//! they are on one process. The heap, the outer continuum and the impactor
//! are numbered one after the other, each along the curve, so a rank whose
//! range crosses from one to the next owns two compact pieces.
//!
//! Cut positions are multiples of `align` elements ([`CUT_ALIGN`] in the
//! solver's use: whole 64-byte cache lines of every per-element `f64` array
//! on each side; the work near the bead is concentrated in a few dozen
//! elements, so coarser cuts cannot balance it),
//! and never fall inside an indivisible range (the impactor: a rigid body
//! whose nodes are moved by the sum of all their forces must be on one
//! rank). They are not aligned to the solver's reduction chunks (2,048
//! elements: the quick example would allow two ranks only); a fixed-order
//! reduction over a chunk that a cut splits is formed by the ranks in turn,
//! each continuing the running sum of the one before, which gives the
//! single process's bits.
//!
//! The cuts are placed one after the other at the candidate position whose
//! prefix cost is nearest `k / ranks` of the total, never before the
//! previous cut. The result depends only on the costs, so it is the same on
//! every rank and for every thread count.

use std::ops::Range;

/// Cut positions are multiples of this many elements.
pub const CUT_ALIGN: usize = 8;

/// Why a partition could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PartitionError {
    /// Fewer places to cut than ranks need.
    #[error(
        "cannot give {ranks} ranks one element range each: {elements} elements in chunks of \
         {align} leave {places} places to cut (use at most {} ranks, or a smaller chunk)",
        places + 1
    )]
    TooManyRanks {
        /// Ranks asked for.
        ranks: usize,
        /// Elements.
        elements: usize,
        /// Chunk size.
        align: usize,
        /// Cut positions available.
        places: usize,
    },
    /// No ranks, or no chunk.
    #[error("a partition needs at least one rank and a chunk of at least one element (got {ranks} ranks, chunk {align})")]
    Empty {
        /// Ranks asked for.
        ranks: usize,
        /// Chunk size.
        align: usize,
    },
}

/// Which rank owns each element.
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// Number of ranks.
    pub ranks: usize,
    /// Owning rank of each element.
    pub owner: Vec<u16>,
    /// Each rank's element range (contiguous cuts; empty for none).
    pub ranges: Vec<Range<usize>>,
    /// Each rank's cost, in the unit of the costs given.
    pub cost: Vec<f64>,
}

impl Partition {
    /// Largest rank cost over the mean (1 is a perfect balance).
    pub fn imbalance(&self) -> f64 {
        let total: f64 = self.cost.iter().sum();
        let max = self.cost.iter().cloned().fold(0.0, f64::max);
        if total > 0.0 {
            max * self.ranks as f64 / total
        } else {
            1.0
        }
    }

    /// One rank owning everything.
    pub fn single(n_elems: usize, costs: &[f64]) -> Partition {
        let all = 0..n_elems;
        Partition {
            ranks: 1,
            owner: vec![0; n_elems],
            ranges: vec![all],
            cost: vec![costs.iter().sum()],
        }
    }
}

/// Cut the element order into `ranks` contiguous ranges of near-equal cost.
/// `costs` has one entry per element; `indivisible` lists ranges no cut may
/// fall inside.
pub fn contiguous_cuts(
    costs: &[f64],
    ranks: usize,
    align: usize,
    indivisible: &[Range<usize>],
) -> Result<Partition, PartitionError> {
    let n = costs.len();
    if ranks == 0 || align == 0 {
        return Err(PartitionError::Empty { ranks, align });
    }
    let inside = |c: usize| indivisible.iter().any(|r| r.start < c && c < r.end);
    // Candidate cut positions, strictly between 0 and n, and the ends of the
    // indivisible ranges (so that a range can start or end a rank's share).
    let mut places: Vec<usize> = (1..)
        .map(|k| k * align)
        .take_while(|&c| c < n)
        .filter(|&c| !inside(c))
        .collect();
    for r in indivisible {
        for c in [r.start, r.end] {
            if c > 0 && c < n {
                places.push(c);
            }
        }
    }
    places.sort_unstable();
    places.dedup();
    if places.len() + 1 < ranks {
        return Err(PartitionError::TooManyRanks {
            ranks,
            elements: n,
            align,
            places: places.len(),
        });
    }
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for &c in costs {
        prefix.push(prefix.last().unwrap() + c);
    }
    let total = prefix[n];
    let mut cuts = vec![0usize];
    let mut next = 0usize; // first candidate not yet used
    for k in 1..ranks {
        let target = total * k as f64 / ranks as f64;
        // Keep enough candidates for the cuts still to come.
        let last_allowed = places.len() - (ranks - 1 - k) - 1;
        let mut i = next + places[next..=last_allowed].partition_point(|&c| prefix[c] < target);
        i = i.min(last_allowed);
        if i > next && (target - prefix[places[i - 1]]) <= (prefix[places[i]] - target) {
            i -= 1;
        }
        cuts.push(places[i]);
        next = i + 1;
    }
    cuts.push(n);
    let mut owner = vec![0u16; n];
    let mut ranges = Vec::with_capacity(ranks);
    let mut cost = Vec::with_capacity(ranks);
    for r in 0..ranks {
        let range = cuts[r]..cuts[r + 1];
        for o in &mut owner[range.clone()] {
            *o = r as u16;
        }
        cost.push(prefix[range.end] - prefix[range.start]);
        ranges.push(range);
    }
    Ok(Partition {
        ranks,
        owner,
        ranges,
        cost,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_costs_give_equal_chunk_aligned_shares() {
        let p = contiguous_cuts(&[1.0; 1000], 4, 50, &[]).unwrap();
        assert_eq!(p.ranges, vec![0..250, 250..500, 500..750, 750..1000]);
        assert!(p.ranges.iter().all(|r| r.start % 50 == 0));
        assert!((p.imbalance() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_expensive_region_gets_a_smaller_range() {
        // The first 100 elements cost 8 each (three levels finer), the rest 1.
        let mut c = vec![1.0; 1000];
        c[..100].iter_mut().for_each(|x| *x = 8.0);
        let p = contiguous_cuts(&c, 2, 10, &[]).unwrap();
        // Total 1700: the cut lands where the prefix reaches 850, at 850 - 800
        // + 100 = 150.
        assert_eq!(p.ranges, vec![0..150, 150..1000]);
        assert_eq!(p.cost, vec![850.0, 850.0]);
    }

    #[test]
    fn no_cut_falls_inside_the_impactor() {
        let bead = 40..70;
        let p = contiguous_cuts(&[1.0; 100], 2, 1, &[bead]).unwrap();
        assert!(p.ranges.iter().all(|r| !(r.start > 40 && r.start < 70)));
        assert_eq!(p.owner[40], p.owner[69]);
    }

    #[test]
    fn too_many_ranks_for_the_chunks_is_refused_with_a_hint() {
        let e = contiguous_cuts(&[1.0; 100], 8, 32, &[]).unwrap_err();
        assert!(matches!(e, PartitionError::TooManyRanks { places: 3, .. }));
        assert!(e.to_string().contains("at most 4 ranks"), "{e}");
    }

    #[test]
    fn every_element_has_one_owner_and_ranges_tile_the_order() {
        let c: Vec<f64> = (0..997).map(|i| 1.0 + (i % 7) as f64).collect();
        for ranks in 1..=9 {
            let bead = 900..950;
            let p = contiguous_cuts(&c, ranks, 16, &[bead]).unwrap();
            assert_eq!(p.ranges.first().unwrap().start, 0);
            assert_eq!(p.ranges.last().unwrap().end, 997);
            for w in p.ranges.windows(2) {
                assert_eq!(w[0].end, w[1].start);
            }
            assert!(
                p.ranges.iter().all(|r| !r.is_empty()),
                "{ranks}: {:?}",
                p.ranges
            );
            let sum: f64 = p.cost.iter().sum();
            assert!((sum - c.iter().sum::<f64>()).abs() < 1e-9);
        }
    }
}
