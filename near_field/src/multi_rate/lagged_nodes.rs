//! How the contact stage reads the nodes under local time stepping: a node
//! of a level not due is read back along its path, plus its response to the
//! impulses it has gathered since its last kick.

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
    /// Impulses gathered since each node's last kick, N s.
    impulse: &'a [[f64; 3]],
    /// Their moments about the cycle start, N s^2.
    moment: &'a [[f64; 3]],
    /// Inertial masses, kg.
    inertia: &'a [f64],
    /// Time since the cycle start, s.
    t_rel: f64,
    /// Nodes from here on move rigidly (the rigid impactor).
    rigid_from: usize,
    /// The model, for its roller constraints (the corrections keep to the
    /// planes).
    model: &'a Model,
}

impl<'a> LaggedNodes<'a> {
    /// The view of `model`'s nodes at `t_rel` after the cycle start, each
    /// level read `lag[level]` from its stored position.
    pub(super) fn new(
        model: &'a Model,
        level: &'a [u8],
        impulse: &'a [[f64; 3]],
        moment: &'a [[f64; 3]],
        lag: [f64; MAX_LEVELS],
        t_rel: f64,
    ) -> Self {
        LaggedNodes {
            x: &model.nodes.x,
            v: &model.nodes.v,
            level,
            lag,
            impulse,
            moment,
            inertia: &model.nodes.inertia,
            t_rel,
            rigid_from: rigid_from(model),
            model,
        }
    }
}

impl NodeView for LaggedNodes<'_> {
    /// On its straight path, plus the response to the impulses it has
    /// gathered since its last kick (what it would have moved had it
    /// stepped with its faster partners; applied to it at its next kick).
    #[inline]
    fn x(&self, n: usize) -> [f64; 3] {
        self.xv(n).0
    }
    /// Its velocity plus the same impulses' response.
    #[inline]
    fn v(&self, n: usize) -> [f64; 3] {
        self.xv(n).1
    }
    /// Both from one read of the node's data.
    #[inline]
    fn xv(&self, n: usize) -> ([f64; 3], [f64; 3]) {
        let s = self.lag[self.level[n] as usize];
        let (x, v) = (self.x[n], self.v[n]);
        let mut p = [x[0] + s * v[0], x[1] + s * v[1], x[2] + s * v[2]];
        if n >= self.rigid_from {
            return (p, v);
        }
        let (j, mo, mi) = (self.impulse[n], self.moment[n], self.inertia[n]);
        let dx = self
            .model
            .without_constrained(n, [0, 1, 2].map(|d| (j[d] * self.t_rel - mo[d]) / mi));
        let dv = self
            .model
            .without_constrained(n, [j[0] / mi, j[1] / mi, j[2] / mi]);
        for d in 0..3 {
            p[d] += dx[d];
        }
        (p, [v[0] + dv[0], v[1] + dv[1], v[2] + dv[2]])
    }
}

/// First node of the rigid impactor (`usize::MAX` when it is elastic).
fn rigid_from(m: &Model) -> usize {
    if m.impactor.model == crate::config::ImpactorModel::Rigid {
        m.impactor.first_node
    } else {
        usize::MAX
    }
}
