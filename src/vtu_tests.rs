//! Tests of the snapshot writer (`src/vtu.rs`): an independent reader of
//! appended, zlib-compressed VTU files parses what the writer wrote and
//! compares every array bit for bit with the solver state it came from.

use super::*;
use near_field::model::Body;
use near_field::solver::Solver;
use std::path::Path;

/// A fresh, empty temporary folder unique to this process and `name`.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cosim-vtu-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// The names of the entries of `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// A small solver: the default config on a 3 cm sector (a few hundred
/// tets) with the bead, its state then scrambled so that every array has
/// distinct, awkward values (negative zero, subnormals, huge and tiny
/// numbers, inactive elements, both bodies).
fn small_solver() -> Solver {
    let mut cfg = crate::config_file::load(None).unwrap().config;
    cfg.mesh.radius = 0.03;
    cfg.mesh.depth = 0.03;
    cfg.mesh.h_min = 0.006;
    cfg.mesh.h_max = 0.012;
    cfg.mesh.fine_radius = 0.0;
    let meshes = near_field::run::build_meshes(&cfg, Path::new(".")).unwrap();
    let mut s = near_field::run::build_solver(&cfg, &meshes);
    // A fixed pseudo-random sequence (xorshift), mapped to awkward floats.
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let u = (state >> 11) as f64 / (1u64 << 53) as f64;
        match state % 7 {
            0 => -0.0,
            1 => 4.9e-320 * (1.0 + u),
            2 => -1.0e300 * u,
            _ => (u - 0.5) * 10f64.powi((state % 23) as i32 - 11),
        }
    };
    let m = &mut s.model;
    for i in 0..m.n_nodes() {
        for d in 0..3 {
            m.nodes.x[i][d] = m.nodes.x0[i][d] + 1e-4 * next();
            m.nodes.v[i][d] = next();
        }
    }
    for e in 0..m.n_elems() {
        m.elems.pressure[e] = next();
        m.elems.peak_pressure[e] = next();
        m.elems.eps_max[e] = next();
        m.elems.active[e] = e % 5 != 3;
    }
    assert!(m.elems.body.contains(&Body::Impactor) && m.elems.body.contains(&Body::Target));
    assert!(m.elems.active.contains(&false));
    s
}

// ---------------------------------------------------------------------------
// An independent reader of appended raw zlib-compressed VTU (UInt64 headers).

/// One `<DataArray>` as the reader found it.
#[derive(Debug)]
struct ReadArray {
    /// The enclosing section: `Points`, `PointData`, `CellData` or `Cells`.
    section: String,
    name: String,
    ty: String,
    ncomp: usize,
    /// The inflated bytes.
    bytes: Vec<u8>,
    /// The compression header: `[nblocks, block size, last size, sizes...]`.
    header: Vec<u64>,
    /// Where the header starts, bytes after the `_`.
    offset: usize,
    /// Length of the header and the compressed blocks, bytes.
    packed_len: usize,
}

#[derive(Debug)]
struct ReadVtu {
    /// Length of the appended data: from after the `_` to `</AppendedData>`
    /// (less its newline).
    appended_len: usize,
    n_points: usize,
    n_cells: usize,
    /// Attributes of the `<VTKFile>` element.
    root: Vec<(String, String)>,
    arrays: Vec<ReadArray>,
}

impl ReadVtu {
    fn get(&self, name: &str) -> &ReadArray {
        self.arrays
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no array {name}"))
    }
    fn root_attr(&self, key: &str) -> Option<&str> {
        self.root
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The `key="value"` attributes of the inside of a tag.
fn attrs(tag: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq]
            .split_whitespace()
            .last()
            .unwrap_or("")
            .to_string();
        let after = &rest[eq + 2..];
        let close = after.find('"').expect("unterminated attribute");
        out.push((key, after[..close].to_string()));
        rest = &after[close + 1..];
    }
    out
}

fn attr<'a>(a: &'a [(String, String)], key: &str) -> Option<&'a str> {
    a.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

/// Parse a VTU file: the XML part up to `<AppendedData encoding="raw">`,
/// then each array's compressed blocks at its offset after the `_`.
fn read_vtu(file: &[u8]) -> ReadVtu {
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = file
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("no <AppendedData encoding=\"raw\">");
    let xml = std::str::from_utf8(&file[..at]).expect("XML part is UTF-8");
    let mut data_start = at + marker.len();
    while file[data_start].is_ascii_whitespace() {
        data_start += 1;
    }
    assert_eq!(file[data_start], b'_', "appended data must start with _");
    let data = &file[data_start + 1..];
    let tail = b"\n</AppendedData>\n</VTKFile>\n";
    assert!(
        file.ends_with(tail),
        "file must end with </AppendedData></VTKFile>"
    );

    let mut root = Vec::new();
    let (mut n_points, mut n_cells) = (usize::MAX, usize::MAX);
    let mut section = String::new();
    let mut arrays = Vec::new();
    let mut rest = xml;
    while let Some(open) = rest.find('<') {
        let close = rest[open..].find('>').expect("unterminated tag") + open;
        let tag = &rest[open + 1..close];
        rest = &rest[close + 1..];
        let tname = tag
            .split(|c: char| c.is_whitespace() || c == '/')
            .next()
            .unwrap();
        let a = attrs(tag);
        match tname {
            "VTKFile" => root = a,
            "Piece" => {
                n_points = attr(&a, "NumberOfPoints").unwrap().parse().unwrap();
                n_cells = attr(&a, "NumberOfCells").unwrap().parse().unwrap();
            }
            "Points" | "PointData" | "CellData" | "Cells" => section = tname.to_string(),
            "DataArray" => {
                assert_eq!(attr(&a, "format"), Some("appended"), "{tag}");
                let offset: usize = attr(&a, "offset").expect("offset").parse().unwrap();
                let ncomp = attr(&a, "NumberOfComponents").map_or(1, |c| c.parse().unwrap());
                let h = &data[offset..];
                let nblocks = u64_at(h, 0) as usize;
                let mut header: Vec<u64> = (0..3 + nblocks).map(|i| u64_at(h, 8 * i)).collect();
                let (block, last) = (header[1] as usize, header[2] as usize);
                let mut pos = 8 * (3 + nblocks);
                let mut bytes = Vec::new();
                for b in 0..nblocks {
                    let csize = header[3 + b] as usize;
                    let raw = miniz_oxide::inflate::decompress_to_vec_zlib(&h[pos..pos + csize])
                        .expect("inflate");
                    // VTK's convention: every block but the last holds
                    // `block` bytes; the last holds `last`, or `block` when
                    // `last` is 0.
                    let want = if b + 1 == nblocks && last != 0 {
                        last
                    } else {
                        block
                    };
                    assert_eq!(raw.len(), want, "block {b} of {tag}");
                    bytes.extend_from_slice(&raw);
                    pos += csize;
                }
                header.truncate(3 + nblocks);
                arrays.push(ReadArray {
                    section: section.clone(),
                    name: attr(&a, "Name").unwrap_or("").to_string(),
                    ty: attr(&a, "type").unwrap().to_string(),
                    ncomp,
                    bytes,
                    header,
                    offset,
                    packed_len: pos,
                });
            }
            _ => {}
        }
    }
    ReadVtu {
        appended_len: data.len() - tail.len(),
        n_points,
        n_cells,
        root,
        arrays,
    }
}

fn f64s(b: &[u8]) -> Vec<u64> {
    assert_eq!(b.len() % 8, 0);
    b.chunks_exact(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn i64s(b: &[u8]) -> Vec<i64> {
    assert_eq!(b.len() % 8, 0);
    b.chunks_exact(8)
        .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The bit patterns of the flattened 3-vectors.
fn bits3(v: impl IntoIterator<Item = [f64; 3]>) -> Vec<u64> {
    v.into_iter().flatten().map(f64::to_bits).collect()
}

fn bits(v: impl IntoIterator<Item = f64>) -> Vec<u64> {
    v.into_iter().map(f64::to_bits).collect()
}

/// The arrays are packed back to back from offset 0, each header says
/// `[nblocks, BLOCK_SIZE, partial size, ...]` consistently with the data,
/// and the appended data holds nothing else.
fn check_layout(r: &ReadVtu) {
    let mut at = 0;
    for a in &r.arrays {
        assert_eq!(a.offset, at, "{} is not packed after the previous", a.name);
        at += a.packed_len;
        let n = a.bytes.len();
        let nblocks = n.div_ceil(BLOCK_SIZE);
        assert_eq!(
            a.header[..3],
            [nblocks as u64, BLOCK_SIZE as u64, (n % BLOCK_SIZE) as u64],
            "{}",
            a.name
        );
        let packed: u64 = a.header[3..].iter().sum();
        assert_eq!(a.packed_len as u64, 8 * (3 + nblocks as u64) + packed);
    }
    assert_eq!(at, r.appended_len, "stray bytes in the appended data");
}

/// The snapshot as the old ASCII writer wrote it (the same arrays, in
/// `format="ascii"`), for the size comparison.
fn ascii_vtu(s: &Solver) -> String {
    use std::fmt::Write as _;
    let m = &s.model;
    let (n, ne) = (m.n_nodes(), m.n_elems());
    let mut o = String::new();
    let _ = writeln!(o, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid><Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{ne}\">\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">");
    for x in &m.nodes.x {
        let _ = writeln!(o, "{:e} {:e} {:e}", x[0], x[1], x[2]);
    }
    let _ = writeln!(o, "</DataArray></Points>\n<PointData Vectors=\"velocity\">");
    for name in ["velocity", "displacement"] {
        let _ = writeln!(o, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
        for i in 0..n {
            let v = if name == "velocity" {
                m.nodes.v[i]
            } else {
                let (a, b) = (m.nodes.x[i], m.nodes.x0[i]);
                [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
            };
            let _ = writeln!(o, "{:e} {:e} {:e}", v[0], v[1], v[2]);
        }
        let _ = writeln!(o, "</DataArray>");
    }
    let _ = writeln!(o, "</PointData>\n<CellData Scalars=\"pressure\">");
    let cells: [(&str, Vec<f64>); 5] = [
        ("pressure", m.elems.pressure.clone()),
        ("peak_pressure", m.elems.peak_pressure.clone()),
        ("eps_max", m.elems.eps_max.clone()),
        (
            "active",
            m.elems.active.iter().map(|&a| a as u8 as f64).collect(),
        ),
        (
            "body",
            m.elems
                .body
                .iter()
                .map(|&b| (b == Body::Impactor) as u8 as f64)
                .collect(),
        ),
    ];
    for (name, v) in cells {
        let _ = writeln!(
            o,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for x in v {
            let _ = writeln!(o, "{x:e}");
        }
        let _ = writeln!(o, "</DataArray>");
    }
    let _ = writeln!(
        o,
        "</CellData>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    );
    for t in &m.elems.nodes {
        let _ = writeln!(o, "{} {} {} {}", t[0], t[1], t[2], t[3]);
    }
    let _ = writeln!(
        o,
        "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    for e in 0..ne {
        let _ = writeln!(o, "{}", 4 * (e + 1));
    }
    let _ = writeln!(
        o,
        "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    );
    for _ in 0..ne {
        let _ = writeln!(o, "10");
    }
    let _ = writeln!(
        o,
        "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>"
    );
    o
}

// ---------------------------------------------------------------------------

/// Every array the snapshot promises (section, name, type, components) is
/// there, in that order, and holds exactly the solver's values.
#[test]
fn snapshot_round_trips_bit_for_bit() {
    let s = small_solver();
    let m = &s.model;
    let (n, ne) = (m.n_nodes(), m.n_elems());
    let dir = temp_dir("round-trip");
    let path = write_snapshot(&dir, 7, &s).unwrap();
    assert_eq!(path, dir.join("snapshot_007.vtu"));
    let file = std::fs::read(&path).unwrap();
    assert!(file.starts_with(b"<?xml version=\"1.0\"?>\n"));
    let r = read_vtu(&file);

    assert_eq!(r.root_attr("type"), Some("UnstructuredGrid"));
    assert_eq!(r.root_attr("version"), Some("1.0"));
    assert_eq!(r.root_attr("byte_order"), Some("LittleEndian"));
    assert_eq!(r.root_attr("header_type"), Some("UInt64"));
    assert_eq!(r.root_attr("compressor"), Some("vtkZLibDataCompressor"));
    assert_eq!((r.n_points, r.n_cells), (n, ne));

    let layout: Vec<(&str, &str, &str, usize)> = r
        .arrays
        .iter()
        .map(|a| (a.section.as_str(), a.name.as_str(), a.ty.as_str(), a.ncomp))
        .collect();
    assert_eq!(
        layout,
        [
            ("Points", "", "Float64", 3),
            ("PointData", "velocity", "Float64", 3),
            ("PointData", "displacement", "Float64", 3),
            ("CellData", "pressure", "Float64", 1),
            ("CellData", "peak_pressure", "Float64", 1),
            ("CellData", "eps_max", "Float64", 1),
            ("CellData", "active", "Float64", 1),
            ("CellData", "body", "Float64", 1),
            ("Cells", "connectivity", "Int64", 1),
            ("Cells", "offsets", "Int64", 1),
            ("Cells", "types", "UInt8", 1),
        ]
    );

    assert_eq!(f64s(&r.arrays[0].bytes), bits3(m.nodes.x.iter().copied()));
    assert_eq!(
        f64s(&r.get("velocity").bytes),
        bits3(m.nodes.v.iter().copied())
    );
    let disp = (0..n).map(|i| {
        let (a, b) = (m.nodes.x[i], m.nodes.x0[i]);
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    });
    assert_eq!(f64s(&r.get("displacement").bytes), bits3(disp));
    assert_eq!(
        f64s(&r.get("pressure").bytes),
        bits(m.elems.pressure.iter().copied())
    );
    assert_eq!(
        f64s(&r.get("peak_pressure").bytes),
        bits(m.elems.peak_pressure.iter().copied())
    );
    assert_eq!(
        f64s(&r.get("eps_max").bytes),
        bits(m.elems.eps_max.iter().copied())
    );
    assert_eq!(
        f64s(&r.get("active").bytes),
        bits(m.elems.active.iter().map(|&a| if a { 1.0 } else { 0.0 }))
    );
    assert_eq!(
        f64s(&r.get("body").bytes),
        bits(
            m.elems
                .body
                .iter()
                .map(|&b| if b == Body::Impactor { 1.0 } else { 0.0 })
        )
    );
    let conn: Vec<i64> = m.elems.nodes.iter().flatten().map(|&i| i as i64).collect();
    assert_eq!(i64s(&r.get("connectivity").bytes), conn);
    let offs: Vec<i64> = (1..=ne as i64).map(|e| 4 * e).collect();
    assert_eq!(i64s(&r.get("offsets").bytes), offs);
    assert_eq!(r.get("types").bytes, vec![10u8; ne]);
    check_layout(&r);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writing a snapshot and the collection leaves exactly those two files
/// (no temporary file), also when they replace earlier versions.
#[test]
fn no_temporary_file_remains() {
    let s = small_solver();
    let dir = temp_dir("no-temp");
    for _ in 0..2 {
        let p = write_snapshot(&dir, 0, &s).unwrap();
        write_collection(&dir, &[(0.0, "snapshot_000.vtu".into())]).unwrap();
        assert_eq!(entries(&dir), ["snapshot_000.vtu", "snapshots.pvd"]);
        read_vtu(&std::fs::read(p).unwrap());
    }
    // A folder that does not exist: an error, and nothing is created.
    let missing = dir.join("missing");
    assert!(write_snapshot(&missing, 1, &s).is_err());
    assert!(write_collection(&missing, &[]).is_err());
    assert!(!missing.exists());
    assert_eq!(entries(&dir), ["snapshot_000.vtu", "snapshots.pvd"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The binary file is much smaller than the ASCII one of the same state.
#[test]
fn snapshot_is_smaller_than_ascii() {
    let s = small_solver();
    let dir = temp_dir("size");
    let p = write_snapshot(&dir, 0, &s).unwrap();
    let binary = std::fs::metadata(&p).unwrap().len() as usize;
    let ascii = ascii_vtu(&s).len();
    println!(
        "snapshot of {} tets: binary {binary} B, ascii {ascii} B",
        s.model.n_elems()
    );
    assert!(
        binary < ascii * 3 / 4,
        "binary {binary} B vs ascii {ascii} B"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The collection lists every snapshot, in order, with its exact time.
#[test]
fn collection_lists_the_snapshots() {
    let dir = temp_dir("pvd");
    let items: Vec<(f64, String)> = [0.0, 1.25e-4, 1.0 / 3.0 * 1e-3]
        .iter()
        .enumerate()
        .map(|(k, &t)| (t, format!("snapshot_{k:03}.vtu")))
        .collect();
    write_collection(&dir, &items).unwrap();
    let text = std::fs::read_to_string(dir.join("snapshots.pvd")).unwrap();
    assert!(text.contains("<VTKFile type=\"Collection\""), "{text}");
    assert!(text.trim_end().ends_with("</VTKFile>"), "{text}");
    let listed: Vec<(f64, String)> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .map(|l| {
            let a = attrs(l);
            (
                attr(&a, "timestep").unwrap().parse().unwrap(),
                attr(&a, "file").unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(listed, items);
    assert_eq!(entries(&dir), ["snapshots.pvd"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Arrays of several blocks, the last partial or full, and of one block,
/// partial or full: the headers follow VTK's layout (the last block's size,
/// or 0 when it is full) and the data come back exactly.
#[test]
fn block_headers_follow_vtk_layout() {
    // 1366 points: 32784 bytes of coordinates, a full block and 16 bytes.
    let points: Vec<[f64; 3]> = (0..1366)
        .map(|i| [i as f64, -(i as f64) * 0.5, (i as f64).sqrt()])
        .collect();
    let p: Vec<f64> = (0..1366).map(|i| (i as f64).sin()).collect();
    // 4096 tets: 32768 bytes per Float64 scalar, exactly one block.
    let tets: Vec<[u32; 4]> = (0..4096u32)
        .map(|i| [i % 1363, i % 1363 + 1, i % 1363 + 2, 1365])
        .collect();
    let scalar: Vec<f64> = (0..4096).map(|i| 1.0 / (i as f64 + 0.5)).collect();
    let tensor: Vec<f64> = (0..4096 * 9).map(|i| (i as f64).cos()).collect();
    let g = Grid {
        points: points.clone(),
        tets: tets.clone(),
        point_data: vec![
            Array::vec3("v", points.iter().map(|x| [x[2], x[1], x[0]])),
            Array::f64("p", 1, p.iter().copied()),
        ],
        cell_data: vec![
            Array::f64("scalar", 1, scalar.iter().copied()),
            Array::f64("tensor", 9, tensor.iter().copied()),
        ],
    };
    let file = encode(&g);
    let r = read_vtu(&file);
    check_layout(&r);
    assert_eq!((r.n_points, r.n_cells), (1366, 4096));
    let h = |name: &str| r.get(name).header[..3].to_vec();
    assert_eq!(r.arrays[0].header[..3], [2, 32768, 16]);
    assert_eq!(h("v"), [2, 32768, 16]);
    assert_eq!(h("p"), [1, 32768, 1366 * 8]);
    assert_eq!(h("scalar"), [1, 32768, 0]);
    assert_eq!(h("tensor"), [9, 32768, 0]);
    assert_eq!(h("connectivity"), [4, 32768, 0]);
    assert_eq!(h("offsets"), [1, 32768, 0]);
    assert_eq!(h("types"), [1, 32768, 4096]);
    assert_eq!(f64s(&r.arrays[0].bytes), bits3(points.iter().copied()));
    assert_eq!(
        f64s(&r.get("v").bytes),
        bits3(points.iter().map(|x| [x[2], x[1], x[0]]))
    );
    assert_eq!(f64s(&r.get("p").bytes), bits(p));
    assert_eq!(f64s(&r.get("scalar").bytes), bits(scalar));
    assert_eq!(f64s(&r.get("tensor").bytes), bits(tensor));
    assert_eq!(r.get("tensor").ncomp, 9);
    let conn: Vec<i64> = tets.iter().flatten().map(|&i| i as i64).collect();
    assert_eq!(i64s(&r.get("connectivity").bytes), conn);
    // The first point array is a vector, the first cell array a scalar:
    // they are the active ones. A scalar first in the point data is not
    // named as Vectors.
    let text = String::from_utf8_lossy(&file);
    assert!(text.contains("<PointData Vectors=\"v\">\n"));
    assert!(text.contains("<CellData Scalars=\"scalar\">\n"));
    let mut g2 = g.clone();
    g2.point_data.reverse();
    let file2 = encode(&g2);
    assert!(String::from_utf8_lossy(&file2).contains("<PointData>\n"));
}

/// A grid with no points, cells or data is still a valid file.
#[test]
fn empty_grid_is_valid() {
    let g = Grid {
        points: vec![],
        tets: vec![],
        point_data: vec![],
        cell_data: vec![],
    };
    let r = read_vtu(&encode(&g));
    check_layout(&r);
    assert_eq!((r.n_points, r.n_cells), (0, 0));
    assert_eq!(r.arrays.len(), 4);
    for a in &r.arrays {
        assert_eq!(a.header, [0, 32768, 0]);
    }
}

/// File names with XML special characters are escaped in the collection.
#[test]
fn collection_escapes_file_names() {
    let dir = temp_dir("pvd-escape");
    write_collection(&dir, &[(1.0, "a&b\"<c>.vtu".into())]).unwrap();
    let text = std::fs::read_to_string(dir.join("snapshots.pvd")).unwrap();
    assert!(
        text.contains("file=\"a&amp;b&quot;&lt;c&gt;.vtu\""),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
