//! The paper's studies, cut down (`cosim study ... --quick`: 8 mm elements
//! at the impact, a 0.4 m sector, 2-2.5 ms), end to end through the binary.
//!
//! Checked: every output is written whole and agrees with itself (CSV
//! against JSON, one row per run, provenance), and the qualitative
//! relations of the paper that this model reproduces at any resolution
//! tried (docs/physics.md section 4; the quantitative comparison is the full
//! studies' reports in `examples/paper_*`):
//! - Table 1: the peak pressure at 20 cm falls with K_trans (run 1, 7.9 MPa,
//!   against run 4, 0.9 MPa: the paper's ratio is 6.1, a linear Hugoniot
//!   P ~ v sqrt(K rho) gives 3.0; we require more than 2), the plastic wave
//!   velocity falls with K_trans over runs 1-4 (each step is 2.6-4.5 standard
//!   errors at this size: 115, 101, 82, 64 m/s), and the elastic wave
//!   outruns the plastic one in every run;
//! - transition: peak pressure falls with distance at least as 1/r over the
//!   binned range; and, in the variant whose elastic wave does not yield
//!   (below), Figure 2a's break on the vertical axis, where the peak falls
//!   below P_el, moving out as P_el falls, and its two waves (the peak
//!   slower than the elastic front above P_el, riding with it below);
//! - yield: the change of the waves away from the source grows as P_Smax
//!   falls from 1e5 to 1e3 Pa;
//! - gravity: without gravity the 21 cm vertical sensor does not rebound.
//!
//! What the reports show the model does not reproduce (the elastic and
//! plastic speeds themselves, the break's position in the default model,
//! the rebound with gravity) is listed in the reports and not asserted here.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn study(args: &[&str], out: &Path) {
    study_with(args, &[], out);
}

/// A quick study with `--set KEY=VALUE` changes.
fn study_with(args: &[&str], sets: &[&str], out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("study")
        .args(args)
        .arg("--quick")
        .args(sets.iter().flat_map(|s| ["--set", s]))
        .arg("--out")
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success(), "cosim study {args:?} failed");
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn assert_png(p: &Path) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        p.display()
    );
}

fn no_partials(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!n.ends_with(".partial"), "left behind: {n}");
    }
}

#[test]
fn table1_quick() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("t1");
    study(&["table1"], &out);
    for f in ["table1.csv", "table1.md", "report.md"] {
        assert!(out.join(f).exists(), "{f}");
    }
    for f in [
        "table1_moveout.png",
        "table1_summary.png",
        "table1_waveforms.png",
    ] {
        assert_png(&out.join(f));
    }
    no_partials(&out);
    let j = json(&out.join("table1.json"));
    assert_eq!(
        j["provenance"]["generated_by"],
        "cosim study table1 --quick"
    );
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    // The CSV says what the JSON says.
    let csv = std::fs::read_to_string(out.join("table1.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 9);
    for (line, row) in lines[1..].iter().zip(rows) {
        let c: Vec<&str> = line.split(',').collect();
        let p20: f64 = c[13].parse().unwrap();
        let want = row["p20"].as_f64().unwrap() / 1e3;
        assert!(
            (p20 - want).abs() <= 1e-6 * want.abs().max(1.0),
            "{p20} vs {want}"
        );
    }
    let v = |k: usize, what: &str| rows[k][what]["velocity"].as_f64();
    let p20 = |k: usize| rows[k]["p20"].as_f64().unwrap();
    assert!(
        p20(0) > 2.0 * p20(3),
        "peak P at 20 cm: run 1 {} against run 4 {}",
        p20(0),
        p20(3)
    );
    for k in 0..3 {
        let (a, b) = (v(k, "plastic").unwrap(), v(k + 1, "plastic").unwrap());
        assert!(
            a > b,
            "plastic wave not slower with lower K_trans: run {} {a} against run {} {b}",
            k + 1,
            k + 2
        );
    }
    for k in 0..8 {
        let (e, p) = (v(k, "elastic").unwrap(), v(k, "plastic").unwrap());
        assert!(
            e > p,
            "run {}: elastic {e} not faster than plastic {p}",
            k + 1
        );
    }
}

#[test]
fn transition_quick() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("tr");
    study(&["transition"], &out);
    assert_png(&out.join("transition_peak.png"));
    assert_png(&out.join("transition_waveforms.png"));
    no_partials(&out);
    let j = json(&out.join("transition.json"));
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    // The peak pressure falls with distance (paper Figure 2a) at least as
    // fast as the geometric spreading of a spherical wave, 1/r, over the
    // binned range (3 cm to ~22 cm; the crushing in between only adds
    // loss). The break in its slope is not asserted: at this size it is not
    // resolved (see the transition report).
    for r in rows {
        let col = |k: &str| -> Vec<f64> {
            r["profile"][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        let (m, d) = (col("median"), col("distance"));
        assert!(m.len() >= 7, "too few bins");
        let (fall, spread) = (m[0] / m[m.len() - 1], d[d.len() - 1] / d[0]);
        assert!(
            fall >= spread,
            "P_el {}: peak pressure falls by {fall} over a distance ratio {spread}: {m:?}",
            r["p_el"]
        );
    }
}

/// Figure 2a's break, on the vertical axis's sensors, in the variant of
/// `examples/paper_transition/reference_dissipative_slope3/`: shear-free
/// crushing, stiff unloading, and the strength line's slope 3 (S_max 3 MPa)
/// instead of the default 1.5, under which a wave in uniaxial strain
/// (sqrt(3 J2) / P = 2G/K = 2) yields at every amplitude and so has no
/// elastic regime to break into (the transition README, "Why no break").
/// The quick mesh is run to 4.5 ms, so that the peak has passed the axis
/// sensors out to ~27 cm, with absorbing walls in place of the rigid tank:
/// the 0.4 m quick sector's rigid bottom sends the wave back up over the
/// sensors within that time.
///
/// Checked, for P_el 1e4 and 1e5 Pa: the slope inside the break is steeper
/// than outside by more than 1 for both, and the break lies nearer for the
/// higher P_el (measured 17 and 12 cm). The default model fails this (1e5
/// Pa: break at 18 cm, peak = P_el at 8.5 cm; the break does not move with
/// P_el), so it can fail. Also checked: the two waves of Figures 2b and 2c
/// (below).
///
/// Printed, not asserted: whether the break lies within 20 % of the
/// distance where the axis peak falls below P_el (the study's acceptance
/// criterion, which its report scores). For 1e5 Pa it did on the bead's
/// tetrahedra with elastic debris (+7 %: 12 against 11.2 cm); with the
/// configs' lossy debris (`target.debris_restitution = 0.1`) the axis peak
/// inside the break is lower (the element at 9-11 cm from 1.14e5 to
/// 0.65e5 Pa), so the peak falls below P_el at 8.6 cm (+40 %), and the
/// studies' mesh shows the same move (break 14 cm, peak = P_el at 8.0 cm,
/// +75 %, a miss in `examples/paper_transition/reference_dissipative_slope3/`).
/// The model misses the criterion there; the study says so, and this test
/// keeps the relations that still hold. For 1e4 Pa the axis peak hovers
/// near 1e4 Pa from 17 to 21 cm on this mesh, and where it falls below moves
/// with details that do not change the physics (17.9 cm before the contact
/// slots ratcheted their area, 20.5-20.7 cm since, 15.6 cm now).
#[test]
fn transition_break_quick() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("tr");
    study_with(
        &["transition", "--p-el", "1e4", "--p-el", "1e5"],
        &[
            "target.crush_shear=relaxed",
            "target.k_unload=5e7",
            "target.s_max=3e6",
            "time.end=4.5e-3",
            "boundary.walls=absorbing",
        ],
        &out,
    );
    let j = json(&out.join("transition.json"));
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let mut breaks = Vec::new();
    for r in rows {
        let p_el = r["p_el"].as_f64().unwrap();
        let h = &r["axis_hinge"];
        let at = h["distance"].as_f64().unwrap();
        let (inner, outer) = (
            h["slope_inner"].as_f64().unwrap(),
            h["slope_outer"].as_f64().unwrap(),
        );
        let crossing = r["axis_r_pel"]
            .as_f64()
            .unwrap_or_else(|| panic!("P_el {p_el}: the axis peak does not fall below P_el: {r}"));
        assert!(
            inner < outer - 1.0,
            "P_el {p_el}: no break on the axis: slopes {inner} inside, {outer} outside {at} m"
        );
        println!(
            "P_el {p_el}: axis break at {at} m, peak below P_el from {crossing} m ({:+.0} %)",
            100.0 * (at / crossing - 1.0)
        );
        breaks.push(at);
    }
    assert!(
        breaks[1] < breaks[0],
        "the break does not move in as P_el rises: {breaks:?} m for P_el 1e4, 1e5 Pa"
    );
    // Figures 2b and 2c for P_el 1e4 Pa (1e5 Pa has no line sensor above
    // it from 8 cm out): on the measuring line the pressure peak above P_el
    // moves out slower than the elastic front (measured 57 +- 3 against
    // 160 +- 2 m/s), and below P_el at nearly the front's speed (143 +- 8):
    // its slowness is nearer the front's than the plastic peak's. The
    // default model fails the second (109, 120 and 153 m/s).
    let w = &rows[0]["two_waves"];
    let v = |k: &str, f: &str| w[k][f].as_f64().unwrap_or_else(|| panic!("{k}: {w}"));
    let (vp, ve, vb) = (
        v("plastic", "velocity"),
        v("elastic", "velocity"),
        v("below", "velocity"),
    );
    let gap = 2.0 * v("plastic", "sigma").hypot(v("elastic", "sigma"));
    assert!(
        ve - vp > gap,
        "P_el 1e4: the peak above P_el ({vp} m/s) is not clearly slower than the front ({ve})"
    );
    assert!(
        (1.0 / vb - 1.0 / ve).abs() < (1.0 / vb - 1.0 / vp).abs(),
        "P_el 1e4: below P_el the peak ({vb} m/s) moves nearer the plastic ({vp}) than the elastic speed ({ve})"
    );
}

#[test]
fn yield_quick() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("y");
    study(&["yield"], &out);
    assert_png(&out.join("yield_waveforms.png"));
    no_partials(&out);
    let j = json(&out.join("yield.json"));
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let l2: Vec<f64> = rows
        .iter()
        .map(|r| r["largest_rel_l2"].as_f64().unwrap())
        .collect();
    assert!(
        l2[0] < l2[1] && l2[1] < l2[2],
        "change against P_Smax: {l2:?}"
    );
}

#[test]
fn gravity_quick() {
    let d = tempfile::tempdir().unwrap();
    // The default config with its relaxed-state cache in the temporary folder.
    let text = std::fs::read_to_string(root().join("examples/avgr_pumice/cosim.toml"))
        .unwrap()
        .replace(
            "state_dir = \"runs/.preload\"",
            &format!(
                "state_dir = {:?}",
                d.path().join("preload").display().to_string()
            ),
        );
    let cfg = d.path().join("cosim.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = d.path().join("g");
    study(&["gravity", "--config", cfg.to_str().unwrap()], &out);
    assert_png(&out.join("gravity_waveforms.png"));
    no_partials(&out);
    let j = json(&out.join("gravity.json"));
    let no_g = &j["rows"][1];
    assert_eq!(no_g["gravity"], false);
    let after = no_g["v21_max_after"].as_f64().unwrap();
    assert!(after < 0.0, "V21 rebounds without gravity: {after}");
}
