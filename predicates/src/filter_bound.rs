//! The filters' error bounds, derived by running the predicate polynomials on an abstract error domain.
//!
//! The semi-static filters ([`crate::filter`] in `f64`, [`crate::refined`] in double-double) translate to the last
//! point, take the maximum absolute value `m_c` of each column, evaluate the polynomial and accept its sign when
//! `|value| > C * prod_c m_c`. The constant `C` must bound the rounding error of that evaluation in units of
//! `prod_c m_c`. Instead of deriving it by hand for each predicate, [`ErrorBound`] evaluates the *same* generic
//! polynomial on pairs (bound on the computed magnitude, bound on the accumulated error), with every column's
//! entries normalised to magnitude 1; the polynomials are homogeneous in every column, so the result scales by
//! `prod_c m_c`. The constants used by the filters are checked against these derivations by the tests below.
//!
//! The model (u = 2^-53 is the unit roundoff, `x~` a computed value, `x` the exact one), per [`Model`]:
//! - a translated entry: in `f64`, `fl(p - q)` has `|x~ - x| <= u |x| <= u (1 + 2u) |x~|`; in double-double the
//!   difference is exact and its magnitude at most `(1 + u)` times that of its high word, of which the maxima are taken;
//! - `a ± b` adds `ADD (|a~| + |b~|)` and `a b` adds `MUL |a~ b~|` to the propagated errors. In `f64`, `ADD = u`
//!   and `MUL = 2u`: `u` for the rounding plus `u` for underflow, which the range guard (every column maximum in
//!   `[2^-250, 2^250]`, so every magnitude bound of an intermediate is a normal number) keeps below `u` times the
//!   intermediate's magnitude bound. In double-double, `ADD = 8u^2` and `MUL = 16u^2`, over twice the published
//!   bounds (`3u^2/(1 - 4u)` and `7u^2`), the slack covering underflow of the low words under the guard
//!   `[2^-180, 2^180]`.
//! - The lifted column `|d|^2 - dw` is normalised by `m_l = mx^2 + my^2 (+ mz^2) (+ mw)`: the error and magnitude of
//!   the lift are linear in `(dx^2, dy^2, dz^2, |dw|)` with non-negative coefficients, so their maximum over
//!   `dx^2 + dy^2 + dz^2 + |dw| <= m_l` is attained at a vertex of that simplex; [`lift_bound`] evaluates the vertices.
//! - The runtime product `C * mx * my * mz * m_l` is itself rounded (at most `(1 - u)^4` low), and `m_l` is computed
//!   in floating point (at most `(1 - u)^6` low): the derived constants are inflated by `(1 + 16u)`.

use crate::ring::Ring;
use std::marker::PhantomData;

/// Unit roundoff of binary64.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// The arithmetic a filter evaluates in: the error charged to each operation, relative to its operands' magnitudes.
pub(crate) trait Model {
    /// A translated entry of a column normalised to magnitude 1.
    const ENTRY: (f64, f64);
    /// Relative error charged to a sum or difference.
    const ADD: f64;
    /// Relative error charged to a product.
    const MUL: f64;
}

/// Plain `f64` arithmetic (stage one).
pub(crate) struct Binary64;
impl Model for Binary64 {
    const ENTRY: (f64, f64) = (1.0, U * (1.0 + 2.0 * U));
    const ADD: f64 = U;
    const MUL: f64 = 2.0 * U;
}

/// Double-double arithmetic on exact differences (stage two).
pub(crate) struct DoubleWord;
impl Model for DoubleWord {
    const ENTRY: (f64, f64) = (1.0 + U, 0.0);
    const ADD: f64 = 8.0 * U * U;
    const MUL: f64 = 16.0 * U * U;
}

/// An abstract value: `mag` bounds the computed magnitude, `err` bounds its distance to the exact value.
pub(crate) struct ErrorBound<M> {
    pub mag: f64,
    pub err: f64,
    model: PhantomData<M>,
}

impl<M> Clone for ErrorBound<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for ErrorBound<M> {}

impl<M: Model> ErrorBound<M> {
    pub(crate) fn new(mag: f64, err: f64) -> Self {
        ErrorBound { mag, err, model: PhantomData }
    }
    /// A translated entry of a column normalised to magnitude 1.
    pub(crate) fn entry() -> Self {
        Self::new(M::ENTRY.0, M::ENTRY.1)
    }
    /// An exact zero.
    pub(crate) fn zero() -> Self {
        Self::new(0.0, 0.0)
    }
    fn add_like(&self, rhs: &Self) -> Self {
        let sum = self.mag + rhs.mag;
        Self::new(sum * (1.0 + M::ADD), self.err + rhs.err + M::ADD * sum)
    }
}

impl<M: Model> Ring for ErrorBound<M> {
    fn add(&self, rhs: &Self) -> Self {
        self.add_like(rhs)
    }
    fn sub(&self, rhs: &Self) -> Self {
        self.add_like(rhs)
    }
    fn mul(&self, rhs: &Self) -> Self {
        let product = self.mag * rhs.mag;
        Self::new(
            product * (1.0 + M::MUL),
            self.err * rhs.mag + self.mag * rhs.err + self.err * rhs.err + M::MUL * product,
        )
    }
}

/// The bound on a lifted entry in units of `m_l`: the worst vertex of the simplex of `(dx^2, .., |dw|)`.
/// `lift` maps the `dim` coordinates and the weight difference (index 3, ignored by unweighted lifts) to the lift.
pub(crate) fn lift_bound<M: Model>(
    dim: usize,
    weighted: bool,
    lift: impl Fn(&[ErrorBound<M>; 4]) -> ErrorBound<M>,
) -> ErrorBound<M> {
    let mut worst = ErrorBound::<M>::zero();
    for vertex in 0..dim + usize::from(weighted) {
        let mut entries = [ErrorBound::<M>::zero(); 4];
        entries[if vertex < dim { vertex } else { 3 }] = ErrorBound::entry();
        let b = lift(&entries);
        worst = ErrorBound::new(worst.mag.max(b.mag), worst.err.max(b.err));
    }
    let slack = 1.0 + 16.0 * U;
    ErrorBound::new(worst.mag * slack, worst.err * slack)
}

/// The final constant: the derived error in units of the product of column maxima, inflated for the rounding of
/// the runtime bound.
pub(crate) fn constant<M>(det: ErrorBound<M>) -> f64 {
    det.err * (1.0 + 16.0 * U)
}

/// The derived constants of the six predicates under model `M`, in the order orient2d, orient3d, incircle,
/// power_incircle, insphere, power_insphere.
pub(crate) fn derived_constants<M: Model>() -> [f64; 6] {
    use crate::poly::{det2, det3, det4, lift2, lift3, power_lift2, power_lift3};
    let e = ErrorBound::<M>::entry();
    let lifted3 = |l: ErrorBound<M>| constant(det3([[&e, &e, &l]; 3]));
    let lifted4 = |l: ErrorBound<M>| constant(det4([[&e, &e, &e, &l]; 4]));
    [
        constant(det2([[&e, &e], [&e, &e]])),
        constant(det3([[&e; 3]; 3])),
        lifted3(lift_bound(2, false, |v| lift2(&v[0], &v[1]))),
        lifted3(lift_bound(2, true, |v| power_lift2(&v[0], &v[1], &v[3]))),
        lifted4(lift_bound(3, false, |v| lift3(&v[0], &v[1], &v[2]))),
        lifted4(lift_bound(3, true, |v| power_lift3(&v[0], &v[1], &v[2], &v[3]))),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{filter, refined};

    const NAMES: [&str; 6] = ["orient2d", "orient3d", "incircle", "power_incircle", "insphere", "power_insphere"];

    fn check(stage: &str, used: [f64; 6], derived: [f64; 6]) {
        let mut wrong = Vec::new();
        for ((name, used), derived) in NAMES.iter().zip(used).zip(derived) {
            println!("{stage} {name}: derived {derived:.17e}, used {used:.17e}");
            // Sound (at least the derivation) and not wastefully loose (within 1% of it).
            if !(used >= derived && used <= derived * 1.01) {
                wrong.push(format!("{stage} {name}: constant {used:e}, derived bound {derived:.17e}"));
            }
        }
        assert!(wrong.is_empty(), "filter constants do not match their derivations: {wrong:#?}");
    }

    #[test]
    fn binary64_filter_constants_cover_the_derived_bounds() {
        check("binary64", filter::BOUNDS, derived_constants::<Binary64>());
    }

    #[test]
    fn double_double_filter_constants_cover_the_derived_bounds() {
        check("double-double", refined::BOUNDS, derived_constants::<DoubleWord>());
    }

    #[test]
    fn lifted_entries_are_bounded_by_the_weight_vertex_too() {
        let unweighted = lift_bound::<Binary64>(3, false, |e| crate::poly::lift3(&e[0], &e[1], &e[2]));
        let weighted = lift_bound::<Binary64>(3, true, |e| crate::poly::power_lift3(&e[0], &e[1], &e[2], &e[3]));
        assert!(weighted.err >= unweighted.err);
        assert!(unweighted.mag >= 1.0 && unweighted.mag < 1.0 + 1e-14);
    }
}

#[cfg(test)]
mod range_tests {
    #[test]
    fn range_guards_are_the_documented_powers_of_two() {
        assert_eq!(crate::filter::RANGE, (2f64.powi(-250), 2f64.powi(250)));
        assert_eq!(crate::refined::RANGE, (2f64.powi(-180), 2f64.powi(180)));
    }
}
