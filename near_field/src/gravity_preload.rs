//! Gravity preload by damped dynamic relaxation, with a state file reused by
//! later runs with the same target.
//!
//! Method: the impactor is held still, gravity acts on the target, and the
//! equations of motion are integrated with mass-proportional damping at the
//! critical rate of the column's fundamental mode, `alpha = 2 omega_1`,
//! `omega_1 = pi c / (2 H)` (c the heap's P-wave speed, H the depth). Since
//! only the static end state matters, the inertia of elements smaller than the
//! median is scaled up so that all take the median element's step (mass
//! scaling; gravity still acts on the true mass, so the static state is
//! unchanged). Convergence criterion: after at least four transit times of
//! the column, the kinetic energy is below `relax_tolerance` times its peak
//! during relaxation. Then the velocities are zeroed, the true masses
//! restored, and the relaxed state (positions, stresses, crushed state,
//! contact histories) is encoded with how the relaxation ended (converged or
//! stopped at `relax_max_steps`) and handed to a [`PreloadStore`] under the
//! config hash, a hash over every config key that changes the relaxed
//! target. Where the store keeps it is the caller's (the application: a file
//! `<gravity.state_dir>/preload-<hash>.bin`). A run with a larger
//! `relax_max_steps` does not reuse an unconverged state: it relaxes again.

use crate::config::{NearFieldConfig, TargetMode};
use crate::preload_store::PreloadStore;
use crate::solver::{BlowUp, Solver};
use sha2::{Digest, Sha256};
use std::time::Instant;

/// What the preload did.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct PreloadInfo {
    /// Was gravity on at all.
    pub enabled: bool,
    /// Loaded from a state file instead of relaxed.
    pub from_cache: bool,
    /// Where the state is kept (`PreloadStore::location`).
    pub file: String,
    /// The config hash.
    pub hash: String,
    /// Relaxation steps.
    pub steps: u64,
    /// Relaxation pseudo-time, s.
    pub pseudo_time: f64,
    /// Wall time of the relaxation, s (when loaded from a state file, that
    /// of the relaxation that wrote it).
    pub wall_s: f64,
    /// Final kinetic energy over its peak.
    pub ke_ratio: f64,
    /// Did it meet the criterion.
    pub converged: bool,
    /// Damping rate used, 1/s.
    pub damping: f64,
}

/// The hash of everything that changes the relaxed target.
///
/// The `[target]` keys enter as serialised, except: the attenuation keys
/// (`inverse_q`, `attenuation_band`, `attenuation_mechanisms`) never do,
/// since the attenuation is suspended during the relaxation and armed after
/// it (it acts on the change from the preloaded state only); nor does
/// `continuum_material` (the elastic outer continuum is armed at launch, about
/// the relaxed state, and relaxes as the heap does), nor `debris_restitution`
/// and `debris_dissipation` (no element erodes under gravity alone); and the depth
/// stiffness keys (`depth_stiffness_exponent`, `depth_stiffness_reference`)
/// enter only when the exponent is not 0 (they change the relaxed
/// equilibrium then, and with the exponent 0 the reference depth does
/// nothing). So configs without these keys keep the hash, and the state
/// files, they had before the keys existed.
pub fn preload_hash(cfg: &NearFieldConfig) -> String {
    let mut target = serde_json::to_value(&cfg.target).unwrap_or_default();
    if let Some(t) = target.as_object_mut() {
        // Keys that act only from first contact on.
        for k in [
            "inverse_q",
            "attenuation_band",
            "attenuation_mechanisms",
            "continuum_material",
            "debris_restitution",
            "debris_dissipation",
        ] {
            t.remove(k);
        }
        if cfg.target.depth_stiffness_exponent == 0.0 {
            for k in ["depth_stiffness_exponent", "depth_stiffness_reference"] {
                t.remove(k);
            }
        }
    }
    // The bead's surface enters as what it is in effect (below), whether
    // the key is written or left to its default.
    let mut contact = serde_json::to_value(&cfg.contact).unwrap_or_default();
    if let Some(c) = contact.as_object_mut() {
        c.remove("bead_surface");
    }
    let key = serde_json::json!({
        // Raised when the code's relaxed state changes for the same keys
        // (3: the contact slots' ratcheted area).
        "version": 3,
        "mesh": cfg.mesh,
        "target": target,
        "contact": contact,
        "gravity_g": cfg.gravity.g,
        "tolerance": cfg.gravity.relax_tolerance,
        "boundary": cfg.boundary,
        "safety": cfg.time.safety,
    });
    // The bead's sphere changes the pairs and forces the state holds; a
    // config on the bead's mesh keeps the hash it had before the sphere.
    let mut key = key;
    if cfg.contact.bead_is_sphere(&cfg.impactor) {
        key["bead_sphere"] = serde_json::Value::Bool(true);
    }
    let mut h = Sha256::new();
    h.update(key.to_string().as_bytes());
    let d = h.finalize();
    d.iter().take(10).map(|b| format!("{b:02x}")).collect()
}

/// Version 2 records how the relaxation ended (converged or not, steps,
/// pseudo-time, KE ratio, wall time) after the hash; version 3 also holds
/// each pair's live mask (without it, the first rebuild after a load paired
/// the loaded pairs with the new solver's masks and dropped or misassigned
/// their contact histories); version 4 holds four numbers per normal-law
/// slot (the ratcheted area, `contact::normal_law`). Older files are
/// relaxed again.
const MAGIC: &[u8; 16] = b"COSIM-PRELOAD-4\n";

fn put_f64s(out: &mut Vec<u8>, v: impl IntoIterator<Item = f64>) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// Serialise the relaxed target state and how its relaxation ended.
fn encode(s: &Solver, hash: &str, info: &PreloadInfo) -> Vec<u8> {
    let m = &s.model;
    let nt = m.n_target_nodes;
    let et = m.n_target_elems;
    let c = &s.contact;
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(hash.as_bytes());
    out.push(info.converged as u8);
    out.extend_from_slice(&info.steps.to_le_bytes());
    put_f64s(&mut out, [info.pseudo_time, info.ke_ratio, info.wall_s]);
    for n in [nt as u64, et as u64, c.pairs.len() as u64] {
        out.extend_from_slice(&n.to_le_bytes());
    }
    put_f64s(&mut out, m.nodes.x[..nt].iter().flatten().copied());
    put_f64s(&mut out, m.elems.dev[..et].iter().flatten().copied());
    put_f64s(&mut out, m.elems.pressure[..et].iter().copied());
    put_f64s(&mut out, m.elems.eps_max[..et].iter().copied());
    out.extend(m.elems.active[..et].iter().map(|&a| a as u8));
    for &(a, b) in &c.pairs {
        out.extend_from_slice(&a.to_le_bytes());
        out.extend_from_slice(&b.to_le_bytes());
    }
    for &mask in &c.live {
        out.extend_from_slice(&mask.to_le_bytes());
    }
    put_f64s(&mut out, c.tangential.iter().flatten().flatten().copied());
    // Normal-law histories with the incremental law (the contact config is
    // in the hash, so a file is only read back under the same law).
    put_f64s(&mut out, c.normal.iter().flatten().flatten().copied());
    out
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at + n)?;
        self.at += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

/// Load a relaxed state into `s` and how its relaxation ended into `info`;
/// `Err` with the reason when it does not fit. A file is what this config's
/// relaxation would compute (it is deterministic) when it converged within
/// `max_steps`, or stopped unconverged at exactly `max_steps`; any other is
/// relaxed again (so raising `relax_max_steps` continues an unconverged
/// relaxation instead of reusing it).
fn decode(
    s: &mut Solver,
    bytes: &[u8],
    hash: &str,
    max_steps: usize,
    info: &mut PreloadInfo,
) -> Result<(), String> {
    let mut r = Reader { b: bytes, at: 0 };
    let bad = || "truncated file".to_string();
    if r.take(16).ok_or_else(bad)? != MAGIC {
        return Err("not a cosim preload file of this version".into());
    }
    if r.take(hash.len()).ok_or_else(bad)? != hash.as_bytes() {
        return Err("hash differs".into());
    }
    let converged = r.take(1).ok_or_else(bad)?[0] != 0;
    let steps = r.u64().ok_or_else(bad)?;
    let (pseudo_time, ke_ratio, wall_s) = (
        r.f64().ok_or_else(bad)?,
        r.f64().ok_or_else(bad)?,
        r.f64().ok_or_else(bad)?,
    );
    if converged && steps as usize > max_steps {
        return Err(format!(
            "it converged after {steps} steps, beyond relax_max_steps = {max_steps}"
        ));
    }
    if !converged && steps as usize != max_steps {
        return Err(format!(
            "it stopped unconverged at {steps} steps, relax_max_steps is now {max_steps}"
        ));
    }
    let nt = r.u64().ok_or_else(bad)? as usize;
    let et = r.u64().ok_or_else(bad)? as usize;
    let np = r.u64().ok_or_else(bad)? as usize;
    let m = &mut s.model;
    if nt != m.n_target_nodes || et != m.n_target_elems {
        return Err(format!(
            "sizes differ: file has {nt} nodes / {et} elements, model {} / {}",
            m.n_target_nodes, m.n_target_elems
        ));
    }
    // The whole length, checked before anything is written into the model:
    // a file cut short must leave the model as it was, to be relaxed again.
    // Per pair: the stick forces (3 numbers a slot) and, with the
    // incremental law, the normal histories (4 a slot).
    let slots = 2 * crate::contact::SLOTS_PER_SIDE;
    let tang_bytes = slots * 3 * 8;
    let normal_bytes = if s.contact.incremental() {
        slots * std::mem::size_of::<crate::contact::normal_law::NormalHistory>()
    } else {
        0
    };
    let expected =
        r.at + nt * 24 + et * (6 * 8 + 8 + 8 + 1) + np * (8 + 4 + tang_bytes + normal_bytes);
    if bytes.len() != expected {
        return Err(format!(
            "{} bytes where {nt} nodes, {et} elements and {np} pairs take {expected}",
            bytes.len()
        ));
    }
    for n in 0..nt {
        for d in 0..3 {
            m.nodes.x[n][d] = r.f64().ok_or_else(bad)?;
        }
    }
    for e in 0..et {
        for k in 0..6 {
            m.elems.dev[e][k] = r.f64().ok_or_else(bad)?;
        }
    }
    for e in 0..et {
        m.elems.pressure[e] = r.f64().ok_or_else(bad)?;
    }
    for e in 0..et {
        m.elems.eps_max[e] = r.f64().ok_or_else(bad)?;
    }
    for e in 0..et {
        m.elems.active[e] = r.take(1).ok_or_else(bad)?[0] != 0;
    }
    let mut pairs = Vec::with_capacity(np);
    for _ in 0..np {
        pairs.push((r.u32().ok_or_else(bad)?, r.u32().ok_or_else(bad)?));
    }
    let mut live = Vec::with_capacity(np);
    for _ in 0..np {
        live.push(r.u32().ok_or_else(bad)?);
    }
    let mut tang = vec![[[0.0; 3]; 2 * crate::contact::SLOTS_PER_SIDE]; np];
    for t in tang.iter_mut() {
        for slot in t.iter_mut() {
            for d in slot.iter_mut() {
                *d = r.f64().ok_or_else(bad)?;
            }
        }
    }
    let mut normal = Vec::new();
    if s.contact.incremental() {
        normal =
            vec![[crate::contact::normal_law::NO_CONTACT; 2 * crate::contact::SLOTS_PER_SIDE]; np];
        for h in normal.iter_mut() {
            for slot in h.iter_mut() {
                for d in slot.iter_mut() {
                    *d = r.f64().ok_or_else(bad)?;
                }
            }
        }
    }
    info.converged = converged;
    info.steps = steps;
    info.pseudo_time = pseudo_time;
    info.ke_ratio = ke_ratio;
    info.wall_s = wall_s;
    // The pairs with their masks and histories; `start_from_relaxed` has
    // the contact rebuilt around the loaded positions.
    s.contact.pairs = pairs;
    s.contact.live = live;
    s.contact.tangential = tang;
    s.contact.normal = normal;
    Ok(())
}

/// Relax the target under gravity, or load the relaxed state from `store`
/// (and give it a fresh relaxation to keep). On return the solver is at
/// rest at t = 0 with its energy ledger reset.
pub fn preload<F: FnMut(&str)>(
    s: &mut Solver,
    cfg: &NearFieldConfig,
    store: &mut dyn PreloadStore,
    mut log: F,
) -> Result<PreloadInfo, BlowUp> {
    let mut info = PreloadInfo {
        enabled: cfg.gravity.enabled,
        ..Default::default()
    };
    if !cfg.gravity.enabled {
        return Ok(info);
    }
    // The relaxation finds the elastic equilibrium: no attenuation (it is
    // armed again from the relaxed state in `finish`).
    s.model.suspend_attenuation();
    let speed_at_build = s.model.impactor_speed;
    let hash = preload_hash(cfg);
    let file = store.location(&hash);
    info.hash = hash.clone();
    info.file = file.clone();
    let t0 = Instant::now();
    match store.load(&hash) {
        Ok(Some(bytes)) => match decode(s, &bytes, &hash, cfg.gravity.relax_max_steps, &mut info) {
            Ok(()) => {
                info.from_cache = true;
                finish(s, speed_at_build);
                log(&format!(
                        "gravity preload: loaded relaxed state {file} ({} after {} steps, KE/peak = {:.2e})",
                        if info.converged {
                            "converged"
                        } else {
                            "NOT converged: relax_max_steps reached"
                        },
                        info.steps,
                        info.ke_ratio
                    ));
                return Ok(info);
            }
            Err(why) => log(&format!(
                "gravity preload: ignoring {file} ({why}); relaxing again"
            )),
        },
        Ok(None) => {}
        Err(why) => log(&format!(
            "gravity preload: cannot read {file} ({why}); relaxing again"
        )),
    }
    // The bead is held still, so its nodes are at rest and the dynamic
    // bead-target penalty (`contact.dynamic_overlap`, which scales with the
    // bead's speed as recorded at the last broad-phase update) must not act.
    // With the launch speed the model was built with, it set the step of the
    // target elements next to the bead, and so of the whole relaxation
    // (measured on the default mesh with 3 mm at the impact: 1.6e-7 s
    // against 2.3e-5 s, so that 20,000 steps relaxed 3 ms of pseudo-time and
    // the kinetic energy had not begun to fall), and the mass scaling below
    // took those elements' steps for their own. So the bead is stopped, one
    // step evaluates the elements' stable steps without the dynamic penalty,
    // and the mass scaling follows; `finish` puts the speed back for the
    // launch. With the dynamic penalty off nothing reads the bead's speed
    // here.
    s.impactor_frozen = true;
    if cfg.contact.dynamic_overlap > 0.0 {
        s.model.impactor_speed = 0.0;
        let imp = &s.model.impactor;
        let range = imp.first_node..imp.first_node + imp.n_nodes;
        for v in &mut s.model.nodes.v[range] {
            *v = [0.0; 3];
        }
        s.step()?;
    }
    // Mass scaling to the median element step.
    let et = s.model.n_target_elems;
    let mut dts: Vec<f64> = s.model.elems.dt_stable[..et].to_vec();
    dts.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let dt_r = dts[dts.len() / 2];
    let rho_saved = s.model.elems.density0.clone();
    for e in 0..et {
        let r = (dt_r / s.model.elems.dt_stable[e]).max(1.0);
        s.model.elems.density0[e] *= r * r;
    }
    let mut inertia = s.model.nodes.mass.clone();
    for n in inertia.iter_mut().take(s.model.n_target_nodes) {
        *n = 0.0;
    }
    for e in 0..et {
        let mass = s.model.elems.density0[e] * s.model.elems.volume0[e] / 4.0;
        for &n in &s.model.elems.nodes[e] {
            inertia[n as usize] += mass;
        }
    }
    s.model.nodes.inertia = inertia;
    // Damping: critical for the fundamental mode of the column.
    let t = &cfg.target;
    let p = cfg.contact.penalty_factor;
    // The column's speed at mid-depth (the depth stiffness factor, exactly
    // 1 when off, stiffens it).
    let mut c = ((t.k_el + 4.0 / 3.0 * t.shear_modulus) / t.density).sqrt()
        * t.depth_stiffness_factor(0.5 * cfg.mesh.depth).sqrt();
    if t.mode == TargetMode::Discrete {
        c *= (p / (1.0 + p)).sqrt();
    }
    let omega1 = std::f64::consts::PI * c / (2.0 * cfg.mesh.depth);
    s.damping = 2.0 * omega1;
    info.damping = s.damping;
    s.dt_max = f64::INFINITY;
    // Re-evaluate the step with the scaled masses.
    s.step = 0;
    let _ = s.step();
    let transit = 2.0 * cfg.mesh.depth / c;
    let min_time = 4.0 * transit;
    let mut ke_peak = 0.0f64;
    let mut last_log = Instant::now();
    loop {
        s.step()?;
        let ke = s.energy.kinetic;
        ke_peak = ke_peak.max(ke);
        info.steps = s.step;
        info.pseudo_time = s.time;
        info.ke_ratio = if ke_peak > 0.0 { ke / ke_peak } else { 0.0 };
        if s.time > min_time && info.ke_ratio < cfg.gravity.relax_tolerance {
            info.converged = true;
            break;
        }
        if s.step as usize >= cfg.gravity.relax_max_steps {
            break;
        }
        if last_log.elapsed().as_secs_f64() > 2.0 {
            last_log = Instant::now();
            log(&format!(
                "gravity preload: step {} pseudo-time {:.4} s  dt = {:.3e} s (element {})  KE/peak = {:.2e} (target {:.1e})",
                s.step, s.time, s.dt, s.limiting.element, info.ke_ratio, cfg.gravity.relax_tolerance
            ));
        }
    }
    info.wall_s = t0.elapsed().as_secs_f64();
    // Where the remaining motion is (for the log).
    let nt = s.model.n_target_nodes;
    let (imax, vmax) = (0..nt)
        .map(|n| (n, crate::tet_geometry::norm(s.model.nodes.v[n])))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    log(&format!(
        "gravity preload: fastest node {imax} at {:?} m moves at {vmax:.3e} m/s",
        s.model.nodes.x[imax]
    ));
    // Restore the true masses.
    s.model.elems.density0 = rho_saved;
    s.model.nodes.inertia = s.model.nodes.mass.clone();
    s.damping = 0.0;
    if let Err(e) = store.store(&hash, &encode(s, &hash, &info)) {
        log(&format!("gravity preload: could not keep {file}: {e}"));
    }
    log(&format!(
        "gravity preload: {} after {} steps ({:.3} s pseudo-time, {:.1} s wall), KE/peak = {:.2e}",
        if info.converged {
            "converged"
        } else {
            "NOT converged (relax_max_steps reached)"
        },
        info.steps,
        info.pseudo_time,
        info.wall_s,
        info.ke_ratio
    ));
    finish(s, speed_at_build);
    Ok(info)
}

/// Reset everything the state file does not hold to what it is in a solver
/// just built, so that a run from the file and one from a fresh relaxation
/// start from the same state, bit for bit (`tests/verify_gravity.rs`
/// `a_run_from_the_state_file_is_the_run_from_a_fresh_relaxation`). Before,
/// the loaded run started from a different contact list (the relaxation's
/// last incremental update against a rebuild from scratch, with another
/// step in the search buffer) and was measurably another run.
///
/// Kept from the relaxation (in the file): positions, stresses, pressures,
/// crushed state, erosion, the contact pairs with their masks and stick
/// and normal-law histories. Reset: every velocity (the bead's too: it is
/// at rest until `Solver::launch_impactor`), the rigid bead's speed and
/// the speed the dynamic bead penalty records (`finish` puts the latter
/// back once the forces at rest are evaluated), the
/// pairs' last forces (evaluated again), the search buffer (the contact is
/// rebuilt from scratch around the relaxed positions at the next
/// evaluation, with the histories carried over), the current step, and the
/// record of the largest pressure reached and of yielding (they describe
/// the impact run: the preloaded pressure is its starting value, and the
/// largest pressure is at least that after the first step). The broad
/// phase's counters restart too, so reports count the impact run's
/// updates.
fn start_from_relaxed(s: &mut Solver) {
    for v in s.model.nodes.v.iter_mut() {
        *v = [0.0; 3];
    }
    s.impactor_vz = 0.0;
    s.model.impactor_speed = 0.0;
    s.model.nodes.half_step_all = 0.0;
    s.dt = 0.0;
    s.dt_prev = 0.0;
    let e = &mut s.model.elems;
    e.peak_pressure.iter_mut().for_each(|p| *p = 0.0);
    e.yielded.iter_mut().for_each(|y| *y = false);
    s.eroded = e.active.iter().filter(|&&a| !a).count();
    let c = &mut s.contact;
    c.forces = vec![[[0.0; 3]; 8]; c.pairs.len()];
    c.x_build.clear();
    c.rebuilds = 0;
    c.partial_rebuilds = 0;
}

/// The same end for a fresh relaxation and a loaded one: the state outside
/// the file reset ([`start_from_relaxed`]), the impactor unfrozen, clocks and
/// ledger reset, forces re-evaluated at the relaxed state, and the bead's
/// recorded speed put back to `speed_at_build`, m/s.
fn finish(s: &mut Solver, speed_at_build: f64) {
    start_from_relaxed(s);
    s.impactor_frozen = false;
    s.damping = 0.0;
    // The relaxed state is the attenuation's reference.
    s.model.arm_attenuation();
    s.reset_clock();
    // The bead's speed as recorded when the model was built, for the
    // launch's first step (the dynamic penalty of its first contact).
    s.model.impactor_speed = speed_at_build;
}
