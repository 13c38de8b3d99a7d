//! The discrepancy workflow end to end through the binary, at the CI size
//! (`tests/data/diagnose_small.toml`: 1,362 tets, 2 ms, ~1.5 s a run).
//!
//! Each case makes observed data with `cosim synth` from the baseline
//! config (40 dB SNR, a fixed seed: deterministic) and runs `cosim
//! diagnose` on it with the same baseline:
//! - three hidden catalog effects (gravity, depth-dependent stiffness,
//!   attenuation): the hidden effect is named first, its strength is
//!   recovered within the stated 95 % interval (two stated standard
//!   deviations: a fixed seed is one draw of the noise, and a one-sigma
//!   interval misses the truth one time in three by construction), and the
//!   total misfit falls at least by half;
//! - null: the baseline plus noise: nothing is named;
//! - out of catalog: one sensor's gain off by 1.6 (not in the station
//!   file): nothing is named, and the report finds the sensor and calls the
//!   disagreement gain-like;
//! - real-data imperfections: every channel's gain jittered by 5 % and one
//!   channel's off by 30 % with attenuation hidden (named, recovered, the
//!   channel reported); a dead and a reversed channel (found, left out or
//!   corrected, nothing named);
//! - bad observed data: a station without a position, an unknown quantity,
//!   a trace missing from the station file and a run file without a noise
//!   level are refused with messages naming what is wrong; a channel with a
//!   gap and clipped channels are flagged and left out.
//!
//! - published features only (arrival, peak, move-out; `cosim synth
//!   --features-out`) with attenuation hidden: named and recovered;
//! - one published move-out, which several effects match: the best two
//!   fitted together, one named;
//! - data from a finer mesh than the model's, nothing hidden: far from the
//!   model against the noise alone; nothing named with the resolution
//!   check, which reports the model's mesh error (the cases above are made
//!   on the model's own mesh and run without it).
//!
//! The cases share one forward-run cache (runs are keyed by their config
//! and the solver is deterministic), and run one at a time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, OnceLock};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn config() -> PathBuf {
    root().join("tests/data/diagnose_small.toml")
}

/// One case at a time, one cache for all.
fn shared() -> &'static (Mutex<()>, PathBuf) {
    static S: OnceLock<(Mutex<()>, PathBuf)> = OnceLock::new();
    S.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("cosim-diagnose-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        (Mutex::new(()), d)
    })
}

fn cosim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .unwrap()
}

fn p(x: &Path) -> &str {
    x.to_str().unwrap()
}

fn synth(name: &str, effects: &[&str]) -> PathBuf {
    synth_with(name, effects, &[])
}

fn synth_with(name: &str, effects: &[&str], extra: &[&str]) -> PathBuf {
    synth_from(&config(), name, effects, extra)
}

fn synth_from(cfg: &Path, name: &str, effects: &[&str], extra: &[&str]) -> PathBuf {
    let out = shared().1.join(format!("obs-{name}"));
    let _ = std::fs::remove_dir_all(&out);
    let mut a = vec!["synth", "--config", p(cfg), "--seed", "7", "--out", p(&out)];
    for e in effects {
        a.push("--effect");
        a.push(e);
    }
    a.extend_from_slice(extra);
    let o = cosim(&a);
    assert!(
        o.status.success(),
        "synth {name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// `cosim diagnose` on data made from the model's own mesh: such data carry
/// none of the mesh's error, so the resolution check is off
/// (`--resolution-check 0`); with it, the CI model's resolution error
/// (30-130 % of the records between meshes 1.5 times apart) would rightly
/// leave nothing nameable ([`finer_mesh_data_are_not_blamed_on_an_effect`]).
fn diagnose(name: &str, obs: &Path) -> (serde_json::Value, String) {
    diagnose_with(name, obs, &["--resolution-check", "0"])
}

fn diagnose_with(name: &str, obs: &Path, extra: &[&str]) -> (serde_json::Value, String) {
    let out = shared().1.join(format!("diag-{name}"));
    let cache = shared().1.join("cache");
    let model = config();
    let mut args = vec![
        "diagnose",
        "--observed",
        p(obs),
        "--config",
        p(&model),
        "--out",
        p(&out),
        "--cache",
        p(&cache),
    ];
    args.extend_from_slice(extra);
    let o = cosim(&args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "diagnose {name}: {err}");
    for f in ["report.md", "diagnosis.json", "updated.toml"] {
        assert!(out.join(f).is_file(), "{name}: no {f}");
    }
    for f in ["waveforms.png", "misfit_by_sensor.png", "ranking.png"] {
        let b = std::fs::read(out.join(f)).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{name}: {f} is not a PNG");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    eprintln!("{name}: {}", err.lines().last().unwrap_or(""));
    (j, report)
}

/// `cosim diagnose` on a features file alone, one round, made on the
/// model's own mesh (no resolution check: see [`diagnose`]).
fn features_diagnosis(features: &Path, out: &Path) -> Output {
    cosim(&[
        "diagnose",
        "--observed-features",
        p(features),
        "--config",
        p(&config()),
        "--out",
        p(out),
        "--cache",
        p(&shared().1.join("cache")),
        "--resolution-check",
        "0",
        "--max-rounds",
        "1",
    ])
}

/// `effect` is named first and its strength recovered within two stated
/// standard deviations of `truth`.
fn named_first(j: &serde_json::Value, effect: &str, truth: f64) {
    let named = j["named"].as_array().unwrap();
    assert!(!named.is_empty(), "{effect}: nothing named ({})", j["stop"]);
    assert_eq!(named[0]["effect"], effect, "{effect}: named {}", named[0]);
    let v = named[0]["value"].as_f64().unwrap();
    let s = named[0]["sigma"].as_f64().unwrap();
    assert!(
        (v - truth).abs() <= 2.0 * s,
        "{effect}: recovered {v} +- {s}, hidden {truth}"
    );
}

/// Hidden effect `effect = value`: named first, recovered, misfit halved.
fn hidden(effect: &str, value: f64) {
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth(effect, &[&format!("{effect}={value}")]);
    let (j, _) = diagnose(effect, &obs);
    named_first(&j, effect, value);
    let (b, a) = (
        j["chi2_before"].as_f64().unwrap(),
        j["chi2_after"].as_f64().unwrap(),
    );
    assert!(a <= 0.5 * b, "{effect}: misfit {b} -> {a}");
    // The updated config carries the fitted strength.
    let up =
        std::fs::read_to_string(shared().1.join(format!("diag-{effect}/updated.toml"))).unwrap();
    assert!(
        up.contains(&format!("#   {effect} = ")),
        "{effect}: updated.toml header"
    );
}

#[test]
fn hidden_gravity_is_named_and_recovered() {
    hidden("gravity", 9.81);
}

#[test]
fn hidden_depth_stiffness_is_named_and_recovered() {
    hidden("depth_stiffness", 0.3);
}

#[test]
fn hidden_attenuation_is_named_and_recovered() {
    hidden("attenuation", 0.08);
}

#[test]
fn null_data_names_nothing() {
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth("null", &[]);
    let (j, report) = diagnose("null", &obs);
    assert!(
        j["named"].as_array().unwrap().is_empty(),
        "named {}",
        j["named"]
    );
    assert!(report.contains("No effect named"));
    // The same data as SAC files (one a channel) read the same way: the
    // same channels used and the same misfit.
    let sac = synth_with("null-sac", &[], &["--format", "sac"]);
    assert!(sac.join("XX.V21..HNZ.sac").is_file());
    let (js, _) = diagnose("null-sac", &sac);
    assert!(js["named"].as_array().unwrap().is_empty());
    let (a, b) = (
        j["chi2_before"].as_f64().unwrap(),
        js["chi2_before"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 1e-6 * a, "MiniSEED {a} against SAC {b}");
}

#[test]
fn a_sensor_gain_error_is_not_misnamed() {
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth("gain", &["sensor_gain.V21=1.6"]);
    let (j, report) = diagnose("gain", &obs);
    assert!(
        j["named"].as_array().unwrap().is_empty(),
        "named {}",
        j["named"]
    );
    // The report finds where the misfit sits and what it looks like.
    let top = j["per_sensor"]
        .as_array()
        .unwrap()
        .iter()
        .max_by(|a, b| {
            a["share_before"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["share_before"].as_f64().unwrap())
        })
        .unwrap()
        .clone();
    assert_eq!(top["station"], "V21");
    let g = top["gain_ratio"].as_f64().unwrap();
    assert!((g - 1.6).abs() < 0.1, "gain ratio {g}");
    assert!(report.contains("gain (calibration) error"), "{report}");
}

#[test]
fn jittered_gains_and_one_bad_channel_do_not_hide_the_effect() {
    // Every channel's gain off by 5 % RMS and V21's vertical by 30 % more,
    // none of it in the station file: the hidden attenuation is still named
    // and recovered, and the bad channel is reported with its gain.
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth_with(
        "gains",
        &["attenuation=0.08", "sensor_gain.V21.HNZ=1.3"],
        &["--gain-jitter", "0.05"],
    );
    let (j, report) = diagnose("gains", &obs);
    named_first(&j, "attenuation", 0.08);
    let suspects = j["gain_suspects"].as_array().unwrap();
    let ids: Vec<&str> = suspects.iter().map(|g| g["id"].as_str().unwrap()).collect();
    // 1.3 times a 5 % jitter: within three jitter deviations of 1.3; no
    // other channel is 3 prior deviations (15 %) off.
    assert_eq!(ids, ["XX.V21..HNZ"], "{suspects:?}");
    let g = suspects[0]["gain"].as_f64().unwrap();
    assert!((g - 1.3).abs() < 3.0 * 0.05 * 1.3, "V21 gain {g}");
    assert!(report.contains("Calibration suspects"), "{report}");
}

#[test]
fn dead_and_reversed_channels_are_found() {
    // D20's radial channel records nothing, H10's radial one is reversed:
    // the first is flagged and left out, the second used negated, and the
    // baseline data then fit within the noise with nothing named.
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth_with(
        "wired",
        &["sensor_gain.D20.HN1=0", "sensor_gain.H10.HN1=-1"],
        &[],
    );
    let (j, report) = diagnose("wired", &obs);
    assert!(j["named"].as_array().unwrap().is_empty(), "{}", j["named"]);
    let flagged = j["flagged"].to_string();
    assert!(
        flagged.contains("XX.D20..HN1") && flagged.contains("dead"),
        "{flagged}"
    );
    let corrected = j["corrected"].to_string();
    assert!(
        corrected.contains("XX.H10..HN1") && corrected.contains("polarity reversed"),
        "{corrected}"
    );
    let checks = j["channel_checks"].as_array().unwrap();
    let verdict = |id: &str| {
        checks
            .iter()
            .find(|c| c["id"] == id)
            .map(|c| c["verdict"].as_str().unwrap().to_string())
    };
    assert_eq!(verdict("XX.D20..HN1").as_deref(), Some("dead"));
    assert_eq!(verdict("XX.H10..HN1").as_deref(), Some("reversed"));
    assert_eq!(verdict("XX.D20..HN2").as_deref(), Some("ok"));
    let r = j["reduced_chi2_before"].as_f64().unwrap();
    assert!(r < 1.2, "reduced chi-square {r} after the corrections");
    assert!(report.contains("Corrected and used"), "{report}");
}

#[test]
fn finer_mesh_data_are_not_blamed_on_an_effect() {
    // Data from the CI model on a mesh two-thirds its size (every edge
    // length, as `--resolution-check` scales them), nothing hidden. Against
    // the noise alone the model misses them by far (the check off, compared
    // only); with the resolution check (the default) the misfit is the
    // model's own mesh error, nothing is named, and the report says so.
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let text = std::fs::read_to_string(config()).unwrap();
    let scaled = |t: &str, key: &str, from: &str, to: &str| {
        let old = format!("{key} = {from} ");
        assert!(t.contains(&old), "{key} in the CI config");
        t.replacen(&old, &format!("{key} = {to} "), 1)
    };
    let fine = scaled(&text, "h_min", "0.012", "0.008");
    let fine = scaled(&fine, "h_max", "0.05", "0.03333");
    let fine = scaled(&fine, "growth", "0.15", "0.1");
    let cfg = shared().1.join("diagnose_small_fine.toml");
    std::fs::write(&cfg, fine).unwrap();
    let obs = synth_from(&cfg, "finer-mesh", &[], &[]);
    let (j, _) = diagnose_with(
        "finer-mesh-unchecked",
        &obs,
        &["--resolution-check", "0", "--max-rounds", "0"],
    );
    let unchecked = j["reduced_chi2_before"].as_f64().unwrap();
    assert!(
        unchecked > 10.0,
        "reduced chi-square {unchecked} against the noise alone"
    );
    let (j, report) = diagnose_with("finer-mesh", &obs, &[]);
    assert!(j["named"].as_array().unwrap().is_empty(), "{}", j["named"]);
    let r = j["reduced_chi2_before"].as_f64().unwrap();
    assert!(r < 1.2, "reduced chi-square {r} with the resolution error");
    let median = j["resolution_error"]["median_ratio"].as_f64().unwrap();
    assert!(median > 0.3, "resolution error {median} of the data");
    assert!(
        report.contains("the model is not resolved at these sensors"),
        "{report}"
    );
}

#[test]
fn published_features_alone_recover_the_hidden_effect() {
    // The features a paper would publish (arrival and peak per station,
    // the vertical line's move-out), drawn about the hidden model's with 3 %
    // sigma (`cosim synth --features-out`), and no waveform: attenuation is
    // named and recovered within two stated deviations. A features file
    // with a misspelt key is refused, naming the file and the key.
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let features = shared().1.join("features-attenuation.toml");
    synth_with(
        "features",
        &["attenuation=0.08"],
        &["--features-out", p(&features)],
    );
    let text = std::fs::read_to_string(&features).unwrap();
    assert!(text.contains("kind = \"moveout\"") && text.contains("kind = \"peak\""));
    let out = shared().1.join("diag-features");
    let run = |f: &Path| features_diagnosis(f, &out);
    let o = run(&features);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    named_first(&j, "attenuation", 0.08);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Published features"), "{report}");
    let bad = shared().1.join("features-bad.toml");
    std::fs::write(&bad, text.replacen("sigma = ", "sgima = ", 1)).unwrap();
    let o = run(&bad);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("features-bad.toml") && e.contains("sgima"),
        "{e}"
    );
}

#[test]
fn a_single_feature_leaves_two_effects_ambiguous_and_they_are_fitted_together() {
    // One published number, the vertical line's move-out (300 +- 10 m/s
    // against the model's 359), which several effects can each match: the
    // best two come within the ambiguity gap and are fitted jointly on a
    // grid; one number cannot pay for a second parameter, so one effect is
    // named. The stations are the CI model's six, in its order, so that
    // the screening's runs are those of the other cases.
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let mut text = String::from(
        "[source]\nreference = \"one move-out, for the joint fit\"\n[record]\ndt = 1e-5\nend = 2e-3\n",
    );
    for (name, pos) in [
        ("V10", "[0.0, 0.0, -0.1]"),
        ("V15", "[0.0, 0.0, -0.15]"),
        ("V21", "[0.0, 0.0, -0.21]"),
        ("H10", "[0.0966, 0.0259, -0.03]"),
        ("H20", "[0.1932, 0.0518, -0.03]"),
        ("D20", "[0.1366, 0.0366, -0.1414]"),
    ] {
        text.push_str(&format!(
            "[[station]]\nname = \"{name}\"\nposition = {pos}\n"
        ));
    }
    text.push_str("[[feature]]\nkind = \"moveout\"\nstations = [\"V10\", \"V15\", \"V21\"]\nvalue = 300.0\nsigma = 10.0\n");
    let f = shared().1.join("features-moveout.toml");
    std::fs::write(&f, text).unwrap();
    let out = shared().1.join("diag-joint");
    let o = features_diagnosis(&f, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    let round = &j["rounds"][0];
    let joint = &round["joint"];
    assert!(joint.is_object(), "no joint fit: {round}");
    assert!(joint["points"].as_array().unwrap().len() >= 9, "{joint}");
    assert_eq!(joint["named"], false, "{joint}");
    assert!(round["also_named"].is_null(), "{round}");
    let named = j["named"].as_array().unwrap();
    assert_eq!(named.len(), 1, "{named:?}");
    assert_eq!(named[0]["effect"], joint["effects"][0], "{named:?} {joint}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("fitted together"), "{report}");
}

#[test]
fn bad_observed_data_is_refused_or_flagged() {
    let _g = shared().0.lock().unwrap_or_else(|e| e.into_inner());
    let obs = synth("bad", &[]);
    let text = std::fs::read_to_string(obs.join("stations.toml")).unwrap();
    let run_diag = |dir: &Path| {
        cosim(&[
            "diagnose",
            "--observed",
            p(dir),
            "--config",
            p(&config()),
            "--out",
            p(&shared().1.join("diag-bad")),
            "--cache",
            p(&shared().1.join("cache")),
            "--max-rounds",
            "1",
        ])
    };
    let variant = |name: &str, st: &str| -> PathBuf {
        let d = shared().1.join(format!("obs-bad-{name}"));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for e in std::fs::read_dir(&obs).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), d.join(e.file_name())).unwrap();
        }
        std::fs::write(d.join("stations.toml"), st).unwrap();
        d
    };
    // A station without a position.
    let first = text.find("position = ").unwrap();
    let eol = first + text[first..].find('\n').unwrap();
    let d = variant("nopos", &format!("{}{}", &text[..first], &text[eol + 1..]));
    let o = run_diag(&d);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("position") && e.contains("stations.toml"),
        "{e}"
    );
    // An unknown quantity.
    let d = variant("units", &text.replacen("\"acceleration\"", "\"strain\"", 1));
    let o = run_diag(&d);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("strain") && e.contains("velocity"),
        "{e}"
    );
    // A trace without a station entry.
    let cut = text
        .find("[[station]]\nnetwork = \"XX\"\nname = \"H20\"")
        .unwrap();
    let next = cut + 10 + text[cut + 10..].find("[[station]]").unwrap();
    let d = variant("extra", &format!("{}{}", &text[..cut], &text[next..]));
    let o = run_diag(&d);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("XX.H20..") && e.contains("no entry"),
        "{e}"
    );
    // A gap: H20's records again, an hour earlier, in the same file.
    let d = variant("gap", &text);
    let f = d.join("XX.H20.mseed");
    let mut b = std::fs::read(&f).unwrap();
    let mut later = b.clone();
    let reclen = 4096;
    for r in 0..later.len() / reclen {
        // BTIME hour at byte 24 of the fixed header (23 h: the record
        // starts 2 ms before midnight).
        later[r * reclen + 24] -= 1;
    }
    b.extend_from_slice(&later);
    std::fs::write(&f, b).unwrap();
    let o = run_diag(&d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(shared().1.join("diag-bad/diagnosis.json")).unwrap(),
    )
    .unwrap();
    let flagged = j["flagged"].to_string();
    assert!(
        flagged.contains("XX.H20..HNZ") && flagged.contains("segments"),
        "{flagged}"
    );
    // The near sensors clip at the digitiser's full scale (synth's
    // realistic gain): flagged, not used.
    assert!(
        flagged.contains("XX.V10..HNZ") && flagged.contains("clipped"),
        "{flagged}"
    );
    // A run file as observed data needs a noise level.
    let run = shared().1.join("run-as-observed");
    let o = cosim(&[
        "run",
        "--stage",
        "near",
        "--config",
        p(&config()),
        "--out",
        p(&run),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = cosim(&[
        "diagnose",
        "--observed",
        p(&run.join("run.h5")),
        "--config",
        p(&config()),
        "--out",
        p(&shared().1.join("diag-bad2")),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("--noise-level"), "{e}");
}

#[test]
fn the_catalog_lists_every_effect_with_its_range() {
    let o = cosim(&["diagnose", "--list-effects"]);
    assert!(o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let effects = j.as_array().unwrap();
    let names: Vec<&str> = effects
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    for want in [
        "gravity",
        "depth_stiffness",
        "attenuation",
        "shear_modulus",
        "elastic_limit",
        "k_trans",
        "absorbing_walls",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for e in effects {
        let r = e["range"].as_array().unwrap();
        let (lo, hi) = (r[0].as_f64().unwrap(), r[1].as_f64().unwrap());
        let absent = e["absent"].as_f64().unwrap();
        assert!(lo < hi && absent >= lo && absent <= hi, "{e}");
        for k in ["parameter", "unit", "description", "kind"] {
            assert!(e[k].as_str().is_some_and(|s| !s.is_empty()), "{e}: {k}");
        }
    }
}
