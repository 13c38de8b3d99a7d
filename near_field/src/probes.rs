//! Point probes: locate a point in the reference mesh and interpolate nodal
//! fields at it. Used by sensors and coupling-surface faces.

use crate::model::{Body, Model};
use crate::tet_geometry::TetShape;

/// A point fixed to the material: its element and barycentric weights.
#[derive(Clone, Copy, Debug)]
pub struct Probe {
    /// Element that contained the point in the reference configuration.
    pub element: u32,
    /// Barycentric weights in that element.
    pub weights: [f64; 4],
}

/// A simple uniform grid over target element centroids to locate points fast.
pub struct Locator {
    lo: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    /// Largest element extent, m (search radius).
    reach: f64,
}

impl Locator {
    /// Build over the target elements of `model` in the reference configuration.
    pub fn new(model: &Model) -> Locator {
        let ne = model.n_target_elems;
        let x0 = &model.nodes.x0;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut reach = 0.0f64;
        let mut cents = Vec::with_capacity(ne);
        for e in 0..ne {
            let en = model.elems.nodes[e];
            let mut c = [0.0; 3];
            let mut elo = [f64::INFINITY; 3];
            let mut ehi = [f64::NEG_INFINITY; 3];
            for &n in &en {
                let p = x0[n as usize];
                for k in 0..3 {
                    c[k] += 0.25 * p[k];
                    elo[k] = elo[k].min(p[k]);
                    ehi[k] = ehi[k].max(p[k]);
                }
            }
            for k in 0..3 {
                lo[k] = lo[k].min(elo[k]);
                hi[k] = hi[k].max(ehi[k]);
                reach = reach.max(ehi[k] - elo[k]);
            }
            cents.push(c);
        }
        let vol: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(1e-9)).product();
        let cell = (vol / (ne.max(1) as f64) * 8.0).cbrt();
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell).ceil() as usize).max(1));
        let ncell = dims[0] * dims[1] * dims[2];
        let idx = |c: [f64; 3]| -> usize {
            let i = [0, 1, 2].map(|k| (((c[k] - lo[k]) / cell) as usize).min(dims[k] - 1));
            (i[2] * dims[1] + i[1]) * dims[0] + i[0]
        };
        let mut start = vec![0u32; ncell + 1];
        for c in &cents {
            start[idx(*c) + 1] += 1;
        }
        for i in 0..ncell {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; ne];
        for (e, c) in cents.iter().enumerate() {
            let i = idx(*c);
            items[fill[i] as usize] = e as u32;
            fill[i] += 1;
        }
        Locator {
            lo,
            cell,
            dims,
            start,
            items,
            reach,
        }
    }

    /// Locate `p`: the target element containing it (the one with the
    /// largest smallest barycentric coordinate among candidates, so points on
    /// faces and edges are found), or `None` when it is outside the mesh.
    pub fn locate(&self, model: &Model, p: [f64; 3]) -> Option<Probe> {
        let r = self.reach;
        let lo =
            [0, 1, 2].map(|k| (((p[k] - r - self.lo[k]) / self.cell).floor().max(0.0)) as usize);
        let hi = [0, 1, 2].map(|k| {
            ((((p[k] + r - self.lo[k]) / self.cell).floor().max(0.0)) as usize)
                .min(self.dims[k] - 1)
        });
        let mut best: Option<(f64, Probe)> = None;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let c = (z * self.dims[1] + y) * self.dims[0] + x;
                    for &e in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                        let en = model.elems.nodes[e as usize];
                        if model.elems.body[e as usize] != Body::Target {
                            continue;
                        }
                        let xs = en.map(|n| model.nodes.x0[n as usize]);
                        let Some(s) = TetShape::new(&xs) else {
                            continue;
                        };
                        let w = s.barycentric(xs[0], p);
                        let m = w.iter().cloned().fold(f64::INFINITY, f64::min);
                        if best
                            .as_ref()
                            .is_none_or(|(bm, bp)| m > *bm || (m == *bm && e < bp.element))
                        {
                            best = Some((
                                m,
                                Probe {
                                    element: e,
                                    weights: w,
                                },
                            ));
                        }
                    }
                }
            }
        }
        match best {
            Some((m, pr)) if m > -1e-9 => Some(pr),
            _ => None,
        }
    }
}

/// Values interpolated at a probe at the current step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeValues {
    /// Displacement from the reference position, m.
    pub disp: [f64; 3],
    /// Velocity, m/s.
    pub vel: [f64; 3],
    /// Acceleration (force over inertial mass), m/s^2.
    pub acc: [f64; 3],
    /// EOS pressure of the element, Pa.
    pub pressure: f64,
    /// Cauchy stress of the element (xx, yy, zz, xy, yz, zx), tension positive, Pa
    /// (the stress applied to the nodes: with attenuation, less the memory variables).
    pub stress: [f64; 6],
}

impl ProbeValues {
    /// The change from a reference state `base`: displacement and stress
    /// minus the reference's (velocity, acceleration and pressure as they are).
    pub fn perturbation(&self, base: &ProbeValues) -> ProbeValues {
        let mut v = *self;
        for d in 0..3 {
            v.disp[d] -= base.disp[d];
        }
        for k in 0..6 {
            v.stress[k] -= base.stress[k];
        }
        v
    }

    /// Linear interpolation between two samples: `a + s (b - a)`.
    pub fn lerp(a: &ProbeValues, b: &ProbeValues, s: f64) -> ProbeValues {
        let l3 = |x: [f64; 3], y: [f64; 3]| [0, 1, 2].map(|k| x[k] + s * (y[k] - x[k]));
        ProbeValues {
            disp: l3(a.disp, b.disp),
            vel: l3(a.vel, b.vel),
            acc: l3(a.acc, b.acc),
            pressure: a.pressure + s * (b.pressure - a.pressure),
            stress: [0, 1, 2, 3, 4, 5].map(|k| a.stress[k] + s * (b.stress[k] - a.stress[k])),
        }
    }
}

/// Evaluate a probe on the current state.
pub fn probe_values(model: &Model, p: &Probe) -> ProbeValues {
    let e = p.element as usize;
    let en = model.elems.nodes[e];
    let mut out = ProbeValues::default();
    for a in 0..4 {
        let n = en[a] as usize;
        let w = p.weights[a];
        let x = model.nodes.x[n];
        let x0 = model.nodes.x0[n];
        let v = model.velocity_now(n);
        let acc = model.acceleration(n);
        for k in 0..3 {
            out.disp[k] += w * (x[k] - x0[k]);
            out.vel[k] += w * v[k];
            out.acc[k] += w * acc[k];
        }
    }
    let el = &model.elems;
    out.pressure = el.pressure[e];
    let pq = el.pressure[e] + el.q[e];
    let d = el.dev[e];
    out.stress = [d[0] - pq, d[1] - pq, d[2] - pq, d[3], d[4], d[5]];
    if !el.memory.is_empty() {
        // With attenuation the element applies its material stress less
        // the memory variables: report what the nodes see.
        let r = model.memory_stress(e);
        for k in 0..6 {
            out.stress[k] -= r[k];
        }
    }
    out
}
