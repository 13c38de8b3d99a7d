//! The normal contact law of one quadrature slot: how the penetration depth
//! `d` of a face point in an element becomes a normal traction.
//!
//! Two laws, chosen by `contact.normal_law`:
//!
//! - `total` (when the key is absent): `t = k d`, `k` the pair's penalty
//!   per unit area now, times the slot's area now. The
//!   penalty follows the elements' tangent modulus (and, with
//!   `contact.dynamic_overlap`, the impactor's speed), so `k` changes while
//!   a spring is compressed. A rise of `k` at a fixed `d` raises the force
//!   at once with no work done on it: the spring then gives back more than
//!   it took, `(k_2 / k_1)` times its stored energy. At the fully compacted
//!   state the tangent is ~1e4 times the fresh one; measured on a 3 mm
//!   mesh at the impact (Table 1 run 1, no gravity, 0.3 ms), the contact
//!   forces did a net -7 J of work (the springs created energy) and
//!   friction dissipated 18-32 J of a 10.9 J impact, with either stiffer
//!   impactor rule.
//! - `incremental` (the embedded default's): a hypoelastic spring with
//!   memory. Per slot the history
//!   holds the traction `t`, the depth `d_prev` at the last evaluation and
//!   the stiffness `k_h`, the largest penalty the slot has seen since it
//!   came into contact (a ratchet). At each evaluation
//!   `k_h = max(k_h, k)`, `t = max(0, t + k_h (d - d_prev))`. A stiffness
//!   rise changes only the slope of what follows, never the force now, and
//!   since the slope never falls while the slot is in contact the unloading
//!   line is at least as steep as any part of the loading path: along any
//!   path the work done on the spring is at least its stored energy
//!   `t^2 / (2 k_h)`, and what the spring returns never exceeds what it took
//!   (the unit tests check this on random paths). The price: where the
//!   stiffness rose, the spring stops pushing (`t = 0`) while a residual
//!   overlap remains, like an indentation; and with a constant penalty the
//!   two laws agree (`t = k d` to round-off).
//!
//! With the incremental law the dynamic impactor penalty
//! (`contact.dynamic_overlap`) is fixed per slot at its first contact, with
//! the impactor's speed then: the early, fast contacts keep their stiff
//! springs while the bead slows, later ones are softer, and no spring is
//! stiffened while it is loaded. The stable step of a target element takes
//! the stiffest slot it has against the impactor
//! ([`crate::contact::ContactState::mark_against_impactor`]).
//!
//! The slot's area. A face point carries the force `t a`, `a` its share of
//! the face's area projected on the contact plane (`contact::penalty`),
//! which changes as the faces turn. Taken as it is at each evaluation, a
//! rise of `a` under load raises the force with no work done on it, like a
//! stiffness rise with the total law. The incremental law ratchets `a` as
//! it does `k`: `a_h = max(a_h, a)`, and where `a_h` rises the traction is
//! scaled by `a_old / a_new`, so the force now is unchanged and only the
//! slope of what follows (`k_h a_h`) rises. In force units the spring is
//! then the same ratchet as above: it stores `(t a_h)^2 / (2 k_h a_h)` and
//! never returns more than it took. Measured in the frictionless elastic
//! collision of two blocks (`tests/verify_energy.rs`, contact work less the
//! energy still stored, over the initial kinetic energy): the total law
//! created energy (-7.6 % net work; 118 % of the initial kinetic energy at
//! the end with the projection weights unclamped), the incremental law
//! with the area taken as it is -15.8 %, with the ratcheted area -0.15 %.
//!
//! The history of a slot is `[t, d_prev, k_h, a_h]` (Pa, m, Pa/m, m^2); all
//! zero means "not in contact", and it is zeroed whenever the point is found
//! outside.

/// Per slot: traction (Pa), depth at the last evaluation (m), the
/// ratcheted stiffness (Pa/m) and the ratcheted area (m^2); zeros when not
/// in contact.
pub type NormalHistory = [f64; 4];

/// A slot out of contact.
pub const NO_CONTACT: NormalHistory = [0.0; 4];

pub use crate::config::NormalLaw;

/// The incremental law: update `hist` for depth `d` (m, > 0) and the
/// current penalty `k` (Pa/m), and return the traction (Pa). A fresh
/// history (all zero) starts from `d_prev = max(0, d - entry)`, `entry` (m)
/// the depth the point can have travelled into the element since the last
/// evaluation (its approach speed times the interval): a point that came in
/// within that time gets `k d`, as with the total law; one found deeper
/// (a new candidate pair, the node of a freshly eroded element) is not
/// thrown out by a spring that was never compressed: that jump would be
/// energy from nothing.
#[inline]
pub fn incremental_traction(hist: &mut NormalHistory, k: f64, d: f64, entry: f64) -> f64 {
    incremental_force(hist, k, 1.0, d, entry)
}

/// The incremental law for a slot of area `a` (m^2, > 0) now: as
/// [`incremental_traction`], with the area ratcheted like the stiffness
/// (module docs); returns the force (N).
#[inline]
pub fn incremental_force(hist: &mut NormalHistory, k: f64, a: f64, d: f64, entry: f64) -> f64 {
    if hist[2] == 0.0 {
        hist[1] = (d - entry).max(0.0);
    }
    let kh = hist[2].max(k);
    let ah = hist[3].max(a);
    // A larger area keeps the force now: only the slope of what follows rises.
    let t0 = if ah > hist[3] && hist[3] > 0.0 {
        hist[0] * hist[3] / ah
    } else {
        hist[0]
    };
    let t = (t0 + kh * (d - hist[1])).max(0.0);
    *hist = [t, d, kh, ah];
    t * ah
}

/// Stored energy per unit area of a slot (J/m^2): `t^2 / (2 k_h)`.
#[inline]
pub fn stored_energy_density(hist: &NormalHistory) -> f64 {
    if hist[2] > 0.0 {
        0.5 * hist[0] * hist[0] / hist[2]
    } else {
        0.0
    }
}

/// Stored energy of a slot (J): `t^2 a_h / (2 k_h)`.
#[inline]
pub fn stored_energy(hist: &NormalHistory) -> f64 {
    stored_energy_density(hist) * hist[3]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), enough for test paths.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn constant_penalty_is_the_total_law() {
        let mut h = NO_CONTACT;
        let k = 3.7e10;
        for &d in &[1e-6, 4e-6, 2.5e-6, 7e-6, 1e-7] {
            let t = incremental_traction(&mut h, k, d, d);
            assert!(
                (t - k * d).abs() <= 1e-12 * k * d,
                "d {d}: {t} vs {}",
                k * d
            );
        }
    }

    /// Loaded at `k1` to `d1`, then the penalty rises 1e4-fold and the slot
    /// unloads. Each expectation is independent of the code under test:
    /// - the work done on the spring, integrated numerically along the
    ///   loading path (trapezoid, exact for the linear branch), is the
    ///   linear spring's `k1 d1^2 / 2`, and equals the energy the slot
    ///   reports as stored (`stored_energy_density`);
    /// - the force is continuous at the stiffness rise (the module docs: a
    ///   rise changes only the slope of what follows): `k1 d1` before and
    ///   after, not the total law's `k2 d1`;
    /// - after the rise the unloading slope is `k2`: one small unloading
    ///   step `e` drops the traction by `k2 e`, the traction reaches zero at
    ///   `d1 - k1 d1 / k2`, and the energy given back, integrated
    ///   numerically along the unloading path, is the triangle
    ///   `(k1 d1)^2 / (2 k2)` = `k1 / k2` of what was absorbed (to 1e-5:
    ///   the trapezoid over the 1e-13 m step across the zero crossing errs
    ///   by at most `k2 e^2 / 2`, 1e-6 of the triangle), the rest staying
    ///   as the residual overlap (an indentation);
    /// - the stored energy after the rise is that same triangle.
    #[test]
    fn a_stiffness_rise_under_load_changes_no_force_now() {
        let (k1, k2, d1) = (1e10, 1e14, 1e-6);
        let mut h = NO_CONTACT;
        // Load in 1000 steps, each entering by one step (a point that came in
        // within the interval gets k d).
        let n = 1000;
        let step = d1 / n as f64;
        let (mut absorbed, mut t_prev, mut d_prev) = (0.0, 0.0, 0.0);
        let mut t1 = 0.0;
        for i in 1..=n {
            let d = d1 * i as f64 / n as f64;
            t1 = incremental_traction(&mut h, k1, d, step);
            absorbed += 0.5 * (t1 + t_prev) * (d - d_prev);
            t_prev = t1;
            d_prev = d;
        }
        let e_lin = 0.5 * k1 * d1 * d1;
        assert!(
            (absorbed / e_lin - 1.0).abs() < 1e-9,
            "{absorbed} vs {e_lin}"
        );
        assert!((t1 / (k1 * d1) - 1.0).abs() < 1e-9, "{t1} vs {}", k1 * d1);
        let stored = stored_energy_density(&h);
        assert!(
            (stored / absorbed - 1.0).abs() < 1e-9,
            "{stored} vs {absorbed}"
        );
        // The rise: no force change at the same depth.
        let t_after = incremental_traction(&mut h, k2, d1, 0.0);
        assert_eq!(t_after, t1);
        assert!(t_after < 1e-3 * k2 * d1);
        let tri = 0.5 * t1 * t1 / k2;
        assert!(
            (stored_energy_density(&h) / tri - 1.0).abs() < 1e-9,
            "stored after the rise {} vs {tri}",
            stored_energy_density(&h)
        );
        // One small unloading step: the slope is k2 now.
        let e = 1e-13;
        let t_e = incremental_traction(&mut h, k2, d1 - e, 0.0);
        assert!(
            ((t1 - t_e) / (k2 * e) - 1.0).abs() < 1e-6,
            "unloading slope {} vs {k2}",
            (t1 - t_e) / e
        );
        // Unload to d = 0 in steps of 1e-13 m across the zero crossing (1e-10
        // m below d1), then coarsely; trapezoidal work.
        let d_zero = d1 - t1 / k2;
        let (mut returned, mut t_prev, mut d_prev) = (0.5 * (t1 + t_e) * e, t_e, d1 - e);
        let mut d_first_zero = None;
        let mut path: Vec<f64> = (2..=2000).map(|i| d1 - i as f64 * e).collect();
        path.extend((1..=1000).map(|i| (d1 - 2000.0 * e) * (1.0 - i as f64 / 1000.0)));
        for d in path {
            let t = incremental_traction(&mut h, k2, d.max(1e-30), 0.0);
            returned += 0.5 * (t + t_prev) * (d_prev - d);
            if t == 0.0 && d_first_zero.is_none() {
                d_first_zero = Some(d);
            }
            t_prev = t;
            d_prev = d;
        }
        let dz = d_first_zero.expect("the traction reaches zero");
        assert!(
            dz <= d_zero && dz > d_zero - 1.0001 * e,
            "zero at {dz}, expected {d_zero}"
        );
        assert!(
            (returned / tri - 1.0).abs() < 1e-5,
            "returned {returned} vs (k1 d1)^2 / (2 k2) = {tri}"
        );
        assert!((returned / absorbed - k1 / k2).abs() < 1e-5 * k1 / k2);
        assert_eq!(stored_energy_density(&h), 0.0);
    }

    #[test]
    fn a_point_found_deep_inside_starts_from_its_last_travel() {
        // Entered 0.1 um in the last interval but found 5 um deep: the
        // spring holds k * 0.1 um, not k * 5 um.
        let mut h = NO_CONTACT;
        let k = 2e10;
        let t = incremental_traction(&mut h, k, 5e-6, 1e-7);
        assert!((t - k * 1e-7).abs() <= 1e-9 * t, "{t}");
        // And then follows the law from there.
        let t = incremental_traction(&mut h, k, 6e-6, 1e-7);
        assert!((t - k * 1.1e-6).abs() <= 1e-9 * t, "{t}");
    }

    #[test]
    fn no_path_returns_more_than_it_took() {
        // Random depth paths with random stiffness changes (rises and
        // falls): the work done on the spring is never less than the energy it stores (to round-off), so the
        // spring is a sink, never a source. Reference: the argument in the
        // module doc (unloading slope >= every loading slope).
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for path in 0..200 {
            let mut h = NO_CONTACT;
            let (mut work, mut d_prev, mut t_prev) = (0.0, 0.0, 0.0);
            // Sum of |increments|: the scale of the sum's round-off.
            let mut scale = 0.0f64;
            let mut k = 1e10 * (1.0 + 10.0 * rng.next());
            let mut d = 0.0f64;
            for _ in 0..500 {
                if rng.next() < 0.05 {
                    k *= 10f64.powf(3.0 * (rng.next() - 0.3));
                }
                d = (d + 2e-7 * (rng.next() - 0.45)).max(1e-12);
                let t = incremental_traction(&mut h, k, d, 2e-7);
                // The work of this increment along the law's own path: a
                // straight line of slope k_h, or, where the traction hit
                // zero, the unloading to zero and nothing after it.
                let dw = if t > 0.0 {
                    0.5 * (t + t_prev) * (d - d_prev)
                } else {
                    -0.5 * t_prev * t_prev / h[2]
                };
                work += dw;
                scale += dw.abs();
                let stored = stored_energy_density(&h);
                assert!(
                    work >= stored - 1e-12 * scale,
                    "path {path}: work {work} < stored {stored}"
                );
                d_prev = d;
                t_prev = t;
            }
        }
    }
}
