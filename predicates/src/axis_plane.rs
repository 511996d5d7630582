//! An exact shortcut for power tests where four of the five points share one coordinate.
//!
//! A restricted diagram of a planar soup triangulates coplanar sites inside far auxiliary sites, so the power test
//! often has the query point and three vertices on the plane `z = const` and the fourth vertex far off it. The
//! semi-static filter bounds the error by the column maxima, which the far vertex inflates, while the determinant
//! itself is small: the filter fails and the double-double stage runs. But after translating by the query point
//! the `z` column is then zero except in one row `k`, and the Laplace expansion along it is an exact identity:
//!
//! `det4 = (-1)^(k + c) dz_k det3(the other three rows, columns (x, y, lift))`
//!
//! where the 3x3 minor is exactly the 2D power test of those three points about the query point (for rows whose
//! `dz` is zero the 3D lift `dx^2 + dy^2 + dz^2 - dw` equals the 2D one). The 2D test has its own filter, with
//! maxima from the plane only. A translated entry is zero exactly when the coordinates are equal (a floating-point
//! difference is zero only if the exact one is), and its sign is the exact difference's sign, so the shortcut
//! decides exactly what the 3D determinant's sign is. The same holds for a shared `x` or `y`.

use crate::{power_incircle, Sign};

/// The sign of [`crate::power_insphere`] from the 2D power test when exactly one of `a, b, c, d` differs from `e`
/// in some coordinate `c` (and the other three equal `e` there); `None` otherwise.
#[inline]
pub(crate) fn power_insphere_by_axis_plane(
    a: [f64; 4],
    b: [f64; 4],
    c: [f64; 4],
    d: [f64; 4],
    e: [f64; 4],
) -> Option<Sign> {
    let rows = [a, b, c, d];
    for axis in 0..3 {
        let mut off = None;
        let mut count = 0;
        for (k, r) in rows.iter().enumerate() {
            if r[axis] != e[axis] {
                off = Some(k);
                count += 1;
            }
        }
        let (Some(k), 1) = (off, count) else { continue };
        // The other two coordinates, in increasing order, and the weight: the 2D weighted points.
        let (u, v) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let flat = |p: [f64; 4]| [p[u], p[v], p[3]];
        let mut minor = [[0.0; 3]; 3];
        for (slot, r) in minor.iter_mut().zip(rows.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, r)| r)) {
            *slot = flat(*r);
        }
        let planar = power_incircle(minor[0], minor[1], minor[2], flat(e));
        let dz = if rows[k][axis] > e[axis] { Sign::Positive } else { Sign::Negative };
        let cofactor = if (k + axis) % 2 == 0 { Sign::Positive } else { Sign::Negative };
        return Some(cofactor * dz * planar);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*, uniform in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn the_shortcut_agrees_with_the_exact_determinant() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut decided = 0;
        for case in 0..20_000 {
            let axis = case % 3;
            let plane = [0.5, -3.25, 1e-3][case % 3];
            // Five points, four on the plane (sometimes cocircular-ish on a grid), one of them moved far off it.
            let mut p = [[0.0f64; 4]; 5];
            for q in p.iter_mut() {
                for x in q.iter_mut().take(3) {
                    *x = if case % 4 == 0 { (rng.unit() * 8.0).floor() / 4.0 } else { rng.unit() };
                }
                q[axis] = plane;
                q[3] = if case % 5 == 0 { 0.0 } else { 1e-2 * rng.unit() };
            }
            let far = (case / 3) % 4;
            p[far][axis] = plane + if case % 2 == 0 { 20.0 } else { -7.5 };
            let got = power_insphere_by_axis_plane(p[0], p[1], p[2], p[3], p[4]).expect("one point off the plane");
            // The exact stage evaluates the 4x4 determinant itself, in big integers.
            assert_eq!(got, crate::exact::power_insphere(p[0], p[1], p[2], p[3], p[4]), "case {case}: {p:?}");
            decided += 1;
        }
        assert_eq!(decided, 20_000);
        // Not applicable: no coordinate shared by four, or all five on the plane (the filter's zero column).
        let generic = [
            [0.1, 0.2, 0.3, 0.0],
            [1.0, 0.0, 0.5, 0.0],
            [0.0, 1.0, 0.25, 0.0],
            [0.3, 0.3, 1.0, 0.0],
            [0.2, 0.1, 0.7, 0.0],
        ];
        assert_eq!(power_insphere_by_axis_plane(generic[0], generic[1], generic[2], generic[3], generic[4]), None);
    }
}
