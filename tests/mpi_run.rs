//! `cosim run` under `mpirun`: the near field stepped by 2 and 3 ranks
//! together writes the single process's run file (issue: identical results
//! on any rank count). The 2 ranks are started by `mpirun` by hand, the 3 by
//! `cosim run --ranks 3`, which starts `mpirun` itself.
//!
//! The case is the quick example with the global step (local stepping does
//! not run on several ranks yet) cut to 25 us, with its snapshot moved into
//! that window, near stage only. Reference: the same config on one process
//! (no mpirun). Every numeric dataset of `run.h5` (sensors, coupling
//! surfaces, energies, peaks, crater) must be bitwise equal: energies are
//! summed in fixed point on both sides (order-free)
//! (`near_field::partition::distributed`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn config(dir: &Path) -> PathBuf {
    let quick = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/avgr_pumice/quick.toml"
    ))
    .unwrap();
    let mut text = String::new();
    let mut replaced = 0;
    for line in quick.lines() {
        let l = if line.starts_with("end = ") {
            "end = 2.5e-5".to_string()
        } else if line.starts_with("stepping = ") {
            "stepping = \"global\"".to_string()
        } else if line.starts_with("snapshots = ") {
            "snapshots = [1.0e-5]".to_string()
        } else {
            text.push_str(line);
            text.push('\n');
            continue;
        };
        replaced += 1;
        text.push_str(&l);
        text.push('\n');
    }
    assert_eq!(
        replaced, 3,
        "quick.toml no longer has the keys this test sets"
    );
    let p = dir.join("quick_global.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// A fresh, empty temporary folder for test `name`.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cosim-mpi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `program` with the environment every run here wants: Open MPI allowed
/// to run as root (CI runs as root), one thread a rank, iceoryx2 quiet.
fn with_env(program: &str) -> Command {
    let mut c = Command::new(program);
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("RAYON_NUM_THREADS", "1")
        .env("IOX2_LOG_LEVEL", "Error");
    c
}

/// Run the near stage on `ranks` ranks: under `mpirun` by hand, or with
/// `cosim run --ranks` when `flag`.
fn run(cfg: &Path, out: &Path, ranks: usize, flag: bool) {
    let exe = env!("CARGO_BIN_EXE_cosim");
    let mut cmd = if ranks > 1 && !flag {
        let mut c = with_env("mpirun");
        c.args(["--oversubscribe", "-n", &ranks.to_string(), exe]);
        c
    } else {
        with_env(exe)
    };
    if flag {
        cmd.args(["run", "--ranks", &ranks.to_string()]);
    } else {
        cmd.arg("run");
    }
    let o = cmd
        .args(["--stage", "near", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run cosim (under mpirun: Open MPI's launcher, which scripts/setup.sh installs)");
    assert!(o.status.success(), "{ranks} ranks: {}", output_text(&o));
}

/// A finished command's stdout and then its stderr, as text.
fn output_text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The run file's stats (its `stats` attribute, JSON).
fn stats(file: &Path) -> serde_json::Value {
    let f = hdf5::File::open(file).unwrap();
    let s: hdf5::types::VarLenUnicode = f.attr("stats").unwrap().read_scalar().unwrap();
    serde_json::from_str(s.as_str()).unwrap()
}

/// Every f64 dataset of the file, by path.
fn datasets(file: &Path) -> BTreeMap<String, Vec<f64>> {
    fn walk(g: &hdf5::Group, prefix: &str, out: &mut BTreeMap<String, Vec<f64>>) {
        for n in g.member_names().unwrap() {
            let path = format!("{prefix}{n}");
            if let Ok(sub) = g.group(&n) {
                walk(&sub, &format!("{path}/"), out);
            } else if let Ok(d) = g.dataset(&n) {
                if let Ok(v) = d.read_raw::<f64>() {
                    out.insert(path, v);
                }
            }
        }
    }
    let f = hdf5::File::open(file).unwrap();
    let mut out = BTreeMap::new();
    walk(&f, "", &mut out);
    out
}

#[test]
fn two_and_three_ranks_write_the_single_process_run_file() {
    let dir = temp_dir("run");
    let cfg = config(&dir);
    run(&cfg, &dir.join("one"), 1, false);
    let one = datasets(&dir.join("one/run.h5"));
    assert!(
        one.keys().any(|k| k.starts_with("sensors/")),
        "no sensor datasets: {:?}",
        one.keys()
    );
    for ranks in [2, 3] {
        let out = dir.join(format!("r{ranks}"));
        run(&cfg, &out, ranks, ranks == 3);
        let many = datasets(&out.join("run.h5"));
        assert_eq!(
            one.keys().collect::<Vec<_>>(),
            many.keys().collect::<Vec<_>>(),
            "{ranks} ranks: other datasets"
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (k, a) in &one {
            assert_eq!(bits(a), bits(&many[k]), "{ranks} ranks: {k} differs");
        }
        assert!(
            one.keys().any(|k| k.starts_with("energy/")),
            "no energy series compared"
        );
        assert!(
            one.keys().any(|k| k.starts_with("coupling/")),
            "no coupling data compared"
        );
        // The run file says how the work was shared.
        let stats = stats(&out.join("run.h5"));
        let r = &stats["ranks"];
        assert_eq!(r["count"].as_u64(), Some(ranks as u64), "{r}");
        let owned: u64 = r["owned_elements"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(Some(owned), stats["n_elements"].as_u64(), "{r}");
        let m = r["measured_imbalance"].as_f64().unwrap();
        assert!(
            m >= 1.0 && r["busy_s"].as_array().unwrap().len() == ranks,
            "{r}"
        );
    }
    assert!(
        stats(&dir.join("one/run.h5")).get("ranks").is_none(),
        "one process reports no ranks"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Both stages under `cosim run --ranks 2`: rank 0 starts the far field as
/// its child, which is no rank of the job (it used to read the launcher's
/// rank variables as its own and refuse to run). The source of a 25 us
/// record is not valid (too short to resolve a band), so only the files'
/// presence and the exit status are checked here.
#[test]
fn both_stages_run_with_ranks() {
    let dir = temp_dir("both");
    let cfg = config(&dir);
    let out = dir.join("both");
    let o = with_env(env!("CARGO_BIN_EXE_cosim"))
        .args(["run", "--ranks", "2", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run cosim");
    let text = output_text(&o);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("far field: surface"), "{text}");
    for f in ["run.h5", "far.h5", "source.png"] {
        assert!(out.join(f).is_file(), "{f} missing: {text}");
    }
    let h = hdf5::File::open(out.join("run.h5")).unwrap();
    assert!(h.group("source").is_ok(), "run.h5 has no /source");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--ranks` with the far stage alone is refused before anything starts.
#[test]
fn ranks_with_the_far_stage_alone_is_refused() {
    let o = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args([
            "run", "--ranks", "2", "--stage", "far", "--replay", "none.h5",
        ])
        .output()
        .expect("run cosim");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(e.contains("`--ranks` is for the near field"), "{e}");
}

/// The pids of the live processes whose environment names them rank
/// `rank` of an MPI job and whose command line mentions `marker`.
fn rank_pids(rank: usize, marker: &str) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let (Ok(env), Ok(cmd)) = (
            std::fs::read(e.path().join("environ")),
            std::fs::read(e.path().join("cmdline")),
        ) else {
            continue;
        };
        let env = String::from_utf8_lossy(&env);
        let cmd = String::from_utf8_lossy(&cmd);
        let is_rank = env
            .split('\0')
            .any(|kv| kv == format!("OMPI_COMM_WORLD_RANK={rank}"));
        if is_rank && cmd.contains(marker) && cmd.contains("cosim") {
            out.push(pid);
        }
    }
    out
}

/// A rank killed in the middle of a run ends the job: `cosim run --ranks 2`
/// fails and says so, and no run file that looks complete is left (the
/// file is written as `run.h5.partial` and renamed only at a clean end).
#[test]
fn a_rank_that_dies_ends_the_run_without_a_complete_file() {
    let dir = temp_dir("kill");
    // Long enough to be killed while stepping: 2.5 ms of the quick example.
    let short = config(&dir);
    let text = std::fs::read_to_string(&short)
        .unwrap()
        .replace("end = 2.5e-5", "end = 2.5e-3");
    let cfg = dir.join("long.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join("killed");
    let child = with_env(env!("CARGO_BIN_EXE_cosim"))
        .args(["run", "--ranks", "2", "--stage", "near", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run cosim");
    // Wait until the ranks are stepping (near.log has a step line).
    let t0 = std::time::Instant::now();
    let marker = out.display().to_string();
    let victim = loop {
        let log = std::fs::read_to_string(out.join("near.log")).unwrap_or_default();
        let pids = rank_pids(1, &marker);
        if log.lines().any(|l| l.starts_with("step")) && !pids.is_empty() {
            break pids[0];
        }
        assert!(
            t0.elapsed().as_secs() < 120,
            "the run did not start stepping within 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    let killed = Command::new("kill")
        .args(["-9", &victim.to_string()])
        .status()
        .unwrap();
    assert!(killed.success(), "could not kill rank 1 (pid {victim})");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the run succeeded with a rank killed");
    assert!(err.contains("the near field on 2 ranks failed"), "{err}");
    assert!(
        !out.join("run.h5").exists(),
        "a run.h5 was left that looks complete"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
