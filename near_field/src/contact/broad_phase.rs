//! Broad phase: candidate element pairs whose inflated bounding boxes overlap.
//!
//! A graded mesh has elements of very different sizes, so one uniform grid is
//! either too fine for the large elements or too coarse for the small ones. We
//! use a hierarchy of hashed grids: an element goes into the level whose cell
//! size is the smallest power-of-two multiple of the base cell that is not
//! smaller than its box, and is registered in the (at most 8) cells its box
//! touches there. A query visits its own level and the coarser ones (a few
//! cells each). Cost: O(N * levels), near O(N) for a bounded size ratio.
//! The result is sorted, so it is independent of the thread count.

use rayon::prelude::*;
use std::collections::HashMap;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
pub struct Aabb {
    /// Lower corner, m.
    pub lo: [f64; 3],
    /// Upper corner, m.
    pub hi: [f64; 3],
}

impl Aabb {
    /// Do two boxes overlap (touching counts)?
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] && o.lo[k] <= self.hi[k])
    }
}

type CellKey = (u8, i32, i32, i32);

/// A simple multiplicative hash for integer cell keys (std's SipHash is
/// needlessly slow here and keys are not attacker-controlled).
#[derive(Default, Clone, Copy)]
struct CellHasher(u64);

impl std::hash::Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100000001b3);
        }
    }
    fn write_i32(&mut self, i: i32) {
        self.0 = (self.0 ^ (i as u32 as u64))
            .wrapping_mul(0x9E3779B97F4A7C15)
            .rotate_left(23);
    }
    fn write_u8(&mut self, i: u8) {
        self.0 = (self.0 ^ i as u64)
            .wrapping_mul(0x9E3779B97F4A7C15)
            .rotate_left(17);
    }
}

type BuildCellHasher = std::hash::BuildHasherDefault<CellHasher>;

/// The hierarchy of hashed grids over a set of boxes, kept between broad
/// phases so that moved boxes can be re-inserted and queried alone.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    /// Cell size of level 0 (the smallest box at build time), m.
    base: f64,
    /// Level of each box.
    levels: Vec<u8>,
    /// Levels in use, sorted.
    used: Vec<u8>,
    /// Cell -> boxes registered there (entries of moved boxes stay behind;
    /// queries test the current boxes, so they only cost time).
    cells: HashMap<CellKey, Vec<u32>, BuildCellHasher>,
}

#[inline]
fn box_size(b: &Aabb) -> f64 {
    (0..3).map(|k| b.hi[k] - b.lo[k]).fold(0.0f64, f64::max)
}

impl Grid {
    /// Register every box.
    pub fn build(boxes: &[Aabb]) -> Grid {
        let base = boxes
            .iter()
            .map(box_size)
            .fold(f64::INFINITY, f64::min)
            .max(1e-12);
        let mut g = Grid {
            base,
            levels: vec![0; boxes.len()],
            used: Vec::new(),
            cells: HashMap::default(),
        };
        for (i, b) in boxes.iter().enumerate() {
            g.insert(i, b);
        }
        g
    }

    fn level_of(&self, b: &Aabb) -> u8 {
        let s = box_size(b) / self.base;
        let mut l = 0u8;
        let mut c = 1.0;
        while c < s && l < 30 {
            c *= 2.0;
            l += 1;
        }
        l
    }

    #[inline]
    fn range(&self, b: &Aabb, l: u8) -> ([i32; 3], [i32; 3]) {
        let c = self.base * (1u64 << l) as f64;
        let lo = [0, 1, 2].map(|k| (b.lo[k] / c).floor() as i32);
        let hi = [0, 1, 2].map(|k| (b.hi[k] / c).floor() as i32);
        (lo, hi)
    }

    /// Register box `i` (anew, after it moved or grew).
    pub fn insert(&mut self, i: usize, b: &Aabb) {
        let l = self.level_of(b);
        self.levels[i] = l;
        if let Err(p) = self.used.binary_search(&l) {
            self.used.insert(p, l);
        }
        let (lo, hi) = self.range(b, l);
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let v = self.cells.entry((l, x, y, z)).or_default();
                    if v.last() != Some(&(i as u32)) {
                        v.push(i as u32);
                    }
                }
            }
        }
    }

    /// Boxes registered at levels `>= min_level` in the cells `b` touches
    /// there whose current box overlaps `b`, into `out` (sorted, no repeats,
    /// without `me`). `None` when a finer level would need more than
    /// `max_cells` cells (the caller then rebuilds from scratch).
    pub fn query(
        &self,
        me: usize,
        b: &Aabb,
        min_level: u8,
        boxes: &[Aabb],
        max_cells: usize,
        out: &mut Vec<u32>,
    ) -> Option<()> {
        out.clear();
        for &l in self.used.iter().filter(|&&l| l >= min_level) {
            let (lo, hi) = self.range(b, l);
            let n = (0..3)
                .map(|k| (hi[k] - lo[k] + 1) as usize)
                .product::<usize>();
            if n > max_cells {
                return None;
            }
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        if let Some(list) = self.cells.get(&(l, x, y, z)) {
                            for &j in list {
                                let ju = j as usize;
                                if ju != me && self.levels[ju] == l && b.overlaps(&boxes[ju]) {
                                    out.push(j);
                                }
                            }
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        Some(())
    }
}

/// All pairs `(i, j)`, `i < j`, of overlapping boxes for which `keep(i, j)`,
/// sorted; also returns the grid, for later incremental queries.
pub fn overlapping_pairs<F>(boxes: &[Aabb], keep: F) -> (Vec<(u32, u32)>, Grid)
where
    F: Fn(usize, usize) -> bool + Sync + Send,
{
    if boxes.is_empty() {
        return (Vec::new(), Grid::default());
    }
    let grid = Grid::build(boxes);
    let mut pairs: Vec<(u32, u32)> = (0..boxes.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let li = grid.levels[i];
            let mut found: Vec<u32> = Vec::new();
            grid.query(i, &boxes[i], li, boxes, usize::MAX, &mut found);
            // Each pair once: from the finer box, or from the lower index
            // at equal levels.
            found.retain(|&j| {
                let lj = grid.levels[j as usize];
                (lj > li || (lj == li && j as usize > i))
                    && keep(i.min(j as usize), i.max(j as usize))
            });
            found
                .into_iter()
                .map(move |j| (i.min(j as usize) as u32, i.max(j as usize) as u32))
        })
        .collect();
    pairs.par_sort_unstable();
    (pairs, grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(boxes: &[Aabb]) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if boxes[i].overlaps(&boxes[j]) {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    #[test]
    fn matches_brute_force_on_graded_boxes() {
        // Boxes of sizes spanning two decades, on a deterministic pseudo-random layout.
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut boxes = Vec::new();
        for _ in 0..600 {
            let c = [rnd(), rnd(), rnd()];
            let h = 0.002 + 0.1 * rnd().powi(3);
            boxes.push(Aabb {
                lo: [c[0] - h, c[1] - h, c[2] - h],
                hi: [c[0] + h, c[1] + h, c[2] + h],
            });
        }
        assert_eq!(overlapping_pairs(&boxes, |_, _| true).0, brute(&boxes));
    }
}
