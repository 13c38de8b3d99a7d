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
use far_field::analytic::sample_surface;
use far_field::analytic::timefn::TimeFn;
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

/// The recorded lab impactor (`write_run`): 0.29 g at 980 m/s.
const LAB_MASS: f64 = 0.29e-3;
const LAB_SPEED: f64 = 980.0;

/// Sum over the faces of the recorded surface of radius `r` of A T . u for
/// the unit load (J per N^2), the faces and field `write_run` records.
fn unit_work_sum(r: f64) -> f64 {
    let w = spherical_wedge(r, 30.0, 90.0, 180.0, 12, 3, [0.0; 3]);
    let unit = Boussinesq {
        load: 1.0,
        medium: medium(),
    };
    let (tr1, u1) = sample_surface(&unit, &w.centroids, &w.normals, 0.0);
    (0..w.len())
        .map(|j| w.areas[j] * (0..3).map(|c| tr1[j][c] * u1[j][c]).sum::<f64>())
        .sum()
}

/// Rim-to-rim crater diameter, m, by the gravity-regime pi scaling
/// (Holsapple 1993, Annu. Rev. Earth Planet. Sci. 21, 333-373): impactor
/// radius a = (3 m / (4 pi delta))^(1/3), pi_2 = g a / U^2,
/// pi_V = K1 [pi_2 (rho / delta)^((6 nu - 2 - mu) / (3 mu))]^(-3 mu / (2 + mu)),
/// V = pi_V m / rho, D = 2 Kr V^(1/3), with the dry-sand constants K1 = 0.24,
/// Kr = 1.1, mu = 0.41, nu = 0.4 (docs/physics.md section 6), written out
/// here by hand.
fn crater_by_hand(m: f64, u: f64, delta: f64, rho: f64, g: f64) -> f64 {
    let (k1, kr, mu, nu) = (0.24, 1.1, 0.41, 0.4);
    let a = (3.0 * m / (4.0 * std::f64::consts::PI * delta)).cbrt();
    let pi2 = g * a / (u * u);
    let pi_v = k1
        * (pi2 * (rho / delta).powf((6.0 * nu - 2.0 - mu) / (3.0 * mu)))
            .powf(-3.0 * mu / (2.0 + mu));
    2.0 * kr * (pi_v * m / rho).cbrt()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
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
        energy_checks(&g, &t, &force);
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
    mars_scaling_checks(&out, &mars, &txt);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The seismic efficiency and the radiated energy of the replayed run
/// against values computed here from what the test recorded and what the
/// run wrote:
/// - efficiency = E / (m v^2 / 2) with E the energy through the coupling
///   surface (`far_field::processing::SourceSummary::seismic_efficiency`:
///   the surface energy when known, as it is for a replayed surface) and
///   m v^2 / 2 = 139.258 J the recorded impactor's kinetic energy. The
///   surface energy is `-sum_faces A T . du` over the whole surface (the
///   chosen 30 degree wedge r200 and its 11 rotated copies, 360 / 30 = 12).
///   The recorded field is the unit Boussinesq field times P(t), so the
///   work telescopes: sum_i (P_i + P_(i-1)) / 2 (P_i - P_(i-1)) = P_end^2 / 2,
///   and E = -12 P_end^2 / 2 sum_faces A T1 . u1, the static strain energy
///   outside the surface, positive. Relative 1e-9 (round-off of the sums).
/// - the radiated energy (whole-space point-source estimate, Aki and
///   Richards eqs. 4.23 and 4.29, far_field/src/energy.rs):
///   E_rad = integral |F'|^2 dt (1 / (12 pi rho alpha^3) + 1 / (6 pi rho beta^3))
///   plus the moment terms of the radiating (effective surface) moment,
///   computed here from the written `force` and `surface_moment` series
///   with first and second differences and a midpoint sum (a different
///   discretisation from the code's: 1 %), and against the closed form
///   for the recorded ramp, F_z = -P, P = 2 N (t / tr - sin(2 pi t / tr) / (2 pi)),
///   tr = 6 ms: integral P'^2 dt = 1.5 (2 N)^2 / tr = 1000 N^2 / s, the
///   moment part negligible (below 1 % of the force part, asserted: a
///   vertical surface force has no effective surface moment, up to the
///   faces' midpoint rule). 2 %: the face sums put F_z within 5e-3 of -P
///   (asserted above), 1 % in its square, and the differences of the 1e-4 s
///   samples of a 6 ms ramp another 0.2 %.
fn energy_checks(g: &hdf5::Group, t: &[f64], force: &[f64]) {
    let ke = 0.5 * LAB_MASS * LAB_SPEED * LAB_SPEED;
    assert!(rel(ke, 139.258) < 1e-12);
    let p_end = load(*t.last().unwrap());
    assert_eq!(p_end, LOAD, "the ramp has ended by the last frame");
    let e_surface = -12.0 * 0.5 * p_end * p_end * unit_work_sum(0.2);
    let eff = attr(g, "seismic_efficiency");
    eprintln!(
        "efficiency {eff:.6e}, by hand {:.6e} (surface energy {e_surface:.6e} J over {ke:.3} J); written surface energy {:.6e} J",
        e_surface / ke,
        attr(g, "surface_energy")
    );
    assert!(e_surface > 0.0, "surface energy {e_surface}");
    assert!(
        rel(attr(g, "surface_energy"), e_surface) < 1e-9,
        "surface energy {} against {e_surface} by hand",
        attr(g, "surface_energy")
    );
    assert!(
        rel(eff, e_surface / ke) < 1e-9,
        "efficiency {eff} against {} by hand",
        e_surface / ke
    );
    // Radiated energy from the written series.
    assert_eq!(
        g.attr("free_surface")
            .unwrap()
            .read_scalar::<i32>()
            .unwrap(),
        1,
        "the lower hemisphere is closed by the free surface"
    );
    let sm = g
        .dataset("surface_moment")
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    let m = medium();
    let (alpha, beta) = (
        ((m.lambda + 2.0 * m.mu) / m.rho).sqrt(),
        (m.mu / m.rho).sqrt(),
    );
    let pi = std::f64::consts::PI;
    let cf = 1.0 / (12.0 * pi * m.rho * alpha.powi(3)) + 1.0 / (6.0 * pi * m.rho * beta.powi(3));
    let n = t.len();
    let mut e_force = 0.0;
    for i in 1..n {
        let h = t[i] - t[i - 1];
        let d2: f64 = (0..3)
            .map(|c| ((force[3 * i + c] - force[3 * (i - 1) + c]) / h).powi(2))
            .sum();
        e_force += d2 * h;
    }
    let mut e_moment = 0.0;
    for i in 1..n - 1 {
        let h = 0.5 * (t[i + 1] - t[i - 1]);
        let dd =
            |c: usize| (sm[3 * (i + 1) + c] - 2.0 * sm[3 * i + c] + sm[3 * (i - 1) + c]) / (h * h);
        let (xx, yy, xy) = (dd(0), dd(1), dd(2));
        let tr = xx + yy;
        let ddot = xx * xx + yy * yy + 2.0 * xy * xy;
        e_moment += h
            * ((tr * tr + 2.0 * ddot) / (60.0 * pi * m.rho * alpha.powi(5))
                + (3.0 * ddot - tr * tr) / (60.0 * pi * m.rho * beta.powi(5)));
    }
    let e_rad = attr(g, "radiated_energy");
    let e_hand = cf * e_force + e_moment;
    let e_closed = cf * 1.5 * LOAD * LOAD / 6e-3;
    eprintln!(
        "radiated energy {e_rad:.6e} J; from the written series {e_hand:.6e} J (moment part {e_moment:.3e}); closed form {e_closed:.6e} J"
    );
    assert!(rel(e_rad, e_hand) < 1e-2, "{e_rad} against {e_hand}");
    assert!(rel(e_rad, e_closed) < 2e-2, "{e_rad} against {e_closed}");
    assert!(e_moment.abs() < 1e-2 * e_hand, "moment part {e_moment}");
}

/// The Mars scaling (`cosim scale`, default target `mars`: 10 kg at 10 km/s)
/// against the scaling law applied here by hand (far_field/src/scaling.rs
/// assumptions 1-4, docs/physics.md section 6): crater diameters by
/// [`crater_by_hand`] (lab: 0.29 g Pyrex, 2230 kg/m^3, at 980 m/s into 880
/// kg/m^3 under 9.81 m/s^2; Mars: a 2700 kg/m^3 stony impactor into 1500
/// kg/m^3 regolith under 3.71 m/s^2), c_t / c_lab = 170 m/s over the lab's
/// S speed sqrt(mu / rho), momentum ratio p = (10 kg 1e4 m/s) / (0.29 g 980 m/s),
/// time stretch s = (D_t / D_lab) / (c_t / c_lab), moment factor p (c_t / c_lab),
/// force factor p / s. The written numbers (scaling.json, scaling.txt) and
/// the scaled series in run.h5 (time = s t_lab, force = (p / s) F_lab,
/// effective surface moment = moment factor x the lab's) must agree to
/// round-off (1e-12; scaling.txt's 7 significant digits to 1e-6).
fn mars_scaling_checks(lab: &Path, mars: &Path, txt: &str) {
    let d_lab = crater_by_hand(LAB_MASS, LAB_SPEED, 2230.0, 880.0, 9.81);
    let d_mars = crater_by_hand(10.0, 1e4, 2700.0, 1500.0, 3.71);
    let m = medium();
    let c_ratio = 170.0 / (m.mu / m.rho).sqrt();
    let p_ratio = (10.0 * 1e4) / (LAB_MASS * LAB_SPEED);
    let s = (d_mars / d_lab) / c_ratio;
    let mf = p_ratio * c_ratio;
    let ff = p_ratio / s;
    eprintln!(
        "Mars by hand: D_lab {d_lab:.4} m, D_mars {d_mars:.3} m, s {s:.4e}, moment factor {mf:.4e}, force factor {ff:.4e}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(mars.join("scaling.json")).unwrap()).unwrap();
    let num = |k: &str| j[k].as_f64().unwrap_or_else(|| panic!("scaling.json {k}"));
    for (k, want) in [
        ("time_stretch", s),
        ("moment_factor", mf),
        ("force_factor", ff),
    ] {
        assert!(
            rel(num(k), want) < 1e-12,
            "{k}: {} against {want} by hand",
            num(k)
        );
    }
    let d = &j["crater_diameter_m"];
    assert!(rel(d[0].as_f64().unwrap(), d_lab) < 1e-12, "lab crater {d}");
    assert!(
        rel(d[1].as_f64().unwrap(), d_mars) < 1e-12,
        "Mars crater {d}"
    );
    // scaling.txt states the same numbers (7 significant digits).
    let stated = |what: &str| -> f64 {
        let l = txt
            .lines()
            .find(|l| l.starts_with(what))
            .unwrap_or_else(|| panic!("no {what} line in\n{txt}"));
        // The value is the first number in e-notation after the quantity.
        l.split_whitespace()
            .filter(|w| w.contains('e'))
            .find_map(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("no value in {l}"))
    };
    for (what, want) in [
        ("time stretch s", s),
        ("moment factor", mf),
        ("force factor", ff),
        ("lab crater diameter", d_lab),
        ("target crater diameter", d_mars),
    ] {
        let v = stated(what);
        assert!(
            rel(v, want) < 1e-6,
            "scaling.txt {what}: {v} against {want}"
        );
    }
    // The scaled series.
    let read = |p: &Path| {
        let f = hdf5::File::open(p.join("run.h5")).unwrap();
        let g = f.group("source").unwrap();
        let r = |n: &str| g.dataset(n).unwrap().read_raw::<f64>().unwrap();
        (r("time"), r("force"), r("surface_moment"))
    };
    let (t0, f0, m0) = read(lab);
    let (t1, f1, m1) = read(mars);
    assert_eq!(t1.len(), t0.len());
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let (fp, mp) = (peak(&f0), peak(&m0));
    assert!(fp > 0.0);
    for i in 0..t0.len() {
        assert!(
            (t1[i] - s * t0[i]).abs() <= 1e-12 * s * t0[t0.len() - 1],
            "time {i}"
        );
    }
    for i in 0..f0.len() {
        assert!(
            (f1[i] - ff * f0[i]).abs() <= 1e-12 * ff * fp,
            "force {i}: {} against {}",
            f1[i],
            ff * f0[i]
        );
    }
    for i in 0..m0.len() {
        assert!(
            (m1[i] - mf * m0[i]).abs() <= 1e-12 * mf * mp.max(f64::MIN_POSITIVE),
            "surface moment {i}"
        );
    }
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
