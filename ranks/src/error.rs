//! What can go wrong between ranks.

/// An exchange that could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RankError {
    /// A peer stopped (its process or thread ended) before the exchange.
    #[error("rank {rank}: rank {peer} has stopped (it failed or exited); the run cannot go on without it")]
    PeerGone {
        /// This rank.
        rank: usize,
        /// The peer.
        peer: usize,
    },
    /// A peer sent a buffer of another length than the plan says.
    #[error("rank {rank}: rank {peer} sent {got} values where the exchange plan expects {expected}; the ranks' plans disagree")]
    Length {
        /// This rank.
        rank: usize,
        /// The peer.
        peer: usize,
        /// Expected length.
        expected: usize,
        /// Received length.
        got: usize,
    },
    /// A peer outside `0..size`, or this rank itself.
    #[error(
        "rank {rank}: no peer {peer} among {size} ranks (a rank does not exchange with itself)"
    )]
    NoSuchPeer {
        /// This rank.
        rank: usize,
        /// The peer named.
        peer: usize,
        /// Number of ranks.
        size: usize,
    },
}

/// Check that `peer` is another rank of `size`.
pub(crate) fn check_peer(rank: usize, peer: usize, size: usize) -> Result<(), RankError> {
    if peer >= size || peer == rank {
        Err(RankError::NoSuchPeer { rank, peer, size })
    } else {
        Ok(())
    }
}
