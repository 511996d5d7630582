//! Fixed-capacity signed integers on the stack: the exact stage's arithmetic.
//!
//! Sign and magnitude, little-endian `u64` limbs, with the used length tracked so that small values cost little.
//! There is no overflow check on the hot path: the caller proves the capacity beforehand with
//! [`crate::width::Width`] (an operation writes at most `len(a) + len(b)` limbs, and the caller guarantees that the
//! widest value plus two limbs of slack fits in `N` limbs).

use crate::ring::Ring;
use crate::sign::Sign;
use std::cmp::Ordering;

/// A signed integer of at most `64 * N` bits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StackInt<const N: usize> {
    limbs: [u64; N],
    len: usize,
    negative: bool,
}

impl<const N: usize> StackInt<N> {
    /// The integer zero.
    #[inline]
    pub(crate) fn zero() -> Self {
        StackInt { limbs: [0; N], len: 0, negative: false }
    }

    /// `(-1)^negative * mantissa * 2^shift`. Needs `shift + 64 <= 64 * N`.
    #[inline]
    pub(crate) fn from_shifted(mantissa: u64, shift: u32, negative: bool) -> Self {
        let mut out = Self::zero();
        if mantissa == 0 {
            return out;
        }
        let word = (shift / 64) as usize;
        let bit = shift % 64;
        out.limbs[word] = mantissa << bit;
        if bit != 0 && word + 1 < N {
            out.limbs[word + 1] = mantissa >> (64 - bit);
        }
        out.len = word + 2;
        out.negative = negative;
        out.normalize();
        out
    }

    #[inline]
    fn normalize(&mut self) {
        let mut len = self.len.min(N);
        while len > 0 && self.limbs[len - 1] == 0 {
            len -= 1;
        }
        self.len = len;
        if len == 0 {
            self.negative = false;
        }
    }

    /// The sign of the value.
    #[inline]
    pub(crate) fn sign(&self) -> Sign {
        if self.len == 0 {
            Sign::Zero
        } else if self.negative {
            Sign::Negative
        } else {
            Sign::Positive
        }
    }

    #[inline]
    fn cmp_magnitude(&self, other: &Self) -> Ordering {
        if self.len != other.len {
            return self.len.cmp(&other.len);
        }
        for i in (0..self.len).rev() {
            match self.limbs[i].cmp(&other.limbs[i]) {
                Ordering::Equal => continue,
                unequal => return unequal,
            }
        }
        Ordering::Equal
    }

    /// `|a| + |b|` with the given sign.
    #[inline]
    fn add_magnitudes(a: &Self, b: &Self, negative: bool) -> Self {
        let (long, short) = if a.len >= b.len { (a, b) } else { (b, a) };
        let mut out = Self::zero();
        let mut carry = false;
        for i in 0..long.len {
            let (s, c1) = long.limbs[i].overflowing_add(if i < short.len { short.limbs[i] } else { 0 });
            let (s, c2) = s.overflowing_add(carry as u64);
            out.limbs[i] = s;
            carry = c1 | c2;
        }
        out.len = long.len;
        if carry {
            out.limbs[long.len] = 1;
            out.len += 1;
        }
        out.negative = negative;
        out.normalize();
        out
    }

    /// `|a| - |b|` (needs `|a| >= |b|`) with the given sign.
    #[inline]
    fn sub_magnitudes(a: &Self, b: &Self, negative: bool) -> Self {
        let mut out = Self::zero();
        let mut borrow = false;
        for i in 0..a.len {
            let (d, b1) = a.limbs[i].overflowing_sub(if i < b.len { b.limbs[i] } else { 0 });
            let (d, b2) = d.overflowing_sub(borrow as u64);
            out.limbs[i] = d;
            borrow = b1 | b2;
        }
        debug_assert!(!borrow, "sub_magnitudes needs |a| >= |b|");
        out.len = a.len;
        out.negative = negative;
        out.normalize();
        out
    }

    /// `a + (-1)^flip_b * b`.
    #[inline]
    fn add_signed(a: &Self, b: &Self, flip_b: bool) -> Self {
        let b_negative = b.negative ^ flip_b;
        if b.len == 0 {
            return *a;
        }
        if a.len == 0 {
            let mut out = *b;
            out.negative = b_negative;
            return out;
        }
        if a.negative == b_negative {
            return Self::add_magnitudes(a, b, a.negative);
        }
        match a.cmp_magnitude(b) {
            Ordering::Less => Self::sub_magnitudes(b, a, b_negative),
            _ => Self::sub_magnitudes(a, b, a.negative),
        }
    }
}

impl<const N: usize> Ring for StackInt<N> {
    #[inline]
    fn add(&self, rhs: &Self) -> Self {
        Self::add_signed(self, rhs, false)
    }

    #[inline]
    fn sub(&self, rhs: &Self) -> Self {
        Self::add_signed(self, rhs, true)
    }

    #[inline]
    fn mul(&self, rhs: &Self) -> Self {
        let mut out = Self::zero();
        if self.len == 0 || rhs.len == 0 {
            return out;
        }
        for i in 0..self.len {
            let ai = self.limbs[i] as u128;
            let mut carry = 0u64;
            for j in 0..rhs.len {
                let t = ai * rhs.limbs[j] as u128 + out.limbs[i + j] as u128 + carry as u128;
                out.limbs[i + j] = t as u64;
                carry = (t >> 64) as u64;
            }
            out.limbs[i + rhs.len] = carry;
        }
        out.len = self.len + rhs.len;
        out.negative = self.negative != rhs.negative;
        out.normalize();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;
    use rand::{Rng, SeedableRng};

    fn to_big<const N: usize>(x: &StackInt<N>) -> BigInt {
        let mut v = BigInt::from(0);
        for i in (0..x.len).rev() {
            v = (v << 64) + BigInt::from(x.limbs[i]);
        }
        if x.negative {
            -v
        } else {
            v
        }
    }

    fn random_value<const N: usize>(rng: &mut impl Rng) -> (StackInt<N>, BigInt) {
        let m: u64 = rng.gen::<u64>() >> rng.gen_range(0..64);
        let shift = rng.gen_range(0..130);
        let neg = rng.gen();
        let x = StackInt::<N>::from_shifted(m, shift, neg);
        let b = BigInt::from(m) << shift;
        (x, if neg { -b } else { b })
    }

    #[test]
    fn arithmetic_matches_bigint() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20_000 {
            let (a, ab) = random_value::<12>(&mut rng);
            let (b, bb) = random_value::<12>(&mut rng);
            assert_eq!(to_big(&a), ab);
            assert_eq!(to_big(&a.add(&b)), &ab + &bb);
            assert_eq!(to_big(&a.sub(&b)), &ab - &bb);
            assert_eq!(to_big(&b.sub(&a)), &bb - &ab);
            assert_eq!(to_big(&a.sub(&a)), BigInt::from(0));
            assert_eq!(to_big(&a.mul(&b)), &ab * &bb);
            let p = a.mul(&b).sub(&b.mul(&b));
            assert_eq!(to_big(&p), &ab * &bb - &bb * &bb);
            let expected = match (&ab * &bb - &bb * &bb).sign() {
                num_bigint::Sign::Minus => Sign::Negative,
                num_bigint::Sign::NoSign => Sign::Zero,
                num_bigint::Sign::Plus => Sign::Positive,
            };
            assert_eq!(p.sign(), expected);
        }
    }
}
