//! How the contact stage reads the nodes under local time stepping: a node
//! of a level not due is read back along its straight path from its next
//! due time.

use super::MAX_LEVELS;
use crate::contact::NodeView;
use crate::model::Model;

/// Nodes read at substep `k` of a cycle: a node of a level not due is
/// read back along its path from its next due time.
pub(super) struct LaggedNodes<'a> {
    x: &'a [[f64; 3]],
    v: &'a [[f64; 3]],
    level: &'a [u8],
    /// Per level, `t - t_next` (<= 0), s.
    lag: [f64; MAX_LEVELS],
}

impl<'a> LaggedNodes<'a> {
    /// The view of `model`'s nodes, each level read `lag[level]` from its
    /// stored position.
    pub(super) fn new(model: &'a Model, level: &'a [u8], lag: [f64; MAX_LEVELS]) -> Self {
        LaggedNodes {
            x: &model.nodes.x,
            v: &model.nodes.v,
            level,
            lag,
        }
    }
}

impl NodeView for LaggedNodes<'_> {
    /// On its straight path at the evaluation time. The impulses a node has
    /// gathered from faster partners since its last kick act at its next
    /// kick, like its element's force (the module docs say why).
    #[inline]
    fn x(&self, n: usize) -> [f64; 3] {
        let s = self.lag[self.level[n] as usize];
        let (x, v) = (self.x[n], self.v[n]);
        [x[0] + s * v[0], x[1] + s * v[1], x[2] + s * v[2]]
    }
    /// Its drift velocity.
    #[inline]
    fn v(&self, n: usize) -> [f64; 3] {
        self.v[n]
    }
}
