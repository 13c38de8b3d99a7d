//! Bringing the replicated state of every rank up to date: each rank's
//! owned nodes (position, velocity, force) and owned elements (their whole
//! evolving state) gathered to all ranks.
//!
//! A distributed step keeps every array at full size on every rank but
//! updates only what the rank owns or evaluates; the rest goes stale. Before
//! anything reads the whole model (the broad phase's rebuild, which can make
//! any element a ghost; observers), [`synchronise`] makes every rank's copy
//! the single process's: what is gathered is the owners' values, copied.
//! Its cost is the whole state, so it runs at those times only.

use super::halo::HaloPlan;
use crate::model::Model;
use ranks::{RankError, Ranks};

/// Values per element: deviator 6, pressure, q, eps_max, peak pressure,
/// yielded, active, h, p_modulus, shape 13, force 12, dt_stable.
const ELEM_FIXED: usize = 6 + 4 + 2 + 2 + 13 + 12 + 1;

fn elem_values(m: &Model) -> usize {
    let e = &m.elems;
    let n_mech = if e.memory.is_empty() {
        0
    } else {
        e.memory.len() / m.n_target_elems.max(1)
    };
    ELEM_FIXED + if e.elastic_ref.is_empty() { 0 } else { 2 } + 6 * n_mech
}

fn pack_elem(m: &Model, el: usize, out: &mut Vec<f64>) {
    let e = &m.elems;
    out.extend_from_slice(&e.dev[el]);
    out.extend_from_slice(&[e.pressure[el], e.q[el], e.eps_max[el], e.peak_pressure[el]]);
    out.extend_from_slice(&[e.yielded[el] as u8 as f64, e.active[el] as u8 as f64]);
    out.extend_from_slice(&[e.h[el], e.p_modulus[el], e.shape[el].volume]);
    for g in &e.shape[el].grad {
        out.extend_from_slice(g);
    }
    for f in &e.force[el] {
        out.extend_from_slice(f);
    }
    out.push(e.dt_stable[el]);
    if !e.elastic_ref.is_empty() {
        out.extend_from_slice(&e.elastic_ref[el]);
    }
    if !e.memory.is_empty() && el < m.n_target_elems {
        let k = e.memory.len() / m.n_target_elems;
        for r in &e.memory[k * el..k * (el + 1)] {
            out.extend_from_slice(r);
        }
    }
}

fn unpack_elem(m: &mut Model, el: usize, b: &[f64]) -> usize {
    let nt = m.n_target_elems;
    let e = &mut m.elems;
    let mut i = 0;
    let mut take = |k: usize| {
        let s = &b[i..i + k];
        i += k;
        s
    };
    e.dev[el].copy_from_slice(take(6));
    let s = take(4);
    (e.pressure[el], e.q[el], e.eps_max[el], e.peak_pressure[el]) = (s[0], s[1], s[2], s[3]);
    let s = take(2);
    (e.yielded[el], e.active[el]) = (s[0] != 0.0, s[1] != 0.0);
    let s = take(3);
    (e.h[el], e.p_modulus[el], e.shape[el].volume) = (s[0], s[1], s[2]);
    for g in e.shape[el].grad.iter_mut() {
        g.copy_from_slice(take(3));
    }
    for f in e.force[el].iter_mut() {
        f.copy_from_slice(take(3));
    }
    e.dt_stable[el] = take(1)[0];
    if !e.elastic_ref.is_empty() {
        e.elastic_ref[el].copy_from_slice(take(2));
    }
    if !e.memory.is_empty() && el < nt {
        let k = e.memory.len() / nt;
        for j in 0..k {
            let s = take(6);
            e.memory[k * el + j].copy_from_slice(s);
        }
    }
    i
}

/// Gather the listed nodes (position, velocity, force) and elements (their
/// whole state) from their owners to all ranks: what observers read (the
/// sensors' and coupling surfaces' elements and their nodes, the bead's
/// nodes), at a cost of the lists' size, every step. `elem_owner` gives
/// each element's owner (the partition's).
pub fn synchronise_subset(
    ranks: &mut dyn Ranks,
    plan: &HaloPlan,
    elem_owner: &[u16],
    m: &mut Model,
    nodes: &[u32],
    elems: &[u32],
) -> Result<(), RankError> {
    let me = ranks.rank() as u16;
    let mut buf = Vec::new();
    for &n in nodes.iter().filter(|&&n| plan.node_owner[n as usize] == me) {
        let n = n as usize;
        buf.extend_from_slice(&m.nodes.x[n]);
        buf.extend_from_slice(&m.nodes.v[n]);
        buf.extend_from_slice(&m.nodes.f[n]);
    }
    for &e in elems.iter().filter(|&&e| elem_owner[e as usize] == me) {
        pack_elem(m, e as usize, &mut buf);
    }
    let all = ranks.all_gather(&buf)?;
    for (r, b) in all.iter().enumerate() {
        let r = r as u16;
        let mut i = 0;
        for &n in nodes.iter().filter(|&&n| plan.node_owner[n as usize] == r) {
            let n = n as usize;
            m.nodes.x[n].copy_from_slice(&b[i..i + 3]);
            m.nodes.v[n].copy_from_slice(&b[i + 3..i + 6]);
            m.nodes.f[n].copy_from_slice(&b[i + 6..i + 9]);
            i += 9;
        }
        for &e in elems.iter().filter(|&&e| elem_owner[e as usize] == r) {
            i += unpack_elem(m, e as usize, &b[i..]);
        }
    }
    Ok(())
}

/// Gather every rank's owned nodes and elements to all ranks.
pub fn synchronise(ranks: &mut dyn Ranks, plan: &HaloPlan, m: &mut Model) -> Result<(), RankError> {
    let me = ranks.rank();
    let rp = &plan.ranks[me];
    let mut buf = Vec::with_capacity(9 * rp.owned_nodes.len());
    for &n in &rp.owned_nodes {
        let n = n as usize;
        buf.extend_from_slice(&m.nodes.x[n]);
        buf.extend_from_slice(&m.nodes.v[n]);
        buf.extend_from_slice(&m.nodes.f[n]);
    }
    let all = ranks.all_gather(&buf)?;
    for (r, b) in all.iter().enumerate() {
        for (k, &n) in plan.ranks[r].owned_nodes.iter().enumerate() {
            let n = n as usize;
            m.nodes.x[n].copy_from_slice(&b[9 * k..9 * k + 3]);
            m.nodes.v[n].copy_from_slice(&b[9 * k + 3..9 * k + 6]);
            m.nodes.f[n].copy_from_slice(&b[9 * k + 6..9 * k + 9]);
        }
    }
    let per = elem_values(m);
    let mut buf = Vec::with_capacity(per * rp.owned_elems.len());
    for &e in &rp.owned_elems {
        pack_elem(m, e as usize, &mut buf);
    }
    let all = ranks.all_gather(&buf)?;
    for (r, b) in all.iter().enumerate() {
        let mut i = 0;
        for &e in &plan.ranks[r].owned_elems {
            i += unpack_elem(m, e as usize, &b[i..]);
        }
    }
    Ok(())
}
