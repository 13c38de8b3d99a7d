//! The quick example end to end (`cosim run --stage near`), checked against
//! what the experiment and the paper say it must show:
//! - the run file has the groups of docs/run_file.md and is marked complete;
//! - the 21 cm vertical sensor sees a downward pulse, and the vertical
//!   move-out of the pulse beyond it (30 and 42 cm sensors, half-peak
//!   arrivals) implies a speed between 100 and 170 m/s (the measured
//!   vertical move-out is 150 m/s, docs/physics.md section 1; the paper's model
//!   gives 133-138 m/s). At the quick example's resolution (12 mm elements
//!   at the impact, 5 cm at 21 cm) the bead is smaller than the elements it
//!   hits and penetrates far too deep, so the arrival at 21 cm itself is
//!   early (about 250 m/s with the default penalty): the move-out between the outer
//!   sensors is what the coarse case can be held to;
//! - the peak pressure against distance falls monotonically outside the
//!   crater (binned medians from 10 cm out, paper Figure 2a).

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn quick_example_runs_and_shows_the_vertical_pulse() {
    let out = tempfile::tempdir().unwrap();
    let cfg = root().join("examples/avgr_pumice/quick.toml");
    let state = out.path().join("preload");
    // Keep the relaxed-state cache inside the temporary folder.
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        "state_dir = \"runs/.preload\"",
        &format!("state_dir = {:?}", state.display().to_string()),
    );
    let cfg_path = out.path().join("quick.toml");
    std::fs::write(&cfg_path, text).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["run", "--stage", "near", "--config"])
        .arg(&cfg_path)
        .arg("--out")
        .arg(out.path().join("run"))
        .status()
        .unwrap();
    assert!(status.success(), "cosim run failed");
    let f = hdf5::File::open(out.path().join("run/run.h5")).unwrap();
    for g in ["sensors", "peak", "energy", "coupling", "mesh"] {
        assert!(f.group(g).is_ok(), "missing /{g}");
    }
    let complete: u8 = f.attr("complete").unwrap().read_scalar().unwrap();
    assert_eq!(complete, 1);
    let read_vz = |name: &str| -> (Vec<f64>, Vec<f64>) {
        let s = f.group(&format!("sensors/{name}")).unwrap();
        let t: Vec<f64> = s.dataset("time").unwrap().read_raw().unwrap();
        let vel: Vec<f64> = s.dataset("vel").unwrap().read_raw().unwrap();
        (t, vel.chunks(3).map(|c| c[2]).collect())
    };
    // Arrival: first sample where the downward velocity exceeds half its peak.
    let arrival = |name: &str| -> (f64, f64) {
        let (t, vz) = read_vz(name);
        let vmin = vz.iter().cloned().fold(0.0, f64::min);
        let k = vz.iter().position(|&v| v < 0.5 * vmin).unwrap();
        (t[k], vmin)
    };
    let (t21, v21) = arrival("V21");
    assert!(
        v21 < 0.0,
        "the pulse at 21 cm must be downward (min vz {v21})"
    );
    let (t30, v30) = arrival("V30");
    let (t42, v42) = arrival("V42");
    let speed = (0.42 - 0.30) / (t42 - t30);
    eprintln!("half-peak arrivals: V21 {:.3} ms ({v21:.3} m/s), V30 {:.3} ms ({v30:.3} m/s), V42 {:.3} ms ({v42:.3} m/s); move-out 30-42 cm {speed:.1} m/s", t21 * 1e3, t30 * 1e3, t42 * 1e3);
    assert!(v30 < 0.0 && v42 < 0.0, "downward pulses at 30 and 42 cm");
    assert!(
        (100.0..=170.0).contains(&speed),
        "vertical move-out {speed} m/s outside 100-170 m/s"
    );
    // Peak pressure against distance: medians in bins beyond the crater.
    let d: Vec<f64> = f.dataset("peak/distance").unwrap().read_raw().unwrap();
    let p: Vec<f64> = f.dataset("peak/pressure").unwrap().read_raw().unwrap();
    let edges = [0.1, 0.15, 0.2, 0.3, 0.45];
    let mut med = Vec::new();
    for w in edges.windows(2) {
        let mut v: Vec<f64> = d
            .iter()
            .zip(&p)
            .filter(|(x, _)| **x >= w[0] && **x < w[1])
            .map(|(_, y)| *y)
            .collect();
        assert!(v.len() >= 3, "too few elements in [{}, {})", w[0], w[1]);
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        med.push(v[v.len() / 2]);
    }
    eprintln!("peak pressure medians by distance bin: {med:?}");
    for m in med.windows(2) {
        assert!(
            m[1] < m[0],
            "peak pressure must fall with distance: {med:?}"
        );
    }
}

/// The source case (`examples/source/cosim.toml`, the main job's default) at
/// a cut record and a coarse mesh: gravity preload on the held absorbing
/// walls, release, the elastic outer continuum and both stages run; the far
/// stage finds its surfaces linear (they lie in the elastic region) and,
/// with 1 ms of record, no valid band, and says so in `/source`.
#[test]
fn the_source_case_runs_at_a_cut_record() {
    let out = tempfile::tempdir().unwrap();
    let cfg_path = cut_source_case(out.path(), &[]);
    let err = cosim_run(&cfg_path, &out.path().join("run"), &[]);
    assert!(err.contains("valid band: no valid band"), "{err}");
    assert!(!err.contains("linearity:"), "{err}");
    assert!(!err.contains("did not converge"), "{err}");
    let f = hdf5::File::open(out.path().join("run/run.h5")).unwrap();
    let g = f.group("source").unwrap();
    let valid: i32 = g.attr("valid").unwrap().read_scalar().unwrap();
    assert_eq!(valid, 0);
    let v: hdf5::types::VarLenUnicode = g.attr("validity").unwrap().read_scalar().unwrap();
    assert!(v.as_str().contains("linearity: passed"), "{}", v.as_str());
}

/// A gravity preload cut short by `gravity.relax_max_steps` is said on the
/// terminal, with the figure reached and the key to raise, and the run file
/// records it; the run itself goes on (a study may mean to start from a
/// partly relaxed heap). Before, only `near.log` said so.
#[test]
fn a_preload_that_did_not_converge_is_warned_about() {
    let out = tempfile::tempdir().unwrap();
    let cfg_path = cut_source_case(out.path(), &[("relax_max_steps", "relax_max_steps = 30")]);
    let err = cosim_run(&cfg_path, &out.path().join("run"), &["--stage", "near"]);
    assert!(
        err.contains("warning: the gravity preload did not converge")
            && err.contains("after 30 steps")
            && err.contains("gravity.relax_max_steps (now 30)"),
        "{err}"
    );
    let log = std::fs::read_to_string(out.path().join("run/near.log")).unwrap();
    assert!(
        log.contains("warning: the gravity preload did not converge"),
        "{log}"
    );
    let f = hdf5::File::open(out.path().join("run/run.h5")).unwrap();
    let stats: hdf5::types::VarLenUnicode = f.attr("stats").unwrap().read_scalar().unwrap();
    let stats: serde_json::Value = serde_json::from_str(stats.as_str()).unwrap();
    assert_eq!(stats["preload"]["converged"], serde_json::json!(false));
    assert_eq!(stats["preload"]["steps"], serde_json::json!(30));
}

/// `cosim run --config cfg --out out` with `extra` arguments; it must
/// succeed. Its stderr (the summary lines).
fn cosim_run(cfg: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .env("IOX2_LOG_LEVEL", "Error")
        .arg("run")
        .args(extra)
        .arg("--config")
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "cosim run failed: {err}");
    err
}

/// The source case cut to a coarse mesh and 1 ms of record, written into
/// `dir` with its preload kept there; `overrides` replace the lines of the
/// listed keys (over the cuts too).
fn cut_source_case(dir: &std::path::Path, overrides: &[(&str, &str)]) -> PathBuf {
    let state = dir.join("preload");
    let text = std::fs::read_to_string(root().join("examples/source/cosim.toml"))
        .unwrap()
        .replace(
            "state_dir = \"runs/.preload\"",
            &format!("state_dir = {:?}", state.display().to_string()),
        );
    let mut cfg = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        let new = match overrides.iter().find(|(k, _)| *k == key) {
            Some((_, l)) => l.to_string(),
            None => match key {
                "h_min" => "h_min = 0.05".to_string(),
                "h_max" => "h_max = 0.15".to_string(),
                "growth" => "growth = 0.3".to_string(),
                "h" => "h = 3.0e-3".to_string(),
                "end" => "end = 1.0e-3".to_string(),
                "relax_tolerance" => "relax_tolerance = 1.0e-3".to_string(),
                "snapshots" => "snapshots = []".to_string(),
                _ => line.to_string(),
            },
        };
        cfg.push_str(&new);
        cfg.push('\n');
    }
    let cfg_path = dir.join("source.toml");
    std::fs::write(&cfg_path, cfg).unwrap();
    cfg_path
}
