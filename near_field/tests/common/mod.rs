//! Shared set-up of the verification tests (`verify_*.rs`): the base config,
//! an elastic variant of the target material, hand-built box meshes split
//! into Kuhn tetrahedra, and solver construction.
//!
//! Not every test file uses every helper.
#![allow(dead_code)]

use near_field::config::{NearFieldConfig, TargetMode, WallKind};
use near_field::contact::ContactState;
use near_field::material::Unloading;
use near_field::mesh::{tags, TetMesh};
use near_field::model::Model;
use near_field::solver::Solver;

/// Path of the quick example config (the base of every test config).
pub const QUICK_TOML: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/avgr_pumice/quick.toml"
);

/// The quick example config, parsed.
pub fn base_config() -> NearFieldConfig {
    let text = std::fs::read_to_string(QUICK_TOML).expect("read examples/avgr_pumice/quick.toml");
    toml::from_str(&text).expect("parse examples/avgr_pumice/quick.toml")
}

/// The config of `examples/<example>/cosim.toml`, parsed.
pub fn example_config(example: &str) -> NearFieldConfig {
    let path = format!(
        "{}/../examples/{example}/cosim.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {path}: {e}"));
    toml::from_str(&text).unwrap_or_else(|e| panic!("parse {path}: {e}"))
}

/// Make the target material linear elastic in the strain range of the tests:
/// the elastic limit is at a volumetric strain of 0.4 (still below eps_fc,
/// so the config stays valid), the strength is practically infinite, the
/// unloading line is the loading line (k_unload = K_el), and there is no
/// bulk viscosity. K and G are left at the paper's 10 MPa.
pub fn make_elastic(cfg: &mut NearFieldConfig) {
    let t = &mut cfg.target;
    t.p_el = 0.4 * t.k_el;
    t.k_unload = t.k_el;
    t.unloading = Unloading::Constant;
    t.s_c = 1.0e12;
    t.s_max = 1.0e12;
    t.viscosity_linear = 0.0;
    t.viscosity_quadratic = 0.0;
    t.erosion_volume_ratio = 0.0;
}

/// Continuum P-wave speed sqrt((K + 4/3 G) / rho) of the target material.
pub fn p_wave_speed(cfg: &NearFieldConfig) -> f64 {
    let t = &cfg.target;
    ((t.k_el + 4.0 / 3.0 * t.shear_modulus) / t.density).sqrt()
}

/// A fresh, empty temporary folder unique to this process and `name`.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("cosim-verify-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// An impactor mesh with no nodes and no elements (the model then has only
/// the target).
pub fn no_impactor() -> TetMesh {
    TetMesh {
        nodes: vec![],
        tets: vec![],
        node_tags: vec![],
    }
}

/// Signed volume of the tet with vertices `p`, m^3 (positive when
/// `p[1] - p[0]`, `p[2] - p[0]`, `p[3] - p[0]` are right-handed).
pub fn signed_volume(p: &[[f64; 3]; 4]) -> f64 {
    let a = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let b = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let c = [p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]];
    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0]))
        / 6.0
}

/// The six Kuhn tetrahedra of the unit cube along its main diagonal, as
/// corner indices `a + 2 b + 4 c` of corner `(a, b, c)`, positively oriented
/// for a right-handed (x, y, z) cube.
pub fn kuhn_tets() -> [[usize; 4]; 6] {
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = [[0usize; 4]; 6];
    for (k, p) in perms.iter().enumerate() {
        let mut c = [0usize; 3];
        let mut t = [0usize; 4];
        for s in 0..3 {
            c[p[s]] = 1;
            t[s + 1] = c[0] + 2 * c[1] + 4 * c[2];
        }
        let corner = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
        let pts = [corner(t[0]), corner(t[1]), corner(t[2]), corner(t[3])];
        if signed_volume(&pts) < 0.0 {
            t.swap(2, 3);
        }
        out[k] = t;
    }
    out
}

/// A box `[x0, x0 + nx a] x [y0, y0 + ny a] x [z0, z0 + nz a]` of cubic hexes
/// of side `a`, each split into six Kuhn tets, with shared nodes and all
/// tags zero. Nodes are numbered `i + (nx+1) (j + (ny+1) k)`.
pub fn box_mesh(origin: [f64; 3], a: f64, n: [usize; 3]) -> TetMesh {
    let [nx, ny, nz] = n;
    let id = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let mut nodes = Vec::new();
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([
                    origin[0] + i as f64 * a,
                    origin[1] + j as f64 * a,
                    origin[2] + k as f64 * a,
                ]);
            }
        }
    }
    let kt = kuhn_tets();
    let mut tets = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let corner = |c: usize| id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                for t in &kt {
                    tets.push(t.map(corner));
                }
            }
        }
    }
    let node_tags = vec![0; nodes.len()];
    TetMesh {
        nodes,
        tets,
        node_tags,
    }
}

/// A vertical column of `n_layers` layers of cubes of side `a`, from z = 0
/// (top) down to z = -n_layers a, with lateral rollers (one-dimensional
/// strain) and the rigid bottom (`BOTTOM`, v_z = 0) at z = -n_layers a.
/// Needs `mesh.angle_deg = 90` (the `SYM_WEDGE` plane is then x = const and
/// its roller constrains v_x wherever the node is) and rigid walls.
///
/// Continuum mode: one cube in cross section, and every node is tagged
/// `SYM_Y0 | SYM_WEDGE` (v_x = v_y = 0 everywhere: exact 1-D strain).
///
/// Discrete mode: 2 x 2 cubes in cross section, tags by position: the side
/// planes y = 0 and y = 2a get `SYM_Y0`, x = 0 and x = 2a get `SYM_WEDGE`,
/// so every lateral face is a roller and a symmetry-plane ("mirror") face for
/// contact, on which a node may lie and still be inside the element it
/// presses on. Tagging every node as in continuum mode would make every face a
/// mirror face, through which contact cannot push; a single cube in cross
/// section would put every node on a lateral face that is not a mirror face,
/// so no node could ever be strictly inside another element (see the report
/// on rigid walls). The nodes of the centre line are laterally free; by
/// symmetry they move (nearly) vertically.
pub fn column(a: f64, n_layers: usize, mode: TargetMode) -> TetMesh {
    let depth = n_layers as f64 * a;
    let nxy = match mode {
        TargetMode::Continuum => 1,
        TargetMode::Discrete => 2,
    };
    let w = nxy as f64 * a;
    let mut m = box_mesh([0.0, 0.0, -depth], a, [nxy, nxy, n_layers]);
    let on = |v: f64, at: f64| (v - at).abs() < 1e-9 * depth;
    for (p, t) in m.nodes.iter().zip(m.node_tags.iter_mut()) {
        *t = match mode {
            TargetMode::Continuum => tags::SYM_Y0 | tags::SYM_WEDGE,
            TargetMode::Discrete => {
                let mut t = 0;
                if on(p[1], 0.0) || on(p[1], w) {
                    t |= tags::SYM_Y0;
                }
                if on(p[0], 0.0) || on(p[0], w) {
                    t |= tags::SYM_WEDGE;
                }
                t
            }
        };
        if on(p[2], -depth) {
            *t |= tags::BOTTOM;
        }
        if on(p[2], 0.0) {
            *t |= tags::TOP;
        }
    }
    m
}

/// Config for a column test: the quick config, elastic unless `elastic` is
/// false, with the sector angle 90 degrees (see [`column`]), rigid walls,
/// no gravity, and the mesh keys describing the column (used by the preload
/// for its damping rate and minimum relaxation time).
pub fn column_config(mode: TargetMode, a: f64, n_layers: usize, elastic: bool) -> NearFieldConfig {
    let mut cfg = base_config();
    if elastic {
        make_elastic(&mut cfg);
    }
    cfg.target.mode = mode;
    cfg.mesh.angle_deg = 90.0;
    cfg.mesh.depth = n_layers as f64 * a;
    cfg.mesh.h_min = a;
    cfg.mesh.h_max = a;
    cfg.boundary.walls = WallKind::Rigid;
    cfg.gravity.enabled = false;
    cfg.sensors.clear();
    cfg
}

/// Model, contact and solver for a config and meshes.
pub fn solver(cfg: &NearFieldConfig, target: &TetMesh, impactor: &TetMesh, g: [f64; 3]) -> Solver {
    let model = Model::build(cfg, target, impactor);
    let contact = ContactState::new(&model, &cfg.contact);
    Solver::new(model, contact, cfg.time.safety, g)
}

/// Model with a hook to change it (initial velocities, masses) before the
/// solver evaluates the first forces.
pub fn solver_with(
    cfg: &NearFieldConfig,
    target: &TetMesh,
    impactor: &TetMesh,
    g: [f64; 3],
    edit: impl FnOnce(&mut Model),
) -> Solver {
    let mut model = Model::build(cfg, target, impactor);
    edit(&mut model);
    let contact = ContactState::new(&model, &cfg.contact);
    Solver::new(model, contact, cfg.time.safety, g)
}

/// Mass-weighted mean velocity component `d` (m/s) of `nodes`: a station
/// of the column and slab wave tests.
pub fn station_velocity(s: &Solver, nodes: &[usize], d: usize) -> f64 {
    let m = &s.model.nodes;
    let (mut p, mut mass) = (0.0, 0.0);
    for &n in nodes {
        p += m.mass[n] * m.v[n][d];
        mass += m.mass[n];
    }
    p / mass
}

/// Tension-positive sigma_zz of element `e`: `-(P + q) + s_zz`.
pub fn sigma_zz(s: &Solver, e: usize) -> f64 {
    let el = &s.model.elems;
    -(el.pressure[e] + el.q[e]) + el.dev[e][2]
}

/// Reference centroid of element `e` of the model.
pub fn ref_centroid(s: &Solver, e: usize) -> [f64; 3] {
    let mut c = [0.0; 3];
    for &n in &s.model.elems.nodes[e] {
        for d in 0..3 {
            c[d] += 0.25 * s.model.nodes.x0[n as usize][d];
        }
    }
    c
}

/// Print a JSON value and write it to `<target dir>/verify/<name>.json`
/// (best effort; the target dir is `$CARGO_TARGET_DIR` or the workspace's
/// `target/`).
pub fn report_json(name: &str, value: &serde_json::Value) {
    let text = serde_json::to_string_pretty(value).unwrap_or_default();
    println!("{name}: {text}");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
    let dir = target.join("verify");
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join(format!("{name}.json")), text);
    }
}

/// A small discrete impact: a 30 degree sector of `radius` (and as deep)
/// graded 4 -> 8 mm with the quick config's paper material, and the rigid
/// bead at its impact speed touching the surface; no gravity preload,
/// gravity vector `g` (m/s^2).
pub fn discrete_impact(radius: f64, g: [f64; 3]) -> Solver {
    discrete_impact_with(radius, g, None)
}

/// The same, with the heap's outer continuum beyond `continuum_beyond` m
/// (`target.continuum_beyond`: elements sharing nodes) when given.
pub fn discrete_impact_with(radius: f64, g: [f64; 3], continuum_beyond: Option<f64>) -> Solver {
    use near_field::mesh::{generate_sector, generate_sphere_wedge, SectorMeshSpec};
    let mut cfg = base_config();
    cfg.target.mode = TargetMode::Discrete;
    cfg.gravity.enabled = false;
    cfg.target.continuum_beyond = continuum_beyond;
    let spec = SectorMeshSpec {
        radius,
        depth: radius,
        angle_deg: 30.0,
        h_min: 0.004,
        h_max: 0.008,
        growth: 0.2,
        fine_radius: 0.0,
        h_far: 0.0,
    };
    let target = generate_sector(&spec).expect("sector mesh");
    let r = cfg.impactor.radius;
    let bead = generate_sphere_wedge(r, 30.0, cfg.impactor.h, [0.0, 0.0, r]).expect("bead");
    solver(&cfg, &target, &bead, g)
}
