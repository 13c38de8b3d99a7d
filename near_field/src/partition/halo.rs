//! What each rank owns, what it evaluates besides, and what it must receive
//! from the others: the ghost layers and the halo exchange plan.
//!
//! The scheme (owner computes, ghosts evaluated redundantly, reactions
//! returned):
//! - A node belongs to the rank owning the lowest-numbered element that
//!   uses it. In the discrete heap every element owns its four nodes, so
//!   node and element go together; in the outer continuum and the impactor,
//!   where elements share nodes, a node on a cut goes to one side.
//! - A rank evaluates every element it owns, every element that loads one
//!   of its nodes (so each of its nodes' force sums is formed from the same
//!   element forces, in the same order, as on one process) and both
//!   elements of every pair it owns.
//!   The ones it does not own are ghost elements: their state evolves on
//!   this rank exactly as on their owner's, since they see the same node
//!   positions at the same times.
//! - A contact pair belongs to the rank owning its first (lower-numbered)
//!   element and is evaluated there only: found once, owned once. Its
//!   forces on each element's four vertices (a side) are returned to every
//!   other rank that owns a node loaded by that element. A node's contact sum is formed from
//!   the per-pair forces in the per-element pair order, as on one process,
//!   so returned forces sum to the same bits.
//! - Ghost nodes are the nodes of the evaluated elements that the rank does
//!   not own; their owners send their positions and velocities after every
//!   kick and drift. That is the node halo. The returned pair forces are
//!   the pair halo.
//!
//! [`HaloPlan::check`] verifies the invariants the scheme needs (every pair
//! owned exactly once, every load on an owned node available, every input
//! of an evaluation owned or received, send and receive lists matching).

use super::sfc_cuts::Partition;

/// One rank's share and its exchange lists. All lists are sorted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RankPlan {
    /// The rank.
    pub rank: usize,
    /// Elements it owns.
    pub owned_elems: Vec<u32>,
    /// Nodes it owns (kicks and drifts).
    pub owned_nodes: Vec<u32>,
    /// Every element it evaluates: those it owns, those loading an owned
    /// node and both elements of every owned pair.
    pub evaluated: Vec<u32>,
    /// Nodes of evaluated elements owned elsewhere (received).
    pub ghost_nodes: Vec<u32>,
    /// Pairs it owns and evaluates.
    pub owned_pairs: Vec<u32>,
    /// Pairs owned elsewhere whose forces load an owned node (received).
    pub pairs_in: Vec<u32>,
    /// Per peer rank, the ghost nodes it sends here.
    pub recv_nodes: Vec<(u16, Vec<u32>)>,
    /// Per peer rank, the owned nodes sent there.
    pub send_nodes: Vec<(u16, Vec<u32>)>,
    /// Per peer rank, the pair sides whose forces it sends here: entry
    /// `2 p + s` is side `s` of pair `p` (0 for its first element's four
    /// vertices, 1 for its second's), sent where that element loads a node
    /// of this rank.
    pub recv_pairs: Vec<(u16, Vec<u32>)>,
    /// Per peer rank, the owned pairs' sides sent there (entries as in
    /// `recv_pairs`).
    pub send_pairs: Vec<(u16, Vec<u32>)>,
}

/// The plan of every rank, and the owners behind it.
#[derive(Clone, Debug, PartialEq)]
pub struct HaloPlan {
    /// One per rank.
    pub ranks: Vec<RankPlan>,
    /// Owner of each node.
    pub node_owner: Vec<u16>,
    /// Owner of each pair (`u16::MAX` for a pair that is not live).
    pub pair_owner: Vec<u16>,
}

/// Group `(peer, item)` entries by peer, items sorted within each.
fn by_peer(mut v: Vec<(u16, u32)>) -> Vec<(u16, Vec<u32>)> {
    v.sort_unstable();
    v.dedup();
    let mut out: Vec<(u16, Vec<u32>)> = Vec::new();
    for (p, i) in v {
        match out.last_mut() {
            Some((q, items)) if *q == p => items.push(i),
            _ => out.push((p, vec![i])),
        }
    }
    out
}

impl HaloPlan {
    /// The plan for partition `part` of a model with `n_nodes` nodes,
    /// element vertices `elem_nodes` and candidate pairs `pairs` (`a < b`),
    /// of which those with `pair_live` are evaluated.
    pub fn build(
        part: &Partition,
        elem_nodes: &[[u32; 4]],
        n_nodes: usize,
        pairs: &[(u32, u32)],
        pair_live: &[bool],
    ) -> HaloPlan {
        let nr = part.ranks;
        let mut node_owner = vec![u16::MAX; n_nodes];
        for (e, vs) in elem_nodes.iter().enumerate() {
            for &n in vs {
                if node_owner[n as usize] == u16::MAX {
                    node_owner[n as usize] = part.owner[e];
                }
            }
        }
        // A node no element uses is kept by rank 0 (it never moves).
        for o in &mut node_owner {
            if *o == u16::MAX {
                *o = 0;
            }
        }
        let pair_owner: Vec<u16> = pairs
            .iter()
            .zip(pair_live)
            .map(|(&(a, _), &live)| {
                if live {
                    part.owner[a as usize]
                } else {
                    u16::MAX
                }
            })
            .collect();
        // Ranks whose nodes each element loads.
        let loads = |e: usize| -> Vec<u16> {
            let mut r: Vec<u16> = elem_nodes[e]
                .iter()
                .map(|&n| node_owner[n as usize])
                .collect();
            r.sort_unstable();
            r.dedup();
            r
        };
        let mut plans: Vec<RankPlan> = (0..nr)
            .map(|r| RankPlan {
                rank: r,
                ..Default::default()
            })
            .collect();
        for (e, &o) in part.owner.iter().enumerate() {
            plans[o as usize].owned_elems.push(e as u32);
        }
        for (n, &o) in node_owner.iter().enumerate() {
            plans[o as usize].owned_nodes.push(n as u32);
        }
        let mut evaluated: Vec<Vec<u32>> = vec![Vec::new(); nr];
        for e in 0..elem_nodes.len() {
            // Its owner always evaluates it, so that the owner's copy of its
            // state is current (it is the one sent when ranks synchronise),
            // even where other elements have taken all its nodes.
            evaluated[part.owner[e] as usize].push(e as u32);
            for r in loads(e) {
                evaluated[r as usize].push(e as u32);
            }
        }
        let mut pair_recv: Vec<(usize, u16, u32)> = Vec::new(); // (to, from, pair)
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let o = pair_owner[p];
            if o == u16::MAX {
                continue;
            }
            plans[o as usize].owned_pairs.push(p as u32);
            evaluated[o as usize].push(a);
            evaluated[o as usize].push(b);
            // Each side goes to the ranks whose nodes that element loads.
            for (side, e) in [(0u32, a), (1, b)] {
                for r in loads(e as usize) {
                    if r != o {
                        pair_recv.push((r as usize, o, 2 * p as u32 + side));
                    }
                }
            }
        }
        let mut node_recv: Vec<(usize, u16, u32)> = Vec::new();
        for (r, ev) in evaluated.iter_mut().enumerate() {
            ev.sort_unstable();
            ev.dedup();
            let mut ghosts: Vec<u32> = ev
                .iter()
                .flat_map(|&e| elem_nodes[e as usize])
                .filter(|&n| node_owner[n as usize] as usize != r)
                .collect();
            ghosts.sort_unstable();
            ghosts.dedup();
            for &n in &ghosts {
                node_recv.push((r, node_owner[n as usize], n));
            }
            plans[r].ghost_nodes = ghosts;
            plans[r].evaluated = std::mem::take(ev);
        }
        let mut recv_n: Vec<Vec<(u16, u32)>> = vec![Vec::new(); nr];
        let mut send_n: Vec<Vec<(u16, u32)>> = vec![Vec::new(); nr];
        for (to, from, n) in node_recv {
            recv_n[to].push((from, n));
            send_n[from as usize].push((to as u16, n));
        }
        let mut recv_p: Vec<Vec<(u16, u32)>> = vec![Vec::new(); nr];
        let mut send_p: Vec<Vec<(u16, u32)>> = vec![Vec::new(); nr];
        for (to, from, p) in pair_recv {
            recv_p[to].push((from, p));
            send_p[from as usize].push((to as u16, p));
        }
        for r in 0..nr {
            let rp = &mut plans[r];
            rp.recv_nodes = by_peer(std::mem::take(&mut recv_n[r]));
            rp.send_nodes = by_peer(std::mem::take(&mut send_n[r]));
            rp.recv_pairs = by_peer(std::mem::take(&mut recv_p[r]));
            rp.send_pairs = by_peer(std::mem::take(&mut send_p[r]));
            rp.pairs_in = rp
                .recv_pairs
                .iter()
                .flat_map(|(_, v)| v.iter().map(|&side| side / 2))
                .collect();
            rp.pairs_in.sort_unstable();
            rp.pairs_in.dedup();
        }
        HaloPlan {
            ranks: plans,
            node_owner,
            pair_owner,
        }
    }

    /// Check the invariants of the scheme against the single-process lists;
    /// the first violation found, in words.
    pub fn check(
        &self,
        elem_nodes: &[[u32; 4]],
        pairs: &[(u32, u32)],
        pair_live: &[bool],
    ) -> Result<(), String> {
        let nr = self.ranks.len();
        // Every live pair owned exactly once; no other pair owned.
        let mut times = vec![0u32; pairs.len()];
        for rp in &self.ranks {
            for &p in &rp.owned_pairs {
                times[p as usize] += 1;
            }
        }
        for (p, &t) in times.iter().enumerate() {
            let want = pair_live[p] as u32;
            if t != want {
                return Err(format!(
                    "pair {p} ({:?}, live {}) is owned by {t} ranks",
                    pairs[p], pair_live[p]
                ));
            }
        }
        // Every node owned exactly once.
        let mut nodes = vec![0u32; self.node_owner.len()];
        for rp in &self.ranks {
            for &n in &rp.owned_nodes {
                nodes[n as usize] += 1;
            }
        }
        if let Some(n) = nodes.iter().position(|&t| t != 1) {
            return Err(format!("node {n} is owned by {} ranks", nodes[n]));
        }
        // Per element, the ranks that hold the forces of each of its pairs.
        let mut elem_pairs: Vec<Vec<u32>> = vec![Vec::new(); elem_nodes.len()];
        for (p, &(a, b)) in pairs.iter().enumerate() {
            if pair_live[p] {
                elem_pairs[a as usize].push(p as u32);
                elem_pairs[b as usize].push(p as u32);
            }
        }
        for rp in &self.ranks {
            let r = rp.rank;
            let evaluated = |e: u32| rp.evaluated.binary_search(&e).is_ok();
            let has_node = |n: u32| {
                self.node_owner[n as usize] as usize == r
                    || rp.ghost_nodes.binary_search(&n).is_ok()
            };
            let has_pair = |p: u32| {
                rp.owned_pairs.binary_search(&p).is_ok() || rp.pairs_in.binary_search(&p).is_ok()
            };
            for (e, vs) in elem_nodes.iter().enumerate() {
                let loads_owned = vs
                    .iter()
                    .any(|&n| self.node_owner[n as usize] as usize == r);
                if !loads_owned {
                    continue;
                }
                if !evaluated(e as u32) {
                    return Err(format!(
                        "rank {r}: element {e} loads an owned node but is not evaluated"
                    ));
                }
                if let Some(&p) = elem_pairs[e].iter().find(|&&p| !has_pair(p)) {
                    return Err(format!("rank {r}: pair {p} loads an owned node of element {e} but its forces never arrive"));
                }
            }
            for &p in &rp.owned_pairs {
                let (a, b) = pairs[p as usize];
                if !evaluated(a) || !evaluated(b) {
                    return Err(format!(
                        "rank {r}: owns pair {p} without evaluating both its elements"
                    ));
                }
            }
            for &e in &rp.evaluated {
                if let Some(&n) = elem_nodes[e as usize].iter().find(|&&n| !has_node(n)) {
                    return Err(format!(
                        "rank {r}: evaluates element {e} but never receives node {n}"
                    ));
                }
            }
            for (peer, list) in &rp.recv_nodes {
                let sent = self.ranks[*peer as usize]
                    .send_nodes
                    .iter()
                    .find(|(to, _)| *to as usize == r)
                    .map(|(_, l)| l);
                if sent != Some(list) {
                    return Err(format!(
                        "rank {r}: receives nodes from {peer} that it does not send"
                    ));
                }
            }
            for (peer, list) in &rp.recv_pairs {
                let sent = self.ranks[*peer as usize]
                    .send_pairs
                    .iter()
                    .find(|(to, _)| *to as usize == r)
                    .map(|(_, l)| l);
                if sent != Some(list) {
                    return Err(format!(
                        "rank {r}: receives pair forces from {peer} that it does not send"
                    ));
                }
            }
            if rp
                .recv_nodes
                .iter()
                .any(|(p, _)| *p as usize >= nr || *p as usize == r)
            {
                return Err(format!("rank {r}: a node peer out of range or itself"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::sfc_cuts::contiguous_cuts;
    use super::*;

    /// A row of `n` discrete tets (each its own four nodes), neighbours in
    /// contact, and a shared-node tail of `k` elements (a continuum strip).
    fn row(n: usize, k: usize) -> (Vec<[u32; 4]>, usize, Vec<(u32, u32)>) {
        let mut elems = Vec::new();
        for e in 0..n as u32 {
            elems.push([4 * e, 4 * e + 1, 4 * e + 2, 4 * e + 3]);
        }
        let base = 4 * n as u32;
        for j in 0..k as u32 {
            elems.push([base + j, base + j + 1, base + j + 2, base + j + 3]);
        }
        let n_nodes = base as usize + if k > 0 { k + 3 } else { 0 };
        let pairs: Vec<(u32, u32)> = (0..(n + k.min(1)) as u32 - 1).map(|e| (e, e + 1)).collect();
        (elems, n_nodes, pairs)
    }

    #[test]
    fn a_row_cut_in_two_shares_one_pair_and_its_halo() {
        let (elems, nn, pairs) = row(8, 0);
        let live = vec![true; pairs.len()];
        let part = contiguous_cuts(&[1.0; 8], 2, 1, &[]).unwrap();
        let plan = HaloPlan::build(&part, &elems, nn, &pairs, &live);
        plan.check(&elems, &pairs, &live).unwrap();
        // Pair (3, 4) crosses the cut: owned by rank 0 (element 3's), which
        // evaluates element 4 as a ghost and receives its four nodes.
        assert_eq!(plan.pair_owner[3], 0);
        assert_eq!(plan.ranks[0].ghost_nodes, vec![16, 17, 18, 19]);
        assert_eq!(plan.ranks[1].ghost_nodes, Vec::<u32>::new());
        assert_eq!(plan.ranks[1].pairs_in, vec![3]);
        // Its second side (element 4's vertices) goes back: entry 2 * 3 + 1.
        assert_eq!(plan.ranks[0].send_pairs, vec![(1, vec![7])]);
    }

    #[test]
    fn shared_nodes_on_a_cut_make_a_ring_of_ghost_elements() {
        let (elems, nn, pairs) = row(4, 6);
        let live = vec![true; pairs.len()];
        let part = contiguous_cuts(&[1.0; 10], 2, 1, &[]).unwrap();
        assert_eq!(part.ranges, vec![0..5, 5..10]);
        let plan = HaloPlan::build(&part, &elems, nn, &pairs, &live);
        plan.check(&elems, &pairs, &live).unwrap();
        // Element 4 (first of the strip) owns nodes 16-19; elements 5, 6, 7
        // share nodes 17-19 with it, so rank 0 evaluates them too.
        assert!(plan.ranks[0].evaluated.ends_with(&[4, 5, 6, 7]));
    }

    #[test]
    fn the_check_finds_a_pair_owned_twice() {
        let (elems, nn, pairs) = row(6, 0);
        let live = vec![true; pairs.len()];
        let part = contiguous_cuts(&[1.0; 6], 3, 1, &[]).unwrap();
        let mut plan = HaloPlan::build(&part, &elems, nn, &pairs, &live);
        plan.check(&elems, &pairs, &live).unwrap();
        plan.ranks[2].owned_pairs.insert(0, 1);
        assert!(plan
            .check(&elems, &pairs, &live)
            .unwrap_err()
            .contains("pair 1"));
    }
}
