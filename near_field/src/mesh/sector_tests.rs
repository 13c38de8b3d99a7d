//! Tests of the sector generator: conformity, boundaries, volume, grading,
//! determinism and quality.

use super::faces::FaceTable;
use super::quality::quality;
use super::sector_generator::{generate_sector, SectorMeshSpec};
use super::tags;
use super::tet_mesh::{dist2, TetMesh};

/// A small graded spec (a few thousand tets).
pub(crate) fn small_spec() -> SectorMeshSpec {
    SectorMeshSpec {
        radius: 0.2,
        depth: 0.15,
        angle_deg: 30.0,
        h_min: 0.003,
        h_max: 0.02,
        growth: 0.3,
        fine_radius: 0.0,
        h_far: 0.0,
    }
}

/// Distance of `p` from the boundary surface `bit` of `s` (m); the
/// symmetry planes count as half-planes bounded by the z axis.
pub(crate) fn surface_distance(p: &[f64; 3], s: &SectorMeshSpec, bit: u8) -> f64 {
    let (sin, cos) = s.angle_deg.to_radians().sin_cos();
    let half_plane = |d: f64, along: f64| if along >= -1e-12 { d } else { f64::INFINITY };
    match bit {
        tags::SYM_Y0 => half_plane(p[1], p[0]),
        tags::SYM_WEDGE => half_plane(p[0] * sin - p[1] * cos, p[0] * cos + p[1] * sin),
        tags::OUTER => p[0].hypot(p[1]) - s.radius,
        tags::TOP => p[2],
        tags::BOTTOM => p[2] + s.depth,
        _ => unreachable!(),
    }
}

/// Conformity and boundary checks shared by the generator and import tests.
pub(crate) fn check_conforming_sector(mesh: &TetMesh, s: &SectorMeshSpec) {
    mesh.validate().expect("valid mesh");
    let faces = FaceTable::build(mesh).expect("no face shared by three tets");
    assert_eq!(
        2 * faces.interior.len() + faces.boundary.len(),
        4 * mesh.tets.len()
    );
    let tol = 1e-12 * s.radius.max(s.depth);
    for &f in &faces.boundary {
        let n = FaceTable::nodes(mesh, f);
        let common = n
            .iter()
            .fold(tags::ALL, |acc, &v| acc & mesh.node_tags[v as usize]);
        assert!(
            common != 0,
            "boundary face {n:?} of tet {} has no common tag",
            f.0
        );
    }
    for (v, p) in mesh.nodes.iter().enumerate() {
        let t = mesh.node_tags[v];
        for bit in [
            tags::SYM_Y0,
            tags::SYM_WEDGE,
            tags::OUTER,
            tags::TOP,
            tags::BOTTOM,
        ] {
            let d = surface_distance(p, s, bit);
            if t & bit != 0 {
                assert!(
                    d.abs() <= tol,
                    "node {v} tagged {} is {d:e} m off",
                    tags::describe(bit)
                );
            } else {
                assert!(
                    d.abs() > tol,
                    "untagged node {v} lies on {}",
                    tags::describe(bit)
                );
            }
        }
    }
}

#[test]
fn small_sector_is_conforming_with_exact_boundaries() {
    let s = small_spec();
    let mesh = generate_sector(&s).unwrap();
    assert!(
        mesh.tets.len() > 1000 && mesh.tets.len() < 60_000,
        "{}",
        mesh.tets.len()
    );
    check_conforming_sector(&mesh, &s);
}

#[test]
fn volume_matches_sector_within_faceting_error() {
    // The faceted outer wall is inscribed in the cylinder: a wall face whose
    // edges subtend at most phi at the axis lies at most the sagitta
    // R (1 - cos(phi / 2)) ~ R phi^2 / 8 inside it, so the volume deficit is
    // at most (R phi^2 / 8) * wall area = (phi^2 / 4) * exact volume, and the
    // mesh volume can never exceed the exact one (up to rounding).
    let s = small_spec();
    let mesh = generate_sector(&s).unwrap();
    let exact = s.exact_volume();
    let v = mesh.total_volume();
    let faces = FaceTable::build(&mesh).unwrap();
    let mut phi_max = 0.0f64;
    for &f in &faces.boundary {
        let n = FaceTable::nodes(&mesh, f);
        if n.iter()
            .all(|&v| mesh.node_tags[v as usize] & tags::OUTER != 0)
        {
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                let (p, q) = (mesh.nodes[n[a] as usize], mesh.nodes[n[b] as usize]);
                let phi = (p[1].atan2(p[0]) - q[1].atan2(q[0])).abs();
                phi_max = phi_max.max(phi);
            }
        }
    }
    assert!(phi_max > 0.0 && phi_max < 0.5);
    let bound = phi_max * phi_max / 4.0;
    let rel = (exact - v) / exact;
    assert!(
        rel >= -1e-12 && rel <= bound,
        "rel deficit {rel:e}, bound {bound:e}"
    );
}

#[test]
fn outer_zone_coarsens_beyond_the_fine_radius() {
    // The size function is continuous at fine_radius and grows from there
    // by `growth` up to h_far; the mesh follows it: inside the fine radius
    // the same sizes as without the zone, beyond it larger elements, fewer
    // tets in all, still conforming.
    let plain = SectorMeshSpec {
        radius: 0.3,
        depth: 0.2,
        h_max: 0.02,
        ..small_spec()
    };
    let zoned = SectorMeshSpec {
        fine_radius: 0.12,
        h_far: 0.06,
        ..plain.clone()
    };
    let at = |s: &SectorMeshSpec, d: f64| s.size_at(&[d, 0.0, 0.0]);
    assert_eq!(at(&zoned, 0.12), at(&plain, 0.12));
    assert!((at(&zoned, 0.12 + 1e-9) - at(&zoned, 0.12)).abs() < 1e-9);
    assert!((at(&zoned, 0.17) - (0.02 + 0.3 * 0.05)).abs() < 1e-12);
    assert_eq!(at(&zoned, 0.29), 0.06);
    assert_eq!(at(&zoned, 0.05), at(&plain, 0.05));
    let (mp, mz) = (
        generate_sector(&plain).unwrap(),
        generate_sector(&zoned).unwrap(),
    );
    check_conforming_sector(&mz, &zoned);
    assert!(
        mz.tets.len() < mp.tets.len() / 2,
        "{} against {}",
        mz.tets.len(),
        mp.tets.len()
    );
    let mean_edge = |m: &TetMesh, e: usize| {
        let t = m.tets[e];
        super::bisection::EDGES
            .iter()
            .map(|&(i, j)| dist2(&m.nodes[t[i] as usize], &m.nodes[t[j] as usize]).sqrt())
            .sum::<f64>()
            / 6.0
    };
    let shell = |m: &TetMesh, lo: f64, hi: f64| {
        let (mut sum, mut n) = (0.0, 0);
        for e in 0..m.tets.len() {
            let d = m.centroid(e).iter().map(|x| x * x).sum::<f64>().sqrt();
            if d > lo && d < hi {
                sum += mean_edge(m, e);
                n += 1;
            }
        }
        sum / n as f64
    };
    // Inside: within 15 % of the plain mesh's sizes (the zone's coarser
    // initial mesh is bisected down to the same size limit).
    let (ip, iz) = (shell(&mp, 0.06, 0.10), shell(&mz, 0.06, 0.10));
    assert!((iz / ip - 1.0).abs() < 0.15, "inside {iz} against {ip}");
    // Outside, near the far cap: clearly coarser.
    let (op, oz) = (shell(&mp, 0.26, 0.29), shell(&mz, 0.26, 0.29));
    assert!(oz > 1.8 * op, "outside {oz} against {op}");
}

#[test]
fn grading_follows_size_function() {
    // Mean edge length of each tet over the target h at its centroid, in
    // the graded zone and in the far zone, and the tets at the origin.
    let s = small_spec();
    let mesh = generate_sector(&s).unwrap();
    let far_from = (s.h_max - s.h_min) / s.growth + s.h_max;
    let (mut near, mut n_near, mut far, mut n_far) = (0.0, 0, 0.0, 0);
    let (mut at_origin, mut n_origin) = (0.0, 0);
    for (e, t) in mesh.tets.iter().enumerate() {
        let c = mesh.centroid(e);
        let d = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mean_edge = super::bisection::EDGES
            .iter()
            .map(|&(i, j)| dist2(&mesh.nodes[t[i] as usize], &mesh.nodes[t[j] as usize]).sqrt())
            .sum::<f64>()
            / 6.0;
        if t.iter().any(|&v| mesh.nodes[v as usize] == [0.0; 3]) {
            at_origin += mean_edge;
            n_origin += 1;
        }
        if d < far_from - s.h_max {
            near += mean_edge / s.size_at(&c);
            n_near += 1;
        } else if d > far_from {
            far += mean_edge / s.h_max;
            n_far += 1;
        }
    }
    let at_origin = at_origin / n_origin as f64;
    let (near, far) = (near / n_near as f64, far / n_far as f64);
    assert!(
        n_origin > 0 && at_origin > 0.5 * s.h_min && at_origin < 2.0 * s.h_min,
        "{at_origin}"
    );
    assert!(
        near > 0.7 && near < 1.3,
        "graded zone: mean edge / h = {near}"
    );
    assert!(
        far > 0.7 && far < 1.3,
        "far zone: mean edge / h_max = {far}"
    );
}

#[test]
fn generation_is_deterministic() {
    let s = small_spec();
    let a = generate_sector(&s).unwrap();
    let b = generate_sector(&s).unwrap();
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.node_tags, b.node_tags);
    let bits =
        |m: &TetMesh| -> Vec<[u64; 3]> { m.nodes.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn quality_is_bounded() {
    let mesh = generate_sector(&small_spec()).unwrap();
    let q = quality(&mesh);
    assert!(q.worst_quality >= 0.15, "{q:?}");
    assert!(q.mean_quality >= 0.6, "{q:?}");
}

#[test]
fn other_angles_and_uniform_sizes_work() {
    for angle in [10.0, 90.0, 180.0] {
        let s = SectorMeshSpec {
            radius: 0.1,
            depth: 0.05,
            angle_deg: angle,
            h_min: 0.02,
            h_max: 0.02,
            growth: 0.0,
            fine_radius: 0.0,
            h_far: 0.0,
        };
        let mesh = generate_sector(&s).unwrap();
        check_conforming_sector(&mesh, &s);
        let rel = (s.exact_volume() - mesh.total_volume()) / s.exact_volume();
        assert!((-1e-12..0.02).contains(&rel), "angle {angle}: {rel}");
    }
}

#[test]
fn odd_shapes_are_valid() {
    // Thin, deep, shallow and coarse sectors (h_max above the radius).
    for (radius, depth, angle, h_min, h_max, growth) in [
        (0.3, 0.5, 10.0, 0.01, 0.03, 0.5),
        (0.3, 0.02, 45.0, 0.004, 0.02, 0.2),
        (0.05, 0.05, 30.0, 0.02, 1.0, 1.0),
    ] {
        let s = SectorMeshSpec {
            radius,
            depth,
            angle_deg: angle,
            h_min,
            h_max,
            growth,
            fine_radius: 0.0,
            h_far: 0.0,
        };
        let mesh = generate_sector(&s).unwrap();
        check_conforming_sector(&mesh, &s);
        let q = quality(&mesh);
        assert!(q.worst_quality > 0.1, "{s:?}: {q:?}");
    }
}

#[test]
fn bad_specs_are_rejected_by_name() {
    let mut s = small_spec();
    s.h_max = 0.001;
    let msg = generate_sector(&s).unwrap_err().to_string();
    assert!(msg.contains("h_max") && msg.contains(">= h_min"), "{msg}");
    let mut s = small_spec();
    s.angle_deg = 200.0;
    assert!(generate_sector(&s)
        .unwrap_err()
        .to_string()
        .contains("angle_deg"));
    let mut s = small_spec();
    s.h_min = 1e-6;
    s.growth = 0.0;
    s.h_max = 1e-6;
    let msg = generate_sector(&s).unwrap_err().to_string();
    assert!(msg.contains("tetrahedra"), "{msg}");
}
