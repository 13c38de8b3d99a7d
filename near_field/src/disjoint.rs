//! Parallel writes to distinct entries of one slice, selected by an index
//! list: the local time stepping updates the elements, nodes and contact
//! pairs of the active levels only, which are scattered through the arrays.
//!
//! Soundness rests on one rule, checked in debug builds by the callers'
//! lists being strictly increasing: no index is handed out twice while the
//! references live.

use std::marker::PhantomData;

/// A slice whose entries may be borrowed mutably from several threads, one
/// thread per entry.
pub struct DisjointSlice<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: the wrapper only hands out `&mut T` to distinct entries (the
// caller's contract of `get`), so sharing it between threads is like
// splitting the slice; `T: Send` is needed because entries are written from
// other threads.
unsafe impl<T: Send> Sync for DisjointSlice<'_, T> {}
// SAFETY: as above.
unsafe impl<T: Send> Send for DisjointSlice<'_, T> {}

impl<'a, T> DisjointSlice<'a, T> {
    /// Borrow the slice for disjoint writes.
    pub fn new(s: &'a mut [T]) -> Self {
        DisjointSlice {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _borrow: PhantomData,
        }
    }

    /// Entry `i`, mutably.
    ///
    /// # Safety
    /// While the returned reference lives no other reference to entry `i`
    /// may be created (each index of the caller's list is used by one
    /// thread only, and the list has no repeats).
    #[allow(clippy::mut_from_ref)]
    #[inline]
    pub unsafe fn get(&self, i: usize) -> &mut T {
        assert!(i < self.len, "index {i} out of {}", self.len);
        // SAFETY: in bounds (checked); exclusive by the caller's contract.
        unsafe { &mut *self.ptr.add(i) }
    }

    /// Entries `start .. start + len`, mutably.
    ///
    /// # Safety
    /// While the returned slice lives no other reference to any of its
    /// entries may be created (each range is used by one thread only, and
    /// the ranges handed out do not overlap).
    #[allow(clippy::mut_from_ref)]
    #[inline]
    pub unsafe fn slice(&self, start: usize, len: usize) -> &mut [T] {
        assert!(
            start <= self.len && len <= self.len - start,
            "range {start}..{} out of {}",
            start + len,
            self.len
        );
        // SAFETY: in bounds (checked); exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), len) }
    }
}

/// Is `list` strictly increasing (so no index repeats)?
pub fn strictly_increasing(list: &[u32]) -> bool {
    list.windows(2).all(|w| w[0] < w[1])
}

/// Chunk size of the parallel loops: fixed, so reductions do not depend on
/// the thread count.
pub const CHUNK: usize = 2048;

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn parallel_writes_to_listed_entries_only() {
        let mut v = vec![0u64; 1000];
        let list: Vec<u32> = (0..1000).filter(|i| i % 3 == 0).collect();
        assert!(strictly_increasing(&list));
        {
            let d = DisjointSlice::new(&mut v);
            list.par_iter().for_each(|&i| {
                // SAFETY: the list has no repeats.
                let e = unsafe { d.get(i as usize) };
                *e = i as u64 + 1;
            });
        }
        for (i, x) in v.iter().enumerate() {
            assert_eq!(*x, if i % 3 == 0 { i as u64 + 1 } else { 0 });
        }
    }
}
