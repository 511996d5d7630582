//! # monge-predicates
//!
//! Filtered exact geometric predicates with symbolic perturbation: the one place in monge where robustness is
//! decided. Every predicate returns the [`Sign`] of the exact real value of its polynomial at the given floats,
//! for **every finite `f64` input**, including magnitudes where products overflow or underflow (1e-300, 1e+150,
//! subnormals). Nothing above this crate compares a float against an epsilon to decide combinatorics.
//!
//! ## The predicates
//! | function | value whose sign is returned | positive when |
//! |---|---|---|
//! | [`orient2d`]`(a, b, c)` | `det[a - c; b - c]` | a, b, c counter-clockwise |
//! | [`orient3d`]`(a, b, c, d)` | `det[a - d; b - d; c - d]` | d below the plane of a, b, c (counter-clockwise seen from above) |
//! | [`incircle`]`(a, b, c, d)` | `det` of rows `(p - d, |p - d|^2)` | d inside the circle of counter-clockwise a, b, c |
//! | [`insphere`]`(a, b, c, d, e)` | `det` of rows `(p - e, |p - e|^2)` | e inside the sphere of a, b, c, d with `orient3d(a, b, c, d) > 0` |
//! | [`power_incircle`]`(a, b, c, d)` | rows `(p - d, |p - d|^2 - (w_p - w_d))` | weighted d in conflict with the power circle of a, b, c |
//! | [`power_insphere`]`(a, b, c, d, e)` | rows `(p - e, |p - e|^2 - (w_p - w_e))` | weighted e in conflict with the power sphere of a, b, c, d |
//!
//! Signs follow Shewchuk's conventions (those of the `robust` crate). Weighted points are `[x, y, w]` and
//! `[x, y, z, w]`, with power distance `|x - p|^2 - w`; with zero weights the power tests equal the unweighted ones.
//! Inputs must be finite: non-finite input is the caller's to reject (checked by `debug_assert!` only).
//!
//! ## Stages
//! Each predicate is written once, as a polynomial generic over a ring (`predicate.rs`, `poly.rs`), and evaluated
//! 1. by a semi-static filter ([`filter`]): CGAL's translate-to-the-last-point form with per-column maxima and an
//!    error bound derived by running the same polynomial on an abstract error domain (`filter_bound.rs`);
//! 2. when the filter cannot decide, exactly ([`exact`]): the floats are integers over a common power of two, so the
//!    polynomial is evaluated in fixed-size stack integers (no heap), sized beforehand by evaluating it on bit
//!    widths; only exponent spreads of hundreds of binary orders of magnitude take heap big integers.
//!
//! ## Symbolic perturbation
//! The `_sos` variants ([`orient3d_sos`], [`power_insphere_sos`], ...) take the points' indices and never return
//! [`Sign::Zero`] for distinct indices (Simulation of Simplicity keyed by index; see [`sos`](crate::orient2d_sos)):
//! ```
//! use monge_predicates::{insphere, insphere_sos, Sign};
//! // Five points on the unit sphere: exactly cospherical.
//! let (a, b, c, d, e) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]);
//! assert_eq!(insphere(a, b, c, d, e), Sign::Zero);
//! let s = insphere_sos(a, b, c, d, e, [0, 1, 2, 3, 4]);
//! assert_ne!(s, Sign::Zero);
//! assert_eq!(insphere_sos(b, a, c, d, e, [1, 0, 2, 3, 4]), -s);
//! ```
//!
//! [`power_insphere_laguerre_sos`] perturbs the weights only (Devillers–Teillaud), which keeps orientations exact:
//! regular triangulations use it, so that no flat tetrahedron appears on a planar hull face; its perturbation is the
//! Laguerre side tests' one, so that the triangulation is dual to the clipped cells.
//!
//! The `oracle` feature adds `oracle` (exact rationals, independent code) and `families` (degenerate input
//! generators) for tests, fuzzing and benchmarks.

#![warn(missing_docs)]
// `is_multiple_of` is newer than the minimum supported Rust version.
#![allow(unknown_lints, clippy::manual_is_multiple_of)]

mod axis_plane;
mod bisector;
mod double_double;
mod dyadic;
pub mod exact;
#[cfg(feature = "oracle")]
pub mod families;
pub mod filter;
#[cfg(test)]
mod filter_bound;
#[cfg(feature = "oracle")]
pub mod fuzzing;
mod laguerre;
#[cfg(feature = "oracle")]
pub mod oracle;
mod poly;
mod predicate;
pub mod refined;
mod ring;
mod sign;
mod small_integers;
mod sos;
mod stack_int;
mod weight_perturbation;
mod width;

pub use bisector::{bisector_reach, FrameOrigin, PointFilter};
pub use laguerre::{laguerre_corner_side, laguerre_side, LaguerreFrame, LaguerreSite, PreparedVertex};
pub use sign::Sign;
pub use sos::{incircle_sos, insphere_sos, orient2d_sos, orient3d_sos, power_incircle_sos, power_insphere_sos};
pub use weight_perturbation::{
    power_incircle_laguerre_sos, power_insphere_laguerre_sos, power_insphere_laguerre_sos_lazy,
};

macro_rules! debug_assert_finite {
    ($($p:expr),*) => {
        debug_assert!([$(&$p[..]),*].iter().all(|p| p.iter().all(|x| x.is_finite())), "predicate input must be finite")
    };
}

/// Stage one, then the double-double stage, then the exact stage; but input whose every value has a short mantissa
/// (at most 26 significant bits: lattices, grids, small integers scaled by powers of two) goes from stage one straight
/// to the exact stage, whose native-integer path is cheap on it, since the double-double stage can only fail there:
/// the `f64` filter is nearly exact on such input, so what it leaves undecided is (nearly) exactly degenerate.
macro_rules! staged {
    ($name:ident; $($arg:ident: $ty:ty),+) => {
        staged!($name, first |$(_: $ty),+| None; $($arg: $ty),+)
    };
    ($name:ident, first $shortcut:expr; $($arg:ident: $ty:ty),+) => {{
        // The later stages run rarely: kept out of line so that the filter inlines into hot loops whole.
        #[cold]
        #[inline(never)]
        fn later_stages($($arg: $ty),+) -> Sign {
            let shortcut: fn($($ty),+) -> Option<Sign> = $shortcut;
            if let Some(sign) = shortcut($($arg),+) {
                return sign;
            }
            if short_mantissas(&[$(&$arg[..]),+]) {
                exact::$name($($arg),+)
            } else {
                match refined::$name($($arg),+) {
                    Some(sign) => sign,
                    None => exact::$name($($arg),+),
                }
            }
        }
        match filter::$name($($arg),+) {
            Some(sign) => sign,
            None => later_stages($($arg),+),
        }
    }};
}

/// Whether every value has its 27 lowest mantissa bits clear.
#[inline]
fn short_mantissas(points: &[&[f64]]) -> bool {
    points.iter().all(|p| p.iter().all(|x| x.to_bits() & ((1 << 27) - 1) == 0))
}

/// Orientation of three points in the plane: `Positive` when a, b, c are counter-clockwise.
///
/// ```
/// use monge_predicates::{orient2d, Sign};
/// assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
/// assert_eq!(orient2d([0.1, 0.1], [0.2, 0.2], [0.30000000000000004, 0.30000000000000004]), Sign::Zero);
/// ```
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    debug_assert_finite!(a, b, c);
    staged!(orient2d; a: [f64; 2], b: [f64; 2], c: [f64; 2])
}

/// Orientation of four points in space: `Positive` when d lies below the plane of a, b, c, "below" meaning that
/// a, b, c appear counter-clockwise seen from above (the sign of `det[a - d; b - d; c - d]`).
///
/// ```
/// use monge_predicates::{orient3d, Sign};
/// let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
/// assert_eq!(orient3d(a, b, c, [0.0, 0.0, -1.0]), Sign::Positive);
/// assert_eq!(orient3d(a, b, c, [1e-300, 1e-300, 0.0]), Sign::Zero);
/// assert_eq!(orient3d(a, b, c, [0.3, 0.3, 5e-324]), Sign::Negative);
/// ```
#[inline]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    debug_assert_finite!(a, b, c, d);
    staged!(orient3d, first small_integers::orient3d; a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3])
}

/// In-circle test: `Positive` when d lies inside the circle through counter-clockwise a, b, c.
///
/// ```
/// use monge_predicates::{incircle, Sign};
/// let (a, b, c) = ([1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]);
/// assert_eq!(incircle(a, b, c, [0.0, 0.5]), Sign::Positive);
/// assert_eq!(incircle(a, b, c, [0.0, -1.0]), Sign::Zero);
/// ```
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Sign {
    debug_assert_finite!(a, b, c, d);
    staged!(incircle; a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2])
}

/// In-sphere test: `Positive` when e lies inside the sphere through a, b, c, d, for `orient3d(a, b, c, d)`
/// positive (the sign flips with the orientation).
///
/// ```
/// use monge_predicates::{insphere, orient3d, Sign};
/// let (a, b, c, d) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]);
/// let o = orient3d(a, b, c, d);
/// assert_eq!(insphere(a, b, c, d, [0.0, 0.0, 0.0]), o);
/// assert_eq!(insphere(a, b, c, d, [2.0, 0.0, 0.0]), -o);
/// ```
#[inline]
pub fn insphere(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> Sign {
    debug_assert_finite!(a, b, c, d, e);
    staged!(insphere; a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3])
}

/// Power test in the plane for weighted points `[x, y, w]`: `Positive` when d is in conflict with the power
/// circle of counter-clockwise a, b, c (its power distance to the circle orthogonal to them is negative).
///
/// ```
/// use monge_predicates::{incircle, power_incircle, Sign};
/// let (a, b, c) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]);
/// // On the unit circle with zero weight: degenerate, as for incircle.
/// assert_eq!(power_incircle(a, b, c, [0.0, -1.0, 0.0]), Sign::Zero);
/// // A positive weight pushes it into conflict, a negative one out.
/// assert_eq!(power_incircle(a, b, c, [0.0, -1.0, 0.25]), Sign::Positive);
/// assert_eq!(power_incircle(a, b, c, [0.0, -1.0, -0.25]), Sign::Negative);
/// ```
#[inline]
pub fn power_incircle(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    debug_assert_finite!(a, b, c, d);
    staged!(power_incircle; a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3])
}

/// Power test in space for weighted points `[x, y, z, w]`: `Positive` when e is in conflict with the power
/// sphere of a, b, c, d, for `orient3d(a, b, c, d)` positive. With zero weights it is [`insphere`].
///
/// ```
/// use monge_predicates::{power_insphere, Sign};
/// let (a, b, c, d) = ([0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]);
/// // orient3d(a, b, c, d) < 0 here, so conflict reads Negative.
/// assert_eq!(power_insphere(a, b, c, d, [0.25, 0.25, 0.25, 0.0]), Sign::Negative);
/// assert_eq!(power_insphere(a, b, c, d, [1.0, 1.0, 0.0, 0.0]), Sign::Zero);
/// assert_eq!(power_insphere(a, b, c, d, [1.0, 1.0, 0.0, 1e-9]), Sign::Negative);
/// ```
#[inline]
pub fn power_insphere(a: [f64; 4], b: [f64; 4], c: [f64; 4], d: [f64; 4], e: [f64; 4]) -> Sign {
    debug_assert_finite!(a, b, c, d, e);
    staged!(power_insphere, first |a, b, c, d, e| small_integers::power_insphere(a, b, c, d, e)
        .or_else(|| axis_plane::power_insphere_by_axis_plane(a, b, c, d, e)); a: [f64; 4], b: [f64; 4], c: [f64; 4], d: [f64; 4], e: [f64; 4])
}
