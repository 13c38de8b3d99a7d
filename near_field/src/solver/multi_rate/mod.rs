//! Multi-rate local time stepping (`time.stepping = "local"`, the default).
//!
//! Elements are grouped in power-of-two levels by their stable step: level
//! `L` steps with `dt_L = 2^L dt0`, `dt0 = safety * min_e dt_e`, and an
//! element goes to the highest level with `dt_L <= safety * dt_e`, at most
//! `time.max_level`. A cycle is `2^top` substeps of `dt0`; at substep `k`
//! the levels `L <= trailing_zeros(k)` are due. Cycles end on the sample
//! times of the sensors and coupling surfaces (a cycle is shortened, and
//! `dt0` shrunk by less than 2, to land on the next one), because observers
//! only ever see synchronised states.
//!
//! Why this is sound in the discrete (FDEM) target: every tet owns its four
//! nodes, so an element and its nodes form one unit on one level; the only
//! coupling between units is contact. A contact pair is evaluated at the
//! rate of its faster element (`min` of the two levels). Each evaluation
//! adds the impulse `f w` to an accumulator of every node of both elements,
//! with `w = (dt_before + dt_after) / 2` the pair's own central-difference
//! weight; a node applies what it has gathered at its own next kick. Pair
//! forces are equal and opposite and every impulse is applied exactly once,
//! so linear momentum is conserved exactly whatever the levels
//! (`tests/verify_local_stepping.rs`: 1.5e-13). Element forces act on the
//! element's own nodes at the element's own rate (the usual variable-step
//! central difference). The rigid impactor and all elastic-impactor
//! elements share one level (they share nodes).
//!
//! Kick and drift of a node: `v += ((dt_prev + dt_L)/2 * (f_elem + m g +
//! f_dash) + J) / m`, rollers, then `x += dt_L v` at once ("eager" drift: a
//! node's stored position is the one at its next due time). `J` is the
//! contact impulse gathered since the last kick, with its forward halves
//! carried over the node's own half step (below).
//!
//! A slower node seen by a faster partner is read on its straight path at
//! the evaluation time, `x + (t - t_next) v`. Every force on a node, the
//! impulses from faster partners included, acts at the node's own kicks.
//!
//! A body at rest under a static prestress stays at rest, whatever the
//! levels. Each force on a node is integrated over the node's own dual
//! interval `[t - dt_prev/2, t + dt_L/2]`: the element's and gravity's by
//! the weight above, a pair's by its own evaluations (each weighted by half
//! the pair's interval before and after it), with the forward half of an
//! evaluation at the node's kick time taken as the node's half step
//! `dt_L/2` instead of the pair's (`MultiRate::impulse_adj`; the difference
//! is taken back at the node's next kick, where the pair's own evaluations
//! have covered that time). A balanced node then gets zero net impulse at
//! every kick. Momentum stays exact: each side of a pair gets the same
//! impulses in the end, and `sum m v + MultiRate::momentum_offset` is
//! conserved to round-off (`tests/verify_local_stepping.rs`).
//!
//! Known limits (measured in `docs/local_stepping.md`, with what earlier
//! versions did and why they were replaced): at a level interface a slower
//! node answers a faster pair's impulse only at its own kick. On the quick
//! example that leaves the shallow sensor H10 3.3 % (relative L2) from the
//! converged trace where the global step is 0.6 % from it. It is the
//! level steps' own error on the Coulomb stick springs (without friction
//! the elastic heap agrees to 0.7 %; level steps a quarter of the size
//! bring H10 to 0.95 %), which levels that never climb also avoid, at
//! 26-70 % more element updates (`time.levels_never_climb = true`, off by
//! default; measurements in `docs/local_stepping.md`). The axis
//! sensors from 15 cm are as close as the global step's own step error
//! there. The delay is the price of exactness at rest: of the three
//! orderings of a node's forces tried (both on the node's clock, as here;
//! each on its own clock; the element's held over the faster sub-steps),
//! only this one is both symplectic for the node's own mode and exact under
//! a static prestress (the analysis is in `docs/local_stepping.md`).
//!
//! Levels are graded: across every candidate contact pair and every pair of
//! elements sharing a vertex in the initial heap, levels differ by one at
//! most, so an element is never hit by a much faster partner (the impactor)
//! for many of its own steps before it can answer. Without grading the bead
//! penetrated the first layers far deeper than with the global step and the
//! vertical traces were 8-10 % off; with grading over touching pairs only,
//! 3-4 %; over candidate pairs, below 1 % from 15 cm out. This makes the
//! result depend on the broad phase's candidate list (deterministic, and the
//! same for any thread count).
//!
//! Levels are rebuilt at the end of every cycle from the stable steps then.
//! If an element's stable step shrinks within a cycle (crushing, a stiffer
//! contact) so that its level's step exceeds `LEVEL_SLACK * safety * dt_e`
//! (never more than `HARD_LIMIT * dt_e`), the element is demoted at once, at
//! its own evaluation time, which is due on every finer level too: its nodes
//! kick there with the new step, its pairs follow. If it needs a step below
//! `dt0`, the base step is halved (every level one up: each item keeps its
//! step and its place on the time grid). Nothing is ever cut short or
//! stepped back: an earlier version that truncated the nodes' drifts at a
//! cycle cut applied the wrong half-kick and lost 4 % of the energy.
//!
//! Eroded elements take their level from their stable step like any other:
//! with `target.eroded_nodes = "contact"` that is their nodes' (contact
//! springs of the last modulus, the bead's stiffer ones included, and a
//! kinematic limit of half the initial altitude per step at the fastest
//! node's speed; `element_stage`), infinite when the nodes fly free. They
//! used to be held at the base step: on the full-resolution case that made
//! 302 million of the 784 million pair evaluations (level 0; 12 million
//! now, and 505 s of loop wall where that run took 966 s beside other
//! work), for a maximum energy error of 7.8e-3 against 1.02e-2 now; on a
//! small eroding case either is as close to the global step as
//! the other (`examples/full_resolution/README.md`). `time.eroded_base_step
//! = true` holds them at the base step as before.
//!
//! Energies: the ledger is complete at the end of each cycle (the state the
//! run driver observes, like the global step's integer step): element and
//! contact work are counted at each evaluation with its own interval,
//! gravity work at each drift, dashpot and contact work at each kick.
//!
//! Only the discrete target is supported: in the continuum target nodes are
//! shared between elements of different levels and an element slower than
//! its nodes would need its force spread over their several kicks; the
//! config refuses the combination.

mod cycle;
mod lagged_nodes;
mod level_lists;
mod state;

pub use cycle::step_cycle;
pub use level_lists::LevelLists;
pub use state::{
    level_counts, MultiRate, MultiRateStats, GRADE_CANDIDATES, GRADE_CONTACT, HARD_LIMIT,
    LEVEL_SLACK, MAX_LEVELS, PROMOTE_MARGIN,
};
