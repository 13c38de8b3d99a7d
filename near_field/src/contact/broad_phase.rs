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
//!
//! A box re-inserted after it moved leaves the cells it was registered in:
//! the cells hold exactly the current registrations. (They used to keep the
//! moved boxes' old entries, which queries filtered out: over the
//! full-resolution case's 23,000 incremental updates in its first 0.9 ms the
//! cells around the crater filled with them, and `Grid::query` was 55 % of
//! the run at 1 ms.) Queries return sorted sets, so the order of the entries
//! in a cell does not matter: the pairs found are the same.
//!
//! An incremental query from one moved box must also find the finer boxes
//! (they do not query it back). At a level whose cells are much smaller
//! than the box, it would visit more cells than that level holds boxes (the
//! base cell is the smallest box, often a squeezed element): there it tests
//! the level's boxes one by one instead. Both visits find the same boxes.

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
    /// Cell -> boxes registered there now (a re-inserted box leaves its
    /// old cells; empty cells are dropped).
    cells: HashMap<CellKey, Vec<u32>, BuildCellHasher>,
    /// Level -> the boxes registered at it, each once (a box re-inserted at
    /// another level stays listed at the old one too; queries skip it there).
    members: Vec<Vec<u32>>,
    /// Per box, a bit per level whose `members` list holds it.
    listed: Vec<u32>,
    /// Per box, the cell range it is registered in at its level (`None`
    /// before its first insertion).
    registered: Vec<Option<([i32; 3], [i32; 3])>>,
}

/// The keys of the cells from `lo` to `hi` (inclusive) at level `l`, x
/// outermost.
#[inline]
fn cell_keys(l: u8, lo: [i32; 3], hi: [i32; 3]) -> impl Iterator<Item = CellKey> {
    (lo[0]..=hi[0]).flat_map(move |x| {
        (lo[1]..=hi[1]).flat_map(move |y| (lo[2]..=hi[2]).map(move |z| (l, x, y, z)))
    })
}

/// Number of cells from `lo` to `hi` (inclusive) in each direction.
#[inline]
fn cells_in(lo: [i32; 3], hi: [i32; 3]) -> usize {
    (0..3).map(|k| (hi[k] - lo[k] + 1) as usize).product()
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
            members: Vec::new(),
            listed: vec![0; boxes.len()],
            registered: vec![None; boxes.len()],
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

    /// Register box `i` (anew, after it moved or grew): out of the cells of
    /// its previous registration, into those of `b`.
    pub fn insert(&mut self, i: usize, b: &Aabb) {
        if let Some((lo, hi)) = self.registered[i].take() {
            for key in cell_keys(self.levels[i], lo, hi) {
                if let Some(v) = self.cells.get_mut(&key) {
                    if let Some(k) = v.iter().position(|&j| j as usize == i) {
                        v.swap_remove(k);
                    }
                    if v.is_empty() {
                        self.cells.remove(&key);
                    }
                }
            }
        }
        let l = self.level_of(b);
        self.levels[i] = l;
        if let Err(p) = self.used.binary_search(&l) {
            self.used.insert(p, l);
        }
        if self.listed[i] & (1 << l) == 0 {
            self.listed[i] |= 1 << l;
            if self.members.len() <= l as usize {
                self.members.resize(l as usize + 1, Vec::new());
            }
            self.members[l as usize].push(i as u32);
        }
        let (lo, hi) = self.range(b, l);
        for key in cell_keys(l, lo, hi) {
            self.cells.entry(key).or_default().push(i as u32);
        }
        self.registered[i] = Some((lo, hi));
    }

    /// Entries in all cells (each registration once per cell it touches).
    #[cfg(test)]
    fn cell_entries(&self) -> usize {
        self.cells.values().map(Vec::len).sum()
    }

    /// Number of cells box `b` touches at level `l`.
    fn cell_count(&self, b: &Aabb, l: u8) -> usize {
        let (lo, hi) = self.range(b, l);
        cells_in(lo, hi)
    }

    /// The number of entries a [`Grid::query`] of `b` from `min_level`
    /// visits: per level, the cells it touches or the level's boxes,
    /// whichever are fewer. A cost estimate that visits nothing.
    pub fn query_cost(&self, b: &Aabb, min_level: u8) -> usize {
        self.used
            .iter()
            .filter(|&&l| l >= min_level)
            .map(|&l| self.cell_count(b, l).min(self.members[l as usize].len()))
            .sum()
    }

    /// Boxes registered at levels `>= min_level` whose current box overlaps
    /// `b`, into `out` (sorted, no repeats, without `me`). At each level it
    /// visits the cells `b` touches there, or the level's boxes where they
    /// are fewer (the same boxes are found either way).
    pub fn query(&self, me: usize, b: &Aabb, min_level: u8, boxes: &[Aabb], out: &mut Vec<u32>) {
        out.clear();
        for &l in self.used.iter().filter(|&&l| l >= min_level) {
            let hit = |j: u32| {
                let ju = j as usize;
                ju != me && self.levels[ju] == l && b.overlaps(&boxes[ju])
            };
            let members = &self.members[l as usize];
            let (lo, hi) = self.range(b, l);
            if cells_in(lo, hi) > members.len() {
                out.extend(members.iter().copied().filter(|&j| hit(j)));
                continue;
            }
            for key in cell_keys(l, lo, hi) {
                if let Some(list) = self.cells.get(&key) {
                    out.extend(list.iter().copied().filter(|&j| hit(j)));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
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
            grid.query(i, &boxes[i], li, boxes, &mut found);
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

    /// A deterministic pseudo-random sequence in [0, 1) (an LCG).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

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
        let mut rnd = uniform(12345);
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

    /// Boxes moved and re-inserted many times: every query still finds
    /// exactly the overlapping boxes (brute force), and the cells hold each
    /// box once per cell of its current registration, however often it
    /// moved (before, every move left its old entries behind).
    #[test]
    fn reinserted_boxes_leave_their_old_cells() {
        let mut rnd = uniform(4242);
        let mut boxes: Vec<Aabb> = (0..300)
            .map(|_| {
                let c = [rnd(), rnd(), rnd()];
                let h = 0.004 + 0.05 * rnd().powi(3);
                Aabb {
                    lo: [c[0] - h, c[1] - h, c[2] - h],
                    hi: [c[0] + h, c[1] + h, c[2] + h],
                }
            })
            .collect();
        let mut grid = Grid::build(&boxes);
        let mut out = Vec::new();
        for round in 0..40 {
            // A tenth of the boxes drift (some grow, so they change level).
            for i in (round % 10..boxes.len()).step_by(10) {
                let d = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5].map(|x| 0.03 * x);
                let grow = if rnd() < 0.2 { 0.01 } else { 0.0 };
                let b = &mut boxes[i];
                for k in 0..3 {
                    b.lo[k] += d[k] - grow;
                    b.hi[k] += d[k] + grow;
                }
                grid.insert(i, &boxes[i]);
            }
            let want: usize = (0..boxes.len())
                .map(|i| grid.cell_count(&boxes[i], grid.levels[i]))
                .sum();
            assert_eq!(grid.cell_entries(), want, "round {round}");
            for (i, b) in boxes.iter().enumerate().step_by(7) {
                grid.query(i, b, 0, &boxes, &mut out);
                let brute: Vec<u32> = (0..boxes.len())
                    .filter(|&j| j != i && b.overlaps(&boxes[j]))
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(out, brute, "round {round}, box {i}");
            }
        }
    }

    #[test]
    fn a_query_from_every_level_finds_the_finer_boxes_too() {
        // One tiny box (a squeezed element) makes the base cell so small that
        // the large boxes touch far more cells of the fine levels than those
        // levels hold boxes: the query then tests the level's boxes instead.
        // Either way it must find exactly the overlapping boxes.
        let mut rnd = uniform(777);
        let mut boxes = vec![Aabb {
            lo: [0.5; 3],
            hi: [0.5001; 3],
        }];
        for _ in 0..400 {
            let c = [rnd(), rnd(), rnd()];
            let h = 0.003 + 0.15 * rnd().powi(4);
            boxes.push(Aabb {
                lo: [c[0] - h, c[1] - h, c[2] - h],
                hi: [c[0] + h, c[1] + h, c[2] + h],
            });
        }
        let grid = Grid::build(&boxes);
        let mut scanned = 0;
        let mut out = Vec::new();
        for (i, b) in boxes.iter().enumerate() {
            grid.query(i, b, 0, &boxes, &mut out);
            let want: Vec<u32> = (0..boxes.len())
                .filter(|&j| j != i && b.overlaps(&boxes[j]))
                .map(|j| j as u32)
                .collect();
            assert_eq!(out, want, "box {i}");
            let l = grid.levels[i];
            scanned += grid
                .used
                .iter()
                .filter(|&&k| k < l && grid.cell_count(b, k) > grid.members[k as usize].len())
                .count();
        }
        assert!(scanned > 0, "no query took the box-list path");
    }
}
