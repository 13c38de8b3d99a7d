//! The ranks of an MPI job (feature `mpi`), over the system's MPI library.
//!
//! Exchanges post every send as a non-blocking send, then receive from each
//! peer in the order given, then wait for the sends: no pair of ranks can
//! deadlock on each other whatever the order of the lists. Gathers use
//! `MPI_Allgatherv` after an `MPI_Allgather` of the lengths.
//!
//! A peer that dies: MPI's default error handler ends the whole job, and
//! the launcher (`mpirun`) names the rank that failed; every file the run
//! writes is written whole or left as a `.partial`, so a job ended that way
//! leaves nothing that looks complete.

use crate::error::{check_peer, RankError};
use crate::Ranks;
use mpi::datatype::PartitionMut;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

/// This process's place in the MPI job.
pub struct MpiRanks {
    world: SimpleCommunicator,
    // Finalizes MPI when dropped; kept last so the communicator goes first.
    _universe: mpi::environment::Universe,
}

impl std::fmt::Debug for MpiRanks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "MpiRanks {{ rank: {}, size: {} }}",
            self.rank(),
            self.size()
        )
    }
}

impl MpiRanks {
    /// Initialise MPI (once per process); `None` when it was initialised
    /// already.
    pub fn init() -> Option<MpiRanks> {
        let universe = mpi::initialize()?;
        let world = universe.world();
        Some(MpiRanks {
            world,
            _universe: universe,
        })
    }
}

impl Ranks for MpiRanks {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn exchange(
        &mut self,
        send: &[(usize, &[f64])],
        recv: &[(usize, usize)],
    ) -> Result<Vec<Vec<f64>>, RankError> {
        let (me, size) = (self.rank(), self.size());
        for &(p, _) in send {
            check_peer(me, p, size)?;
        }
        for &(p, _) in recv {
            check_peer(me, p, size)?;
        }
        let world = &self.world;
        mpi::request::scope(|scope| {
            let pending: Vec<_> = send
                .iter()
                .map(|&(p, d)| world.process_at_rank(p as i32).immediate_send(scope, d))
                .collect();
            let mut out = Vec::with_capacity(recv.len());
            for &(p, len) in recv {
                let (v, _status) = world.process_at_rank(p as i32).receive_vec::<f64>();
                if v.len() != len {
                    for r in pending {
                        r.wait();
                    }
                    return Err(RankError::Length {
                        rank: me,
                        peer: p,
                        expected: len,
                        got: v.len(),
                    });
                }
                out.push(v);
            }
            for r in pending {
                r.wait();
            }
            Ok(out)
        })
    }

    fn all_gather(&mut self, data: &[f64]) -> Result<Vec<Vec<f64>>, RankError> {
        let size = self.size();
        let mut counts = vec![0 as Count; size];
        self.world
            .all_gather_into(&(data.len() as Count), &mut counts[..]);
        let displs: Vec<Count> = counts
            .iter()
            .scan(0, |acc, &c| {
                let d = *acc;
                *acc += c;
                Some(d)
            })
            .collect();
        let total: Count = counts.iter().sum();
        let mut buf = vec![0.0f64; total as usize];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            self.world.all_gather_varcount_into(data, &mut part);
        }
        Ok(counts
            .iter()
            .zip(&displs)
            .map(|(&c, &d)| buf[d as usize..(d + c) as usize].to_vec())
            .collect())
    }
}
