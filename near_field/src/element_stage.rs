//! Stage "elements": per element, the current shape, the velocity gradient,
//! the stress update (porous EOS, Jaumann deviatoric rate with radial return,
//! bulk viscosity; neo-Hookean for an elastic impactor), the nodal internal
//! forces, the stable time step and the stress power.
//!
//! Sign convention: the Cauchy stress is tension positive,
//! `sigma = s - (P + q) I` with `P` and `q` positive in compression.
//!
//! Stable step of an element: `dt_e = h / (Q + sqrt(Q^2 + c^2))` with `h` the
//! smallest altitude, `c = sqrt((K_t + 4/3 G) / rho)` from the *current*
//! tangent bulk modulus and `Q = c_lin c + c_quad h |div v|` in compression
//! (the usual bound for a central-difference scheme with bulk viscosity).
//! Target elements multiply it by `1 / sqrt(1 + 2 p_f)` for their normal
//! contact springs (`Model`'s `contact_dt_factor`; more against the
//! impactor); the stick springs are carried by the safety factor's limit,
//! [`largest_stable_safety`].
//!
//! Erosion: an element whose volume ratio falls below
//! `erosion_volume_ratio`, that inverts, or (target elements, with
//! `target.erosion_stretch` > 0) whose largest principal stretch exceeds
//! `erosion_stretch`, is switched off (no stress, no contact as a target);
//! its nodes keep their mass and momentum. By default they then fly on
//! untouched; with `target.eroded_nodes = "contact"` each is a contact point
//! against the active elements (see `contact::penalty`), and the element
//! keeps a stable step from its last modulus and initial altitude for
//! them. This keeps mass and momentum exact and stops one inverted tet from
//! ending a run; the count is reported.
//!
//! With `target.crush_shear = "relaxed"` a target element that is crushing
//! (its volumetric strain beyond `eps_el` and above the largest reached
//! before this step) has its deviatoric stress set to zero after the stress
//! rate update, instead of the radial return; the work it loses is in the
//! internal work like any plastic work (see `TargetConfig::crush_shear`).
//!
//! Optional effects on target elements (both exactly absent by default):
//! the depth factor `f` ([`crate::model`], "Depth-dependent stiffness")
//! multiplies the EOS pressure and tangent and the shear modulus, so the
//! stable step and the contact penalty (from `p_modulus = f (K_t + 4/3 G)`)
//! follow it; the attenuation ([`crate::material::Attenuation`]) takes the
//! memory variables off the material stress, `sigma = s - P I - sum r_k -
//! q I`, and the stress power uses that stress at both ends of the step (at
//! the start, with the memory sum the previous evaluation left), so the
//! energy it dissipates is in the internal work.
//!
//! The heap's outer continuum (`target.continuum_beyond`, [`crate::outer_continuum`])
//! evaluates the EOS at `g_K` times the volumetric strain (its tangent times
//! `g_K`) and has the shear modulus `g_G G` ([`crate::model::Elements`]'
//! `strain_scale`, `shear_scale`; exactly 1.0 elsewhere).

use crate::disjoint::DisjointSlice;
use crate::material::{Attenuation, NeoHookean};
use crate::model::{Body, MaterialSet, Model};
use crate::tet_geometry::TetShape;
use nalgebra::Matrix3;
use ranks::FixedSum;
use rayon::prelude::*;

/// Per-element result of one evaluation, summed in fixed point ([`FixedSum`]): the
/// same whatever the thread count, the chunking or the share of the
/// elements a rank evaluates.
#[derive(Clone, Debug, Default)]
pub struct ElementStageSums {
    /// Stress power (without bulk viscosity) times dt, J (rounded once).
    pub internal_work: f64,
    /// Bulk-viscosity power times dt, J (rounded once).
    pub viscous_work: f64,
    /// Newly eroded elements.
    pub eroded: usize,
    /// `internal_work` before rounding.
    pub internal_exact: FixedSum,
    /// `viscous_work` before rounding.
    pub viscous_exact: FixedSum,
}

impl ElementStageSums {
    /// Merge per-chunk `(internal, viscous, eroded)` sums.
    fn from_parts(parts: Vec<(FixedSum, FixedSum, usize)>) -> Self {
        let mut out = ElementStageSums::default();
        for p in parts {
            out.internal_exact.merge(&p.0);
            out.viscous_exact.merge(&p.1);
            out.eroded += p.2;
        }
        out.internal_work = out.internal_exact.value();
        out.viscous_work = out.viscous_exact.value();
        out
    }
}

/// Smallest stable element step and the element that sets it.
#[derive(Clone, Copy, Debug)]
pub struct StableStep {
    /// Stable step, s (before the safety factor).
    pub dt: f64,
    /// The limiting element.
    pub element: usize,
}

#[inline]
fn to_mat(s: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2])
}

#[inline]
fn from_mat(m: &Matrix3<f64>) -> [f64; 6] {
    [
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(1, 2)],
        m[(0, 2)],
    ]
}

/// The attenuation state of the target elements, for disjoint per-element
/// access from the parallel loops.
struct AttenView<'a> {
    a: Attenuation,
    memory: DisjointSlice<'a, [f64; 6]>,
    stress_ref: &'a [[f64; 6]],
}

impl<'a> AttenView<'a> {
    /// `None` without attenuation (or while it is suspended).
    fn new(
        a: Option<Attenuation>,
        memory: &'a mut [[f64; 6]],
        stress_ref: &'a [[f64; 6]],
    ) -> Option<Self> {
        match a {
            Some(a) if !memory.is_empty() => Some(AttenView {
                a,
                memory: DisjointSlice::new(memory),
                stress_ref,
            }),
            _ => None,
        }
    }
}

/// Everything one element needs that is not its own state.
#[derive(Clone, Copy)]
struct ElemInput<'a> {
    x: &'a [[f64; 3]],
    v: &'a [[f64; 3]],
    mat: &'a MaterialSet,
    dt: f64,
    rigid_impactor: bool,
    against_impactor: &'a [bool],
    impactor_stiffness: f64,
    impactor_speed: f64,
    impactor_slot_stiffness: &'a [f64],
    stiffness_scale: &'a [f64],
    strain_scale: &'a [f64],
    shear_scale: &'a [f64],
    elastic_ref: &'a [[f64; 2]],
    atten: Option<&'a AttenView<'a>>,
}

/// Mutable per-element state, bundled so that the parallel loop zips it.
struct ElemOut<'a> {
    dev: &'a mut [f64; 6],
    pressure: &'a mut f64,
    q: &'a mut f64,
    eps_max: &'a mut f64,
    peak: &'a mut f64,
    yielded: &'a mut bool,
    active: &'a mut bool,
    h: &'a mut f64,
    p_modulus: &'a mut f64,
    shape: &'a mut TetShape,
    force: &'a mut [[f64; 3]; 4],
    dt_stable: &'a mut f64,
}

/// Is the largest principal stretch of the element with current vertices
/// `x` and reference shape gradients `grad0` above `limit`? `F = sum_a x_a
/// (x) grad0_a`; the stretches are the square roots of the eigenvalues of
/// `C = F^T F`, whose trace bounds the largest from above (so the
/// eigenvalues are only computed when the trace exceeds `limit^2`).
#[inline]
fn largest_stretch_exceeds(x: &[[f64; 3]; 4], grad0: &[[f64; 3]; 4], limit: f64) -> bool {
    let f = crate::tet_geometry::deformation_gradient(x, grad0);
    let c = f.transpose() * f;
    let l2 = limit * limit;
    if c.trace() <= l2 {
        return false;
    }
    let ev = c.symmetric_eigenvalues();
    ev.max() > l2
}

#[inline]
fn element_update(
    inp: &ElemInput,
    el: usize,
    nodes: [u32; 4],
    body: Body,
    volume0: f64,
    rho0: f64,
    grad0: &[[f64; 3]; 4],
    o: ElemOut,
) -> (f64, f64, bool) {
    if !*o.active {
        *o.force = [[0.0; 3]; 4];
        *o.dt_stable = if body == Body::Target && inp.mat.eroded_nodes_contact {
            // Its nodes are contact points (`target.eroded_nodes`): step as
            // for contact springs of its last modulus over its initial
            // altitude (its shape is no longer meaningful), the bead's
            // stiffer springs included, and no farther per step than the
            // bead may move (debris is fast).
            let h0 = crate::tet_geometry::min_altitude(grad0);
            let factor = target_contact_factor(inp, el, &o, h0, rho0);
            // The debris dashpot's damping shortens it
            // (`contact::debris_law`).
            let factor = factor * inp.mat.debris.step_factor();
            let dt = factor * h0 / (o.p_modulus.max(1e-300) / rho0).sqrt();
            kinematic_limit(dt, h0, &nodes.map(|n| inp.v[n as usize]))
        } else {
            f64::INFINITY
        };
        return (0.0, 0.0, false);
    }
    let x = nodes.map(|n| inp.x[n as usize]);
    let v = nodes.map(|n| inp.v[n as usize]);
    let stretched = body == Body::Target
        && inp.mat.erosion_stretch > 0.0
        && largest_stretch_exceeds(&x, grad0, inp.mat.erosion_stretch);
    let shape = match TetShape::new(&x) {
        Some(s)
            if s.volume > inp.mat.erosion_volume_ratio * volume0
                && s.volume > 0.0
                && !stretched =>
        {
            s
        }
        _ => {
            *o.active = false;
            *o.force = [[0.0; 3]; 4];
            *o.dt_stable = f64::INFINITY;
            *o.pressure = 0.0;
            *o.q = 0.0;
            *o.dev = [0.0; 6];
            if let (Some(av), Body::Target) = (inp.atten, body) {
                // SAFETY: as for the update below (one thread per element).
                unsafe { av.memory.slice(av.a.n * el, av.a.n) }.fill([0.0; 6]);
            }
            return (0.0, 0.0, true);
        }
    };
    // Stress at the start of the step, for the trapezoidal stress power.
    let mut sigma_old = to_mat(o.dev) - Matrix3::identity() * (*o.pressure + *o.q);
    let q_old = *o.q;
    let l = shape.velocity_gradient(&v);
    let d = 0.5 * (l + l.transpose());
    let div_v = l.trace();
    let h = shape.min_altitude();
    let vol = shape.volume;
    let rho = rho0 * volume0 / vol;
    let (sigma, c) = match body {
        Body::Target => {
            let m = inp.mat;
            // Depth factor: 1.0 (exact) unless depth stiffness is on.
            let f = inp.stiffness_scale[el];
            // Outer continuum: factors on the EOS strain and on G (1.0, exact,
            // elsewhere).
            let g = inp.strain_scale[el];
            let shear = m.shear * f * inp.shear_scale[el];
            let eps = (1.0 - vol / volume0) * g;
            // An elastic far element (`target.continuum_material =
            // "elastic"`): linear about its state at first contact, at the
            // elastic bulk modulus (times the same factors), no crushing,
            // no strength cap, no bulk viscosity.
            let elastic = inp.elastic_ref.get(el).filter(|r| r[0].is_finite());
            let eps_max_before = *o.eps_max;
            let (p, k_t) = match elastic {
                Some(r) => (r[1] + m.eos.k_el * f * (eps - r[0]), m.eos.k_el * f * g),
                None => {
                    let (p, k) = m.eos.pressure_with(eps, o.eps_max, m.unloading);
                    (p * f, k * f * g)
                }
            };
            // Crushing: on the crush curve and loading this step.
            let crushing = elastic.is_none() && eps > eps_max_before && eps > m.eos.eps_el();
            // Material stress at the start of the step (for attenuation).
            let (dev0, p0) = (*o.dev, *o.pressure);
            let mut s = to_mat(o.dev);
            m.stress_rate.update(&mut s, &l, shear, inp.dt);
            if m.crush_shear_relaxed && crushing {
                // `target.crush_shear = "relaxed"`: no shear while crushing.
                if s != Matrix3::zeros() {
                    *o.yielded = true;
                }
                s = Matrix3::zeros();
            } else if elastic.is_none() && m.strength.radial_return(&mut s, p) {
                *o.yielded = true;
            }
            *o.dev = from_mat(&s);
            *o.pressure = p;
            if p > *o.peak {
                *o.peak = p;
            }
            let modulus = k_t + 4.0 / 3.0 * shear;
            *o.p_modulus = modulus;
            let c = (modulus / rho).sqrt();
            let q = if elastic.is_some() {
                0.0
            } else {
                m.viscosity.q(rho, c, h, div_v)
            };
            *o.q = q;
            let mut sigma = s - Matrix3::identity() * (p + q);
            if let Some(av) = inp.atten {
                let n = av.a.n;
                // SAFETY: element `el` is updated by one thread only (chunks
                // of the element range, or a list without repeats), and its
                // memory entries `n el .. n (el + 1)` belong to it alone.
                let mem = unsafe { av.memory.slice(n * el, n) };
                let r_old = crate::material::memory_sum(mem);
                let sref = &av.stress_ref[el];
                let dev1 = from_mat(&s);
                // Forcing: the mid-step material stress `s - P I` minus the
                // reference.
                let mut forcing = [0.0; 6];
                for c in 0..6 {
                    let (a, b) = if c < 3 {
                        (dev0[c] - p0, dev1[c] - p)
                    } else {
                        (dev0[c], dev1[c])
                    };
                    forcing[c] = 0.5 * (a + b) - sref[c];
                }
                let r_new = av.a.update(mem, &forcing, inp.dt);
                sigma -= to_mat(&r_new);
                sigma_old -= to_mat(&r_old);
            }
            (sigma, c)
        }
        Body::Impactor => {
            let nh: &NeoHookean = &inp.mat.impactor;
            let f = crate::tet_geometry::deformation_gradient(&x, grad0);
            let sigma = nh
                .cauchy(&f)
                .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
            let (lam, mu) = nh.lame();
            *o.p_modulus = lam + 2.0 * mu;
            let p = -sigma.trace() / 3.0;
            *o.pressure = p;
            *o.dev = from_mat(&(sigma + Matrix3::identity() * p));
            (sigma, ((lam + 2.0 * mu) / rho).sqrt())
        }
    };
    // Nodal internal forces f_a = -V sigma grad N_a.
    for a in 0..4 {
        let g = shape.grad[a];
        for i in 0..3 {
            o.force[a][i] =
                -vol * (sigma[(i, 0)] * g[0] + sigma[(i, 1)] * g[1] + sigma[(i, 2)] * g[2]);
        }
    }
    let qv = *o.q;
    // Trapezoidal stress power over the step, split into the bulk-viscosity
    // part and the rest.
    let mut power = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            power += 0.5 * (sigma[(i, j)] + sigma_old[(i, j)]) * d[(i, j)];
        }
    }
    let visc_power = -0.5 * (qv + q_old) * div_v;
    let internal_power = power - visc_power;
    let qq = if div_v < 0.0 {
        let m = inp.mat;
        m.viscosity.c_lin * c + m.viscosity.c_quad * h * (-div_v)
    } else {
        0.0
    };
    let factor = if body == Body::Target {
        target_contact_factor(inp, el, &o, h, rho0)
    } else {
        1.0
    };
    let mut dt_e = if body == Body::Impactor && inp.rigid_impactor {
        // A rigid body has no internal stiffness to resolve.
        f64::INFINITY
    } else {
        factor * h / (qq + (qq * qq + c * c).sqrt())
    };
    if body == Body::Impactor {
        // Kinematic limit: the impactor may not move more than a fraction of
        // its element size per step, or it would penetrate the target by a
        // large part of an element before the penalty can act.
        dt_e = kinematic_limit(dt_e, h, &v);
    }
    *o.dt_stable = dt_e;
    *o.h = h;
    *o.shape = shape;
    (
        internal_power * vol * inp.dt,
        visc_power * vol * inp.dt,
        false,
    )
}

/// Run the element stage over all elements in parallel. `dt` is the step
/// that the velocities were advanced with (the strain increment is `D dt`).
pub fn element_stage(model: &mut Model, dt: f64) -> ElementStageSums {
    let e = &mut model.elems;
    let atten = AttenView::new(model.mat.attenuation, &mut e.memory, &e.stress_ref);
    let inp = ElemInput {
        x: &model.nodes.x,
        v: &model.nodes.v,
        mat: &model.mat,
        dt,
        rigid_impactor: model.impactor.model == crate::config::ImpactorModel::Rigid,
        against_impactor: &model.against_impactor,
        impactor_stiffness: model.impactor_stiffness,
        impactor_speed: model.impactor_speed,
        impactor_slot_stiffness: &model.impactor_slot_stiffness,
        stiffness_scale: &e.stiffness_scale,
        strain_scale: &e.strain_scale,
        shear_scale: &e.shear_scale,
        elastic_ref: &e.elastic_ref,
        atten: atten.as_ref(),
    };
    // One tuple per element; results are reduced in fixed chunks.
    let parts: Vec<(FixedSum, FixedSum, usize)> = e
        .dev
        .par_chunks_mut(CHUNK)
        .zip(e.pressure.par_chunks_mut(CHUNK))
        .zip(e.q.par_chunks_mut(CHUNK))
        .zip(e.eps_max.par_chunks_mut(CHUNK))
        .zip(e.peak_pressure.par_chunks_mut(CHUNK))
        .zip(e.yielded.par_chunks_mut(CHUNK))
        .zip(e.active.par_chunks_mut(CHUNK))
        .zip(e.h.par_chunks_mut(CHUNK))
        .zip(e.p_modulus.par_chunks_mut(CHUNK))
        .zip(e.shape.par_chunks_mut(CHUNK))
        .zip(e.force.par_chunks_mut(CHUNK))
        .zip(e.dt_stable.par_chunks_mut(CHUNK))
        .enumerate()
        .map(
            |(ci, (((((((((((dev, pr), q), em), pk), yl), ac), h), pm), sh), fo), dts))| {
                let mut sums = (FixedSum::new(), FixedSum::new(), 0usize);
                for k in 0..dev.len() {
                    let el = ci * CHUNK + k;
                    let (w, wv, er) = element_update(
                        &inp,
                        el,
                        e.nodes[el],
                        e.body[el],
                        e.volume0[el],
                        e.density0[el],
                        &e.grad0[el],
                        ElemOut {
                            dev: &mut dev[k],
                            pressure: &mut pr[k],
                            q: &mut q[k],
                            eps_max: &mut em[k],
                            peak: &mut pk[k],
                            yielded: &mut yl[k],
                            active: &mut ac[k],
                            h: &mut h[k],
                            p_modulus: &mut pm[k],
                            shape: &mut sh[k],
                            force: &mut fo[k],
                            dt_stable: &mut dts[k],
                        },
                    );
                    sums.0.add(w);
                    sums.1.add(wv);
                    sums.2 += er as usize;
                }
                sums
            },
        )
        .collect();
    ElementStageSums::from_parts(parts)
}

/// The element stage on the listed elements only (no repeats), element `e`
/// with the strain increment over `dt_of(e)` (the time since its previous
/// evaluation), velocities from `v` (the model's when `None`). Used by the
/// local time stepping.
pub fn element_stage_list(
    model: &mut Model,
    list: &[u32],
    dt_of: &(dyn Fn(usize) -> f64 + Sync),
    v: Option<&[[f64; 3]]>,
) -> ElementStageSums {
    use crate::disjoint::DisjointSlice as D;
    let e = &mut model.elems;
    let atten = AttenView::new(model.mat.attenuation, &mut e.memory, &e.stress_ref);
    let base = ElemInput {
        x: &model.nodes.x,
        v: v.unwrap_or(&model.nodes.v),
        mat: &model.mat,
        dt: 0.0,
        rigid_impactor: model.impactor.model == crate::config::ImpactorModel::Rigid,
        against_impactor: &model.against_impactor,
        impactor_stiffness: model.impactor_stiffness,
        impactor_speed: model.impactor_speed,
        impactor_slot_stiffness: &model.impactor_slot_stiffness,
        stiffness_scale: &e.stiffness_scale,
        strain_scale: &e.strain_scale,
        shear_scale: &e.shear_scale,
        elastic_ref: &e.elastic_ref,
        atten: atten.as_ref(),
    };
    let (nodes, body, volume0, density0, grad0) =
        (&e.nodes, &e.body, &e.volume0, &e.density0, &e.grad0);
    let dev = D::new(&mut e.dev);
    let pressure = D::new(&mut e.pressure);
    let q = D::new(&mut e.q);
    let eps_max = D::new(&mut e.eps_max);
    let peak = D::new(&mut e.peak_pressure);
    let yielded = D::new(&mut e.yielded);
    let active = D::new(&mut e.active);
    let h = D::new(&mut e.h);
    let p_modulus = D::new(&mut e.p_modulus);
    let shape = D::new(&mut e.shape);
    let force = D::new(&mut e.force);
    let dt_stable = D::new(&mut e.dt_stable);
    let parts: Vec<(FixedSum, FixedSum, usize)> = list
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut sums = (FixedSum::new(), FixedSum::new(), 0usize);
            for &el in chunk {
                let el = el as usize;
                let inp = ElemInput {
                    dt: dt_of(el),
                    ..base
                };
                // SAFETY: the list has no repeats: element `el`'s entries are
                // written by this thread only.
                let o = unsafe {
                    ElemOut {
                        dev: dev.get(el),
                        pressure: pressure.get(el),
                        q: q.get(el),
                        eps_max: eps_max.get(el),
                        peak: peak.get(el),
                        yielded: yielded.get(el),
                        active: active.get(el),
                        h: h.get(el),
                        p_modulus: p_modulus.get(el),
                        shape: shape.get(el),
                        force: force.get(el),
                        dt_stable: dt_stable.get(el),
                    }
                };
                let (w, wv, er) = element_update(
                    &inp,
                    el,
                    nodes[el],
                    body[el],
                    volume0[el],
                    density0[el],
                    &grad0[el],
                    o,
                );
                sums.0.add(w);
                sums.1.add(wv);
                sums.2 += er as usize;
            }
            sums
        })
        .collect();
    ElementStageSums::from_parts(parts)
}

/// Bytes the element stage moves per element evaluation, from the array
/// types: per element its state (read and written), reference data (read)
/// and its four nodes' positions and velocities (read).
pub fn bytes_per_element_step() -> usize {
    use std::mem::size_of;
    let read_write = size_of::<[f64; 6]>() // dev
        + 4 * size_of::<f64>() // pressure, q, eps_max, peak
        + 2 * size_of::<bool>() // yielded, active
        + 2 * size_of::<f64>() // h, p_modulus
        + size_of::<TetShape>()
        + size_of::<[[f64; 3]; 4]>() // force
        + size_of::<f64>(); // dt_stable
    let read = size_of::<[u32; 4]>() + 1 + 2 * size_of::<f64>() + size_of::<[[f64; 3]; 4]>();
    let nodes = 4 * 2 * size_of::<[f64; 3]>();
    2 * read_write + read + nodes
}

/// The largest `time.safety` that keeps the contact heap stable with the
/// stick springs of `contact.tangential_ratio` = `t_r`: `1 / sqrt(1 + t_r)`.
///
/// The stable step of a target element (`Elements::dt_stable`, the module
/// docs) counts the normal penalty springs only: a node is held by
/// the element (`c / h`) and by springs of `k_n = p_f M / h` on its faces, so
/// `omega^2 = (1 + 2 p_f) c^2 / h^2`. The stick springs (`k_t = t_r k_n`,
/// tangential to each face) add to the same node: a vertex lies on three
/// faces whose normals differ, so one face's stick acts along another's
/// normal, and `omega^2 = (1 + 2 p_f (1 + t_r)) c^2 / h^2`, which is at most
/// `(1 + t_r)` times the counted one. The safety factor carries this
/// (`dt_stable` was left as it is so that the calibrated runs keep their
/// steps): `safety < 1 / sqrt(1 + t_r)` (0.707 at the default `t_r = 1`).
///
/// Measured (`tests/verify_stable_step.rs`): a uniform heap of Kuhn
/// tetrahedra, every element at the same step, goes unstable at a safety of
/// 0.9-1.0 without stick and at 0.7-0.8 with `t_r = 1` (predicted 1 and
/// `sqrt(13 / 25)` = 0.72 at `p_f` = 5.5; at `p_f` = 2, 0.75). The element
/// bound itself (`t_r` = 0) is thus within 10 % of the heap's critical step.
pub fn largest_stable_safety(tangential_ratio: f64) -> f64 {
    1.0 / (1.0 + tangential_ratio.max(0.0)).sqrt()
}

/// The factor on a target element's stable step for its contact springs,
/// `1 / sqrt(1 + 2 p_f ratio)`: `ratio` 1 for the heap's own penalty, more
/// against the impactor (its springs are stiffer by the ratio of their
/// penalty to the element's own, `own = M / h`; the frequency of a node held
/// by them scales with the square root): the impactor's `M / h` with the
/// stiffer rule, `rho v^2 / (beta p_f)` at the impactor's speed with the
/// dynamic one.
fn target_contact_factor(inp: &ElemInput, el: usize, o: &ElemOut, h: f64, rho0: f64) -> f64 {
    if !inp.against_impactor[el] {
        return inp.mat.contact_dt_factor;
    }
    let own = o.p_modulus.max(1e-300) / h;
    let mut ratio = 1.0f64;
    if inp.impactor_stiffness > 0.0 {
        ratio = ratio.max(inp.impactor_stiffness / own);
    }
    if inp.mat.dynamic_overlap > 0.0 {
        ratio = ratio.max(
            rho0 * inp.impactor_speed * inp.impactor_speed
                / (inp.mat.dynamic_overlap * inp.mat.penalty_factor * h * own),
        );
        // With the incremental normal law, slots keep the stiffness of their
        // first contact (per unit area, 0.5 p_f k).
        let ks = inp.impactor_slot_stiffness[el];
        if ks > 0.0 {
            ratio = ratio.max(ks / (0.5 * inp.mat.penalty_factor * own));
        }
    }
    1.0 / (1.0 + 2.0 * inp.mat.penalty_factor * ratio).sqrt()
}

/// Largest fraction of its smallest altitude that an impactor element may
/// travel in one step (before the safety factor).
pub const KINEMATIC_FRACTION: f64 = 0.5;

/// `dt` capped so that the fastest of the vertices (velocities `v`, m/s)
/// travels at most [`KINEMATIC_FRACTION`] of the altitude `h` (m) per step;
/// `dt` itself when none moves.
fn kinematic_limit(dt: f64, h: f64, v: &[[f64; 3]; 4]) -> f64 {
    let vmax = v
        .iter()
        .map(|w| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt())
        .fold(0.0, f64::max);
    if vmax > 0.0 {
        dt.min(KINEMATIC_FRACTION * h / vmax)
    } else {
        dt
    }
}

pub use crate::disjoint::CHUNK;

/// The smallest stable element step (ties broken by the lower index).
pub fn stable_step(model: &Model) -> StableStep {
    let (dt, element) = model
        .elems
        .dt_stable
        .par_iter()
        .enumerate()
        .map(|(i, &d)| (d, i))
        .reduce(
            || (f64::INFINITY, usize::MAX),
            |a, b| if (b.0, b.1) < (a.0, a.1) { b } else { a },
        );
    StableStep { dt, element }
}

#[cfg(test)]
mod tests {
    use super::largest_stretch_exceeds;
    use crate::tet_geometry::TetShape;

    /// A rotated tet stretched by `s` along one axis: the check fires just
    /// above `s`, never below it (the reference is the definition of the
    /// principal stretch: a uniaxial stretch `s` times a rotation).
    #[test]
    fn stretch_check_matches_a_rotated_uniaxial_stretch() {
        let x0 = [
            [0.0, 0.0, 0.0],
            [1e-3, 0.0, 0.0],
            [0.2e-3, 0.9e-3, 0.0],
            [0.3e-3, 0.2e-3, 0.8e-3],
        ];
        let grad0 = TetShape::new(&x0).expect("valid tet").grad;
        let (c, s_) = (0.6f64, 0.8f64);
        for stretch in [1.0, 1.7, 3.0] {
            let x = x0.map(|p| {
                let q = [p[0] * stretch, p[1], p[2]];
                // Rotation by 53 degrees about z.
                [c * q[0] - s_ * q[1], s_ * q[0] + c * q[1], q[2]]
            });
            assert!(!largest_stretch_exceeds(&x, &grad0, stretch * 1.001));
            if stretch > 1.0 {
                assert!(largest_stretch_exceeds(&x, &grad0, stretch * 0.999));
            }
        }
    }
}
