//! Golden-file tests of the exporters (layouts: docs/specfem.md, which
//! records what SPECFEM2D 8.1.0 and SPECFEM3D_Cartesian 4.1.1 actually read, and
//! the CMTSOLUTION / FORCESOLUTION / SOURCE sections of their manuals; see
//! tests/data/README.md). Set UPDATE_GOLDEN=1 to rewrite the golden files after a
//! deliberate change, and review the diff.

use far_field::export::{self, ExportOptions, MomentChoice, Station};
use far_field::{LinearityReport, Medium, SourceTimeFunction};
use std::path::{Path, PathBuf};

fn source() -> SourceTimeFunction {
    let n = 11;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let s = |i: usize| (i as f64 / (n - 1) as f64).powi(2);
    SourceTimeFunction {
        force: (0..n)
            .map(|i| [0.0, 0.0, -2.0 * s(i) * (1.0 - s(i))])
            .collect(),
        moment: (0..n)
            .map(|i| {
                let a = 3.0e2 * s(i);
                let c = 5.0e2 * s(i);
                [[a, 0.0, 10.0 * s(i)], [0.0, a, 0.0], [10.0 * s(i), 0.0, c]]
            })
            .collect(),
        time,
        max_antisymmetry_ratio: 0.0,
        coupling_radius: 0.3,
        linearity: LinearityReport::default(),
        medium: Medium::from_bulk_shear(10e6, 10e6, 880.0).unwrap(),
        free_surface: false,
        surface_work: Vec::new(),
    }
}

fn options() -> ExportOptions {
    ExportOptions {
        dt: 5e-5,
        nstep: 25,
        position: [0.0, 0.0, 0.0],
        moment: MomentChoice::Full,
        stations: vec![
            Station {
                name: "S21".into(),
                network: "CO".into(),
                position: [0.0, 0.0, -0.21],
            },
            Station {
                name: "H30".into(),
                network: "CO".into(),
                position: [0.3, 0.0, -0.03],
            },
        ],
        event_name: "golden".into(),
        notes: vec!["valid band 0..80 Hz".into()],
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("far_field_golden_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn compare(files: &[PathBuf], golden: &Path) {
    let update = std::env::var("UPDATE_GOLDEN").is_ok();
    for f in files {
        let name = f.file_name().unwrap();
        let g = golden.join(name);
        let got = std::fs::read_to_string(f).unwrap();
        if update {
            std::fs::create_dir_all(golden).unwrap();
            std::fs::write(&g, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&g)
            .unwrap_or_else(|_| panic!("missing golden file {}", g.display()));
        assert_eq!(got, want, "{} differs from {}", f.display(), g.display());
    }
}

fn data(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(sub)
}

#[test]
fn specfem3d_golden() {
    let dir = tmp("3d");
    let files = export::specfem3d::write(&source(), &options(), &dir).unwrap();
    compare(&files, &data("specfem3d"));
    // Structure as SPECFEM3D reads it.
    let cmt = std::fs::read_to_string(dir.join("CMTSOLUTION")).unwrap();
    let lines: Vec<&str> = cmt.lines().collect();
    assert_eq!(lines.len() % 14, 0, "13 lines plus the STF name per block");
    let keys = [
        "event name:",
        "time shift:",
        "half duration:",
        "latorUTM:",
        "longorUTM:",
        "depth:",
        "Mrr:",
        "Mtt:",
        "Mpp:",
        "Mrt:",
        "Mrp:",
        "Mtp:",
    ];
    for b in lines.chunks(14) {
        assert!(b[0].starts_with("PDE "));
        for (k, key) in keys.iter().enumerate() {
            assert!(b[k + 1].starts_with(key), "{}", b[k + 1]);
        }
        // SPECFEM3D opens the file relative to its run folder; the export
        // folder is meant to become DATA/.
        let name = b[13]
            .strip_prefix("DATA/")
            .expect("STF path must be DATA/<file>");
        let stf = std::fs::read_to_string(dir.join(name)).unwrap();
        let vals: Vec<&str> = stf.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(vals.len(), 25);
        assert!(
            vals.iter().all(|v| v.split_whitespace().count() == 1),
            "one value per line"
        );
    }
    // Mrr = Mzz = 500 N m = 5e9 dyne cm, in its own block.
    assert!(
        cmt.contains("Mrr:    5.000000e9") || cmt.contains("Mrr:") && cmt.contains("5.000000e9")
    );
    let force = std::fs::read_to_string(dir.join("FORCESOLUTION")).unwrap();
    assert!(force.starts_with("FORCE  001\n"));
    assert_eq!(force.lines().count(), 12);
    let st = std::fs::read_to_string(dir.join("STATIONS")).unwrap();
    assert_eq!(
        st.lines().next().unwrap(),
        "S21 CO 0.000000 0.000000 0.0 -0.210000"
    );
}

#[test]
fn specfem2d_golden() {
    let dir = tmp("2d");
    let files = export::specfem2d::write(&source(), &options(), &dir).unwrap();
    compare(&files, &data("specfem2d"));
    let src = std::fs::read_to_string(dir.join("SOURCE")).unwrap();
    let keys = [
        "source_surf",
        "xs",
        "zs",
        "source_type",
        "time_function_type",
        "name_of_source_file",
        "burst_band_width",
        "f0",
        "tshift",
        "anglesource",
        "Mxx",
        "Mzz",
        "Mxz",
        "factor",
        "vx",
        "vz",
    ];
    let lines: Vec<&str> = src.lines().collect();
    assert_eq!(lines.len() % 16, 0);
    for b in lines.chunks(16) {
        for (k, key) in keys.iter().enumerate() {
            assert_eq!(b[k].split('=').next().unwrap().trim(), *key);
        }
        let file = b[5].split('=').nth(1).unwrap().trim();
        let file = file
            .strip_prefix("./DATA/")
            .expect("STF path must be ./DATA/<file>");
        let t = std::fs::read_to_string(dir.join(file)).unwrap();
        assert_eq!(t.lines().count(), 25);
        assert!(t
            .lines()
            .all(|l| l.split_whitespace().count() == 2 && !l.starts_with('#')));
    }
    let st = std::fs::read_to_string(dir.join("STATIONS")).unwrap();
    assert!(!st.contains('#'));
}

#[test]
fn csv_json_golden() {
    let dir = tmp("table");
    let meta = serde_json::json!({"seismic_moment": 1.0, "coupling_radius": 0.3});
    let a = export::table::write_csv(&source(), MomentChoice::Full, &meta, &dir).unwrap();
    let b = export::table::write_json(&source(), MomentChoice::Full, &meta, &dir).unwrap();
    compare(&[a.clone(), b.clone()], &data("table"));
    let csv = std::fs::read_to_string(a).unwrap();
    assert_eq!(csv.lines().filter(|l| !l.starts_with('#')).count(), 12);
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b).unwrap()).unwrap();
    assert_eq!(j["moment"].as_array().unwrap().len(), 11);
    assert_eq!(j["units"]["moment"], "N m");
}

/// The anti-alias filter: downsampling a 50 Hz + 2 kHz signal from 10 kHz to 1 kHz
/// keeps the 50 Hz part (within 1 %) and removes the 2 kHz part (which would alias
/// to 0 Hz... it sits at 4x the new Nyquist frequency) to below 1 % of its amplitude.
#[test]
fn resample_anti_alias() {
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-4).collect();
    let lo = |x: f64| (2.0 * std::f64::consts::PI * 50.0 * x).sin();
    let v: Vec<f64> = t
        .iter()
        .map(|&x| lo(x) + (2.0 * std::f64::consts::PI * 2000.0 * x + 0.3).sin())
        .collect();
    let r = far_field::resample::resample(&t, &v, 0.0, 1e-3, 200);
    let err = (20..180)
        .map(|i| (r[i] - lo(i as f64 * 1e-3)).abs())
        .fold(0.0, f64::max);
    assert!(err < 0.01, "{err}");
}
