//! The arithmetic every predicate polynomial is written against.
//!
//! A predicate's polynomial is written once, generic over [`Ring`], and evaluated in several rings: `f64` (the
//! filter's approximation), [`crate::filter_bound::ErrorBound`] (the static derivation of the filter's error bound),
//! [`crate::width::Width`] (the bit-width bound that sizes the exact stage's buffers), `i128` and the stack integers of
//! [`crate::stack_int`] (the exact stage) and [`num_bigint::BigInt`] (the exact stage at extreme exponent spreads).

use num_bigint::BigInt;

/// A commutative ring with the three operations a determinant needs.
pub(crate) trait Ring: Sized {
    fn add(&self, rhs: &Self) -> Self;
    fn sub(&self, rhs: &Self) -> Self;
    fn mul(&self, rhs: &Self) -> Self;
}

impl Ring for f64 {
    #[inline(always)]
    fn add(&self, rhs: &Self) -> Self {
        self + rhs
    }
    #[inline(always)]
    fn sub(&self, rhs: &Self) -> Self {
        self - rhs
    }
    #[inline(always)]
    fn mul(&self, rhs: &Self) -> Self {
        self * rhs
    }
}

/// Exact as long as no value exceeds 127 bits, which the exact stage checks beforehand with
/// [`crate::width::Width`].
impl Ring for i128 {
    #[inline(always)]
    fn add(&self, rhs: &Self) -> Self {
        self + rhs
    }
    #[inline(always)]
    fn sub(&self, rhs: &Self) -> Self {
        self - rhs
    }
    #[inline(always)]
    fn mul(&self, rhs: &Self) -> Self {
        self * rhs
    }
}

impl Ring for BigInt {
    #[inline]
    fn add(&self, rhs: &Self) -> Self {
        self + rhs
    }
    #[inline]
    fn sub(&self, rhs: &Self) -> Self {
        self - rhs
    }
    #[inline]
    fn mul(&self, rhs: &Self) -> Self {
        self * rhs
    }
}
