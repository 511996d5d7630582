//! The answer of every predicate: the sign of a determinant.

use std::ops::Neg;

/// The sign of the exact value of a predicate's polynomial.
///
/// For the orientation tests `Positive` means counter-clockwise (2D) or "the last point is below the plane of the
/// first three" (3D, Shewchuk's convention); for the in-circle/in-sphere and power tests it means the last point
/// lies inside (is in conflict with) the circle/sphere of the others, when those are positively oriented.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    /// The value is strictly negative.
    Negative,
    /// The value is exactly zero: the input is degenerate for this predicate.
    Zero,
    /// The value is strictly positive.
    Positive,
}

impl Sign {
    /// The sign of an `f64` (zero for both signed zeros).
    ///
    /// ```
    /// use monge_predicates::Sign;
    /// assert_eq!(Sign::of_f64(-0.0), Sign::Zero);
    /// assert_eq!(Sign::of_f64(2.5), Sign::Positive);
    /// ```
    #[inline]
    pub fn of_f64(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The sign of an `i32`: -1, 0 or 1 in, `Negative`, `Zero` or `Positive` out.
    #[inline]
    pub fn of_i32(x: i32) -> Sign {
        match x.cmp(&0) {
            std::cmp::Ordering::Less => Sign::Negative,
            std::cmp::Ordering::Equal => Sign::Zero,
            std::cmp::Ordering::Greater => Sign::Positive,
        }
    }

    /// -1, 0 or 1.
    #[inline]
    pub fn to_i32(self) -> i32 {
        match self {
            Sign::Negative => -1,
            Sign::Zero => 0,
            Sign::Positive => 1,
        }
    }

    /// `true` for [`Sign::Zero`].
    #[inline]
    pub fn is_zero(self) -> bool {
        self == Sign::Zero
    }
}

impl Neg for Sign {
    type Output = Sign;
    #[inline]
    fn neg(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
}

impl std::ops::Mul for Sign {
    type Output = Sign;
    #[inline]
    fn mul(self, rhs: Sign) -> Sign {
        Sign::of_i32(self.to_i32() * rhs.to_i32())
    }
}
