//! The bisector of two weighted sites in a frame at a point near where it is evaluated, with rigorous error bounds.
//!
//! `s_m(x) = pi_i(x) - pi_m(x)` (`pi_k(x) = |x - y_k|^2 + psi_k`) is affine: `s_m(x) = c + g . (x - o)` with
//! `g = 2 (y_m - y_i)` and `c = s_m(o)` for any origin `o`. Evaluated in absolute coordinates, as
//! `(|x - y_i|^2 + psi_i) - (|x - y_m|^2 + psi_m)`, it cancels catastrophically when the sites are far from `x`
//! (sites 1e8 away from a unit triangle leave no correct digit of `s_m` there, and clipped pieces then overlap or
//! leave gaps). In the frame at a corner `o` of the simplex being clipped, only `c` carries that cancellation, and it
//! is computed once per bisector in the form that does not cancel,
//! `c = (y_m - y_i) . ((o - y_i) + (o - y_m)) + (psi_i - psi_m)`, by stages (as every predicate here):
//! 0. in `f64` in absolute form, `pi_i(o) - pi_m(o)`, the owner's half computed once per simplex and owner
//!    ([`FrameOrigin`]): the cheapest, enough where the sites are near `o`;
//! 1. in `f64` in the form above, with a rigorous error bound (enough where the sites are within a few simplex sizes
//!    of `o`, and the weights of the order of the squared distances);
//! 2. in double-double arithmetic on exact differences (enough up to about `10^16` simplex sizes);
//! 3. exactly, in integers over a common power of two ([`crate::dyadic`]), then rounded.
//!
//! A stage is accepted when its bound is at most `2^-45 (|c| + |g| scale)`, `scale` bounding the distance from `o` to
//! the points evaluated: `s_m` is then known at every such point to a relative `2^-44` of its own range over them,
//! so the points constructed from it (crossings of the bisector with edges) are placed to about `2^-44` of the
//! simplex. Every combinatorial decision taken from these values is certain ([`PointFilter::sign`]); an undecided one
//! goes to the exact predicate [`crate::laguerre_side`].

use crate::double_double::{two_sum, DoubleDouble};
use crate::dyadic::{common_scale, Dyadic};
use crate::laguerre::LaguerreSite;
use crate::ring::Ring;
use crate::sign::Sign;
use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};

/// `2^-52`, twice the unit roundoff.
const ROUNDOFF: f64 = 2.220_446_049_250_313e-16;
/// `2^-1074`, the smallest subnormal: what one underflowed operation can lose.
const UNDERFLOW: f64 = 4.940_656_458_412_465e-324;
/// A stage's value of `c` is accepted when its error is at most this times `|c| + |g| scale`.
const ACCEPT: f64 = 2.842_170_943_040_400_7e-14; // 2^-45
/// Double-double arithmetic is used only when every non-zero magnitude it multiplies lies in `[2^-450, 2^450]`, where
/// neither the exact products nor the sums can underflow or overflow.
const DD_RANGE: (f64, f64) = (3.481_659_405_224_841e-136, 2.872_201_195_389_081_4e135);

/// A first filter for [`crate::laguerre_side`] from a *Cartesian* position: the sign of `s_m(x) = pi_i(x) - pi_m(x)`
/// at an exact point `x` known only to lie within a distance `error` of a floating-point `point` (a vertex constructed
/// in `f64` with a rigorous bound on its distance to the exact symbolic vertex), and the value itself for the
/// constructions. One owner `i`, one test site `m` and one origin `o` per filter (module docs: the frame); each
/// evaluation is a dozen flops, no cofactors.
///
/// ## Error bound
/// With `c` within `c_error` of the exact `s_m(o)` (module docs), the computed `c + g . fl(point - o)` is within
/// `c_error + 16 * 2^-52 (|c| + sum_k |g_k| |point_k - o_k|) + 64 * 2^-1074` of the exact `s_m(point)`: `g_k` and the
/// differences carry one rounding each, the three products and three sums one each (eight units of `2^-53` at first
/// order, charged sixteen; the absolute term covers underflowed products). `s_m` has gradient `g`, so
/// `|s_m(x) - s_m(point)| <= |g| error`, with `|g|` bounded by the `f64` norm of the rounded difference (relative
/// error below `5 * 2^-53`) times `1 + 16 * 2^-52`, plus `10^-150` for underflowed squares (three of them lose at most
/// `3 * 2^-1074`, whose square root is below `10^-161`). The bound is computed in `f64` from non-negative terms (a
/// few roundings of relative size `2^-53`) and enlarged by `1 + 10^-10`.
///
/// ## Why the sign is the perturbed one
/// When `|value| > bound` the exact, unperturbed `s_m(x)` is non-zero with the sign of `value`. The perturbed value
/// is continuous in the perturbation wherever the vertex exists (its denominator is non-zero), so for an
/// infinitesimal perturbation it has the same sign: the filter never decides differently from
/// [`crate::laguerre_side`]. It decides nothing for an exact tie (`s_m(x) = 0`), which the symbolic perturbation
/// settles.
///
/// ```
/// use monge_predicates::{laguerre_side, LaguerreSite, PointFilter, Sign};
/// let a = LaguerreSite { point: [0.0, 0.0, 0.0], psi: 0.0, index: 0 };
/// let b = LaguerreSite { point: [1.0, 0.0, 0.0], psi: 0.0, index: 1 };
/// let filter = PointFilter::new(a, b, [0.0; 3], 1.0);
/// // A point known to within 0.1 of (0.2, 0, 0): certainly on a's side.
/// assert_eq!(filter.sign([0.2, 0.0, 0.0], 0.1), Some(Sign::Negative));
/// // Within 0.5 of it: it could be across the bisector x = 0.5, so the filter does not decide.
/// assert_eq!(filter.sign([0.2, 0.0, 0.0], 0.5), None);
/// assert_eq!(filter.sign([0.2, 0.0, 0.0], 0.0), Some(laguerre_side(&[[0.2, 0.0, 0.0]], a, &[], b)));
///
/// // Sites 1e12 away whose bisector passes through the origin, s(x) = x_0 + 2 x_1: evaluated in absolute
/// // coordinates no digit of s(0, 1/4, 0) = 1/2 would be right; in the frame at the origin every one is.
/// let owner = LaguerreSite { point: [1e12, 0.0, 0.0], psi: 0.0, index: 0 };
/// let test = LaguerreSite { point: [1e12 + 0.5, 1.0, 0.0], psi: -1e12 - 1.25, index: 1 };
/// let (value, bound) = PointFilter::new(owner, test, [0.0; 3], 1.0).evaluate([0.0, 0.25, 0.0], 0.0);
/// assert!((value - 0.5).abs() <= bound && bound < 1e-14);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct PointFilter {
    origin: [f64; 3],
    /// `g = 2 (y_m - y_i)`, rounded.
    g: [f64; 3],
    /// `s_m(origin)` and a bound on its error.
    c: f64,
    c_error: f64,
    /// An upper bound on the exact `|g|`.
    gradient: f64,
    /// The stage that gave `c` (module docs): 0 or 1 (`f64`), 2 (double-double) or 3 (exact).
    stage: u8,
}

/// One owner's power at one origin, `pi_i(o)`, for the filters of all of its bisectors in the frame at `o`
/// ([`FrameOrigin::filter`]: stage 0 of the module docs).
#[derive(Clone, Copy, Debug)]
pub struct FrameOrigin {
    origin: [f64; 3],
    owner: LaguerreSite,
    /// `pi_i(o)` and the sum of the magnitudes it is made of.
    power: f64,
    magnitude: f64,
}

impl FrameOrigin {
    /// The owner's power at `origin`.
    #[inline]
    pub fn new(origin: [f64; 3], owner: LaguerreSite) -> FrameOrigin {
        let (power, magnitude) = power_and_magnitude(origin, owner);
        FrameOrigin { origin, owner, power, magnitude }
    }

    /// [`PointFilter::new`]`(owner, test, origin, scale)`, starting from the absolute form `pi_i(o) - pi_m(o)`: its
    /// error is below `8 * 2^-52` of the magnitudes of both powers (`5 * 2^-53` for each squared distance, one unit
    /// for each weight's addition and one for the subtraction, at first order), plus `6 * 2^-1074` for underflowed
    /// squares, and it is refined as in [`PointFilter::new`] when that is not within `2^-45 (|c| + |g| scale)`.
    #[inline]
    pub fn filter(&self, test: LaguerreSite, scale: f64) -> PointFilter {
        let (power, magnitude) = power_and_magnitude(self.origin, test);
        let (yi, ym) = (self.owner.point, test.point);
        let e = [ym[0] - yi[0], ym[1] - yi[1], ym[2] - yi[2]];
        let gradient = 2.0 * ((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() * (1.0 + 16.0 * ROUNDOFF) + 1e-150);
        let c = self.power - power;
        let c_error = (8.0 * ROUNDOFF * (self.magnitude + magnitude) + 8.0 * UNDERFLOW) * (1.0 + 1e-10);
        let mut filter = PointFilter { origin: self.origin, g: e.map(|x| 2.0 * x), c, c_error, gradient, stage: 0 };
        if !(c_error <= ACCEPT * (c.abs() + gradient * scale)) {
            filter.refine_from(1, self.owner, test, scale);
        }
        filter
    }
}

impl FrameOrigin {
    /// `s_m` at the origin and a bound on its distance to `s_m(x)` for every `x` within `radius` of the origin, for
    /// culling tests (certain, not accurate): from the absolute form of [`filter`](Self::filter), and from the
    /// non-cancelling form ([`PointFilter::coarse_with_gradient`]) only where the absolute form's rounding, not the
    /// ball, is what keeps it from deciding (sites far from the origin). `gradient` is the caller's bound on
    /// `2 |y_m - y_i|`, as for [`PointFilter::coarse_with_gradient`].
    #[inline]
    pub fn over_ball(&self, test: LaguerreSite, gradient: f64, radius: f64) -> (f64, f64) {
        let (power, magnitude) = power_and_magnitude(self.origin, test);
        let value = self.power - power;
        let error = (8.0 * ROUNDOFF * (self.magnitude + magnitude) + 8.0 * UNDERFLOW) * (1.0 + 1e-10);
        let reach = (gradient * (1.0 + 16.0 * ROUNDOFF) + 2e-150) * radius;
        if error <= reach || value.abs() > error + reach {
            return (value, (error + reach) * (1.0 + 1e-10));
        }
        PointFilter::coarse_with_gradient(self.owner, test, self.origin, gradient).evaluate(self.origin, radius)
    }
}

/// `pi_k(o)` in `f64` and the sum of the magnitudes it is made of.
#[inline(always)]
fn power_and_magnitude(o: [f64; 3], site: LaguerreSite) -> (f64, f64) {
    let d = [o[0] - site.point[0], o[1] - site.point[1], o[2] - site.point[2]];
    let q = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    (q + site.psi, q + site.psi.abs())
}

impl PointFilter {
    /// The filter for the bisector of `owner` and `test` in the frame at `origin`, accurate for points within about
    /// `scale` of it (module docs: `c` is refined until its error is at most `2^-45 (|c| + |g| scale)`).
    #[inline]
    pub fn new(owner: LaguerreSite, test: LaguerreSite, origin: [f64; 3], scale: f64) -> PointFilter {
        FrameOrigin::new(origin, owner).filter(test, scale)
    }

    /// [`new`](Self::new) with `c` from the `f64` stage only: rigorous, but weak when the sites are far from `origin`
    /// (for culling tests, which need certainty, not accuracy).
    #[inline]
    pub fn coarse(owner: LaguerreSite, test: LaguerreSite, origin: [f64; 3]) -> PointFilter {
        PointFilter::coarse_parts(owner, test, origin, None)
    }

    /// [`coarse`](Self::coarse) with the caller's bound on the gradient, no square root: `gradient` at least twice
    /// the computed norm of the rounded difference `y_m - y_i` (the filter widens it by that norm's rounding).
    #[inline]
    pub fn coarse_with_gradient(
        owner: LaguerreSite,
        test: LaguerreSite,
        origin: [f64; 3],
        gradient: f64,
    ) -> PointFilter {
        PointFilter::coarse_parts(owner, test, origin, Some(gradient))
    }

    #[inline(always)]
    fn coarse_parts(owner: LaguerreSite, test: LaguerreSite, origin: [f64; 3], gradient: Option<f64>) -> PointFilter {
        let (yi, ym) = (owner.point, test.point);
        let mut g = [0.0; 3];
        let (mut c, mut magnitude, mut norm2) = (0.0, 0.0, 0.0);
        for k in 0..3 {
            let e = ym[k] - yi[k];
            let (a, b) = (origin[k] - yi[k], origin[k] - ym[k]);
            c += e * (a + b);
            magnitude += e.abs() * (a.abs() + b.abs());
            norm2 += e * e;
            g[k] = 2.0 * e;
        }
        let weights = owner.psi - test.psi;
        c += weights;
        // Six units of 2^-53 at first order (each difference and sum one, each product one, the three-term sum two,
        // the weights' difference and the final sum one each), charged sixteen units of 2^-52.
        let c_error = (16.0 * ROUNDOFF * (magnitude + weights.abs()) + 64.0 * UNDERFLOW) * (1.0 + 1e-10);
        let gradient = match gradient {
            Some(bound) => bound * (1.0 + 16.0 * ROUNDOFF) + 2e-150,
            None => 2.0 * (norm2.sqrt() * (1.0 + 16.0 * ROUNDOFF) + 1e-150),
        };
        PointFilter { origin, g, c, c_error, gradient, stage: 1 }
    }

    /// Refines `c` from stage `first` on (module docs) until it is accurate enough for `scale`.
    #[cold]
    #[inline(never)]
    fn refine_from(&mut self, first: u8, owner: LaguerreSite, test: LaguerreSite, scale: f64) {
        if first <= 1 {
            let coarse = PointFilter::coarse(owner, test, self.origin);
            if coarse.c_error < self.c_error {
                (self.c, self.c_error, self.stage) = (coarse.c, coarse.c_error, 1);
            }
            if self.c_error <= ACCEPT * (self.c.abs() + self.gradient * scale) {
                return;
            }
        }
        if let Some((c, error)) = offset_double_double(owner, test, self.origin) {
            if error <= ACCEPT * (c.abs() + self.gradient * scale) {
                (self.c, self.c_error, self.stage) = (c, error, 2);
                return;
            }
        }
        (self.c, self.c_error) = offset_exact(owner, test, self.origin);
        self.stage = 3;
    }

    /// The `f64` value of `s_m(point)` and a bound on its distance to `s_m(x)` for every `x` within `error` of
    /// `point` (infinite or NaN when `error` is, or on overflow: such a bound decides nothing).
    #[inline(always)]
    pub fn evaluate(&self, point: [f64; 3], error: f64) -> (f64, f64) {
        let d = [point[0] - self.origin[0], point[1] - self.origin[1], point[2] - self.origin[2]];
        let along = self.g[0] * d[0] + self.g[1] * d[1] + self.g[2] * d[2];
        let magnitude = (self.g[0] * d[0]).abs() + (self.g[1] * d[1]).abs() + (self.g[2] * d[2]).abs();
        let value = self.c + along;
        let bound =
            (self.c_error + 16.0 * ROUNDOFF * (self.c.abs() + magnitude) + 64.0 * UNDERFLOW + self.gradient * error)
                * (1.0 + 1e-10);
        (value, bound)
    }

    /// The sign of `s_m(x)` for the exact point `x` within `error` of `point`, when the filter can tell (then it is
    /// [`crate::laguerre_side`]'s answer for the symbolic vertex `x` stands for).
    #[inline]
    pub fn sign(&self, point: [f64; 3], error: f64) -> Option<Sign> {
        let (value, bound) = self.evaluate(point, error);
        crate::filter::beyond(value, bound)
    }
}

/// A lower bound on the signed distance from `owner`'s point to its bisector with `test`,
/// `t = (d^2 + psi_m - psi_i) / (2 d)` with `d = |y_m - y_i| > 0` (negative when the owner's point is on the test
/// site's side). The bisector misses the ball of radius `r` about `y_i` when the bound exceeds `r`, and then the whole
/// ball is strictly on the owner's side, whatever the perturbation.
///
/// ## The bound
/// The rounded differences carry a relative error of `2^-53`, so the computed `d^2` is within `5 * 2^-53` (first
/// order) of the exact one, and `fl(d)` within `4 * 2^-53` of the exact `d`. The weight difference is rounded once
/// and the sum once: the numerator is within `8 * 2^-53 (d^2 + |psi_m - psi_i|)` of the exact one, charged sixteen
/// units of `2^-52` (and `64 * 2^-1074` for underflow). Its lower end is divided by the end of `d`'s interval that
/// gives the smaller quotient, and the quotient lowered by `4 * 2^-52` of itself for the division's rounding. The
/// weights are subtracted before the squared distance is added, so that weights of `10^24` with differences of
/// order one keep their difference exactly.
///
/// ```
/// use monge_predicates::{bisector_reach, LaguerreSite};
/// let a = LaguerreSite { point: [0.0, 0.0, 0.0], psi: 0.0, index: 0 };
/// let b = LaguerreSite { point: [1.0, 0.0, 0.0], psi: 0.0, index: 1 };
/// let t = bisector_reach(a, b);
/// assert!(t <= 0.5 && t > 0.5 - 1e-14);
/// ```
#[inline]
pub fn bisector_reach(owner: LaguerreSite, test: LaguerreSite) -> f64 {
    let e = [test.point[0] - owner.point[0], test.point[1] - owner.point[1], test.point[2] - owner.point[2]];
    let d2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    let weights = test.psi - owner.psi;
    let numerator = weights + d2;
    let error = (16.0 * ROUNDOFF * (d2 + weights.abs()) + 64.0 * UNDERFLOW) * (1.0 + 1e-10);
    let low = numerator - error;
    let d = d2.sqrt();
    // Divide a positive numerator by an upper bound on 2d, a negative one by a lower bound.
    let denominator =
        if low >= 0.0 { 2.0 * d * (1.0 + 8.0 * ROUNDOFF) + 1e-150 } else { 2.0 * d * (1.0 - 8.0 * ROUNDOFF) };
    let q = low / denominator;
    if q.is_nan() {
        return f64::NEG_INFINITY;
    }
    q - 4.0 * ROUNDOFF * q.abs()
}

/// `c = s_m(origin)` in double-double arithmetic on exact differences, and a bound on its error; `None` out of the
/// stage's range.
///
/// ## The bound
/// The differences `e_k = y_m - y_i`, `a_k = o - y_i`, `b_k = o - y_m` and `psi_i - psi_m` are exact double-words
/// ([`two_sum`]). A double-word sum has relative error at most `3u^2 / (1 - 4u)` and a product `7u^2` (`u = 2^-53`;
/// [`crate::double_double`]), so `s_k = a_k + b_k` is within `4u^2 |s_k|`, the product `e_k s_k` within
/// `12u^2 |e_k| |s_k|` of `e_k (a_k + b_k)`, and the three sums add `4u^2` each of magnitudes at most
/// `P = sum_k |e_k| |s_k| + |psi_i - psi_m|`: in all within `32u^2 P` (first order), charged `64u^2 P`. Rounding the
/// double-word to `f64` adds `u |c|`; the bound is enlarged by `1 + 10^-10` for its own roundings.
fn offset_double_double(owner: LaguerreSite, test: LaguerreSite, origin: [f64; 3]) -> Option<(f64, f64)> {
    const U2: f64 = 1.232_595_164_407_831e-32; // 2^-106
    let in_range = |x: f64| x == 0.0 || (x.abs() >= DD_RANGE.0 && x.abs() <= DD_RANGE.1);
    let exact = |a: f64, b: f64| {
        let (hi, lo) = two_sum(a, -b);
        DoubleDouble { hi, lo }
    };
    let mut sum = exact(owner.psi, test.psi);
    let mut magnitude = sum.hi.abs();
    for k in 0..3 {
        let e = exact(test.point[k], owner.point[k]);
        let s = exact(origin[k], owner.point[k]).add(&exact(origin[k], test.point[k]));
        if ![e.hi, e.lo, s.hi, s.lo].into_iter().all(in_range) {
            return None;
        }
        sum = sum.add(&e.mul(&s));
        magnitude += e.hi.abs() * s.hi.abs();
    }
    let c = sum.hi;
    let error = (64.0 * U2 * magnitude * (1.0 + 8.0 * ROUNDOFF) + 0.5 * ROUNDOFF * c.abs()) * (1.0 + 1e-10);
    (c.is_finite() && error.is_finite()).then_some((c, error))
}

/// `c = s_m(origin)` exactly, rounded to `f64`, with a bound on the rounding: the coordinates as integers over a
/// common power of two `2^k` and the weights over `2^(2k)`, `c 2^(-2k) = sum_k (Y_m - Y_i)(2 O - Y_i - Y_m) +
/// (Psi_i - Psi_m)` in big integers. The conversion truncates to 64 bits (relative error below `2^-63`) and rounds to
/// `f64` (`2^-53`) before scaling by a power of two (exact, or one more rounding of at most `2^-1074` on underflow):
/// within `2^-52 |c| + 2^-1073`. An overflow gives an infinite bound.
fn offset_exact(owner: LaguerreSite, test: LaguerreSite, origin: [f64; 3]) -> (f64, f64) {
    let coordinates: Vec<Dyadic> =
        origin.iter().chain(&owner.point).chain(&test.point).map(|&x| Dyadic::of(x)).collect();
    let weights = [Dyadic::of(owner.psi), Dyadic::of(test.psi)];
    let scale = common_scale(&coordinates, &weights);
    let int = |x: f64| Dyadic::of(x).to_bigint_over(scale);
    let mut total = Dyadic::of(owner.psi).to_bigint_over(2 * scale) - Dyadic::of(test.psi).to_bigint_over(2 * scale);
    for k in 0..3 {
        let (o, yi, ym) = (int(origin[k]), int(owner.point[k]), int(test.point[k]));
        total += (&ym - &yi) * (&o + &o - &yi - &ym);
    }
    let c = scaled_to_f64(&total, 2 * scale);
    let error = 2.0 * ROUNDOFF * c.abs() + 2.0 * UNDERFLOW;
    (c, if c.is_finite() { error } else { f64::INFINITY })
}

/// `x 2^exponent` as `f64`: truncated to its top 64 bits, rounded, then scaled (see [`offset_exact`]).
fn scaled_to_f64(x: &BigInt, exponent: i32) -> f64 {
    if x.is_zero() {
        return 0.0;
    }
    let magnitude = x.abs();
    let shift = magnitude.bits().saturating_sub(64);
    let top = (&magnitude >> shift).to_u64().expect("at most 64 bits") as f64;
    let mut value = top;
    let mut e = i64::from(exponent) + shift as i64;
    // Powers of two in steps that stay normal, so that only the last step can round (on underflow).
    while e > 0 && value.is_finite() {
        let step = e.min(1000);
        value *= 2f64.powi(step as i32);
        e -= step;
    }
    while e < 0 && value != 0.0 {
        let step = (-e).min(1000);
        value *= 2f64.powi(-(step as i32));
        e += step;
    }
    if x.is_negative() {
        -value
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    use rand::{Rng, SeedableRng};

    fn rational(x: f64) -> BigRational {
        BigRational::from_float(x).unwrap()
    }

    /// The exact `s_m(x)`.
    fn exact_value(owner: &LaguerreSite, test: &LaguerreSite, x: [f64; 3]) -> BigRational {
        let power = |s: &LaguerreSite| {
            let mut p = rational(s.psi);
            for k in 0..3 {
                let d = rational(x[k]) - rational(s.point[k]);
                p += &d * &d;
            }
            p
        };
        power(owner) - power(test)
    }

    /// Sites from 1 to 1e12 (and 1e30) away from a unit simplex, weights up to 1e24 (some cancelling the distance, as
    /// the OT solver's do): at points of the simplex the value is within its bound of the exact one, and the bound is within
    /// `2^-43` of `|c| + |g|` (the accuracy the frame promises), for every stage.
    #[test]
    fn values_are_within_their_bounds_and_accurate_at_any_distance() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut stages = [0usize; 4];
        for case in 0..3000 {
            // One case in four beyond what double-double resolves: 1e25 to 1e30 away, sites 1e-14 of that apart.
            let extreme = case % 4 == 3;
            let exponent = if extreme { rng.gen_range(25..=30) } else { rng.gen_range(0..=12) };
            let distance = 10f64.powi(exponent);
            let direction: [f64; 3] = std::array::from_fn(|_| rng.gen::<f64>() - 0.5);
            let centre: [f64; 3] = std::array::from_fn(|k| direction[k] * distance);
            let spacing = if extreme { 10f64.powi(exponent - 14) } else { 10f64.powi(rng.gen_range(-3..=1)) };
            let y = |rng: &mut rand_chacha::ChaCha8Rng| -> [f64; 3] {
                std::array::from_fn(|k| centre[k] + spacing * (rng.gen::<f64>() - 0.5))
            };
            let (yi, ym) = (y(&mut rng), y(&mut rng));
            let base = match case % 3 {
                0 => 0.0,
                1 => -(distance * distance),
                _ => 1e24 * rng.gen::<f64>(),
            };
            let owner = LaguerreSite { point: yi, psi: base + rng.gen::<f64>() * spacing, index: 0 };
            // The test weight puts the bisector through the simplex about as often as not.
            let mid: [f64; 3] = std::array::from_fn(|_| rng.gen::<f64>() - 0.5);
            let cross = exact_value(&owner, &LaguerreSite { point: ym, psi: 0.0, index: 1 }, mid);
            let psi_m = cross.to_f64().unwrap_or(0.0) + (rng.gen::<f64>() - 0.5) * spacing;
            let test = LaguerreSite { point: ym, psi: psi_m, index: 1 };
            let origin = [-0.5, -0.5, -0.5];
            let filter = PointFilter::new(owner, test, origin, 2.0);
            let coarse = PointFilter::coarse(owner, test, origin);
            stages[filter.stage as usize] += 1;
            for _ in 0..4 {
                let x: [f64; 3] = std::array::from_fn(|_| rng.gen::<f64>() - 0.5);
                let exact = exact_value(&owner, &test, x);
                for f in [&filter, &coarse] {
                    let (value, bound) = f.evaluate(x, 0.0);
                    assert!((rational(value) - &exact).abs() <= rational(bound), "case {case}: {value} {bound}");
                }
                let (_, bound) = filter.evaluate(x, 0.0);
                let range = filter.c.abs() + filter.gradient * 2.0;
                assert!(bound <= 2f64.powi(-43) * range, "case {case}: bound {bound} range {range}");
            }
        }
        assert!(stages[0] > 50 && stages[2] > 50 && stages[3] > 50, "every stage ran: {stages:?}");
    }

    /// The reach is a lower bound on the exact distance from the owner to the bisector, and close to it.
    #[test]
    fn reach_is_a_close_lower_bound() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..3000 {
            let magnitude = 10f64.powi(rng.gen_range(-6..=12));
            let yi: [f64; 3] = std::array::from_fn(|_| (rng.gen::<f64>() - 0.5) * magnitude);
            let ym: [f64; 3] = std::array::from_fn(|k| yi[k] + (rng.gen::<f64>() - 0.5) * magnitude.sqrt());
            let base = if rng.gen() { 1e24 } else { 0.0 };
            let owner = LaguerreSite { point: yi, psi: base, index: 0 };
            let test = LaguerreSite { point: ym, psi: base + (rng.gen::<f64>() - 0.5) * magnitude, index: 1 };
            let t = bisector_reach(owner, test);
            // The exact reach squared times its sign: (d^2 + dpsi)^2 / (4 d^2) with the sign of d^2 + dpsi.
            let mut d2 = rational(0.0);
            for k in 0..3 {
                let e = rational(ym[k]) - rational(yi[k]);
                d2 += &e * &e;
            }
            let numerator = &d2 + rational(test.psi) - rational(owner.psi);
            let exact_sign = numerator.is_positive();
            let exact2 = &numerator * &numerator / (&d2 * BigRational::from_integer(4.into()));
            let t2 = rational(t) * rational(t);
            if t >= 0.0 {
                assert!(exact_sign && t2 <= exact2, "{t}");
            } else if exact_sign {
                // A negative bound below a positive reach: allowed, but only within rounding of zero.
                assert!(t > -1e-6 * magnitude.sqrt(), "{t}");
            } else {
                assert!(t2 >= exact2, "{t}");
            }
        }
    }

    #[test]
    fn big_integers_convert_with_their_bound() {
        for (x, e) in [(BigInt::from(3), 0), (BigInt::from(-5) << 200, -260), (BigInt::from(7) << 10, 2000)] {
            let want = rational(x.to_f64().unwrap()) * BigRational::from_integer(2.into()).pow(e);
            let got = scaled_to_f64(&x, e);
            if got.is_finite() {
                assert!((rational(got) - &want).abs() <= rational(2.0 * ROUNDOFF * got.abs() + 2.0 * UNDERFLOW));
            }
        }
    }
}
