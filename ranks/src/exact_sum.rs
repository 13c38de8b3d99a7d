//! An exact sum of `f64` values, rounded once: the same result whatever the
//! order or grouping of the additions, so that a sum formed by any number of
//! ranks or threads, each over its share, is the single process's bit for
//! bit.
//!
//! The sum is held as non-overlapping partials (Shewchuk 1997, "Adaptive
//! precision floating-point arithmetic and fast robust geometric
//! predicates"; the algorithm of Python's `math.fsum`): adding a value runs
//! an error-free two-sum against each partial, so the partials always add up
//! to the exact sum of everything added. [`ExactSum::value`] rounds that
//! exact sum to the nearest `f64` (ties to even). Non-finite values are
//! summed aside and make the result non-finite, as a plain sum would.

/// The exact sum of the values added so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExactSum {
    /// Non-overlapping partials, increasing in magnitude.
    partials: Vec<f64>,
    /// The sum of the non-finite values added (0 when none).
    special: f64,
}

impl ExactSum {
    /// An empty sum.
    pub fn new() -> ExactSum {
        ExactSum::default()
    }

    /// Add `x` exactly.
    #[inline]
    pub fn add(&mut self, mut x: f64) {
        if !x.is_finite() {
            self.special += x;
            return;
        }
        let mut i = 0;
        for j in 0..self.partials.len() {
            let mut y = self.partials[j];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                self.partials[i] = lo;
                i += 1;
            }
            x = hi;
        }
        self.partials.truncate(i);
        self.partials.push(x);
    }

    /// Add everything `other` holds, exactly.
    pub fn merge(&mut self, other: &ExactSum) {
        for &p in &other.partials {
            self.add(p);
        }
        self.special += other.special;
    }

    /// The partials and the non-finite part, for sending to another rank
    /// ([`ExactSum::from_parts`] rebuilds it).
    pub fn to_parts(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.partials.len() + 1);
        v.push(self.special);
        v.extend_from_slice(&self.partials);
        v
    }

    /// The sum whose [`ExactSum::to_parts`] these are.
    pub fn from_parts(parts: &[f64]) -> ExactSum {
        let mut s = ExactSum::new();
        if let Some((&special, rest)) = parts.split_first() {
            for &p in rest {
                s.add(p);
            }
            s.special = special;
        }
        s
    }

    /// The exact sum rounded to the nearest `f64`, ties to even.
    pub fn value(&self) -> f64 {
        if self.special != 0.0 || self.special.is_nan() {
            return self.special + self.partials.iter().sum::<f64>();
        }
        let p = &self.partials;
        let mut n = p.len();
        if n == 0 {
            return 0.0;
        }
        n -= 1;
        let mut hi = p[n];
        let mut lo = 0.0;
        while n > 0 {
            let x = hi;
            n -= 1;
            let y = p[n];
            hi = x + y;
            let yr = hi - x;
            lo = y - yr;
            if lo != 0.0 {
                break;
            }
        }
        // Half-way cases: the rest of the partials decide the direction.
        if n > 0 && ((lo < 0.0 && p[n - 1] < 0.0) || (lo > 0.0 && p[n - 1] > 0.0)) {
            let y = lo * 2.0;
            let x = hi + y;
            let yr = x - hi;
            if y == yr {
                hi = x;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(v: &[f64]) -> f64 {
        let mut s = ExactSum::new();
        for &x in v {
            s.add(x);
        }
        s.value()
    }

    #[test]
    fn cancellation_that_a_plain_sum_loses_is_kept() {
        // 1e100 + 1 - 1e100 = 1 exactly; a plain sum gives 0.
        assert_eq!(sum(&[1e100, 1.0, -1e100]), 1.0);
        assert_eq!(sum(&[0.1; 10]), 1.0); // the plain sum gives 0.9999999999999999
        assert_eq!(sum(&[]), 0.0);
    }

    #[test]
    fn the_result_is_the_same_in_any_order_and_grouping() {
        // A spread of magnitudes and signs, deterministic.
        let mut v = Vec::new();
        let mut x = 0.123_456_789_f64;
        for i in 0..2000 {
            x = (x * 3.987_654_321).fract();
            let mag = 10f64.powi((i % 23) - 11);
            v.push(if i % 3 == 0 { -x * mag } else { x * mag });
        }
        let forward = sum(&v);
        let mut rev = v.clone();
        rev.reverse();
        assert_eq!(forward.to_bits(), sum(&rev).to_bits());
        // Split in uneven shares, summed apart, merged through their parts.
        for cuts in [[1usize, 700, 1999], [13, 14, 1500]] {
            let mut total = ExactSum::new();
            let mut start = 0;
            for &c in cuts.iter().chain(std::iter::once(&v.len())) {
                let mut part = ExactSum::new();
                for &x in &v[start..c] {
                    part.add(x);
                }
                total.merge(&ExactSum::from_parts(&part.to_parts()));
                start = c;
            }
            assert_eq!(total.value().to_bits(), forward.to_bits(), "{cuts:?}");
        }
    }

    #[test]
    fn ties_round_to_even() {
        // 1 + 2^-53 is half-way between 1 and the next f64: ties to even (1);
        // with a further 2^-106 it is past half-way: rounds up.
        let h = 2f64.powi(-53);
        assert_eq!(sum(&[1.0, h]), 1.0);
        assert_eq!(sum(&[1.0, h, h * h]), 1.0 + 2.0 * h);
    }

    #[test]
    fn a_non_finite_value_makes_the_sum_non_finite() {
        assert!(sum(&[1.0, f64::NAN, 2.0]).is_nan());
        assert_eq!(sum(&[1.0, f64::INFINITY]), f64::INFINITY);
    }
}
