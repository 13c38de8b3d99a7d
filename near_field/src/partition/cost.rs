//! What each element costs the rank that owns it, per cycle of the local
//! time stepping: its own evaluations and those of the contact pairs it
//! owns (a pair is owned with its first element, see [`super::halo`]).
//!
//! An item of level `L` is evaluated `2^(top - L)` times in a cycle of
//! `2^top` base steps; under the global step every level is 0 and `top` is
//! 0, so each element costs one evaluation and each pair one. The relative
//! price of a pair evaluation against an element evaluation depends on the
//! contact law and the machine, so it is an input ([`StepCosts`]), measured
//! by the caller where it matters (`cosim bench mpi` times both stages on
//! the model it partitions).

/// Relative wall time of one evaluation, any unit (only ratios matter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepCosts {
    /// One element evaluation (stress update and nodal forces).
    pub element: f64,
    /// One contact pair evaluation (its face points against the other element).
    pub pair: f64,
}

impl StepCosts {
    /// The prices measured on this project's models (`cosim bench mpi`, 2
    /// cores): a contact pair evaluation costs 4.2 element evaluations on
    /// the quick example (246 against 58 ns) and 5.5 on the full-resolution
    /// case (519 against 94 ns); 4 is used where a partition must not
    /// depend on a timing (every rank must cut alike).
    pub fn measured_default() -> StepCosts {
        StepCosts {
            element: 1.0,
            pair: 4.0,
        }
    }

    /// Elements only: a pair costs nothing. For a partition of the element
    /// work alone, or a model without contact.
    pub fn elements_only() -> StepCosts {
        StepCosts {
            element: 1.0,
            pair: 0.0,
        }
    }
}

/// Evaluations per cycle of an item of level `level` in a cycle of `2^top`
/// base steps (1 under the global step).
#[inline]
pub fn evaluations_per_cycle(level: u8, top: usize) -> f64 {
    let l = (level as usize).min(top);
    (1u64 << (top - l)) as f64
}

/// Cost of each element per cycle: its own evaluations, plus those of every
/// pair whose first element it is. `pair_level` and `pair_live` are indexed
/// like `pairs`; pairs that are not live cost nothing.
pub fn element_costs(
    elem_level: &[u8],
    top: usize,
    pairs: &[(u32, u32)],
    pair_level: &[u8],
    pair_live: &[bool],
    costs: StepCosts,
) -> Vec<f64> {
    let mut c: Vec<f64> = elem_level
        .iter()
        .map(|&l| costs.element * evaluations_per_cycle(l, top))
        .collect();
    for (p, &(a, _)) in pairs.iter().enumerate() {
        if pair_live[p] {
            c[a as usize] += costs.pair * evaluations_per_cycle(pair_level[p], top);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_element_two_levels_down_costs_four_times_as_much() {
        let c = element_costs(&[0, 2], 2, &[], &[], &[], StepCosts::elements_only());
        assert_eq!(c, vec![4.0, 1.0]);
    }

    #[test]
    fn a_live_pair_is_charged_to_its_first_element_at_its_rate() {
        let costs = StepCosts {
            element: 1.0,
            pair: 0.5,
        };
        let c = element_costs(
            &[1, 1, 0],
            1,
            &[(0, 2), (1, 2)],
            &[0, 1],
            &[true, false],
            costs,
        );
        // Element 0: one evaluation + the pair at level 0 (2 a cycle x 0.5).
        assert_eq!(c, vec![2.0, 1.0, 2.0]);
    }
}
