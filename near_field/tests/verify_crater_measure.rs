//! Verification: the impact outcome's crater measure
//! (`near_field::impact_outcome`) reads a crater carved by hand.
//!
//! The case: the small discrete sector of the tests (`discrete_impact`:
//! 5 cm, graded 4 -> 8 mm, the bead touching the surface), its pre-impact
//! state recorded, then a paraboloid bowl of depth `d` = 2 cm and radius `R`
//! = 1.5 cm excavated by moving every target node above the bowl 5 cm up
//! with an upward speed of 1 m/s (ejecta: above the surface and rising
//! faster than `sqrt(2 g a)` = 0.25 m/s), and the bead set on the floor.
//!
//! Reference: the bowl itself. The floor on the axis is the highest node
//! left below the bowl within half a bead radius `a` of the axis, so the
//! depth read lies between the bowl's level at `a / 2` (`0.989 d`) and `d +
//! h` (`h` = 4 mm, the mesh size there). The
//! radius is the inner edge of the surface left: the surface nodes from
//! `R` out stay where they were, so it lies between `R` and `R` plus one
//! surface node spacing (at most 8 mm here).

mod common;

use common::*;
use near_field::impact_outcome::{measure, PreImpact};
use near_field::model::Model;

const DEPTH: f64 = 0.02;
const RADIUS: f64 = 0.015;
const H: f64 = 0.004;

/// The bowl's level at horizontal distance `r`, m (negative below the
/// surface; 0 beyond `RADIUS`).
fn bowl(r: f64) -> f64 {
    if r < RADIUS {
        -DEPTH * (1.0 - (r / RADIUS).powi(2))
    } else {
        0.0
    }
}

/// Excavate the bowl in `model` (target nodes above it fly up as ejecta) and
/// set the bead's lowest point on its floor.
fn excavate(model: &mut Model) {
    for n in 0..model.n_target_nodes {
        let x = model.nodes.x[n];
        let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
        if x[2] > bowl(r) + 1e-9 {
            model.nodes.x[n][2] += 0.05;
            model.nodes.v[n][2] = 1.0;
        }
    }
    let imp = &model.impactor;
    let range = imp.first_node..imp.first_node + imp.n_nodes;
    let zmin = model.nodes.x[range.clone()]
        .iter()
        .map(|x| x[2])
        .fold(f64::INFINITY, f64::min);
    for n in range {
        model.nodes.x[n][2] += -DEPTH - zmin;
    }
}

#[test]
fn the_crater_measure_reads_a_carved_bowl() {
    let mut s = discrete_impact(0.05, [0.0; 3]);
    let pre = PreImpact::record(&s.model);
    excavate(&mut s.model);
    let o = measure(&s.model, &pre, 0.0, 980.0);
    println!("{o}");
    assert!(
        o.crater_depth >= -bowl(0.5 * 3.15e-3) && o.crater_depth <= DEPTH + H,
        "crater depth {:.4} m, the bowl's {DEPTH} m (mesh {H} m)",
        o.crater_depth
    );
    assert!(
        o.crater_radius >= RADIUS - 1e-9 && o.crater_radius <= RADIUS + 2.0 * H,
        "crater radius {:.4} m, the bowl's {RADIUS} m",
        o.crater_radius
    );
    assert!((o.bead_depth - DEPTH).abs() < 1e-9);
}

/// Loose debris (nodes of eroded elements) lying in the hole is no floor:
/// the depth is that of the bowl's floor still. The same nodes of an intact
/// element would fill the hole (an apparent crater), which is the
/// difference the measure makes.
#[test]
fn loose_debris_in_the_hole_is_no_floor() {
    let mut s = discrete_impact(0.05, [0.0; 3]);
    let pre = PreImpact::record(&s.model);
    excavate(&mut s.model);
    // An element of the excavated material, dropped into the hole on the
    // axis at half the depth, at rest, eroded.
    let m = &mut s.model;
    let el = (0..m.elems.nodes.len())
        .find(|&e| {
            m.elems.body[e] == near_field::model::Body::Target
                && m.elems.nodes[e]
                    .iter()
                    .all(|&n| m.nodes.v[n as usize][2] > 0.5)
        })
        .expect("an excavated element");
    for (k, &n) in m.elems.nodes[el].clone().iter().enumerate() {
        let n = n as usize;
        m.nodes.x[n] = [1e-4 * k as f64, 1e-4, -0.5 * DEPTH];
        m.nodes.v[n] = [0.0; 3];
    }
    m.elems.active[el] = false;
    let o = measure(&s.model, &pre, 0.0, 980.0);
    assert!(
        o.crater_depth >= -bowl(0.5 * 3.15e-3),
        "eroded debris read as the floor: depth {:.4} m",
        o.crater_depth
    );
    s.model.elems.active[el] = true;
    let o = measure(&s.model, &pre, 0.0, 980.0);
    assert!(
        (o.crater_depth - 0.5 * DEPTH).abs() < 1e-9,
        "intact material in the hole: depth {:.4} m, expected {}",
        o.crater_depth,
        0.5 * DEPTH
    );
}
