//! The mesh module's public API, as the solver and the CLI use it.

use near_field::mesh::{
    generate_sector, generate_sphere_wedge, quality, read_gmsh, tags, write_gmsh, FaceTable,
    MeshError, SectorMeshSpec,
};

fn spec() -> SectorMeshSpec {
    SectorMeshSpec {
        radius: 0.15,
        depth: 0.1,
        angle_deg: 30.0,
        h_min: 0.004,
        h_max: 0.02,
        growth: 0.3,
        fine_radius: 0.0,
        h_far: 0.0,
    }
}

#[test]
fn generate_write_read_and_measure() {
    let s = spec();
    let mesh = generate_sector(&s).unwrap();
    mesh.validate().unwrap();
    let q = quality(&mesh);
    assert_eq!(q.n_tets, mesh.tets.len());
    assert!(q.worst_quality > 0.15 && q.mean_quality > 0.6, "{q:?}");
    assert!((q.volume_total - s.exact_volume()).abs() < 0.01 * s.exact_volume());
    let faces = FaceTable::build(&mesh).unwrap();
    let on_top = faces
        .boundary
        .iter()
        .filter(|&&f| {
            FaceTable::nodes(&mesh, f)
                .iter()
                .all(|&v| mesh.node_tags[v as usize] & tags::TOP != 0)
        })
        .count();
    assert!(on_top > 0);

    let dir = std::env::temp_dir().join(format!("cosim-mesh-api-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sector.msh");
    write_gmsh(&mesh, &path).unwrap();
    let back = read_gmsh(&path, &s).unwrap();
    assert_eq!(back.tets, mesh.tets);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn impactor_and_errors() {
    let r = 0.00315;
    let bead = generate_sphere_wedge(r, 30.0, r / 6.0, [0.0, 0.0, r]).unwrap();
    bead.validate().unwrap();
    let err = read_gmsh(std::path::Path::new("/nonexistent/target.msh"), &spec()).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/target.msh"));
}
