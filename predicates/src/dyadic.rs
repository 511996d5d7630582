//! Every finite `f64` is a dyadic rational `±m 2^e`: the exact stage works on integers over a common exponent.
//!
//! Putting all coordinates of one predicate call over the smallest exponent among them (and the weights over twice
//! that exponent, since a weight has the units of a squared length) turns the determinant into an integer
//! polynomial with the same sign: every column is scaled by a positive power of two. This cannot underflow or
//! overflow, unlike floating-point expansions at magnitudes such as 1e-300 or 1e+300.

use num_bigint::BigInt;

/// `(-1)^negative * mantissa * 2^exponent`, with an odd mantissa (or a zero mantissa for the value 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dyadic {
    pub mantissa: u64,
    pub exponent: i32,
    pub negative: bool,
}

impl Dyadic {
    /// The exact dyadic value of a finite `f64`. Non-finite input gives a meaningless (but finite) value.
    #[inline]
    pub(crate) fn of(x: f64) -> Dyadic {
        let bits = x.to_bits();
        let negative = bits >> 63 == 1;
        let biased = ((bits >> 52) & 0x7ff) as i32;
        let fraction = bits & ((1u64 << 52) - 1);
        let (mantissa, exponent) =
            if biased == 0 { (fraction, -1074) } else { (fraction | (1u64 << 52), biased - 1075) };
        if mantissa == 0 {
            return Dyadic { mantissa: 0, exponent: 0, negative: false };
        }
        let tz = mantissa.trailing_zeros();
        Dyadic { mantissa: mantissa >> tz, exponent: exponent + tz as i32, negative }
    }

    /// `true` for the value 0.
    #[inline]
    pub(crate) fn is_zero(&self) -> bool {
        self.mantissa == 0
    }

    /// Number of bits of the integer `|self| / 2^scale` (which must be an integer: `scale <= exponent`).
    #[inline]
    pub(crate) fn width_over(&self, scale: i32) -> u32 {
        if self.is_zero() {
            0
        } else {
            (64 - self.mantissa.leading_zeros()) + (self.exponent - scale) as u32
        }
    }

    /// The integer `self / 2^scale` as a big integer.
    pub(crate) fn to_bigint_over(self, scale: i32) -> BigInt {
        if self.is_zero() {
            return BigInt::from(0);
        }
        let magnitude = BigInt::from(self.mantissa) << (self.exponent - scale) as usize;
        if self.negative {
            -magnitude
        } else {
            magnitude
        }
    }
}

/// The common scale of one predicate call: the smallest exponent of the coordinates, lowered where needed so that
/// every weight is an integer multiple of `2^(2 scale)`. Zero values impose nothing.
#[inline]
pub(crate) fn common_scale(coordinates: &[Dyadic], weights: &[Dyadic]) -> i32 {
    let mut scale = i32::MAX;
    for c in coordinates.iter().filter(|c| !c.is_zero()) {
        scale = scale.min(c.exponent);
    }
    for w in weights.iter().filter(|w| !w.is_zero()) {
        // floor(e / 2): a weight w = m 2^e is an integer multiple of 2^(2 scale) iff 2 scale <= e.
        scale = scale.min(w.exponent >> 1);
    }
    if scale == i32::MAX {
        0
    } else {
        scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decomposition_is_exact() {
        for &x in &[1.0, -0.75, 3.0e-310, f64::MIN_POSITIVE, 5e-324, f64::MAX, -1e300, 0.1, 0.0, -0.0] {
            let d = Dyadic::of(x);
            if x == 0.0 {
                assert!(d.is_zero());
                continue;
            }
            assert_eq!(d.mantissa % 2, 1);
            let back = (d.mantissa as f64) * 2f64.powi(d.exponent.max(-1022)) * 2f64.powi((d.exponent + 1022).min(0));
            let back = if d.negative { -back } else { back };
            assert_eq!(back, x, "{x:e}");
        }
    }

    #[test]
    fn weights_are_scaled_by_twice_the_scale() {
        let c = [Dyadic::of(0.5), Dyadic::of(3.0)];
        let w = [Dyadic::of(0.125)]; // 2^-3, so the scale must be <= floor(-3/2) = -2
        assert_eq!(common_scale(&c, &w), -2);
        assert_eq!(common_scale(&c, &[]), -1);
        assert_eq!(common_scale(&[], &[]), 0);
    }
}
