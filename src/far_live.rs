//! The far field on the live stream: `cosim run --stage far --live RUN_ID
//! [--config F] --out DIR`, started by `cosim run` as its second process or by
//! hand on another terminal.
//!
//! It connects to the coupler stream of run `RUN_ID` (the near field publishes it
//! through `live_stream.rs`), checks the handshake against the config (coupling
//! interval, end time and medium, so a far field started with the wrong config is
//! refused with the difference named), builds every surface's geometry with the
//! same rules as the replay (`far_stage::surface_symmetry` with the config's
//! `mesh.angle_deg`, which the near field also records as the root attribute
//! `sector_angle_deg`, and `far_stage::surface_closure`), accumulates the source
//! frame by frame, and at end-of-stream writes the same outputs as the replay
//! through `far_stage::write_far_outputs`: `/source` into `DIR/far.h5` (the far
//! field's own file, never `run.h5`, which the near field has open at the same
//! time) and `DIR/source.png`. `cosim run` copies `/source` into `DIR/run.h5` once
//! both processes are done. Live and replay give bitwise identical sources.
//!
//! The impactor (for the seismic efficiency) comes from the config: mass
//! `density * 4/3 pi radius^3` and speed `|velocity|`, the values the near field
//! writes as `impactor_mass` / `impactor_velocity`. The linearity limits come
//! from the config too (`far_stage::linearity_for`), as for a replayed
//! near-field run file.
//!
//! If the stream stops early (the near field died, vanished or aborted), the
//! frames received so far are written as a partial source marked
//! `incomplete = 1`, and the stage fails with an error naming the last frame's
//! sequence number and time.

use crate::config_file::LoadedConfig;
use crate::far_stage::{surface_closure, surface_symmetry, write_far_outputs, FarOutputs};
use crate::source_file::triples;
use anyhow::{anyhow, bail, Context, Result};
use coupler::{Consumer, Error as CouplerError, Expect, Field, Options, Received, StreamCut};
use far_field::{Impactor, Medium, SourceAccumulator, SurfaceGeometry};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// How long the far field waits for the near field's handshake. The near field
/// sends it after building its mesh and preloading gravity, which can take many
/// minutes at full resolution; a parent `cosim run` that dies before is noticed
/// at once through `--exit-with-parent`.
const HANDSHAKE_WAIT: Duration = Duration::from_secs(3600);

/// How long one read waits before it checks again; a slow near field (seconds
/// of wall time between coupling samples) is waited for as long as it lives.
const READ_WAIT: Duration = Duration::from_secs(5);

/// The name of the far field's own output file in the run folder.
pub const FAR_FILE: &str = "far.h5";

/// How the stream ended.
enum Ending {
    /// End-of-stream: every frame arrived.
    Complete,
    /// The producer died, vanished or aborted: the coupler's error.
    Cut(CouplerError),
}

/// Run the far field on the live stream `run_id`; outputs go to `out`.
///
/// With `exit_with_parent`, standard input is watched: when it closes before the
/// handshake (the parent `cosim run` died or ended without a stream), the
/// process exits with an error instead of waiting for a handshake that will not
/// come.
pub fn run_live(
    run_id: &str,
    out: &Path,
    cfg: &LoadedConfig,
    exit_with_parent: bool,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let far = out.join(FAR_FILE);
    for stale in [far.clone(), far.with_extension("h5.partial")] {
        if stale.exists() {
            std::fs::remove_file(&stale)
                .with_context(|| format!("cannot remove the old {}", stale.display()))?;
        }
    }
    let connected = Arc::new(AtomicBool::new(false));
    if exit_with_parent {
        watch_parent(run_id.to_string(), connected.clone());
    }
    let c = &cfg.config;
    let options = Options {
        connect_timeout: HANDSHAKE_WAIT,
        ..Options::default()
    };
    let setup = Consumer::create(run_id, options)
        .with_context(|| format!("far field: cannot join the live stream {run_id:?}"))?;
    let m = crate::near_stage::coupling_medium(c);
    let expect = Expect {
        medium: Some(coupler::Medium {
            lambda: m.lambda,
            mu: m.mu,
            rho: m.rho,
        }),
        coupling_interval: Some(c.coupling.interval),
        end_time: Some(c.time.end),
        ..Expect::default()
    };
    let mut consumer = setup.initialize(&expect).with_context(|| {
        format!(
            "far field: the handshake of live stream {run_id:?} (checked against {})",
            cfg.origin
        )
    })?;
    connected.store(true, Ordering::SeqCst);
    let h = consumer.handshake().clone();

    // One accumulator per surface, built as the replay builds it.
    let mut accs = Vec::new();
    let built: Result<()> = (|| {
        let medium = Medium::new(h.medium.lambda, h.medium.mu, h.medium.rho)?;
        for s in &h.surfaces {
            let geom = SurfaceGeometry::new(
                s.centroids.clone(),
                s.normals.clone(),
                s.areas.clone(),
                surface_symmetry(&s.centroids, Some(c.mesh.angle_deg)),
                surface_closure(&s.centroids),
                [0.0; 3],
            )
            .with_context(|| format!("surface {}", s.name))?;
            accs.push((s.name.clone(), SourceAccumulator::new(geom, medium)));
        }
        Ok(())
    })();
    if let Err(e) = built {
        let msg = format!("far field: unusable coupling surfaces: {e:#}");
        let _ = consumer.abort(&msg);
        bail!("{msg}");
    }

    let tty = std::io::stderr().is_terminal();
    let planned = (h.end_time / h.coupling_interval).round().max(1.0) as u64;
    let every = (planned / 10).max(1);
    let mut received = 0u64;
    let ending = loop {
        match consumer.read_frame(READ_WAIT) {
            Ok(Received::Data(frame)) => {
                let (seq, t) = (frame.seq(), frame.time());
                let mut bad = None;
                for (k, (name, acc)) in accs.iter_mut().enumerate() {
                    let tr = triples(frame.block(k, Field::Traction));
                    let du = triples(frame.block(k, Field::Displacement));
                    if let Err(e) = acc.push(t, &tr, &du) {
                        bad = Some(format!("surface {name}, frame {seq} (t = {t} s): {e}"));
                        break;
                    }
                }
                drop(frame);
                if let Some(msg) = bad {
                    let _ = consumer.abort(&msg);
                    bail!("far field: live stream {run_id:?}: {msg}");
                }
                received += 1;
                if tty && received.is_multiple_of(every) {
                    // "\r" + erase-line first: the line replaces whatever the
                    // near field's progress bar left on the shared terminal;
                    // the bar redraws itself below.
                    eprintln!(
                        "\r\x1b[2Kfar field: {received} frames of about {planned}, t = {:.4} ms",
                        t * 1e3
                    );
                }
            }
            Ok(Received::End(_)) => break Ending::Complete,
            Err(CouplerError::IncompleteStream {
                cause: StreamCut::Timeout(_),
                ..
            }) => continue,
            Err(
                e @ (CouplerError::IncompleteStream { .. } | CouplerError::ProducerAborted { .. }),
            ) => break Ending::Cut(e),
            Err(e) => {
                return Err(anyhow!(e).context(format!("far field: live stream {run_id:?}")));
            }
        }
    };
    if let Ending::Complete = ending {
        consumer
            .finalize()
            .with_context(|| format!("far field: closing live stream {run_id:?}"))?;
    } else {
        drop(consumer);
    }

    let mut sources = Vec::new();
    let mut finish_err = None;
    for (name, acc) in accs {
        match acc.finish() {
            Ok(stf) => sources.push((name, stf)),
            Err(e) => {
                finish_err = Some(format!("surface {name}: {e}"));
                break;
            }
        }
    }
    let origin = format!("live stream {run_id}");
    let impactor = Some(Impactor {
        mass: c.impactor.density * 4.0 / 3.0 * std::f64::consts::PI * c.impactor.radius.powi(3),
        velocity: c.impactor.velocity.abs(),
    });
    let check = crate::far_stage::linearity_for(c);
    let outputs = |incomplete: Option<String>| {
        write_far_outputs(&FarOutputs {
            sources: sources.clone(),
            incomplete,
            impactor,
            check: &check,
            notes: Vec::new(),
            file: &far,
            origin: Path::new(&origin),
            png: &out.join("source.png"),
        })
    };
    match ending {
        Ending::Complete => {
            if let Some(e) = finish_err {
                bail!("far field: live stream {run_id:?} ended after {received} frames: {e}");
            }
            outputs(None)?;
            Ok(())
        }
        Ending::Cut(e) => {
            let partial = match finish_err {
                Some(fe) => format!("no partial source written ({fe})"),
                None => {
                    outputs(Some(format!(
                        "the live stream stopped early ({e}): the source is incomplete"
                    )))?;
                    format!(
                        "wrote the partial source of {received} frames, marked incomplete, to {}",
                        far.display()
                    )
                }
            };
            bail!("far field: live stream {run_id:?}: {e}; {partial}")
        }
    }
}

/// Reads standard input until it closes; if that happens before the handshake
/// was accepted, the parent is gone: exit with an error.
fn watch_parent(run_id: String, connected: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        let _ = std::io::copy(&mut std::io::stdin().lock(), &mut std::io::sink());
        if !connected.load(Ordering::SeqCst) {
            eprintln!(
                "error: far field: the near field (the parent `cosim run`) ended before the handshake of live stream {run_id:?}"
            );
            std::process::exit(1);
        }
    });
}
