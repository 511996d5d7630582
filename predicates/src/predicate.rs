//! The six predicates as polynomials in their translated entries: the one definition every stage evaluates.
//!
//! A predicate on points `p_0 .. p_{n-1}` is a polynomial in the translated entries `t = p_i - p_{n-1}` (row `i`,
//! then coordinate, then the weight difference for the power tests), listed row-major in a `[R; K]`.

use crate::poly::{det2, det3, det4, lift2, lift3, power_lift2, power_lift3};
use crate::ring::Ring;

/// A predicate's polynomial in its `K` translated entries.
pub(crate) trait Value<const K: usize> {
    /// The polynomial's value at the translated entries `t`.
    fn value<R: Ring>(t: &[R; K]) -> R;
}

/// `det[a - c; b - c]`.
pub(crate) struct Orient2d;
/// `det[a - d; b - d; c - d]`.
pub(crate) struct Orient3d;
/// `det` of rows `(p - d, |p - d|^2)` for p = a, b, c.
pub(crate) struct Incircle;
/// `det` of rows `(p - e, |p - e|^2)` for p = a, b, c, d.
pub(crate) struct Insphere;
/// `det` of rows `(p - d, |p - d|^2 - (w_p - w_d))` for p = a, b, c.
pub(crate) struct PowerIncircle;
/// `det` of rows `(p - e, |p - e|^2 - (w_p - w_e))` for p = a, b, c, d.
pub(crate) struct PowerInsphere;

impl Value<4> for Orient2d {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 4]) -> R {
        det2([[&t[0], &t[1]], [&t[2], &t[3]]])
    }
}

impl Value<9> for Orient3d {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 9]) -> R {
        det3([[&t[0], &t[1], &t[2]], [&t[3], &t[4], &t[5]], [&t[6], &t[7], &t[8]]])
    }
}

impl Value<6> for Incircle {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 6]) -> R {
        let l: [R; 3] = std::array::from_fn(|i| lift2(&t[2 * i], &t[2 * i + 1]));
        det3(std::array::from_fn(|i| [&t[2 * i], &t[2 * i + 1], &l[i]]))
    }
}

impl Value<12> for Insphere {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 12]) -> R {
        let l: [R; 4] = std::array::from_fn(|i| lift3(&t[3 * i], &t[3 * i + 1], &t[3 * i + 2]));
        det4(std::array::from_fn(|i| [&t[3 * i], &t[3 * i + 1], &t[3 * i + 2], &l[i]]))
    }
}

impl Value<9> for PowerIncircle {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 9]) -> R {
        let l: [R; 3] = std::array::from_fn(|i| power_lift2(&t[3 * i], &t[3 * i + 1], &t[3 * i + 2]));
        det3(std::array::from_fn(|i| [&t[3 * i], &t[3 * i + 1], &l[i]]))
    }
}

impl Value<16> for PowerInsphere {
    #[inline(always)]
    fn value<R: Ring>(t: &[R; 16]) -> R {
        let l: [R; 4] = std::array::from_fn(|i| power_lift3(&t[4 * i], &t[4 * i + 1], &t[4 * i + 2], &t[4 * i + 3]));
        det4(std::array::from_fn(|i| [&t[4 * i], &t[4 * i + 1], &t[4 * i + 2], &l[i]]))
    }
}
