//! `cosim synth` and `cosim diagnose` called in-process through the library
//! (`cosim::cli`, `cosim::diagnose`), on the smallest fixture
//! (`tests/data/diagnose_small.toml`: 1,362 tets, 2 ms, ~2 s a run; ~10 s
//! in all).
//!
//! Checked:
//! - synth in-process writes byte for byte what the binary writes for the
//!   same arguments (the library is the binary's code; the binary's thread
//!   pool set-up changes no result);
//! - its MiniSEED files read back with `seismic_io` as the station file
//!   says: six stations of three channels, 401 samples at 100 kHz from 2 ms
//!   before the origin time;
//! - diagnose, called as a function with its arguments, on that null data
//!   (the baseline plus noise) names nothing and writes its report.

use clap::Parser;
use cosim::cli::{dispatch, Cli};
use cosim::diagnose::{self, DiagnoseArgs};
use std::path::{Path, PathBuf};
use std::process::Command;

fn config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/diagnose_small.toml")
}

fn synth_args(out: &Path) -> Vec<String> {
    [
        "synth",
        "--config",
        config().to_str().unwrap(),
        "--seed",
        "7",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(["--out".to_string(), out.to_str().unwrap().to_string()])
    .collect()
}

/// The files of `dir`, sorted by name, with their bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn synth_and_diagnose_in_process() {
    let tmp = tempfile::tempdir().unwrap();
    let (lib_out, bin_out) = (tmp.path().join("synth-lib"), tmp.path().join("synth-bin"));

    // synth through the library's command line, then through the binary.
    let cli = Cli::try_parse_from(std::iter::once("cosim".to_string()).chain(synth_args(&lib_out)))
        .unwrap();
    dispatch(cli).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(synth_args(&bin_out))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (files(&lib_out), files(&bin_out));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "XX.D20.mseed",
            "XX.H10.mseed",
            "XX.H20.mseed",
            "XX.V10.mseed",
            "XX.V15.mseed",
            "XX.V21.mseed",
            "stations.toml"
        ]
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name}: in-process and binary output differ");
    }

    // The MiniSEED files as the station file says.
    let stations = std::fs::read_to_string(lib_out.join("stations.toml")).unwrap();
    let origin = seismic_io::parse_utc(diagnose::synth::ORIGIN).unwrap();
    for (name, _) in a.iter().filter(|(n, _)| n.ends_with(".mseed")) {
        let traces = seismic_io::read_mseed(&lib_out.join(name)).unwrap();
        assert_eq!(traces.len(), 3, "{name}");
        for t in &traces {
            assert_eq!(
                (t.data.len(), t.sample_rate, t.start_ns),
                (401, 1e5, origin - 2_000_000),
                "{}",
                t.id()
            );
            assert!(
                t.data.iter().all(|v| v.fract() == 0.0),
                "{}: counts",
                t.id()
            );
            let station = format!("name = \"{}\"", t.station);
            assert!(
                stations.contains(&station),
                "{}: not in stations.toml",
                t.id()
            );
        }
    }

    // diagnose as a function of its arguments: null data, one round.
    let out = tmp.path().join("diag");
    diagnose::run(DiagnoseArgs {
        list_effects: false,
        observed: Some(lib_out.clone()),
        observed_features: None,
        stations: None,
        noise_level: None,
        config: Some(config()),
        out: Some(out.clone()),
        max_rounds: 1,
        model_error: 0.01,
        gain_sigma: 0.05,
        resolution_check: 1.5,
        resolution_order: 1.0,
        cache: None,
    })
    .unwrap();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    assert!(
        j["named"].as_array().unwrap().is_empty(),
        "named {}",
        j["named"]
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("No effect named"), "{report}");
    for f in [
        "updated.toml",
        "waveforms.png",
        "misfit_by_sensor.png",
        "ranking.png",
    ] {
        assert!(out.join(f).is_file(), "no {f}");
    }
}
