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

/// The start of an incremental step for penalty `k` (Pa/m), area `a`
/// (m^2) and depth `d` (m): a fresh slot starts from `d - entry` (see
/// [`incremental_traction`]); returns the ratcheted stiffness and area and
/// the traction now, rescaled where the area rose (a larger area keeps the
/// force now: only the slope of what follows rises).
#[inline]
fn ratchet(hist: &mut NormalHistory, k: f64, a: f64, d: f64, entry: f64) -> (f64, f64, f64) {
    if hist[2] == 0.0 {
        hist[1] = (d - entry).max(0.0);
    }
    let kh = hist[2].max(k);
    let ah = hist[3].max(a);
    let t0 = if ah > hist[3] && hist[3] > 0.0 {
        hist[0] * hist[3] / ah
    } else {
        hist[0]
    };
    (kh, ah, t0)
}

/// The incremental law for a slot of area `a` (m^2, > 0) now: as
/// [`incremental_traction`], with the area ratcheted like the stiffness
/// (module docs); returns the force (N).
#[inline]
pub fn incremental_force(hist: &mut NormalHistory, k: f64, a: f64, d: f64, entry: f64) -> f64 {
    let (kh, ah, t0) = ratchet(hist, k, a, d, entry);
    let t = (t0 + kh * (d - hist[1])).max(0.0);
    *hist = [t, d, kh, ah];
    t * ah
}

/// The incremental law with a hysteretic unloading: as
/// [`incremental_force`], but an unloading step (the depth falls) drops
/// the traction `unload` (>= 1) times as steeply as the loading line
/// rises. Returns the force (N) and the energy the step dissipated (J):
/// a loading step stores only `1 / unload` of the work done on it
/// (`stored_energy_unloading`), the rest is lost; an unloading step gives
/// back what it stored. With `unload = 1` it is [`incremental_force`]
/// exactly, with no loss.
#[inline]
pub fn hysteretic_force(
    hist: &mut NormalHistory,
    k: f64,
    a: f64,
    d: f64,
    entry: f64,
    unload: f64,
) -> (f64, f64) {
    if unload == 1.0 {
        return (incremental_force(hist, k, a, d, entry), 0.0);
    }
    let (kh, ah, t0) = ratchet(hist, k, a, d, entry);
    let dd = d - hist[1];
    let slope = if dd < 0.0 { unload * kh } else { kh };
    let t = (t0 + slope * dd).max(0.0);
    let lost = if t > t0 {
        (1.0 - 1.0 / unload) * (t * t - t0 * t0) / (2.0 * kh) * ah
    } else {
        0.0
    };
    *hist = [t, d, kh, ah];
    (t * ah, lost)
}

/// Stored energy of a slot with the hysteretic unloading `unload` (J):
/// `t^2 a_h / (2 unload k_h)`, what its unloading line gives back.
#[inline]
pub fn stored_energy_unloading(hist: &NormalHistory, unload: f64) -> f64 {
    stored_energy(hist) / unload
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

    /// The hysteretic unloading: loaded at `k` to `d1` and unloaded, a slot
    /// with `unload = L` gives back `1 / L` of the work done on it and
    /// reports the rest as lost, at every step of a random path the work
    /// done on it (trapezoid, exact on each linear branch) equals the change
    /// of its stored energy plus what it lost (to 1e-9 of the work, steps
    /// that cross zero traction excluded: the trapezoid is not exact
    /// there), and with `L = 1` it is the incremental law bitwise.
    /// Reference: a bilinear spring, loading slope `k`, unloading slope
    /// `L k` (Walton and Braun 1986, J. Rheol. 30, 949: restitution
    /// `1 / sqrt(L)`), integrated by hand.
    #[test]
    fn the_hysteretic_unloading_gives_back_a_fraction_and_books_the_rest() {
        let (k, a, d1, l) = (2e10, 1e-6, 1e-6, 100.0);
        let mut h = NO_CONTACT;
        let n = 100;
        let mut lost = 0.0;
        let mut work = 0.0;
        let mut f_prev = 0.0;
        for i in 1..=n {
            let d = d1 * i as f64 / n as f64;
            let (f, dl) = hysteretic_force(&mut h, k, a, d, d1 / n as f64, l);
            work += 0.5 * (f + f_prev) * d1 / n as f64;
            f_prev = f;
            lost += dl;
        }
        let e_lin = 0.5 * k * a * d1 * d1;
        assert!((work / e_lin - 1.0).abs() < 1e-9, "{work} vs {e_lin}");
        assert!((lost / ((1.0 - 1.0 / l) * e_lin) - 1.0).abs() < 1e-9);
        let stored = stored_energy_unloading(&h, l);
        assert!((stored / (e_lin / l) - 1.0).abs() < 1e-9);
        // Unload: the force falls L times as fast and reaches zero at
        // d1 (1 - 1 / L); what comes back is the stored triangle.
        let mut back = 0.0;
        let m = 1000;
        let step = d1 / l / m as f64;
        for i in 1..=m {
            let d = d1 - step * i as f64;
            let (f, dl) = hysteretic_force(&mut h, k, a, d, 0.0, l);
            assert_eq!(dl, 0.0);
            back += 0.5 * (f + f_prev) * step;
            f_prev = f;
        }
        assert!(f_prev.abs() < 1e-6 * k * a * d1, "{f_prev}");
        assert!(
            (back / (e_lin / l) - 1.0).abs() < 1e-6,
            "{back} vs {}",
            e_lin / l
        );
        // Random paths: work = change of stored + lost, step by step.
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let mut h = NO_CONTACT;
        let (mut d_prev, mut f_prev) = (0.0f64, 0.0f64);
        let mut checked = 0;
        for _ in 0..20_000 {
            let d = (d_prev + (rng.next() - 0.45) * 1e-7).max(1e-9);
            let kk = k * (1.0 + rng.next());
            let (e0, kh0) = (stored_energy_unloading(&h, l), h[2]);
            let (f, dl) = hysteretic_force(&mut h, kk, a, d, 1e-7, l);
            let w = 0.5 * (f + f_prev) * (d - d_prev);
            let de = stored_energy_unloading(&h, l) - e0;
            // Skip steps that cross zero, and those where the stiffness rose
            // (a ratchet keeps the force and steepens what follows: the
            // change is in the stored energy, not in work).
            if f > 0.0 && f_prev > 0.0 && h[2] == kh0 {
                let scale = w.abs().max(de.abs()).max(dl);
                assert!(
                    (w - de - dl).abs() <= 1e-9 * scale,
                    "work {w:e} != stored change {de:e} + lost {dl:e}"
                );
                checked += 1;
            }
            d_prev = d;
            f_prev = f;
        }
        assert!(checked > 1000, "only {checked} steps checked");
        // L = 1 is the incremental law.
        let (mut p, mut q) = (NO_CONTACT, NO_CONTACT);
        for i in 0..200 {
            let d = 1e-7 * (1.0 + (i as f64 * 0.37).sin());
            let (f, dl) = hysteretic_force(&mut p, k, a, d, 1e-8, 1.0);
            assert_eq!(f, incremental_force(&mut q, k, a, d, 1e-8));
            assert_eq!(dl, 0.0);
        }
    }
}
