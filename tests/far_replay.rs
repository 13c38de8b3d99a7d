//! End-to-end tests of the far-field stage of the `cosim` binary: a synthetic run
//! file with coupling data is replayed (`cosim run --stage far --replay`), then
//! exported (`cosim export`) and scaled (`cosim scale`).
//!
//! The coupling data are Boussinesq's surface load (Johnson 1985 eq. 3.20) with a
//! smooth ramp of the load, sampled on three 30 degree wedges of the lower
//! hemisphere (R = 0.2, 0.3, 0.4 m), laid out as docs/run_file.md says a near-field run
//! writes them. The field is quasi-static, so the source is exact up to the faces'
//! midpoint rule: F = (0, 0, -P(t)) and a zero effective surface moment, for every
//! radius.

use far_field::analytic::boussinesq::Boussinesq;
use far_field::analytic::mesh::spherical_wedge;
use far_field::analytic::timefn::TimeFn;
use far_field::analytic::{sample_surface, ElasticField};
use far_field::Medium;
use std::path::{Path, PathBuf};
use std::process::Command;

const LOAD: f64 = 2.0;

/// The tests run one at a time: HDF5 locks files with flock, and a child process
/// spawned by one test inherits the descriptor of a file another test is writing,
/// which would then fail to open ("unable to lock file").
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn medium() -> Medium {
    Medium::from_bulk_shear(10e6, 10e6, 880.0).unwrap()
}

fn times() -> Vec<f64> {
    (0..120).map(|i| i as f64 * 1e-4).collect()
}

/// The load history P(t), N.
fn load(t: f64) -> f64 {
    LOAD * TimeFn::ramp(6e-3).value(t)
}

/// Write a run file with `/coupling/r<mm>` groups; `nan_tail` frames at the end are NaN
/// and `nan_inside` puts a NaN in frame 10 of the first surface.
fn write_run(path: &Path, nan_tail: usize, nan_inside: bool, impactor: bool) {
    let f = hdf5::File::create(path).unwrap();
    if impactor {
        f.new_attr::<f64>()
            .shape(())
            .create("impactor_mass")
            .unwrap()
            .write_scalar(&0.29e-3)
            .unwrap();
        f.new_attr::<f64>()
            .shape(())
            .create("impactor_velocity")
            .unwrap()
            .write_scalar(&980.0)
            .unwrap();
    }
    let cg = f.create_group("coupling").unwrap();
    let m = medium();
    let ts = times();
    for (k, &r) in [0.2, 0.3, 0.4].iter().enumerate() {
        let w = spherical_wedge(r, 30.0, 90.0, 180.0, 12, 3, [0.0; 3]);
        let nf = w.len();
        let g = cg
            .create_group(&format!("r{}", (r * 1000.0) as i32))
            .unwrap();
        for (name, v) in [
            ("radius", r),
            ("lambda", m.lambda),
            ("mu", m.mu),
            ("rho", m.rho),
        ] {
            g.new_attr::<f64>()
                .shape(())
                .create(name)
                .unwrap()
                .write_scalar(&v)
                .unwrap();
        }
        let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
        g.new_dataset::<f64>()
            .shape([nf, 3])
            .create("centroid")
            .unwrap()
            .write_raw(&flat(&w.centroids))
            .unwrap();
        g.new_dataset::<f64>()
            .shape([nf, 3])
            .create("normal")
            .unwrap()
            .write_raw(&flat(&w.normals))
            .unwrap();
        g.new_dataset::<f64>()
            .shape([nf])
            .create("area")
            .unwrap()
            .write_raw(&w.areas)
            .unwrap();
        g.new_dataset::<f64>()
            .shape([ts.len()])
            .create("time")
            .unwrap()
            .write_raw(&ts)
            .unwrap();
        let unit = Boussinesq {
            load: 1.0,
            medium: m,
        };
        let (tr1, u1) = sample_surface(&unit, &w.centroids, &w.normals, 0.0);
        let (mut tr, mut du, mut vel) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &t) in ts.iter().enumerate() {
            let p = load(t);
            let dead = i + nan_tail >= ts.len();
            for j in 0..nf {
                for c in 0..3 {
                    tr.push(if dead { f64::NAN } else { p * tr1[j][c] });
                    du.push(if dead { f64::NAN } else { p * u1[j][c] });
                    vel.push(0.0);
                }
            }
        }
        if nan_inside && k == 0 {
            tr[10 * nf * 3 + 4] = f64::NAN;
        }
        for (name, v) in [("traction", &tr), ("displacement", &du), ("velocity", &vel)] {
            g.new_dataset::<f64>()
                .shape([ts.len(), nf, 3])
                .create(name)
                .unwrap()
                .write_raw(v)
                .unwrap();
        }
        let _ = unit.displacement([0.0, 0.0, -r], 0.0);
    }
    drop(cg);
    f.close().unwrap();
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cosim_far_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cosim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .unwrap()
}

/// `cosim run --stage far --replay REC --out OUT`.
fn replay_far(rec: &Path, out: &Path) -> std::process::Output {
    cosim(&["run", "--stage", "far", "--replay", s(rec), "--out", s(out)])
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn attr(g: &hdf5::Group, n: &str) -> f64 {
    g.attr(n).unwrap().read_scalar::<f64>().unwrap()
}

#[test]
fn replay_export_scale() {
    let _guard = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("replay");
    let rec = dir.join("recorded.h5");
    write_run(&rec, 0, false, true);
    let out = dir.join("run");
    let o = replay_far(&rec, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    eprintln!("{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(out.join("source.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    {
        let f = hdf5::File::open(out.join("run.h5")).unwrap();
        let g = f.group("source").unwrap();
        for a in [
            "seismic_moment",
            "corner_frequency",
            "seismic_efficiency",
            "coupling_radius",
        ] {
            assert!(g.attr(a).is_ok(), "missing attribute {a}");
        }
        assert_eq!(
            g.attr("incomplete").unwrap().read_scalar::<i32>().unwrap(),
            0
        );
        assert_eq!(
            g.attr("radius_converged")
                .unwrap()
                .read_scalar::<i32>()
                .unwrap(),
            1
        );
        let name: hdf5::types::VarLenUnicode =
            g.attr("coupling_surface").unwrap().read_scalar().unwrap();
        assert_eq!(
            name.as_str(),
            "r200",
            "the innermost surface agrees with the outer ones"
        );
        assert!((attr(&g, "coupling_radius") - 0.2).abs() < 0.002);
        let t = g.dataset("time").unwrap().read_raw::<f64>().unwrap();
        let force = g.dataset("force").unwrap().read_raw::<f64>().unwrap();
        assert_eq!(force.len(), 3 * t.len());
        assert_eq!(g.dataset("moment").unwrap().shape(), vec![t.len(), 3, 3]);
        for (i, &ti) in t.iter().enumerate() {
            assert!(
                (force[3 * i + 2] + load(ti)).abs() < 5e-3 * LOAD,
                "F_z({ti}) = {}",
                force[3 * i + 2]
            );
        }
        // Impulse is momentum delivered: -int F_z dt over the impactor's m v.
        let ratio = attr(&g, "momentum_ratio");
        assert!(ratio > 0.0 && ratio.is_finite());
        assert!(attr(&g, "seismic_efficiency").is_finite());
        assert_eq!(
            f.group("source/surfaces")
                .unwrap()
                .member_names()
                .unwrap()
                .len(),
            3
        );
    }
    // Exports.
    for fmt in ["specfem3d", "specfem2d", "csv", "json"] {
        let e = dir.join(format!("exp_{fmt}"));
        let o = cosim(&[
            "export",
            s(&out),
            "--to",
            fmt,
            "--out",
            s(&e),
            "--dt",
            "5e-5",
        ]);
        assert!(
            o.status.success(),
            "{fmt}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(dir.join("exp_specfem3d/FORCESOLUTION").exists());
    assert!(dir.join("exp_specfem3d/PAR_FILE_KEYS.txt").exists());
    assert!(dir.join("exp_specfem2d/SOURCE").exists());
    let csv = std::fs::read_to_string(dir.join("exp_csv/source.csv")).unwrap();
    assert!(csv.contains("seismic_moment") && csv.contains("time_s,Fx_N"));
    // Scaling to its own impactor and the lab target is the identity.
    let same = dir.join("same");
    let o = cosim(&[
        "scale",
        s(&out),
        "--impactor-mass",
        "0.00029",
        "--velocity",
        "980",
        "--target",
        "lab",
        "--out",
        s(&same),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &Path| {
        let f = hdf5::File::open(p.join("run.h5")).unwrap();
        let g = f.group("source").unwrap();
        (
            g.dataset("time").unwrap().read_raw::<f64>().unwrap(),
            g.dataset("force").unwrap().read_raw::<f64>().unwrap(),
            g.dataset("surface_moment")
                .unwrap()
                .read_raw::<f64>()
                .unwrap(),
        )
    };
    // The radiating source (force and effective surface moment) is kept;
    // the full tensor's non-radiating M_zz is not carried by a scaled source.
    assert_eq!(read(&same), read(&out));
    let mars = dir.join("mars");
    let o = cosim(&[
        "scale",
        s(&out),
        "--impactor-mass",
        "10",
        "--velocity",
        "10000",
        "--out",
        s(&mars),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let txt = std::fs::read_to_string(mars.join("scaling.txt")).unwrap();
    assert!(txt.contains("Wojcicka") && txt.contains("Holsapple"));
    assert!(txt.contains("valid band"), "{txt}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A source that fails its own linearity check is written (flagged
/// `valid = 0`), and `cosim export` / `cosim scale` refuse it naming the
/// check and the figure; `--allow-invalid-source` takes it and says so in
/// the files it writes. The same Boussinesq data, judged against an elastic
/// limit of 1 Pa (root attribute `p_el`): the 2 N load gives face pressures
/// of order P / (2 pi R^2) = 8 Pa at R = 0.2 m, above 0.5 Pa.
#[test]
fn an_invalid_source_is_refused() {
    let _guard = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("invalid");
    let rec = dir.join("recorded.h5");
    write_run(&rec, 0, false, true);
    {
        let f = hdf5::File::open_rw(&rec).unwrap();
        f.new_attr::<f64>()
            .shape(())
            .create("p_el")
            .unwrap()
            .write_scalar(&1.0)
            .unwrap();
    }
    let out = dir.join("run");
    let o = replay_far(&rec, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("NOT VALID") && err.contains("linearity"),
        "{err}"
    );
    {
        let f = hdf5::File::open(out.join("run.h5")).unwrap();
        let g = f.group("source").unwrap();
        assert_eq!(g.attr("valid").unwrap().read_scalar::<i32>().unwrap(), 0);
        assert!(attr(&g, "band_high_hz") > 0.0);
    }
    let e = dir.join("exp");
    let o = cosim(&["export", s(&out), "--to", "csv", "--out", s(&e)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("refuses") && err.contains("linearity") && err.contains("peak pressure"),
        "{err}"
    );
    assert!(!e.join("source.csv").exists());
    let o = cosim(&[
        "scale",
        s(&out),
        "--impactor-mass",
        "10",
        "--velocity",
        "1e4",
        "--out",
        s(&dir.join("m")),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--allow-invalid-source"));
    let o = cosim(&[
        "export",
        s(&out),
        "--to",
        "csv",
        "--out",
        s(&e),
        "--allow-invalid-source",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(e.join("source.csv")).unwrap();
    assert!(
        csv.contains("INVALID SOURCE taken on with --allow-invalid-source"),
        "{csv}"
    );
    let v = std::fs::read_to_string(e.join("SOURCE_VALIDITY.txt")).unwrap();
    assert!(v.contains("NOT VALID") && v.contains("linearity"), "{v}");
    let e3 = dir.join("exp3d");
    let o = cosim(&[
        "export",
        s(&out),
        "--to",
        "specfem3d",
        "--out",
        s(&e3),
        "--allow-invalid-source",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stf = std::fs::read_dir(&e3)
        .unwrap()
        .filter_map(|x| x.ok())
        .find(|x| x.file_name().to_string_lossy().starts_with("stf_"))
        .expect("a time-function file");
    let t = std::fs::read_to_string(stf.path()).unwrap();
    assert!(t.contains("# INVALID SOURCE"), "{}", &t[..300.min(t.len())]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_incomplete_and_bad_input() {
    let _guard = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("bad");
    let rec = dir.join("cut.h5");
    write_run(&rec, 20, false, false);
    let out = dir.join("cut");
    let o = replay_far(&rec, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("incomplete") && err.contains("impactor_mass"),
        "{err}"
    );
    {
        let f = hdf5::File::open(out.join("run.h5")).unwrap();
        let g = f.group("source").unwrap();
        assert_eq!(
            g.attr("incomplete").unwrap().read_scalar::<i32>().unwrap(),
            1
        );
        assert_eq!(g.dataset("time").unwrap().shape(), vec![100]);
        assert!(attr(&g, "seismic_efficiency").is_nan());
    }
    let rec2 = dir.join("nan.h5");
    write_run(&rec2, 0, true, true);
    let o = cosim(&[
        "run",
        "--stage",
        "far",
        "--replay",
        s(&rec2),
        "--out",
        s(&dir.join("nan")),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("traction of face")
            && err.contains("frame 10")
            && err.contains("/coupling/r200"),
        "{err}"
    );
    assert!(!dir.join("nan/run.h5").exists(), "no half-written run file");
    // A surface that is not linear: an error when the run file asks for one.
    let rec3 = dir.join("nonlinear.h5");
    write_run(&rec3, 0, false, true);
    {
        let f = hdf5::File::open_rw(&rec3).unwrap();
        f.new_attr::<f64>()
            .shape(())
            .create("p_el")
            .unwrap()
            .write_scalar(&1.0)
            .unwrap();
        let v: hdf5::types::VarLenUnicode = "error".parse().unwrap();
        f.new_attr::<hdf5::types::VarLenUnicode>()
            .shape(())
            .create("linearity_check")
            .unwrap()
            .write_scalar(&v)
            .unwrap();
        f.close().unwrap();
    }
    let o = cosim(&[
        "run",
        "--stage",
        "far",
        "--replay",
        s(&rec3),
        "--out",
        s(&dir.join("nl")),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("linearity check failed") && err.contains("peak pressure"),
        "{err}"
    );
    let o = cosim(&[
        "run",
        "--stage",
        "far",
        "--replay",
        s(&dir.join("missing.h5")),
        "--out",
        s(&dir.join("m")),
    ]);
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("cannot open the run file")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
