//! Double-word ("double-double") arithmetic: the second filter stage's ring.
//!
//! A value is the unevaluated sum `hi + lo` of two `f64`. Sums use Joldes, Muller and Popescu's
//! `AccurateDWPlusDW` (relative error at most `3u^2 / (1 - 4u)`), products their `DWTimesDW1` (at most `7u^2`),
//! with Dekker's exact product (Veltkamp splitting) so that no FMA instruction is needed (J.-M. Muller et al.,
//! "Tight and rigorous error bounds for basic building blocks of double-word arithmetic", ACM TOMS 44(2), 2017).
//! The error model of `filter_bound.rs` charges each operation more than twice its published bound.

use crate::ring::Ring;

/// The unevaluated sum `hi + lo`, with `|lo| <= ulp(hi) / 2` after every operation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DoubleDouble {
    pub hi: f64,
    pub lo: f64,
}

/// `a + b` exactly, as `(s, e)` with `s = fl(a + b)`.
#[inline(always)]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a + b` exactly, for `|a| >= |b|` (or `a = 0`).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Veltkamp splitting of `a` into two 26-bit halves (needs `|a| < 2^996`).
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `a * b` exactly (barring underflow), as `(p, e)` with `p = fl(a b)`: Dekker's product.
#[inline(always)]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl DoubleDouble {
    /// `a - b` exactly.
    #[inline(always)]
    pub(crate) fn difference(a: f64, b: f64) -> Self {
        let (hi, lo) = two_sum(a, -b);
        DoubleDouble { hi, lo }
    }
}

impl Ring for DoubleDouble {
    #[inline(always)]
    fn add(&self, y: &Self) -> Self {
        let (sh, sl) = two_sum(self.hi, y.hi);
        let (th, tl) = two_sum(self.lo, y.lo);
        let (vh, vl) = fast_two_sum(sh, sl + th);
        let (hi, lo) = fast_two_sum(vh, tl + vl);
        DoubleDouble { hi, lo }
    }

    #[inline(always)]
    fn sub(&self, y: &Self) -> Self {
        self.add(&DoubleDouble { hi: -y.hi, lo: -y.lo })
    }

    #[inline(always)]
    fn mul(&self, y: &Self) -> Self {
        let (ch, cl1) = two_product(self.hi, y.hi);
        let cl2 = self.hi * y.lo + self.lo * y.hi;
        let (hi, lo) = fast_two_sum(ch, cl1 + cl2);
        DoubleDouble { hi, lo }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    use num_traits::Signed;
    use rand::{Rng, SeedableRng};

    fn exact(x: &DoubleDouble) -> BigRational {
        BigRational::from_float(x.hi).unwrap() + BigRational::from_float(x.lo).unwrap()
    }

    #[test]
    fn operations_stay_within_their_published_bounds() {
        let u2 = BigRational::from_float((f64::EPSILON / 2.0).powi(2)).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..20_000 {
            let mut dd = || {
                let hi: f64 = (rng.gen::<f64>() - 0.5) * 2f64.powi(rng.gen_range(-40..40));
                DoubleDouble::difference(hi, hi * (rng.gen::<f64>() - 0.5) * 1e-17)
            };
            let (a, b) = (dd(), dd());
            let (ea, eb) = (exact(&a), exact(&b));
            let sum = &ea + &eb;
            let err = (exact(&a.add(&b)) - &sum).abs();
            assert!(
                err <= &u2 * BigRational::from_integer(3.into()) * sum.abs() * BigRational::new(101.into(), 100.into())
            );
            let product = &ea * &eb;
            let err = (exact(&a.mul(&b)) - &product).abs();
            assert!(err <= &u2 * BigRational::from_integer(7.into()) * product.abs());
        }
    }

    #[test]
    fn differences_and_products_of_floats_are_exact() {
        let d = DoubleDouble::difference(1.0, 1e-30);
        assert_eq!((d.hi, d.lo), (1.0, -1e-30));
        let (p, e) = two_product(1.0 + f64::EPSILON, 1.0 - f64::EPSILON);
        assert_eq!(p, 1.0);
        assert_eq!(e, -f64::EPSILON * f64::EPSILON);
    }
}
