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
//! What it replaced, and why (measured in `tests/verify_prestress_stepping.rs`:
//! the gravity study's base on a 20 cm sector, preloaded, 8 and 14 levels,
//! |a - a(0)| before range / 1000 m/s, when no wave can have arrived):
//! - The forward half of a pair's impulse was the pair's half step on both
//!   sides. On a node slower than the pair it covered `(dt_pair - dt_L)/2`
//!   less than the node's element force, so a node under a contact force
//!   `F` took a spurious velocity `F (dt_L - dt_pair) / (2 m)` whenever a
//!   level interface formed or moved past it: with the bead at rest, 9.9
//!   m/s^2 at 10 cm and 17 at 15 cm (the global step: 1.5e-3 and 3.5e-4).
//! - A slower node was also moved, between its kicks and at them, by its
//!   response to each impulse from the time it was given (a position
//!   correction `sum J_i (t - t_i) / m`, as an asynchronous variational
//!   integrator would), while its element's force acted at its kicks only.
//!   Under a prestress the two are balanced in total but not in timing, so
//!   the node drifted by `F dt_pair^2 / (4 m)` per interval, and the element
//!   stage saw positions one correction behind the contact's (a force bias
//!   of order `(omega dt)^2 / 4` of the prestress). With the correction and
//!   the old forward halves: 8.8 m/s^2 at 15 cm; with the new halves and
//!   the correction: 16; with neither, as now, 4.5e-4 (global 3.5e-4), and
//!   the same with 14 levels; with the bead launched, 1.1e-3 at 15 cm
//!   (global 6.5e-4) where the record's peak is 250 m/s^2.
//!
//! Without the correction the quick example (no gravity) stays as close
//! to the global step as with it: V15 0.39 %, V21 0.32 %, V30 0.11 %
//! relative L2 (0.2-0.8 % before), H10 3.5 % (4.0 % before).
//!
//! Where it falls short: at the level interfaces a slower node answers a
//! faster partner's push only at its own kick. On the 20 cm preloaded
//! sector of `tests/verify_prestress_stepping.rs` with the bead launched,
//! the peak |a| at 15 cm is 246 m/s^2 against the global step's 125 (the
//! velocities of the quick example agree to 0.4 % there, above). Tried and
//! not kept, each measured on that test and on the quick example against
//! the global step: (a) nodes kicking at their fastest live pair's rate with
//! their element's force held, and pairs at the finest level of their nodes
//! (static-exact, but unstable next to the bead at rest: 7e4 m/s^2 at 5 cm
//! after 0.2 ms); (b) the correction above applied to the faster partners'
//! impulses less their mean over the node's previous interval (V15 0.28 %
//! against the global step on the quick example, but that mean is wrong
//! for the first interval of every pair that turns faster, and the heap at
//! rest records 7.8 m/s^2 at 15 cm); (c) the same less the faster pairs'
//! force at the node's kick (a sample of a stiff contact's oscillation,
//! which aliases: V15 12 %). A scheme both exact at rest and answering at
//! once needs the node's own forces to act on the same sub-steps as the
//! faster impulses; (a) is that, and its instability is not understood.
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
