//! Print the size and quality of a generated sector mesh: `cargo run --release -p near_field --example mesh_count -- H_MIN H_MAX GROWTH [FINE_RADIUS H_FAR]`.
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let spec = near_field::mesh::SectorMeshSpec {
        radius: 0.9,
        depth: 0.9,
        angle_deg: 30.0,
        h_min: a[0],
        h_max: a[1],
        growth: a[2],
        fine_radius: a.get(3).copied().unwrap_or(0.0),
        h_far: a.get(4).copied().unwrap_or(0.0),
    };
    let m = near_field::mesh::generate_sector(&spec).unwrap();
    let q = near_field::mesh::quality(&m);
    println!(
        "{} tets, edges {:.3e}..{:.3e}, worst {:.3}",
        q.n_tets, q.edge_min, q.edge_max, q.worst_quality
    );
}
