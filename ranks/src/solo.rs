//! One rank.

use crate::error::{check_peer, RankError};
use crate::Ranks;

/// A run on one rank: exchanges have no peer, gathers return the data.
#[derive(Debug, Default, Clone, Copy)]
pub struct Solo;

impl Ranks for Solo {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn exchange(
        &mut self,
        send: &[(usize, &[f64])],
        recv: &[(usize, usize)],
    ) -> Result<Vec<Vec<f64>>, RankError> {
        for &(p, _) in send {
            check_peer(0, p, 1)?;
        }
        for &(p, _) in recv {
            check_peer(0, p, 1)?;
        }
        Ok(Vec::new())
    }

    fn all_gather(&mut self, data: &[f64]) -> Result<Vec<Vec<f64>>, RankError> {
        Ok(vec![data.to_vec()])
    }
}
