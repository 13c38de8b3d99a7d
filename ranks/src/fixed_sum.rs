//! A sum of `f64` values that comes out the same whatever the order or
//! grouping of the additions, so that a sum formed by any number of ranks or
//! threads, each over its share, is the single process's bit for bit.
//!
//! How: each value is turned into a fixed-point integer of [`FRACTION_BITS`]
//! fractional bits (rounded toward zero, a property of the value alone) and
//! the integers are added in an `i128`, whose addition is exact and
//! associative. [`FixedSum::value`] converts the integer back once. So the
//! result is the exact sum of the values each cut to a multiple of
//! `2^-100` (7.9e-31; the energies summed with it are of 1e-12 J and
//! more), for sums whose magnitude stays below `2^27` (1.3e8; beyond it the
//! sum is reported as infinite, never wrapped). Non-finite values are summed
//! aside and make the result non-finite, as a plain sum would.
//!
//! Why not a correctly rounded sum (Shewchuk's partials, Python's
//! `math.fsum`): it was tried first, and its adds (a loop over a growing
//! list of partials, on the heap) made the main job's time loop 26 % slower
//! (223.5 s against 176.7 s for the same run); these adds are a few integer
//! operations on the value's bits and an integer add (193.9 s against 188.5
//! s for the plain chunked sums, back to back).

/// Fractional bits of the fixed-point representation.
pub const FRACTION_BITS: i32 = 100;

/// A sum independent of the order of its terms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FixedSum {
    /// The sum in units of `2^-FRACTION_BITS`.
    acc: i128,
    /// Set when the sum left the range (reported as infinite).
    overflow: bool,
    /// The sum of the non-finite values added (0 when none).
    special: f64,
}

const SCALE: f64 = (1u128 << FRACTION_BITS) as f64;

/// `x * 2^FRACTION_BITS` rounded toward zero, as an integer (what
/// `(x * SCALE) as i128` gives, without the library call it compiles to);
/// `None` beyond the range of the sum. `x` is finite.
#[inline]
fn to_fixed(x: f64) -> Option<i128> {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    if exp == 0 {
        // Zero, or subnormal: far below the resolution.
        return Some(0);
    }
    let man = ((bits & ((1u64 << 52) - 1)) | (1u64 << 52)) as i128;
    // x = man * 2^(exp - 1075); times 2^FRACTION_BITS.
    let shift = exp - 1075 + FRACTION_BITS;
    let mag = if shift >= 0 {
        if shift > 126 - 53 {
            return None;
        }
        man << shift
    } else if shift <= -64 {
        0
    } else {
        man >> (-shift)
    };
    Some(if (bits >> 63) != 0 { -mag } else { mag })
}

impl FixedSum {
    /// An empty sum.
    pub fn new() -> FixedSum {
        FixedSum::default()
    }

    /// Add `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.special += x;
            return;
        }
        match to_fixed(x).and_then(|q| self.acc.checked_add(q)) {
            Some(a) => self.acc = a,
            None => {
                self.overflow = true;
                self.special += if x > 0.0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                };
            }
        }
    }

    /// Add everything `other` holds.
    #[inline]
    pub fn merge(&mut self, other: &FixedSum) {
        match self.acc.checked_add(other.acc) {
            Some(a) => self.acc = a,
            None => {
                self.overflow = true;
                self.special += if other.acc > 0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                };
            }
        }
        self.overflow |= other.overflow;
        self.special += other.special;
    }

    /// The sum as three `f64` (for sending to another rank;
    /// [`FixedSum::from_parts`] rebuilds it exactly): the integer's high and
    /// low 64 bits, and the non-finite part.
    pub fn to_parts(&self) -> Vec<f64> {
        let bits = self.acc as u128;
        vec![
            f64::from_bits((bits >> 64) as u64),
            f64::from_bits(bits as u64),
            if self.overflow && self.special == 0.0 {
                f64::INFINITY
            } else {
                self.special
            },
        ]
    }

    /// The sum whose [`FixedSum::to_parts`] these are.
    pub fn from_parts(parts: &[f64]) -> FixedSum {
        let hi = parts[0].to_bits() as u128;
        let lo = parts[1].to_bits() as u128;
        FixedSum {
            acc: ((hi << 64) | lo) as i128,
            overflow: parts[2] != 0.0,
            special: parts[2],
        }
    }

    /// The sum, rounded once to the nearest `f64`.
    pub fn value(&self) -> f64 {
        if self.special != 0.0 || self.special.is_nan() {
            return self.special;
        }
        self.acc as f64 / SCALE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(v: &[f64]) -> f64 {
        let mut s = FixedSum::new();
        for &x in v {
            s.add(x);
        }
        s.value()
    }

    #[test]
    fn the_conversion_is_the_language_cast() {
        let mut x = 0.377_f64;
        for i in 0..20000 {
            x = (x * 3.987_654_321).fract();
            let v = x * 10f64.powi((i % 47) - 40) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let cast = (v * SCALE) as i128;
            assert_eq!(to_fixed(v), Some(cast), "{v:e}");
        }
        assert_eq!(to_fixed(0.0), Some(0));
        assert_eq!(to_fixed(-0.0), Some(0));
        assert_eq!(to_fixed(f64::MIN_POSITIVE / 4.0), Some(0));
        assert_eq!(to_fixed(1e30), None);
    }

    #[test]
    fn sums_that_a_plain_sum_rounds_come_out_exact() {
        assert_eq!(sum(&[0.1; 10]), 1.0); // the plain sum gives 0.9999999999999999
        assert_eq!(sum(&[1e7, 1e-9, -1e7]), 1e-9);
        assert_eq!(sum(&[]), 0.0);
    }

    #[test]
    fn the_result_is_the_same_in_any_order_and_grouping() {
        // A spread of magnitudes and signs, deterministic.
        let mut v = Vec::new();
        let mut x = 0.123_456_789_f64;
        for i in 0..2000 {
            x = (x * 3.987_654_321).fract();
            let mag = 10f64.powi((i % 19) - 12);
            v.push(if i % 3 == 0 { -x * mag } else { x * mag });
        }
        let forward = sum(&v);
        let mut rev = v.clone();
        rev.reverse();
        assert_eq!(forward.to_bits(), sum(&rev).to_bits());
        // Split in uneven shares, summed apart, merged through their parts.
        for cuts in [[1usize, 700, 1999], [13, 14, 1500]] {
            let mut total = FixedSum::new();
            let mut start = 0;
            for &c in cuts.iter().chain(std::iter::once(&v.len())) {
                let mut part = FixedSum::new();
                for &x in &v[start..c] {
                    part.add(x);
                }
                total.merge(&FixedSum::from_parts(&part.to_parts()));
                start = c;
            }
            assert_eq!(total.value().to_bits(), forward.to_bits(), "{cuts:?}");
        }
        // And it is the plain sum to within the plain sum's own rounding.
        let plain: f64 = v.iter().sum();
        assert!((forward - plain).abs() <= 1e-15 * v.iter().map(|x| x.abs()).sum::<f64>());
    }

    #[test]
    fn out_of_range_and_non_finite_values_are_reported_not_wrapped() {
        assert_eq!(sum(&[1e30, 1.0]), f64::INFINITY);
        assert_eq!(sum(&[1e20, 1e20, 1e20]), f64::INFINITY);
        assert!(sum(&[1.0, f64::NAN, 2.0]).is_nan());
        assert_eq!(sum(&[1.0, f64::INFINITY]), f64::INFINITY);
        let mut a = FixedSum::new();
        a.add(1e8);
        let mut b = a;
        for _ in 0..3 {
            b.merge(&b.clone());
        }
        assert_eq!(b.value(), f64::INFINITY);
    }
}
