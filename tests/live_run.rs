//! End-to-end tests of `cosim run` with both stages: the near field in the
//! `cosim` process, the far field as its child on the live coupler stream.
//!
//! The case is `tests/data/live_tiny.toml` (the quick pumice example cut down to
//! a 0.3 m sector with a coarse mesh, no gravity, 0.2 ms; a second of wall time).
//! The fault tests run the same case longer (3 ms) so that there is time to kill
//! a process mid-run.
//!
//! Checked: (a) the live source is bitwise the replayed one; (b) SIGKILL of the
//! far-field child leaves the near field's run file complete and replayable, and
//! the near field neither hangs nor hides the failure; (c) two runs at once do
//! not interfere; (d) SIGKILL of the near field makes the far field write its
//! partial source, marked incomplete, and fail naming the last frame.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The tests run one at a time: HDF5 locks files with flock, and a `cosim`
/// spawned by one test would inherit the descriptor of a file another test has
/// open in this process (HDF5 does not set close-on-exec).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/live_tiny.toml")
}

/// The tiny case with `time.end` = 50 ms, written into `dir`: long enough
/// (a few seconds) for a kill to land while both stages are running.
fn long_config(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(config()).unwrap();
    let mut found = false;
    let text: String = text
        .lines()
        .map(|l| {
            if l.starts_with("end = ") {
                found = true;
                "end = 5.0e-2".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(found, "time.end not found in the test config");
    let p = dir.join("long.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cosim_live_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn cosim() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cosim"));
    c.env("IOX2_LOG_LEVEL", "Error");
    c
}

fn run(args: &[&str]) -> Output {
    cosim().args(args).output().unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Every dataset of `/source` (and `/source/surfaces/*`) as raw bits, by path.
fn source_bits(file: &Path) -> BTreeMap<String, Vec<u64>> {
    let f = hdf5::File::open(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let g = f.group("source").unwrap();
    let mut out = BTreeMap::new();
    let mut add = |g: &hdf5::Group, prefix: &str| {
        for n in ["time", "force", "moment", "surface_moment"] {
            let v = g.dataset(n).unwrap().read_raw::<f64>().unwrap();
            out.insert(
                format!("{prefix}{n}"),
                v.iter().map(|x| x.to_bits()).collect(),
            );
        }
        for a in ["seismic_moment", "coupling_radius"] {
            if let Ok(x) = g.attr(a) {
                out.insert(
                    format!("{prefix}@{a}"),
                    vec![x.read_scalar::<f64>().unwrap().to_bits()],
                );
            }
        }
    };
    add(&g, "");
    let sg = g.group("surfaces").unwrap();
    for n in sg.member_names().unwrap() {
        add(&sg.group(&n).unwrap(), &format!("surfaces/{n}/"));
    }
    out
}

fn source_i32(file: &Path, name: &str) -> i32 {
    let f = hdf5::File::open(file).unwrap();
    f.group("source")
        .unwrap()
        .attr(name)
        .unwrap()
        .read_scalar::<i32>()
        .unwrap()
}

fn source_f64(file: &Path, name: &str) -> f64 {
    let f = hdf5::File::open(file).unwrap();
    f.group("source")
        .unwrap()
        .attr(name)
        .unwrap()
        .read_scalar::<f64>()
        .unwrap()
}

fn run_complete(file: &Path) -> u8 {
    let f = hdf5::File::open(file).unwrap();
    f.attr("complete").unwrap().read_scalar::<u8>().unwrap()
}

/// Replays `dir/run.h5` into `into` and returns the replayed file.
fn replay(dir: &Path, into: &Path) -> PathBuf {
    let o = run(&[
        "run",
        "--stage",
        "far",
        "--replay",
        s(&dir.join("run.h5")),
        "--out",
        s(into),
    ]);
    assert!(o.status.success(), "replay: {}", err(&o));
    into.join("run.h5")
}

fn assert_same_source(live: &Path, replayed: &Path) {
    let (a, b) = (source_bits(live), source_bits(replayed));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same datasets"
    );
    for (k, v) in &a {
        assert!(
            v == &b[k],
            "{k} differs between {} and {}",
            live.display(),
            replayed.display()
        );
    }
}

/// The pid of the `cosim` child of process `parent` (Linux /proc).
fn child_of(parent: u32) -> Option<u32> {
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...
        let Some(rest) = stat.rsplit_once(')').map(|x| x.1) else {
            continue;
        };
        let f: Vec<&str> = rest.split_whitespace().collect();
        if f.get(1).and_then(|p| p.parse::<u32>().ok()) == Some(parent) && stat.contains("(cosim)")
        {
            return Some(pid);
        }
    }
    None
}

/// Starts `cosim run` (both stages) on `cfg` into `out` and waits until the far
/// child exists and the near field has been stepping for `after`.
fn start_and_wait(cfg: &Path, out: &Path, after: Duration) -> (Child, u32) {
    let parent = cosim()
        .args(["run", "--config", s(cfg), "--out", s(out)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let far = loop {
        if let Some(p) = child_of(parent.id()) {
            break p;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "no far-field child");
        std::thread::sleep(Duration::from_millis(20));
    };
    while !out.join("run.h5.partial").exists() {
        assert!(t0.elapsed() < Duration::from_secs(30), "no run file");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(after);
    (parent, far)
}

fn kill9(pid: u32) {
    let st = Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .status()
        .unwrap();
    assert!(st.success(), "kill -KILL {pid}");
}

#[test]
fn live_and_replay_sources_are_bitwise_identical() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("same");
    let out = dir.join("run");
    let o = run(&["run", "--config", s(&config()), "--out", s(&out)]);
    assert!(o.status.success(), "{}", err(&o));
    let far = out.join("far.h5");
    assert!(far.exists() && out.join("source.png").exists());
    assert_eq!(run_complete(&out.join("run.h5")), 1);
    assert_eq!(source_i32(&far, "incomplete"), 0);
    // `cosim run` copied the live /source into the run file.
    assert_same_source(&far, &out.join("run.h5"));
    let replayed = replay(&out, &dir.join("replay"));
    assert_same_source(&far, &replayed);
    // The impactor comes from the config live and from the run file in replay.
    assert_eq!(
        source_f64(&far, "seismic_efficiency").to_bits(),
        source_f64(&replayed, "seismic_efficiency").to_bits()
    );
    // A replay into the run's own folder works too (the file is closed before
    // /source is written back into it).
    let again = replay(&out, &out);
    assert_same_source(&far, &again);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn killed_far_field_leaves_a_complete_replayable_run() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("killfar");
    let cfg = long_config(&dir);
    let out = dir.join("run");
    let t0 = Instant::now();
    let (parent, far) = start_and_wait(&cfg, &out, Duration::from_millis(700));
    kill9(far);
    let o = parent.wait_with_output().unwrap();
    let e = err(&o);
    assert!(!o.status.success(), "a dead far field is a failure: {e}");
    assert!(
        t0.elapsed() < Duration::from_secs(120),
        "the near field went on without hanging"
    );
    assert!(
        e.contains("far-field stream failed") && e.contains("--replay"),
        "the near field says the stream failed and how to replay: {e}"
    );
    assert!(e.contains("consumer lost"), "{e}");
    let runfile = out.join("run.h5");
    assert_eq!(run_complete(&runfile), 1, "{e}");
    assert!(!out.join("far.h5").exists());
    let replayed = replay(&out, &dir.join("replay"));
    assert_eq!(source_i32(&replayed, "incomplete"), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn killed_near_field_leaves_a_partial_source_marked_incomplete() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("killnear");
    let cfg = long_config(&dir);
    let out = dir.join("run");
    let (mut parent, far) = start_and_wait(&cfg, &out, Duration::from_millis(700));
    parent.kill().unwrap();
    // Reading the pipes to their end waits for the far field too (it inherited them).
    let o = parent.wait_with_output().unwrap();
    let e = err(&o);
    let t0 = Instant::now();
    while Path::new(&format!("/proc/{far}/status")).exists()
        && !std::fs::read_to_string(format!("/proc/{far}/status"))
            .unwrap_or_default()
            .contains("zombie")
    {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "far field still running"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        e.contains("incomplete stream") && e.contains("last frame received: seq"),
        "the far field names the last frame: {e}"
    );
    assert!(e.contains("marked incomplete"), "{e}");
    let farfile = out.join("far.h5");
    assert_eq!(source_i32(&farfile, "incomplete"), 1, "{e}");
    assert!(
        !out.join("run.h5").exists(),
        "the near field's file stays partial"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("two");
    let outs = [dir.join("a"), dir.join("b")];
    let kids: Vec<Child> = outs
        .iter()
        .map(|o| {
            cosim()
                .args(["run", "--config", s(&config()), "--out", s(o)])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for k in kids {
        let o = k.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", err(&o));
    }
    for (i, o) in outs.iter().enumerate() {
        let replayed = replay(o, &dir.join(format!("replay{i}")));
        assert_same_source(&o.join("far.h5"), &replayed);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The source of a small real run is judged by its own checks: with its
/// surfaces in the heap (0.10, 0.15 m, 0.2 ms of record) the far stage writes
/// it flagged not valid, with the checks named, and `cosim export` exits
/// non-zero naming the check; `--allow-invalid-source` exports it with the
/// note in what it writes. With the heap made an elastic region beyond
/// 0.04 m (`target.continuum_material = "elastic"`) the same surfaces pass
/// the linearity check (the medium there is linear by the model) while the
/// 0.2 ms record still gives no valid band.
#[test]
fn a_small_runs_invalid_source_is_refused_by_export() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tmp("refuse");
    let out = dir.join("run");
    let o = run(&["run", "--config", s(&config()), "--out", s(&out)]);
    assert!(o.status.success(), "{}", err(&o));
    let e = err(&o);
    assert!(e.contains("NOT VALID") && e.contains("linearity:"), "{e}");
    assert_eq!(source_i32(&out.join("run.h5"), "valid"), 0);
    let x = run(&[
        "export",
        s(&out),
        "--to",
        "json",
        "--out",
        s(&dir.join("x")),
    ]);
    assert!(!x.status.success());
    let xe = err(&x);
    assert!(
        xe.contains("refuses") && xe.contains("linearity") && xe.contains("Pa"),
        "{xe}"
    );
    let x = run(&[
        "export",
        s(&out),
        "--to",
        "json",
        "--out",
        s(&dir.join("x")),
        "--allow-invalid-source",
    ]);
    assert!(x.status.success(), "{}", err(&x));
    let j = std::fs::read_to_string(dir.join("x/source.json")).unwrap();
    assert!(
        j.contains("allowed_invalid") && j.contains("INVALID SOURCE"),
        "{j}"
    );
    // The same run with an elastic region around the surfaces.
    let text = std::fs::read_to_string(config()).unwrap().replace(
        "erosion_volume_ratio = 0.05",
        "erosion_volume_ratio = 0.05\ncontinuum_beyond = 0.04\ncontinuum_material = \"elastic\"",
    );
    let cfg = dir.join("elastic.toml");
    std::fs::write(&cfg, text).unwrap();
    let out2 = dir.join("elastic");
    let o = run(&["run", "--config", s(&cfg), "--out", s(&out2)]);
    assert!(o.status.success(), "{}", err(&o));
    let e = err(&o);
    assert!(!e.contains("linearity:"), "{e}");
    assert!(e.contains("valid band: no valid band"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
