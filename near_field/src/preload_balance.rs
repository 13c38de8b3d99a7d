//! The preloaded heap held in exact balance at launch.
//!
//! The gravity preload (`crate::gravity_preload`) stops its damped
//! relaxation when the kinetic energy has fallen to `relax_tolerance` of its
//! peak. The heap is then still creeping (its deep part sits on its crush
//! curve under its own weight, and crushing converges slowly): on the
//! default case the fastest node moves at 2 mm/s at the end, and the
//! relaxation's damping (`2 omega_1 m v`) carries a part of the weight.
//! The run starts from that state with the velocities zeroed and no
//! damping, so the part the damping carried is an out-of-balance force: the
//! heap goes on settling after launch. Measured on the default case with
//! the bead at rest (no impact, `examples/source`): the material within
//! 0.5 m gained downward momentum at 0.61 N (sector) from the first step,
//! and the far field read that settling as a source of M0 = 3.8 N m with a
//! persistent vertical force of 7-9 N, the same as the persistent force of
//! the impact run; the impact run's force impulse was 4.5 times the bead's
//! momentum.
//!
//! What is done: the total nodal force of the relaxed state at rest
//! (elements, contact, gravity, the walls' held reaction) is the residual of
//! the relaxation; at launch each target node keeps minus its free part as
//! a constant load, beside gravity, so that the relaxed state is an exact
//! equilibrium and nothing moves until the bead arrives. The constrained
//! directions (rollers) carry their own reactions and are left out; the
//! impactor carries none (it is launched). The load is the relaxation's
//! error, small against the weight (its net vertical part within 0.5 m is
//! 0.3 % of that material's weight on the default case), and acts the same
//! on every later state; its work is booked with the held wall reactions'
//! (`dashpot_dissipated` of the ledger). The alternative, relaxing until
//! the creep stops, would take several times the preload's 7,900 steps on
//! the default mesh for the same effect, and the runs' preload cache would
//! be remade for every config.

use crate::model::Model;

impl Model {
    /// Hold the residual of the relaxed state (`nodes.f`, the total nodal
    /// force at rest, evaluated at the relaxed positions) as a constant load
    /// on every target node: its free part (along no roller) is added with
    /// the opposite sign to the held loads ([`Model::held_force`]) and to
    /// `nodes.f`, which is then zero in every free direction. Call once, at
    /// launch, after [`Model::release_walls`]; only with gravity (without
    /// it the relaxed state is the unloaded one and has no residual).
    pub fn hold_preload_balance(&mut self) {
        let nt = self.n_target_nodes;
        if self.held_load.len() != self.nodes.x0.len() {
            self.held_load = vec![[0.0; 3]; self.nodes.x0.len()];
        }
        for n in 0..nt {
            let mut r = self.nodes.f[n];
            // The roller directions of this node (orthonormal) carry their
            // reactions: keep only the free part.
            for c in &self.constraints
                [self.constraint_start[n] as usize..self.constraint_start[n + 1] as usize]
            {
                let rn = crate::tet_geometry::dot(r, c.n);
                for d in 0..3 {
                    r[d] -= rn * c.n[d];
                }
            }
            for d in 0..3 {
                self.held_load[n][d] -= r[d];
                self.nodes.f[n][d] -= r[d];
            }
        }
    }
}
