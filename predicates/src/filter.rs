//! Stage one: semi-static floating-point filters with proven error bounds.
//!
//! CGAL's form: translate to the last point in `f64`, take each column's maximum absolute value, evaluate the
//! predicate's polynomial ([`crate::predicate`]) in `f64`, and accept its sign when it exceeds the constant times
//! the product of the maxima. The constants are derived in `filter_bound.rs` by evaluating the same polynomials
//! on an abstract error domain; the guard keeps every column maximum in `[2^-250, 2^250]`, where neither underflow
//! nor overflow can break the bound. Outside that range, or when the value is within the bound, the filter answers
//! `None` and the caller runs the exact stage. A column that is exactly zero makes the determinant exactly zero.
//!
//! These functions are public so that callers can measure how often the filter decides; the predicates at the
//! crate root are filter + exact stage.

use crate::predicate::{Incircle, Insphere, Orient2d, Orient3d, PowerIncircle, PowerInsphere, Value};
use crate::sign::Sign;

/// Error-bound constants, in units of the product of the column maxima (see `filter_bound.rs`; a test checks
/// each against its derivation).
const ORIENT2D_BOUND: f64 = 1.110_223_024_625_16e-15;
const ORIENT3D_BOUND: f64 = 6.439_293_542_826_0e-15;
const INCIRCLE_BOUND: f64 = 9.103_828_801_926_4e-15;
const POWER_INCIRCLE_BOUND: f64 = 9.769_962_616_701_5e-15;
const INSPHERE_BOUND: f64 = 5.240_252_676_230_8e-14;
const POWER_INSPHERE_BOUND: f64 = 5.506_706_202_140_9e-14;

/// The constants in the order of `filter_bound::derived_constants`.
#[cfg(test)]
pub(crate) const BOUNDS: [f64; 6] =
    [ORIENT2D_BOUND, ORIENT3D_BOUND, INCIRCLE_BOUND, POWER_INCIRCLE_BOUND, INSPHERE_BOUND, POWER_INSPHERE_BOUND];

/// The range every column maximum must lie in for the error model to hold (no harmful underflow or overflow).
pub(crate) const RANGE: (f64, f64) = (5.527_147_875_260_445e-76, 1.809_251_394_333_065_6e75); // 2^-250, 2^250

/// The sign of `value` if it clears `constant * prod(maxima)`; `Zero` when one of the first `exact_columns`
/// maxima (those of computed differences, not of derived lifted columns, which can underflow) is zero.
#[inline(always)]
fn decide<const C: usize>(value: f64, constant: f64, maxima: [f64; C], exact_columns: usize) -> Option<Sign> {
    decide_in_range(value, 0.0, constant, maxima, exact_columns, RANGE)
}

/// [`decide`] for a value `value + tail` with `|tail| <= tail_bound`, under a given range guard.
#[inline(always)]
pub(crate) fn decide_in_range<const C: usize>(
    value: f64,
    tail_bound: f64,
    constant: f64,
    maxima: [f64; C],
    exact_columns: usize,
    range: (f64, f64),
) -> Option<Sign> {
    // Plain comparisons, not f64::min/max: inputs are finite, and the NaN-aware forms cost several instructions.
    let (mut lo, mut hi, mut bound) = (maxima[0], maxima[0], constant);
    for m in maxima {
        lo = if m < lo { m } else { lo };
        hi = if m > hi { m } else { hi };
        bound *= m;
    }
    if lo >= range.0 && hi <= range.1 {
        let bound = bound + tail_bound;
        if value > bound {
            return Some(Sign::Positive);
        }
        if value < -bound {
            return Some(Sign::Negative);
        }
    }
    // Undecided (a zero column always lands here: its determinant is computed as exactly zero). A computed
    // difference is zero only if the exact one is, so a zero column makes the determinant exactly zero.
    if maxima[..exact_columns].contains(&0.0) {
        return Some(Sign::Zero);
    }
    None
}

/// The largest absolute value of column `c` of a row-major matrix with rows of `width` entries.
#[inline(always)]
fn column_max<const K: usize>(t: &[f64; K], width: usize, c: usize) -> f64 {
    column_max_by(t, width, c, |x| *x)
}

/// [`column_max`] of the values `f(entry)`.
#[inline(always)]
pub(crate) fn column_max_by<T, const K: usize>(t: &[T; K], width: usize, c: usize, f: impl Fn(&T) -> f64) -> f64 {
    let mut m = 0.0f64;
    let mut k = c;
    while k < K {
        let x = f(&t[k]).abs();
        m = if x > m { x } else { m };
        k += width;
    }
    m
}

/// Rows `p_i - q` for the points before the last one, flattened row-major (`K = (P - 1) * D`).
#[inline(always)]
fn translate<const D: usize, const P: usize, const K: usize>(points: [[f64; D]; P]) -> [f64; K] {
    let q = points[P - 1];
    std::array::from_fn(|k| points[k / D][k % D] - q[k % D])
}

/// [`crate::orient2d`] if the filter can decide it.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<Sign> {
    let t: [f64; 4] = translate([a, b, c]);
    decide(Orient2d::value(&t), ORIENT2D_BOUND, [column_max(&t, 2, 0), column_max(&t, 2, 1)], 2)
}

/// [`crate::orient3d`] if the filter can decide it.
#[inline]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<Sign> {
    let t: [f64; 9] = translate([a, b, c, d]);
    let m = [column_max(&t, 3, 0), column_max(&t, 3, 1), column_max(&t, 3, 2)];
    decide(Orient3d::value(&t), ORIENT3D_BOUND, m, 3)
}

/// [`crate::incircle`] if the filter can decide it.
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Option<Sign> {
    let t: [f64; 6] = translate([a, b, c, d]);
    let (mx, my) = (column_max(&t, 2, 0), column_max(&t, 2, 1));
    decide(Incircle::value(&t), INCIRCLE_BOUND, [mx, my, mx * mx + my * my], 2)
}

/// [`crate::insphere`] if the filter can decide it.
#[inline]
pub fn insphere(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> Option<Sign> {
    let t: [f64; 12] = translate([a, b, c, d, e]);
    let (mx, my, mz) = (column_max(&t, 3, 0), column_max(&t, 3, 1), column_max(&t, 3, 2));
    decide(Insphere::value(&t), INSPHERE_BOUND, [mx, my, mz, mx * mx + my * my + mz * mz], 3)
}

/// [`crate::power_incircle`] if the filter can decide it.
#[inline]
pub fn power_incircle(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<Sign> {
    let t: [f64; 9] = translate([a, b, c, d]);
    let (mx, my, mw) = (column_max(&t, 3, 0), column_max(&t, 3, 1), column_max(&t, 3, 2));
    decide(PowerIncircle::value(&t), POWER_INCIRCLE_BOUND, [mx, my, mx * mx + my * my + mw], 2)
}

/// [`crate::power_insphere`] if the filter can decide it.
#[inline(always)]
pub fn power_insphere(a: [f64; 4], b: [f64; 4], c: [f64; 4], d: [f64; 4], e: [f64; 4]) -> Option<Sign> {
    let t: [f64; 16] = translate([a, b, c, d, e]);
    let (mx, my, mz) = (column_max(&t, 4, 0), column_max(&t, 4, 1), column_max(&t, 4, 2));
    let mw = column_max(&t, 4, 3);
    decide(PowerInsphere::value(&t), POWER_INSPHERE_BOUND, [mx, my, mz, mx * mx + my * my + mz * mz + mw], 3)
}
