//! With `target.eroded_nodes = "contact"` an eroded element touches through
//! its four nodes (`contact::penalty`); the broad phase must therefore judge
//! the reach of those nodes, not of the element's face points.
//!
//! The case: an active tet B (legs 1 cm) and an eroded tet A whose node 0
//! lies 2 mm inside B while its other three nodes are 5 cm away (the debris
//! of a crushed element: its nodes fly apart). Every face quadrature point
//! of A is more than 1 cm from B, far beyond the search reach (the sum of
//! the two buffers, 5 % of an element size each), so a broad phase that
//! tests face points drops the pair and the node passes through B
//! unopposed. Expected, from the penalty law: the node is one contact point,
//! pushed out of B through its nearest exterior face.

mod common;

use common::*;
use near_field::config::{ErodedNodes, TargetMode};
use near_field::contact::{contact_stage, ContactState};
use near_field::mesh::TetMesh;
use near_field::model::Model;

const CM: f64 = 0.01;

/// Tet B (element 1) and tet A (element 0, nodes `a`), no shared nodes.
fn two_tets(a: [[f64; 3]; 4]) -> TetMesh {
    let nodes = vec![
        a[0],
        a[1],
        a[2],
        a[3],
        // B: the corner tet of a 1 cm cube.
        [0.0, 0.0, 0.0],
        [CM, 0.0, 0.0],
        [0.0, CM, 0.0],
        [0.0, 0.0, CM],
    ];
    let mut tets = vec![[0, 1, 2, 3], [4, 5, 6, 7]];
    // Positive orientation for both.
    for t in &mut tets {
        if signed_volume(&t.map(|n| nodes[n as usize])) < 0.0 {
            t.swap(1, 2);
        }
    }
    TetMesh {
        node_tags: vec![0; nodes.len()],
        nodes,
        tets,
    }
}

/// A stretched by erosion: node 0 inside B, nodes 1-3 far off.
const STRETCHED: [[f64; 3]; 4] = [
    [0.2 * CM, 0.2 * CM, 0.2 * CM],
    [5.0 * CM, 5.0 * CM, 5.0 * CM],
    [6.0 * CM, 5.0 * CM, 5.0 * CM],
    [5.0 * CM, 6.0 * CM, 5.0 * CM],
];

/// A squeezed inside B: all of it (nodes and face points) within reach.
const INSIDE: [[f64; 3]; 4] = [
    [0.1 * CM, 0.1 * CM, 0.1 * CM],
    [0.3 * CM, 0.1 * CM, 0.1 * CM],
    [0.1 * CM, 0.3 * CM, 0.1 * CM],
    [0.1 * CM, 0.1 * CM, 0.3 * CM],
];

/// The model with A eroded (as the element stage leaves it) and its contact
/// state after a broad phase from scratch.
fn eroded_pair(a: [[f64; 3]; 4], eroded_nodes: ErodedNodes) -> (Model, ContactState) {
    let mut cfg = base_config();
    cfg.gravity.enabled = false;
    cfg.target.mode = TargetMode::Discrete;
    cfg.target.eroded_nodes = eroded_nodes;
    let mut m = Model::build(&cfg, &two_tets(a), &no_impactor());
    m.elems.active[0] = false;
    let mut c = ContactState::new(&m, &cfg.contact);
    c.rebuild(&m, 1e-7);
    (m, c)
}

#[test]
fn an_eroded_node_inside_an_element_is_found_and_pushed_out() {
    let (m, mut c) = eroded_pair(STRETCHED, ErodedNodes::Contact);
    let k = c
        .pairs
        .iter()
        .position(|&p| p == (0, 1))
        .expect("the pair of the eroded node's element and B is a candidate");
    assert_ne!(c.live[k], 0, "the pair has a live slot");
    let sums = contact_stage(&m, &mut c, 1e-7);
    assert_eq!(sums.active_points, 1, "one contact point: A's node 0");
    // The force on node 0 pushes it out of B through the nearest exit: the
    // three coordinate faces are 2 mm away, the slanted one (10 - 6) /
    // sqrt(3) = 2.3 mm, so the force points along -x, -y or -z.
    let v0 = m.elems.nodes[0]
        .iter()
        .position(|&n| n == 0)
        .expect("node 0 in A");
    let f = c.forces[k][v0];
    let fmax = f.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(fmax > 0.0, "no force on the node: {f:?}");
    let along = (0..3)
        .find(|&d| f[d].abs() == fmax)
        .expect("a largest component");
    assert!(f[along] < 0.0, "pushed out of B (negative axis): {f:?}");
    // B feels the opposite force.
    let fb: f64 = (4..8).map(|k2| c.forces[k][k2][along]).sum();
    assert!(
        ((fb + f[along]) / fmax).abs() < 1e-9,
        "reaction on B {fb} against {}",
        f[along]
    );
}

#[test]
fn an_eroded_element_inside_another_touches_through_its_nodes() {
    let (m, mut c) = eroded_pair(INSIDE, ErodedNodes::Contact);
    assert!(c.pairs.contains(&(0, 1)), "pairs {:?}", c.pairs);
    assert_eq!(
        contact_stage(&m, &mut c, 1e-7).active_points,
        4,
        "its four nodes"
    );
}

#[test]
fn an_eroded_element_without_node_contact_has_no_pairs() {
    // With `eroded_nodes = "free"` an eroded element exerts no contact: the
    // broad phase gives it no pair to evaluate, even where it lies inside
    // another element (its pairs were kept and evaluated to nothing).
    let (m, mut c) = eroded_pair(INSIDE, ErodedNodes::Free);
    assert!(
        c.pairs.iter().all(|&(a, b)| a != 0 && b != 0),
        "pairs {:?}",
        c.pairs
    );
    assert_eq!(contact_stage(&m, &mut c, 1e-7).active_points, 0);
}

/// An eroded element whose nodes touch steps as its nodes need, no finer
/// (under local stepping its level follows, it is not held at the base
/// step): contact springs of its last modulus over its initial altitude,
/// `contact_dt_factor h0 / c`, and no farther per step than half that
/// altitude at its fastest node's speed (debris flies; the impactor's
/// kinematic limit). Free nodes (`eroded_nodes = "free"`) need no step.
#[test]
fn an_eroded_elements_step_is_its_nodes() {
    for speed in [0.0, 30.0, 3000.0] {
        let (mut m, _) = eroded_pair(STRETCHED, ErodedNodes::Contact);
        let n0 = m.elems.nodes[0][0] as usize;
        m.nodes.v[n0] = [0.0, 0.0, -speed];
        near_field::element_stage::element_stage(&mut m, 1e-7);
        let h0 = near_field::tet_geometry::min_altitude(&m.elems.grad0[0]);
        let c = (m.elems.p_modulus[0] / m.elems.density0[0]).sqrt();
        let mut want = m.mat.contact_dt_factor * h0 / c;
        if speed > 0.0 {
            want = want.min(near_field::element_stage::KINEMATIC_FRACTION * h0 / speed);
        }
        let got = m.elems.dt_stable[0];
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "speed {speed} m/s: dt {got:e} s against {want:e} s"
        );
    }
    let (mut m, _) = eroded_pair(STRETCHED, ErodedNodes::Free);
    near_field::element_stage::element_stage(&mut m, 1e-7);
    assert!(m.elems.dt_stable[0].is_infinite());
}
