//! Elements, nodes or contact pairs by level, with O(1) moves between levels.

use super::MAX_LEVELS;

/// Items (elements, nodes or pairs) by level: `lists[L]` holds level `L`'s
/// items; `pos[i]` is item `i`'s place in its list, so that moving an item
/// to another level is O(1). The order within a list depends only on the
/// sequence of moves, so it is the same for any thread count.
#[derive(Clone, Debug, Default)]
pub struct LevelLists {
    /// Items of each level.
    pub lists: Vec<Vec<u32>>,
    /// Place of each item in its level's list.
    pub pos: Vec<u32>,
}

impl LevelLists {
    /// Lists from `level` (one entry per item), each in increasing index.
    pub fn build(level: &[u8]) -> LevelLists {
        let mut ll = LevelLists {
            lists: vec![Vec::new(); MAX_LEVELS],
            pos: Vec::new(),
        };
        ll.rebuild(level);
        ll
    }

    /// The same lists in place, reusing their storage (no allocation once
    /// the sizes have settled).
    pub fn rebuild(&mut self, level: &[u8]) {
        self.lists.resize(MAX_LEVELS, Vec::new());
        for li in &mut self.lists {
            li.clear();
        }
        self.pos.clear();
        self.pos.resize(level.len(), 0);
        for (i, &l) in level.iter().enumerate() {
            let li = &mut self.lists[l as usize];
            self.pos[i] = li.len() as u32;
            li.push(i as u32);
        }
    }

    /// The items of levels `0..=l` into `out` (cleared first).
    pub fn due_into(&self, l: usize, out: &mut Vec<u32>) {
        out.clear();
        for li in &self.lists[..=l.min(MAX_LEVELS - 1)] {
            out.extend_from_slice(li);
        }
    }

    /// The items of levels above `l` into `out` (cleared first).
    pub fn above_into(&self, l: usize, out: &mut Vec<u32>) {
        out.clear();
        for li in self.lists.iter().skip(l + 1) {
            out.extend_from_slice(li);
        }
    }

    /// Number of items at level `l`.
    pub fn count(&self, l: usize) -> usize {
        self.lists.get(l).map(|x| x.len()).unwrap_or(0)
    }

    /// Move item `i` from level `from` to level `to`.
    pub fn relocate(&mut self, i: usize, from: usize, to: usize) {
        let p = self.pos[i] as usize;
        let li = &mut self.lists[from];
        debug_assert_eq!(li[p] as usize, i);
        li.swap_remove(p);
        if p < li.len() {
            let moved = li[p] as usize;
            self.pos[moved] = p as u32;
        }
        let lt = &mut self.lists[to];
        self.pos[i] = lt.len() as u32;
        lt.push(i as u32);
    }

    /// Every level one up (the base step was halved).
    pub(super) fn shift_up(&mut self) {
        let last = self.lists.pop().unwrap_or_default();
        debug_assert!(last.is_empty());
        self.lists.insert(0, Vec::new());
    }
}
