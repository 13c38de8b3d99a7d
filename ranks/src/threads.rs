//! Ranks as threads of one process, over channels: the fake participants
//! that test each side of an exchange without MPI.
//!
//! [`run_threads`] starts `n` threads, each with a [`ThreadRanks`] of its
//! own, runs the same closure on each and returns their results in rank
//! order. Between every two ranks there is one channel each way, first in
//! first out, so messages match as long as the ranks call the same
//! operations in the same order (as they must under MPI). A rank whose
//! thread has ended drops its channels: a peer waiting on it gets
//! [`RankError::PeerGone`] instead of hanging.

use crate::error::{check_peer, RankError};
use crate::Ranks;
use std::sync::mpsc::{channel, Receiver, Sender};

/// One rank of a threaded run.
#[derive(Debug)]
pub struct ThreadRanks {
    rank: usize,
    size: usize,
    /// `to[p]`: the channel to rank `p` (none to itself).
    to: Vec<Option<Sender<Vec<f64>>>>,
    /// `from[p]`: the channel from rank `p`.
    from: Vec<Option<Receiver<Vec<f64>>>>,
}

impl ThreadRanks {
    fn send(&self, peer: usize, data: Vec<f64>) -> Result<(), RankError> {
        check_peer(self.rank, peer, self.size)?;
        self.to[peer]
            .as_ref()
            .expect("a channel to every other rank")
            .send(data)
            .map_err(|_| RankError::PeerGone {
                rank: self.rank,
                peer,
            })
    }

    fn receive(&self, peer: usize) -> Result<Vec<f64>, RankError> {
        check_peer(self.rank, peer, self.size)?;
        self.from[peer]
            .as_ref()
            .expect("a channel from every other rank")
            .recv()
            .map_err(|_| RankError::PeerGone {
                rank: self.rank,
                peer,
            })
    }
}

impl Ranks for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn exchange(
        &mut self,
        send: &[(usize, &[f64])],
        recv: &[(usize, usize)],
    ) -> Result<Vec<Vec<f64>>, RankError> {
        // Channels do not block the sender: send all, then receive.
        for &(p, d) in send {
            self.send(p, d.to_vec())?;
        }
        recv.iter()
            .map(|&(p, len)| {
                let v = self.receive(p)?;
                if v.len() != len {
                    return Err(RankError::Length {
                        rank: self.rank,
                        peer: p,
                        expected: len,
                        got: v.len(),
                    });
                }
                Ok(v)
            })
            .collect()
    }

    fn all_gather(&mut self, data: &[f64]) -> Result<Vec<Vec<f64>>, RankError> {
        for p in (0..self.size).filter(|&p| p != self.rank) {
            self.send(p, data.to_vec())?;
        }
        (0..self.size)
            .map(|p| {
                if p == self.rank {
                    Ok(data.to_vec())
                } else {
                    self.receive(p)
                }
            })
            .collect()
    }
}

/// Run `f` on `n` ranks, one thread each; the results in rank order. A
/// rank that panics ends its thread (its peers then see
/// [`RankError::PeerGone`]) and its result is the panic's, re-raised here
/// after every thread has ended.
pub fn run_threads<T: Send>(n: usize, f: impl Fn(&mut ThreadRanks) -> T + Sync) -> Vec<T> {
    assert!(n >= 1, "at least one rank");
    let mut to: Vec<Vec<Option<Sender<Vec<f64>>>>> =
        (0..n).map(|_| (0..n).map(|_| None).collect()).collect();
    let mut from: Vec<Vec<Option<Receiver<Vec<f64>>>>> =
        (0..n).map(|_| (0..n).map(|_| None).collect()).collect();
    for a in 0..n {
        for b in 0..n {
            if a != b {
                let (tx, rx) = channel();
                to[a][b] = Some(tx);
                from[b][a] = Some(rx);
            }
        }
    }
    let mut ranks: Vec<ThreadRanks> = to
        .into_iter()
        .zip(from)
        .enumerate()
        .map(|(rank, (to, from))| ThreadRanks {
            rank,
            size: n,
            to,
            from,
        })
        .collect();
    let f = &f;
    std::thread::scope(|s| {
        let handles: Vec<_> = ranks
            .drain(..)
            .map(|mut r| s.spawn(move || f(&mut r)))
            .collect();
        let joined: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
        joined
            .into_iter()
            .map(|j| j.unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_exchange_delivers_each_neighbours_buffer() {
        let got = run_threads(4, |r| {
            let me = r.rank();
            let n = r.size();
            let (next, prev) = ((me + 1) % n, (me + n - 1) % n);
            let data = vec![me as f64; me + 1];
            r.exchange(&[(next, &data)], &[(prev, prev + 1)]).unwrap()
        });
        for (me, v) in got.iter().enumerate() {
            let prev = (me + 3) % 4;
            assert_eq!(v, &vec![vec![prev as f64; prev + 1]]);
        }
    }

    #[test]
    fn gathers_and_reductions_agree_on_every_rank() {
        let got = run_threads(3, |r| {
            let x = [0.1 * (r.rank() + 1) as f64, 1e-17];
            (
                r.all_min(x[0]).unwrap(),
                r.all_any(r.rank() == 2).unwrap(),
                r.ordered_sum(&x).unwrap().to_bits(),
            )
        });
        let serial: f64 = [0.1, 1e-17, 0.2, 1e-17, 0.30000000000000004, 1e-17]
            .iter()
            .fold(0.0, |s, x| s + x);
        for g in &got {
            assert_eq!(g.0, 0.1);
            assert!(g.1);
            assert_eq!(g.2, serial.to_bits());
        }
    }

    #[test]
    fn a_wrong_length_names_the_peer() {
        let got = run_threads(2, |r| {
            let other = 1 - r.rank();
            r.exchange(&[(other, &[1.0, 2.0])], &[(other, 3)])
        });
        assert!(got[0]
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("rank 1 sent 2 values"));
    }

    #[test]
    fn a_rank_that_stops_is_named_by_the_others() {
        let got = run_threads(3, |r| {
            if r.rank() == 1 {
                return Err(RankError::PeerGone { rank: 1, peer: 1 }); // stops at once
            }
            r.all_gather(&[1.0]).map(|_| ())
        });
        let e = got[0].as_ref().unwrap_err().to_string();
        assert!(e.contains("rank 1 has stopped"), "{e}");
    }
}
