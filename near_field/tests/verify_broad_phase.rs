//! Verification: the incremental broad phase (`ContactState::refresh`: only
//! elements that moved more than half their buffer get new boxes and pairs)
//! finds every contact a rebuild from scratch finds.
//!
//! A discrete impact (the quick config's material, the rigid bead at
//! 980 m/s) is stepped with the incremental updates; every few steps a copy
//! of the state is given a full rebuild, and the contact forces of both
//! candidate lists are evaluated on the same state. Reference: the full
//! rebuild; the contact force on every element vertex must agree to
//! round-off (1e-9 of the largest).

mod common;

use common::*;
use near_field::contact::contact_stage;

#[test]
fn incremental_updates_find_every_contact() {
    let mut s = discrete_impact(0.06, [0.0; 3]);
    let mut checked = 0;
    for step in 0..400 {
        s.step().expect("stable");
        if step % 40 != 39 {
            continue;
        }
        let mut inc = s.contact.clone();
        inc.refresh(&s.model, s.dt);
        let mut full = s.contact.clone();
        full.rebuild(&s.model, s.dt);
        contact_stage(&s.model, &mut inc, s.dt_prev);
        contact_stage(&s.model, &mut full, s.dt_prev);
        let mut scale = 0.0f64;
        let mut worst = 0.0f64;
        for e in 0..s.model.n_elems() {
            for a in 0..4 {
                let fi = inc.element_vertex_force(e, a);
                let ff = full.element_vertex_force(e, a);
                for d in 0..3 {
                    scale = scale.max(ff[d].abs());
                    worst = worst.max((fi[d] - ff[d]).abs());
                }
            }
        }
        println!(
            "step {step}: {} pairs incremental, {} from scratch, force difference {worst:.3e} of {scale:.3e} N",
            inc.pairs.len(),
            full.pairs.len()
        );
        assert!(scale > 0.0, "no contact at step {step}");
        assert!(
            worst <= 1e-9 * scale,
            "step {step}: {worst} N against {scale} N"
        );
        checked += 1;
    }
    assert!(
        s.contact.partial_rebuilds > 0,
        "no incremental update was exercised"
    );
    assert!(checked >= 5);
}
