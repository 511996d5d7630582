//! Symbolic perturbation of the weights only, for regular triangulations (Devillers and Teillaud,
//! "Perturbations for Delaunay and weighted Delaunay 3D triangulations", Computational Geometry 44(3), 2011).
//!
//! [`crate::power_insphere_sos`] perturbs coordinates too, which resolves every tie but also moves coplanar points
//! off their plane: a triangulation built on it can have flat tetrahedra on a planar hull face. Perturbing only the
//! weights keeps every orientation exact. The perturbation is the one of the Laguerre side tests
//! ([`crate::laguerre_side`]): `psi_k + ε^(k+1)`, that is the weight `w_k = -psi_k` lowered, the smallest index
//! most. A regular triangulation built on it is then exactly dual to the clipped Laguerre cells, ties included: its
//! edges are the pairs of cells that share a facet under that perturbation, which the clipping loop relies on to
//! find every bisector. (An earlier perturbation raised the weights, the largest index most; on a soup triangle lying
//! in the bisector plane of two sites, it gave the triangulation a neighbour the clipping never met, and a piece of
//! the triangle went missing.)
//!
//! The power test is the homogeneous determinant of rows `(p, |p|^2 - w, 1)` (`(x, y, x^2 + y^2 - w, 1)` in the
//! plane), linear in the weight column, with derivative `(-1)^k orient3d(the other four points, in order)` for the
//! `k`-th of five points (`(-1)^(k+1) orient2d(the other three)` for the `k`-th of four in the plane); so a tie is
//! the sign of minus the first non-zero derivative taken by increasing index. It is `Zero` only if all the points
//! are coplanar (collinear), which never happens for the corners of a cell and one more point.

use crate::{orient2d, orient3d, power_incircle, power_insphere, Sign};

/// [`power_insphere`] (weighted points `[x, y, z, w]`) with ties broken by the Laguerre perturbation `w_k -
/// ε^(k+1)` of the weight of the point with index `ids[k]`: never `Zero` unless the five points are coplanar, and
/// equal to the unperturbed sign whenever that is not `Zero`.
///
/// ```
/// use monge_predicates::{power_insphere, power_insphere_laguerre_sos, Sign};
/// // Five cospherical points with zero weights: a tie, broken consistently by index.
/// let p = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
/// assert_eq!(power_insphere(p[0], p[1], p[2], p[3], p[4]), Sign::Zero);
/// let s = power_insphere_laguerre_sos(p[0], p[1], p[2], p[3], p[4], [0, 1, 2, 3, 4]);
/// assert_ne!(s, Sign::Zero);
/// assert_eq!(power_insphere_laguerre_sos(p[1], p[0], p[2], p[3], p[4], [1, 0, 2, 3, 4]), -s);
/// ```
pub fn power_insphere_laguerre_sos(
    a: [f64; 4],
    b: [f64; 4],
    c: [f64; 4],
    d: [f64; 4],
    e: [f64; 4],
    ids: [u32; 5],
) -> Sign {
    power_insphere_laguerre_sos_lazy(a, b, c, d, e, || ids)
}

/// [`power_insphere_laguerre_sos`] with the indices computed only on a tie, for callers to whom they cost lookups.
///
/// ```
/// use monge_predicates::{power_insphere_laguerre_sos, power_insphere_laguerre_sos_lazy};
/// let p = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
/// let lazy = power_insphere_laguerre_sos_lazy(p[0], p[1], p[2], p[3], p[4], || [4, 3, 2, 1, 0]);
/// assert_eq!(lazy, power_insphere_laguerre_sos(p[0], p[1], p[2], p[3], p[4], [4, 3, 2, 1, 0]));
/// ```
#[inline]
pub fn power_insphere_laguerre_sos_lazy(
    a: [f64; 4],
    b: [f64; 4],
    c: [f64; 4],
    d: [f64; 4],
    e: [f64; 4],
    ids: impl FnOnce() -> [u32; 5],
) -> Sign {
    match power_insphere(a, b, c, d, e) {
        Sign::Zero => perturbed_tie(&[a, b, c, d, e], ids()),
        s => s,
    }
}

#[cold]
fn perturbed_tie(points: &[[f64; 4]; 5], ids: [u32; 5]) -> Sign {
    let mut order = [0usize, 1, 2, 3, 4];
    order.sort_unstable_by_key(|&i| ids[i]);
    for i in order {
        let mut rest = [[0.0; 3]; 4];
        for (slot, j) in rest.iter_mut().zip((0..5).filter(|&j| j != i)) {
            *slot = [points[j][0], points[j][1], points[j][2]];
        }
        let o = orient3d(rest[0], rest[1], rest[2], rest[3]);
        if o != Sign::Zero {
            // d/dw_i has the sign (-1)^i o, and the weight goes down.
            return if i % 2 == 0 { -o } else { o };
        }
    }
    Sign::Zero
}

/// [`power_incircle`] (weighted points `[x, y, w]`, `Positive` for a conflict with the power circle of
/// counter-clockwise `a, b, c`) with ties broken by the Laguerre perturbation `w_k - ε^(k+1)` of the weight of the
/// point with index `ids[k]`: never `Zero` unless the four points are collinear, which never happens for the
/// corners of a triangle and a fourth point, and equal to the unperturbed sign whenever that is not `Zero`.
///
/// The determinant of rows `(x, y, x^2 + y^2 - w, 1)` is linear in each weight with derivative
/// `(-1)^(k+1) orient2d(the other three, in order)` for the `k`-th argument, so a tie is the sign of minus the
/// first non-zero derivative taken by increasing index.
///
/// ```
/// use monge_predicates::{power_incircle, power_incircle_laguerre_sos, Sign};
/// // Four cocircular points with zero weights: a tie, broken consistently by index.
/// let p = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
/// assert_eq!(power_incircle(p[0], p[1], p[2], p[3]), Sign::Zero);
/// // The first index is perturbed most: lowering the weight of the circle's point 0 pushes d inside.
/// assert_eq!(power_incircle_laguerre_sos(p[0], p[1], p[2], p[3], [0, 1, 2, 3]), Sign::Positive);
/// // Lowering d's own weight first pushes it out.
/// assert_eq!(power_incircle_laguerre_sos(p[0], p[1], p[2], p[3], [1, 2, 3, 0]), Sign::Negative);
/// ```
#[inline]
pub fn power_incircle_laguerre_sos(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], ids: [u32; 4]) -> Sign {
    match power_incircle(a, b, c, d) {
        Sign::Zero => planar_tie(&[a, b, c, d], ids),
        s => s,
    }
}

#[cold]
fn planar_tie(points: &[[f64; 3]; 4], ids: [u32; 4]) -> Sign {
    let mut order = [0usize, 1, 2, 3];
    order.sort_unstable_by_key(|&i| ids[i]);
    for i in order {
        let mut rest = [[0.0; 2]; 3];
        for (slot, j) in rest.iter_mut().zip((0..4).filter(|&j| j != i)) {
            *slot = [points[j][0], points[j][1]];
        }
        let o = orient2d(rest[0], rest[1], rest[2]);
        if o != Sign::Zero {
            // d/dw_i has the sign (-1)^(i+1) o, and the weight goes down.
            return if i % 2 == 1 { -o } else { o };
        }
    }
    Sign::Zero
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tie_break_is_the_sign_of_a_small_weight_decrease() {
        // Cospherical integer points (radius 13) with zero weights: lower one weight by 2^-30 at a time (exact)
        // and compare with the perturbation, which lowers the smallest index first.
        let p: [[f64; 4]; 5] = [
            [3.0, 4.0, 12.0, 0.0],
            [5.0, 12.0, 0.0, 0.0],
            [-12.0, 0.0, 5.0, 0.0],
            [0.0, -13.0, 0.0, 0.0],
            [4.0, -3.0, -12.0, 0.0],
        ];
        assert_eq!(power_insphere(p[0], p[1], p[2], p[3], p[4]), Sign::Zero);
        for i in 0..5 {
            let mut q = p;
            q[i][3] -= 2f64.powi(-30);
            let lowered = power_insphere(q[0], q[1], q[2], q[3], q[4]);
            assert_ne!(lowered, Sign::Zero);
            // Give point i the smallest index: it is perturbed first.
            let mut ids = [10, 11, 12, 13, 14];
            ids[i] = 0;
            assert_eq!(power_insphere_laguerre_sos(p[0], p[1], p[2], p[3], p[4], ids), lowered, "point {i}");
        }
    }

    #[test]
    fn coplanar_points_stay_tied_and_permutations_flip_the_sign() {
        let flat = [
            [0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0],
            [2.0, 3.0, 0.0, 0.0],
        ];
        assert_eq!(
            power_insphere_laguerre_sos(flat[0], flat[1], flat[2], flat[3], flat[4], [0, 1, 2, 3, 4]),
            Sign::Zero
        );
        let cube: Vec<[f64; 4]> = (0..8).map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64, 0.0]).collect();
        // A tetrahedron of the cube and a fifth cube vertex: cospherical, never coplanar.
        let (t, e) = ([cube[0], cube[1], cube[2], cube[4]], cube[7]);
        let s = power_insphere_laguerre_sos(t[0], t[1], t[2], t[3], e, [0, 1, 2, 4, 7]);
        assert_ne!(s, Sign::Zero);
        assert_eq!(power_insphere_laguerre_sos(t[1], t[0], t[2], t[3], e, [1, 0, 2, 4, 7]), -s);
        assert_eq!(power_insphere_laguerre_sos(t[1], t[2], t[0], t[3], e, [1, 2, 0, 4, 7]), s);
    }

    #[test]
    fn the_planar_tie_break_is_the_sign_of_a_small_weight_decrease() {
        // Cocircular integer points (radius 5) with zero weights: lower one weight by 2^-30 at a time (exact) and
        // compare with the perturbation, which lowers the smallest index first.
        let p: [[f64; 3]; 4] = [[3.0, 4.0, 0.0], [-4.0, 3.0, 0.0], [-3.0, -4.0, 0.0], [5.0, 0.0, 0.0]];
        assert_eq!(power_incircle(p[0], p[1], p[2], p[3]), Sign::Zero);
        for i in 0..4 {
            let mut q = p;
            q[i][2] -= 2f64.powi(-30);
            let lowered = power_incircle(q[0], q[1], q[2], q[3]);
            assert_ne!(lowered, Sign::Zero);
            let mut ids = [10, 11, 12, 13];
            ids[i] = 0;
            assert_eq!(power_incircle_laguerre_sos(p[0], p[1], p[2], p[3], ids), lowered, "point {i}");
        }
        // Collinear points stay tied; a transposition of the circle's points flips the sign.
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 1.0], [3.0, 0.0, 0.0]];
        assert_eq!(power_incircle_laguerre_sos(line[0], line[1], line[2], line[3], [0, 1, 2, 3]), Sign::Zero);
        let s = power_incircle_laguerre_sos(p[0], p[1], p[2], p[3], [3, 1, 2, 0]);
        assert_eq!(power_incircle_laguerre_sos(p[1], p[0], p[2], p[3], [1, 3, 2, 0]), -s);
    }
}
