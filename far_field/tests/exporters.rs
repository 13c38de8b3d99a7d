//! Golden-file tests of the exporters (layouts: docs/specfem.md, which
//! records what SPECFEM2D 8.1.0 and SPECFEM3D_Cartesian 4.1.1 actually read, and
//! the CMTSOLUTION / FORCESOLUTION / SOURCE sections of their manuals; see
//! tests/data/README.md). Set UPDATE_GOLDEN=1 to rewrite the golden files after a
//! deliberate change, and review the diff. Each golden test also parses the
//! committed golden files and checks their numbers against values worked out
//! by hand from the test source (the `check_*_golden_by_hand` functions), so
//! a wrong exporter cannot pass by regenerating its golden files.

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

// Independent checks of the golden files. `compare` only says that the
// exporter still writes what it wrote when the golden files were made
// (`UPDATE_GOLDEN=1` lets it write them); the checks below parse the
// committed golden files and compare their numbers with values worked out by
// hand from `source()` and `options()`, so that an exporter that went wrong
// and regenerated its golden files would still fail. The source, by hand:
// samples i = 0..10 at t_i = i * 1e-4 s, s_i = (i / 10)^2, F_z = -2 s (1 - s),
// M_xx = M_yy = 300 s, M_zz = 500 s, M_xz = 10 s (N m), the rest zero. The
// export steps are k = 0..24 at DT = 5e-5 s, half the source interval, so
// step k = 2i is source sample i (the interpolation passes through the
// samples); past t = 1e-3 s the source is held at its last value (s = 1, so
// F_z = 0 and each moment at its peak). Peaks: 500, 300, 300 and 10 N m
// (at s = 1); |F_z| is largest at sample 7, 2 * 0.49 * 0.51 = 0.4998 N (the
// continuous maximum 1/2 is at i = 7.07, between samples).

/// Hand values of the test source (see above).
fn hand_s(i: usize) -> f64 {
    (i as f64 / 10.0).powi(2)
}

fn hand_fz(i: usize) -> f64 {
    -2.0 * hand_s(i) * (1.0 - hand_s(i))
}

const HAND_FZ_PEAK: f64 = 2.0 * 0.49 * 0.51;

/// The hand value of the normalised moment STF (M / M_peak = s(t)) at step
/// k. Even k: the sample itself. Odd k inside (3..=17): s(t) is a quadratic
/// in t, which the C1 cubic (Hermite with central-difference slopes, exact
/// for a quadratic) reproduces: ((k / 2) / 10)^2. Odd k in the first and
/// last source interval use a one-sided slope there; the Hermite midpoint
/// (p0 + p1) / 2 + (m0 - m1) / 8 (slopes times h) gives
/// 0.005 + (0.01 - 0.02) / 8 = 0.00375 at k = 1 and
/// 0.905 + (0.18 - 0.19) / 8 = 0.90375 at k = 19. Past k = 20, held at 1.
fn hand_moment_stf(k: usize) -> f64 {
    match k {
        1 => 0.00375,
        19 => 0.90375,
        k if k >= 20 => 1.0,
        k => (k as f64 / 20.0).powi(2),
    }
}

/// The non-comment lines of a golden file.
fn golden_lines(sub: &str, name: &str) -> Vec<String> {
    let p = data(sub).join(name);
    std::fs::read_to_string(&p)
        .unwrap_or_else(|_| panic!("missing golden file {}", p.display()))
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

/// The number after `key` on its line in `text` (Fortran `d` exponents too).
fn value_after(text: &[String], key: &str) -> f64 {
    let l = text
        .iter()
        .find(|l| l.trim_start().starts_with(key))
        .unwrap_or_else(|| panic!("no {key} line"));
    l.trim_start()[key.len()..]
        .trim()
        .trim_start_matches('=')
        .trim()
        .replace('d', "e")
        .parse()
        .unwrap_or_else(|e| panic!("{l}: {e}"))
}

fn near(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: {got} against the hand value {want}"
    );
}

/// SPECFEM3D golden files against the hand values (tolerances: the files'
/// printed precision, 7 digits for the block values, 10 for the STF files).
fn check_specfem3d_golden_by_hand() {
    let g = "specfem3d";
    // CMTSOLUTION: one block per non-zero component, its final value (= its
    // peak) in dyne cm (1 N m = 1e7 dyne cm), r = up, theta = south, phi =
    // east: Mrr = M_zz, Mtt = M_yy, Mpp = M_xx, Mrp = M_xz; Mrt = -M_yz and
    // Mtp = -M_xy are zero and get no block.
    let cmt = golden_lines(g, "CMTSOLUTION");
    let want = [
        ("Mrr", 500.0e7),
        ("Mtt", 300.0e7),
        ("Mpp", 300.0e7),
        ("Mrp", 10.0e7),
    ];
    assert_eq!(
        cmt.len(),
        14 * want.len(),
        "one block per non-zero component"
    );
    let names = ["Mrr", "Mtt", "Mpp", "Mrt", "Mrp", "Mtp"];
    for (b, (name, v)) in cmt.chunks(14).zip(want) {
        assert_eq!(b[1], format!("event name:       golden_{name}"));
        for key in [
            "time shift:",
            "half duration:",
            "latorUTM:",
            "longorUTM:",
            "depth:",
        ] {
            near(value_after(b, key), 0.0, 0.0, key);
        }
        for n in names {
            let got = value_after(b, &format!("{n}:"));
            let w = if n == name { v } else { 0.0 };
            near(got, w, 1e-6 * v, &format!("{name} block {n}"));
        }
        assert_eq!(b[13], format!("DATA/stf_cmt_{name}.txt"));
        // The STF holds M(t) / peak = s(t), whatever the component.
        let stf = golden_lines(g, &format!("stf_cmt_{name}.txt"));
        assert_eq!(stf.len(), 25);
        for (k, l) in stf.iter().enumerate() {
            near(
                l.parse().unwrap(),
                hand_moment_stf(k),
                2e-9,
                &format!("stf_cmt_{name} step {k}"),
            );
        }
    }
    // Time 0 of the STF files is the source's first sample, t = 0.
    let head = std::fs::read_to_string(data(g).join("stf_cmt_Mrr.txt")).unwrap();
    assert!(
        head.contains("SPECFEM time 0 is cosim time 0e0 s"),
        "{head}"
    );
    // FORCESOLUTION: the vertical force alone, factor = its peak, direction up;
    // factor * STF * Z_UP is F_z at the source samples.
    let f = golden_lines(g, "FORCESOLUTION");
    assert_eq!(f.len(), 12);
    assert_eq!(f[0], "FORCE  001");
    for key in [
        "time shift:",
        "hdurorf0:",
        "latorUTM:",
        "longorUTM:",
        "depth:",
        "source time function:",
    ] {
        near(value_after(&f, key), 0.0, 0.0, key);
    }
    let factor = value_after(&f, "factor force source:");
    near(
        factor,
        HAND_FZ_PEAK,
        1e-6 * HAND_FZ_PEAK,
        "factor force source",
    );
    let dir = [
        value_after(&f, "component dir vect source E:"),
        value_after(&f, "component dir vect source N:"),
        value_after(&f, "component dir vect source Z_UP:"),
    ];
    assert_eq!(dir, [0.0, 0.0, 1.0]);
    assert_eq!(f[11], "DATA/stf_force_Z_UP.txt");
    let stf: Vec<f64> = golden_lines(g, "stf_force_Z_UP.txt")
        .iter()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(stf.len(), 25);
    for i in 0..=10 {
        near(
            factor * stf[2 * i] * dir[2],
            hand_fz(i),
            1e-6 * HAND_FZ_PEAK,
            &format!("F_z step {}", 2 * i),
        );
    }
    near(stf[14], -1.0, 2e-9, "the peak sample (i = 7) normalised");
    for (k, v) in stf.iter().enumerate().skip(20) {
        near(*v, 0.0, 0.0, &format!("held F_z step {k}"));
    }
    // STATIONS: `STA NET y x elevation burial`, burial = z (m).
    assert_eq!(
        golden_lines(g, "STATIONS"),
        [
            "S21 CO 0.000000 0.000000 0.0 -0.210000",
            "H30 CO 0.000000 0.300000 0.0 -0.030000"
        ]
    );
}

/// SPECFEM2D golden files against the hand values: the AXISYM force per
/// radian, factor = 0.4998 / (2 pi) N; f0 = 1.2 / (10 DT) = 2400 Hz;
/// anglesource 180 (the force is STF * factor * (sin a, -cos a) = up for a
/// positive STF), so factor * STF * (-cos 180) * 2 pi is F_z at the source
/// samples; the time column is k * DT from the source's t = 0.
fn check_specfem2d_golden_by_hand() {
    let g = "specfem2d";
    let src = golden_lines(g, "SOURCE");
    assert_eq!(src.len(), 16);
    let factor = value_after(&src, "factor");
    let per_radian = HAND_FZ_PEAK / (2.0 * std::f64::consts::PI);
    near(factor, per_radian, 1e-6 * per_radian, "factor");
    near(value_after(&src, "f0"), 2400.0, 1e-3, "f0");
    for (key, want) in [
        ("xs", 0.0),
        ("zs", 0.0),
        ("source_type", 1.0),
        ("time_function_type", 8.0),
        ("tshift", 0.0),
        ("anglesource", 180.0),
        ("Mxx", 0.0),
        ("Mzz", 0.0),
        ("Mxz", 0.0),
    ] {
        near(value_after(&src, key), want, 0.0, key);
    }
    let up = -(180f64.to_radians().cos());
    let rows: Vec<(f64, f64)> = golden_lines(g, "stf_Fz.txt")
        .iter()
        .map(|l| {
            let mut w = l.split_whitespace().map(|x| x.parse::<f64>().unwrap());
            (w.next().unwrap(), w.next().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 25);
    for (k, &(t, _)) in rows.iter().enumerate() {
        near(t, k as f64 * 5e-5, 1e-14, &format!("time of step {k}"));
    }
    for i in 0..=10 {
        let f3d = factor * rows[2 * i].1 * up * 2.0 * std::f64::consts::PI;
        near(
            f3d,
            hand_fz(i),
            1e-6 * HAND_FZ_PEAK,
            &format!("F_z step {}", 2 * i),
        );
    }
    // STATIONS: `name net r z elevation burial`, r the range from the axis.
    assert_eq!(
        golden_lines(g, "STATIONS"),
        [
            "S21 CO 0.000000 -0.210000 0.0 0.0",
            "H30 CO 0.300000 -0.030000 0.0 0.0"
        ]
    );
}

/// The CSV/JSON golden files against the hand values: every source sample,
/// SI units, columns t, F_x, F_y, F_z, M_xx, M_yy, M_zz, M_xy, M_xz, M_yz.
fn check_table_golden_by_hand() {
    let hand = |i: usize| {
        let s = hand_s(i);
        [
            i as f64 * 1e-4,
            0.0,
            0.0,
            hand_fz(i),
            300.0 * s,
            300.0 * s,
            500.0 * s,
            0.0,
            10.0 * s,
            0.0,
        ]
    };
    let csv = golden_lines("table", "source.csv");
    assert_eq!(
        csv[0],
        "time_s,Fx_N,Fy_N,Fz_N,Mxx_Nm,Myy_Nm,Mzz_Nm,Mxy_Nm,Mxz_Nm,Myz_Nm"
    );
    assert_eq!(csv.len(), 12);
    for (i, l) in csv[1..].iter().enumerate() {
        let got: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        for (c, (g, w)) in got.iter().zip(hand(i)).enumerate() {
            near(
                *g,
                w,
                1e-9 * w.abs().max(1e-4),
                &format!("csv row {i} column {c}"),
            );
        }
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("table").join("source.json")).unwrap())
            .unwrap();
    for i in 0..11 {
        let h = hand(i);
        near(j["time"][i].as_f64().unwrap(), h[0], 1e-15, "json time");
        for c in 0..3 {
            near(
                j["force"][i][c].as_f64().unwrap(),
                h[1 + c],
                1e-14,
                "json force",
            );
        }
        for c in 0..6 {
            near(
                j["moment"][i][c].as_f64().unwrap(),
                h[4 + c],
                1e-12,
                "json moment",
            );
        }
    }
}

#[test]
fn specfem3d_golden() {
    let dir = tmp("3d");
    let files = export::specfem3d::write(&source(), &options(), &dir).unwrap();
    compare(&files, &data("specfem3d"));
    check_specfem3d_golden_by_hand();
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
    check_specfem2d_golden_by_hand();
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
    // `factor`: the 3-D point force per radian, the peak of F_z over 2 pi
    // (SPECFEM2D's AXISYM system is integrated over r dr dz without 2 pi;
    // measured against Lamb's problem, specfem/reference/README.md).
    let stf = source();
    let peak = (0..stf.len())
        .map(|i| stf.force[i][2].abs())
        .fold(0.0, f64::max);
    let factor: f64 = lines[13].split('=').nth(1).unwrap().trim().parse().unwrap();
    assert!(
        (factor - peak / (2.0 * std::f64::consts::PI)).abs() <= 1e-6 * factor.abs(),
        "factor {factor} against peak / 2 pi = {}",
        peak / (2.0 * std::f64::consts::PI)
    );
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
    check_table_golden_by_hand();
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

/// A source like the golden one whose M_xy, M_yz and F_x are zero to rounding
/// (1e-14 where the others are ~1e2, as the summed surface integrals leave them).
fn source_with_rounding_zeros() -> SourceTimeFunction {
    let mut s = source();
    let n = s.time.len();
    for i in 0..n {
        let r = 1e-14 * ((i as f64) * 0.7).sin();
        s.moment[i][0][1] = r;
        s.moment[i][1][0] = r;
        s.moment[i][1][2] = -r;
        s.moment[i][2][1] = -r;
        s.force[i][0] = 3.0 * r;
    }
    s
}

/// Components zero to rounding (peak below `ZERO_RELATIVE` of the largest of
/// their kind) get no block and no STF file, and the export says so.
#[test]
fn export_specfem3d_skips_rounding_zeros() {
    let dir = tmp("3d_rounding");
    let files = export::specfem3d::write(&source_with_rounding_zeros(), &options(), &dir).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for skipped in ["stf_cmt_Mrt.txt", "stf_cmt_Mtp.txt", "stf_force_E.txt"] {
        assert!(
            !names.contains(&skipped.to_string()),
            "{skipped} written: {names:?}"
        );
        assert!(!dir.join(skipped).exists(), "{skipped} exists");
    }
    for kept in [
        "stf_cmt_Mrr.txt",
        "stf_cmt_Mtt.txt",
        "stf_cmt_Mpp.txt",
        "stf_cmt_Mrp.txt",
    ] {
        assert!(
            names.contains(&kept.to_string()),
            "{kept} missing: {names:?}"
        );
    }
    let cmt = std::fs::read_to_string(dir.join("CMTSOLUTION")).unwrap();
    assert_eq!(cmt.matches("PDE ").count(), 4, "{cmt}");
    let force = std::fs::read_to_string(dir.join("FORCESOLUTION")).unwrap();
    assert_eq!(force.matches("FORCE ").count(), 1, "{force}");
    assert!(force.contains("stf_force_Z_UP.txt"));
    let keys = std::fs::read_to_string(dir.join("PAR_FILE_KEYS.txt")).unwrap();
    let line = keys
        .lines()
        .find(|l| l.contains("zero to rounding"))
        .unwrap_or_else(|| panic!("no zero-to-rounding line in\n{keys}"));
    for c in ["Mrt", "Mtp", "F_E"] {
        assert!(keys.contains(c), "{c} not recorded in\n{keys}");
    }
    assert!(line.contains("1e-9") || keys.contains("1e-9"), "{keys}");
    // The same source with a genuinely small (not rounding) component keeps it.
    let mut s = source_with_rounding_zeros();
    for m in s.moment.iter_mut() {
        m[0][1] *= 1e8; // 1e-6 of the largest moment: physical, kept
        m[1][0] *= 1e8;
    }
    let dir2 = tmp("3d_small");
    export::specfem3d::write(&s, &options(), &dir2).unwrap();
    assert!(dir2.join("stf_cmt_Mtp.txt").exists());
    assert!(!dir2.join("stf_cmt_Mrt.txt").exists());
}

/// SPECFEM2D lists what an AXISYM run leaves out; components zero to rounding
/// are not among them (they are no source at all) and are named as such.
#[test]
fn export_specfem2d_rounding_zeros_not_listed_as_dropped() {
    let dir = tmp("2d_rounding");
    export::specfem2d::write(&source_with_rounding_zeros(), &options(), &dir).unwrap();
    let keys = std::fs::read_to_string(dir.join("PAR_FILE_KEYS.txt")).unwrap();
    let left = keys
        .split("Left out")
        .nth(1)
        .and_then(|t| t.split("Use SPECFEM3D").next())
        .unwrap_or_else(|| panic!("no Left out list in\n{keys}"));
    for c in ["Mxx", "Myy", "Mzz", "Mxz"] {
        assert!(
            left.contains(c),
            "{c} missing from the dropped list: {left}"
        );
    }
    for c in ["Mxy", "Myz", "Fx"] {
        assert!(
            !left.contains(c),
            "{c} (zero to rounding) listed as dropped: {left}"
        );
    }
    assert!(keys.contains("zero to rounding"), "{keys}");
}

/// The axisymmetric STATIONS put each receiver at its range sqrt(x^2 + y^2)
/// from the axis, whatever its azimuth.
#[test]
fn export_specfem2d_stations_at_range() {
    let mut o = options();
    o.stations = vec![
        Station {
            name: "N35".into(),
            network: "CO".into(),
            position: [0.0, 0.35, 0.0],
        },
        Station {
            name: "W30".into(),
            network: "CO".into(),
            position: [-0.3, 0.0, 0.0],
        },
        Station {
            name: "D50".into(),
            network: "CO".into(),
            position: [0.3, -0.4, -0.02],
        },
    ];
    let dir = tmp("2d_stations");
    export::specfem2d::write(&source(), &o, &dir).unwrap();
    let st = std::fs::read_to_string(dir.join("STATIONS")).unwrap();
    let rows: Vec<Vec<&str>> = st.lines().map(|l| l.split_whitespace().collect()).collect();
    assert_eq!(rows.len(), 3, "{st}");
    let want = [("N35", 0.35, 0.0), ("W30", 0.3, 0.0), ("D50", 0.5, -0.02)];
    for (row, (name, r, z)) in rows.iter().zip(want) {
        assert_eq!(row.len(), 6, "{st}");
        assert_eq!(row[0], name);
        let got_r: f64 = row[2].parse().unwrap();
        let got_z: f64 = row[3].parse().unwrap();
        assert!((got_r - r).abs() < 1e-9, "{name}: r = {got_r}, want {r}");
        assert!((got_z - z).abs() < 1e-9, "{name}: z = {got_z}, want {z}");
    }
}

fn station(name: &str, position: [f64; 3]) -> Station {
    Station {
        name: name.into(),
        network: "CO".into(),
        position,
    }
}

/// `cosim export`'s default record: the source duration (1e-3 s here) plus
/// 1.5 x the farthest receiver distance / the S speed, so that the S wave has
/// passed it; the source duration alone without receivers.
#[test]
fn export_plan_record_covers_the_s_wave() {
    use export::{plan_record, RecordRequest};
    let s = source();
    let req = RecordRequest::default();
    let far = [
        station("A", [0.1, 0.0, 0.0]),
        station("B", [0.0, 0.25, 0.0]),
    ];
    let p = plan_record(&s, &req, [0.0; 3], &far, Some(100.0)).unwrap();
    assert!((p.dt - 1e-4).abs() < 1e-15, "{p:?}");
    let need = 1e-3 + 1.5 * 0.25 / 100.0;
    assert!(
        p.record_s >= need - 1e-12 && p.record_s < need + p.dt,
        "{p:?}"
    );
    assert_eq!(p.nstep, 49);
    assert!(
        p.set_by.contains("S wave") && p.set_by.contains('B'),
        "{}",
        p.set_by
    );
    assert!(p.line().contains("NSTEP = 49"), "{}", p.line());
    // Distances from the source position.
    let q = plan_record(&s, &req, [0.0, -0.25, 0.0], &far, Some(100.0)).unwrap();
    assert!(q.record_s >= 1e-3 + 1.5 * 0.5 / 100.0 - 1e-12, "{q:?}");
    // Without receivers: the source duration.
    let p = plan_record(&s, &req, [0.0; 3], &[], None).unwrap();
    assert_eq!(p.nstep, 11);
    assert!(p.set_by.contains("source duration"), "{}", p.set_by);
    // Receivers but no S speed: an error, unless the length is given.
    assert!(plan_record(&s, &req, [0.0; 3], &far, None).is_err());
    let d = RecordRequest {
        duration: Some(2e-3),
        ..Default::default()
    };
    let p = plan_record(&s, &d, [0.0; 3], &far, None).unwrap();
    assert_eq!(p.nstep, 21);
    assert!(p.set_by.contains("--duration"));
    // --duration and --nstep exclude each other.
    let both = RecordRequest {
        duration: Some(2e-3),
        nstep: Some(30),
        ..Default::default()
    };
    let e = plan_record(&s, &both, [0.0; 3], &far, Some(100.0)).unwrap_err();
    assert!(e.to_string().contains("--duration") && e.to_string().contains("--nstep"));
}

/// --fmax sets DT = 1/(10 fmax) rounded down to 2 digits, never finer than the
/// source's own step unless --dt asks; the highest frequency carried is
/// min(fmax, 0.4 / DT).
#[test]
fn export_plan_record_fmax() {
    use export::{dt_for_fmax, plan_record, RecordRequest};
    assert_eq!(dt_for_fmax(2000.0), 5e-5);
    assert_eq!(dt_for_fmax(3000.0), 3.3e-5);
    assert_eq!(dt_for_fmax(95.0), 1.0e-3);
    assert_eq!(dt_for_fmax(1000.0), 1e-4);
    let s = source(); // step 1e-4 s
    let r = |fmax: f64, dt: Option<f64>| RecordRequest {
        fmax: Some(fmax),
        dt,
        ..Default::default()
    };
    let p = plan_record(&s, &r(300.0, None), [0.0; 3], &[], None).unwrap();
    assert_eq!(p.dt, 3.3e-4);
    assert_eq!(p.fmax_resolved, 300.0);
    assert_eq!(p.nstep, 5); // 1e-3 s at 3.3e-4 s: 4 steps, 5 samples
    let p = plan_record(&s, &r(1e5, None), [0.0; 3], &[], None).unwrap();
    assert!(
        (p.dt - 1e-4).abs() < 1e-15,
        "not finer than the source: {p:?}"
    );
    assert!((p.fmax_resolved - 4000.0).abs() < 1e-6, "{p:?}");
    let p = plan_record(&s, &r(1e5, Some(1e-6)), [0.0; 3], &[], None).unwrap();
    assert_eq!(p.dt, 1e-6);
    assert_eq!(p.fmax_resolved, 1e5);
    let p = plan_record(&s, &RecordRequest::default(), [0.0; 3], &[], None).unwrap();
    assert!((p.fmax_resolved - 4000.0).abs() < 1e-6, "{p:?}");
    assert!(plan_record(&s, &r(-1.0, None), [0.0; 3], &[], None).is_err());
}
