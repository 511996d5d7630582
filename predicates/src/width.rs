//! Bit-width bounds: the ring that sizes the exact stage.
//!
//! Evaluating a predicate's polynomial on the bit widths of its (integer) entries gives an upper bound on the width
//! of every intermediate value: a sum is at most one bit wider than its widest operand, a product at most as wide as
//! its operands together. Every operation's bound is at least its operands' bounds and every intermediate feeds
//! the final value, so the final bound covers all intermediates; the exact stage uses it to pick stack buffers
//! that cannot overflow, or the heap integers when they would.

use crate::ring::Ring;

/// An upper bound on the number of bits of an integer's magnitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Width(pub u32);

impl Ring for Width {
    #[inline]
    fn add(&self, rhs: &Self) -> Self {
        Width(self.0.max(rhs.0).saturating_add(1))
    }
    #[inline]
    fn sub(&self, rhs: &Self) -> Self {
        self.add(rhs)
    }
    #[inline]
    fn mul(&self, rhs: &Self) -> Self {
        Width(self.0.saturating_add(rhs.0))
    }
}
