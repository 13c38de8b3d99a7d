//! The sector's boundaries: roller constraints on the two symmetry planes,
//! and the tank's walls (bottom and outer cylinder), either rigid (rollers)
//! or absorbing (Lysmer dashpots, `rho c_p` normal and `rho c_s`
//! tangential, with the face's element's depth and outer-continuum factors on
//! the speeds).
//!
//! Absorbing walls under gravity: a dashpot carries no static load, so the
//! walls are held as rollers while the gravity preload relaxes on them and
//! released when the impactor is launched, each node keeping the wall's
//! static reaction as a constant force ([`Model::release_walls`]); the work
//! of those forces is booked with the dashpots' (the absorbing boundary's).
//! Without gravity they are released at build.

use crate::config::WallKind;
use crate::mesh::tags;
use crate::model::{Constraint, Dashpot, Model};

impl Model {
    /// Roller constraints on the symmetry planes (always) and on the walls
    /// (rigid), or dashpots on the walls (absorbing).
    pub(crate) fn build_boundaries(&mut self, walls: WallKind, rho: f64) {
        let a = self.angle;
        let n_wedge = [-a.sin(), a.cos(), 0.0];
        let mut cons = Vec::new();
        let mut held = Vec::new();
        for i in 0..self.nodes.x0.len() {
            let tg = self.nodes.tags[i];
            let x = self.nodes.x0[i];
            let mut normals: Vec<[f64; 3]> = Vec::new();
            if tg & tags::SYM_Y0 != 0 {
                normals.push([0.0, 1.0, 0.0]);
            }
            if tg & tags::SYM_WEDGE != 0 {
                normals.push(n_wedge);
            }
            // Absorbing walls are held rigid until the impactor is launched
            // (the gravity preload needs their support), then released into
            // dashpots that keep the static reaction ([`Model::release_walls`]).
            let n_sym = normals.len();
            {
                if tg & tags::BOTTOM != 0 {
                    normals.push([0.0, 0.0, 1.0]);
                }
                if tg & tags::OUTER != 0 {
                    let r = (x[0] * x[0] + x[1] * x[1]).sqrt().max(1e-300);
                    normals.push([x[0] / r, x[1] / r, 0.0]);
                }
            }
            // Gram-Schmidt: an orthonormal basis of the constrained directions
            // (the symmetry planes' first, so a wall's direction is what it
            // adds to them).
            let mut basis: Vec<([f64; 3], bool)> = Vec::new();
            for (k, n) in normals.into_iter().enumerate() {
                let mut w = n;
                for (b, _) in &basis {
                    let d = crate::tet_geometry::dot(w, *b);
                    w = [w[0] - d * b[0], w[1] - d * b[1], w[2] - d * b[2]];
                }
                let l = crate::tet_geometry::norm(w);
                if l > 1e-6 {
                    basis.push(([w[0] / l, w[1] / l, w[2] / l], k >= n_sym));
                }
            }
            for (n, wall) in basis {
                if wall && walls == WallKind::Absorbing {
                    held.push(Constraint { node: i as u32, n });
                } else {
                    cons.push(Constraint { node: i as u32, n });
                }
            }
        }
        if !held.is_empty() {
            self.unheld_constraints = cons.clone();
            cons.extend_from_slice(&held);
            self.held_walls = held;
        }
        self.set_constraints(cons);
        if walls == WallKind::Absorbing {
            let t = self.mat;
            let cp = ((t.eos.k_el + 4.0 / 3.0 * t.shear) / rho).sqrt();
            let cs = (t.shear / rho).sqrt();
            let mut d = Vec::new();
            for e in 0..self.n_target_elems {
                let en = self.elems.nodes[e];
                // The face's element's depth factor: speeds scale with sqrt(f).
                let sf = self.elems.stiffness_scale[e].sqrt();
                // The outer continuum's moduli factors (1.0, exact, elsewhere).
                let (gk, gg) = (self.elems.strain_scale[e], self.elems.shear_scale[e]);
                let sp = ((t.eos.k_el * gk + 4.0 / 3.0 * t.shear * gg)
                    / (t.eos.k_el + 4.0 / 3.0 * t.shear))
                    .sqrt();
                let ss = gg.sqrt();
                for f in crate::tet_geometry::FACE_VERTICES {
                    let fn_ = f.map(|k| en[k]);
                    let common = fn_
                        .iter()
                        .fold(0xffu8, |acc, &n| acc & self.nodes.tags[n as usize]);
                    for wall in [tags::BOTTOM, tags::OUTER] {
                        if common & wall == 0 {
                            continue;
                        }
                        let p = fn_.map(|n| self.nodes.x0[n as usize]);
                        let c = crate::tet_geometry::cross(
                            crate::tet_geometry::sub(p[1], p[0]),
                            crate::tet_geometry::sub(p[2], p[0]),
                        );
                        let l = crate::tet_geometry::norm(c);
                        d.push(Dashpot {
                            nodes: fn_,
                            n: [c[0] / l, c[1] / l, c[2] / l],
                            area3: l / 6.0,
                            zp: rho * cp * sf * sp,
                            zs: rho * cs * sf * ss,
                        });
                    }
                }
            }
            self.held_dashpots = d;
        }
    }

    /// Install `cons` (any order) as the constraints, sorted by node for the
    /// CSR `constraint_start` (stable: a node's directions keep their order).
    fn set_constraints(&mut self, mut cons: Vec<Constraint>) {
        cons.sort_by_key(|c| c.node);
        let mut start = vec![0u32; self.nodes.x0.len() + 1];
        for c in &cons {
            start[c.node as usize + 1] += 1;
        }
        for i in 0..self.nodes.x0.len() {
            start[i + 1] += start[i];
        }
        self.constraints = cons;
        self.constraint_start = start;
    }

    /// Release held absorbing walls (`boundary.walls = "absorbing"`): until
    /// now their nodes were rollers (the gravity preload rests on them); from
    /// now on each keeps, as a constant force, the wall's reaction it felt
    /// in the total nodal force `nodes.f` (the normal part along each wall
    /// direction: `-(f . b) b`, added to `nodes.f` too, so that the forces
    /// stay those of the relaxed state), and the Lysmer dashpots act on its
    /// velocity. The heap then stays in its relaxed equilibrium and the
    /// waves leave through the walls: a dashpot alone carries no static
    /// load, so without the held reaction the preloaded heap would sink
    /// through its absorbing walls. Called when the impactor is launched,
    /// and at build without gravity (no load: no held force); nothing to do
    /// without absorbing walls or when already released.
    pub fn release_walls(&mut self) {
        if self.held_walls.is_empty() && self.held_dashpots.is_empty() {
            return;
        }
        let mut hold = vec![[0.0; 3]; self.nodes.x0.len()];
        for c in std::mem::take(&mut self.held_walls) {
            let n = c.node as usize;
            let fn_ = crate::tet_geometry::dot(self.nodes.f[n], c.n);
            for d in 0..3 {
                hold[n][d] -= fn_ * c.n[d];
            }
        }
        let free = std::mem::take(&mut self.unheld_constraints);
        self.set_constraints(free);
        if hold.iter().any(|h| *h != [0.0; 3]) {
            for (f, h) in self.nodes.f.iter_mut().zip(&hold) {
                for d in 0..3 {
                    f[d] += h[d];
                }
            }
            self.held_load = hold;
        }
        self.dashpots = std::mem::take(&mut self.held_dashpots);
    }

    /// The constant load held on node `n` since launch (a released wall's
    /// reaction, the preload's residual), N; zero elsewhere and before.
    #[inline]
    pub fn held_force(&self, n: usize) -> [f64; 3] {
        self.held_load.get(n).copied().unwrap_or([0.0; 3])
    }
}
