//! The ranks of a distributed run and what they exchange.
//!
//! One trait, [`Ranks`], with the few operations the near field's domain
//! decomposition needs: point-to-point exchange of `f64` buffers with known
//! peers and lengths (the halo), an all-gather in rank order (from which
//! the exact reductions are formed: a minimum, an "any", sums in a fixed
//! order), and the rank and size. Three implementations:
//!
//! - [`Solo`]: one rank, nothing to exchange;
//! - [`threads::run_threads`]: `n` ranks as threads of one process talking
//!   over channels, the fake participants with which each side of an
//!   exchange is tested without MPI;
//! - `MpiRanks` (feature `mpi`): the system's MPI.
//!
//! Every operation is collective over the ranks that take part in it: all
//! ranks call the same operations in the same order. Buffers of an
//! unexpected length, and a peer that has stopped, are errors naming the
//! peer ([`RankError`]), never a silent truncation.

mod error;
pub mod fixed_sum;
#[cfg(feature = "mpi")]
mod mpi_ranks;
mod solo;
pub mod threads;

pub use error::RankError;
pub use fixed_sum::FixedSum;
#[cfg(feature = "mpi")]
pub use mpi_ranks::MpiRanks;
pub use solo::Solo;

/// A rank among `size`, and its exchanges with the others.
pub trait Ranks {
    /// This rank, `0..size`.
    fn rank(&self) -> usize;

    /// Number of ranks.
    fn size(&self) -> usize;

    /// Send each `(peer, data)` of `send` and receive one buffer from each
    /// `(peer, len)` of `recv`, returned in `recv`'s order. At most one
    /// buffer per peer in each direction; every peer named in `send` must
    /// name this rank in its `recv` with the same length, and the other way
    /// round.
    fn exchange(
        &mut self,
        send: &[(usize, &[f64])],
        recv: &[(usize, usize)],
    ) -> Result<Vec<Vec<f64>>, RankError>;

    /// Every rank's `data`, in rank order (lengths may differ).
    fn all_gather(&mut self, data: &[f64]) -> Result<Vec<Vec<f64>>, RankError>;

    /// The smallest of every rank's `x` (exact: a minimum does not round).
    fn all_min(&mut self, x: f64) -> Result<f64, RankError> {
        Ok(self
            .all_gather(&[x])?
            .iter()
            .map(|v| v[0])
            .fold(f64::INFINITY, f64::min))
    }

    /// Whether any rank's `b` is true.
    fn all_any(&mut self, b: bool) -> Result<bool, RankError> {
        Ok(self
            .all_gather(&[b as u8 as f64])?
            .iter()
            .any(|v| v[0] != 0.0))
    }

    /// The exact sum of every rank's `part`, the same on every rank and the
    /// same whatever the rank count ([`FixedSum`]).
    fn all_fixed_sum(&mut self, part: &FixedSum) -> Result<FixedSum, RankError> {
        let mut total = FixedSum::new();
        for v in self.all_gather(&part.to_parts())? {
            total.merge(&FixedSum::from_parts(&v));
        }
        Ok(total)
    }

    /// The sum of every rank's `parts`, added one after the other in rank
    /// order and, within a rank, in the order given: the same bits on every
    /// rank, and the single process's when the parts are its chunk sums in
    /// its order.
    fn ordered_sum(&mut self, parts: &[f64]) -> Result<f64, RankError> {
        let mut s = 0.0;
        for v in self.all_gather(parts)? {
            for x in v {
                s += x;
            }
        }
        Ok(s)
    }
}
