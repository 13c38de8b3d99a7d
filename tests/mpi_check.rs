//! The domain decomposition over real MPI, 1 to 4 ranks (oversubscribed on
//! a 2-core machine), on the quick example's model, both partitioners:
//! `cosim mpi-check` under `mpirun` must report every owned node's load and
//! every ghost node after the halo exchanges, and every rank's whole model
//! after 20 global steps taken together, bitwise equal to the single
//! process's (reference: the single process's own run of the same steps on
//! each rank; exact equality, since the same operations are made in the
//! same order).
//!
//! `mpirun` comes from Open MPI, which `scripts/setup.sh` installs: its
//! absence is a set-up failure, not a skip.

use std::process::Command;

fn mpi_check(ranks: usize, method: &str) -> String {
    let out = Command::new("mpirun")
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_cosim"))
        .args(["mpi-check", "--steps", "20", "--method", method, "--config"])
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/avgr_pumice/quick.toml"
        ))
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("run mpirun (Open MPI's launcher; scripts/setup.sh installs openmpi-bin)");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{ranks} ranks ({method}): {text}");
    text
}

#[test]
fn the_halo_exchanges_reproduce_the_single_process_on_1_to_4_ranks() {
    for method in ["bisection", "curve"] {
        for ranks in 1..=4 {
            let text = mpi_check(ranks, method);
            assert!(
                text.contains(&format!("mpi-check: {ranks} ranks ({method})")),
                "{text}"
            );
            assert!(
                text.contains("bitwise the single process's"),
                "{ranks} ranks ({method}): {text}"
            );
            if ranks > 1 {
                assert!(
                    !text.contains(" 0 pair forces received"),
                    "{ranks} ranks: nothing exchanged: {text}"
                );
            }
        }
    }
}
