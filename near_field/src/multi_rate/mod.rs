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
//! node's stored position is the one at its next due time).
//!
//! A slower node seen by a faster partner is read on its straight path at the
//! evaluation time, plus its response to the impulses it has gathered since
//! its last kick: `x + (t - t_next) v + (J (t - t_c) - M) / m` with `M =
//! sum f w (t_e - t_c)` the impulses' moment about the cycle start `t_c`,
//! and with velocity `v + J / m` (both projected on its rollers). At its kick
//! the node is moved by the same correction, so its trajectory is what it
//! would have been had it stepped with its partners; the element stage takes
//! its strain increment from each node's displacement since the element's
//! last evaluation (which includes that correction), not from the half-step
//! velocity.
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
//!
//! Measured on the quick example (2.5 ms, 5,086 elements, no gravity):
//! 1.1e6 element updates against 2.4e7 for the global step; vertical
//! velocity within 0.2-0.8 % relative L2 of the global step from 15 cm out,
//! 3.6 % at 10 cm and 11 % at 5 cm (inside the crushed zone, where a 10 %
//! smaller global step changes the trace by 6 %); max energy error 5.2e-3
//! against 4.5e-3. On the default (gravity on, 5 ms): 1-2 % in the main
//! pulse, 3-10 % over the late coda, which the global step does not
//! reproduce at 1 % either (safety 0.45 against 0.5: 2-10 %).
//!
//! Where it falls short (measured later on the quick example over 1.6 ms,
//! no erosion in that window): at H10 (10 cm out, 3 cm deep) local differs
//! from global by 4.0 % where halving the global step moves the trace by
//! 0.6 %. The difference is ripples of about 20 kHz and a few per cent of
//! the signal from 1.3 ms on, which the global step does not show, and it
//! grows with the number of levels: 0.47 % with `max_level` = 1, 1.95 % with
//! 2, 3.7 % with 4, 4.0 % with 8. So it comes from the level interfaces,
//! and it shrinks with the step: at safety 0.25 local differs from global
//! (also at 0.25) by 2.4 % at H10, against 4.0 % at 0.5. Not mended. One
//! candidate was ruled out: a slower element read between its evaluations
//! keeps its stored shape while its nodes are read along their paths;
//! taking its shape from the nodes as read left H10 at 4.0 %. At V05 and
//! V10, inside the crushed zone, local against global (10.9 %, 2.4 %) is of
//! the size the step itself makes (8.7 %, 5.8 %).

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
