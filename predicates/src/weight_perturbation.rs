//! Symbolic perturbation of the weights only, for regular triangulations (Devillers and Teillaud,
//! "Perturbations for Delaunay and weighted Delaunay 3D triangulations", Computational Geometry 44(3), 2011).
//!
//! [`crate::power_insphere_sos`] perturbs coordinates too, which resolves every tie but also moves coplanar points
//! off their plane: a triangulation built on it can have flat tetrahedra on a planar hull face. Perturbing only the
//! weights, `w_i + ε_i` with the largest index perturbed most, keeps every orientation exact. The power test is the
//! homogeneous determinant of rows `(p, |p|^2 - w, 1)`, linear in each weight with derivative
//! `∂/∂w_i = (-1)^i orient3d(the other four points, in order)`; so a tie is broken by the first non-zero of these
//! orientations, taken by decreasing index. It is `Zero` only if all five points are coplanar, which never happens
//! for the vertices of a tetrahedron and a fifth point.

use crate::{orient3d, power_insphere, Sign};

/// [`power_insphere`] with ties broken by perturbing the weights by index (Devillers–Teillaud): never `Zero`
/// unless the five points are coplanar, and equal to the unperturbed sign whenever that is not `Zero`.
///
/// ```
/// use monge_predicates::{power_insphere, power_insphere_weight_sos, Sign};
/// // Five cospherical points with zero weights: a tie, broken consistently by index.
/// let p = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
/// assert_eq!(power_insphere(p[0], p[1], p[2], p[3], p[4]), Sign::Zero);
/// let s = power_insphere_weight_sos(p[0], p[1], p[2], p[3], p[4], [0, 1, 2, 3, 4]);
/// assert_ne!(s, Sign::Zero);
/// assert_eq!(power_insphere_weight_sos(p[1], p[0], p[2], p[3], p[4], [1, 0, 2, 3, 4]), -s);
/// ```
pub fn power_insphere_weight_sos(
    a: [f64; 4],
    b: [f64; 4],
    c: [f64; 4],
    d: [f64; 4],
    e: [f64; 4],
    ids: [u32; 5],
) -> Sign {
    power_insphere_weight_sos_lazy(a, b, c, d, e, || ids)
}

/// [`power_insphere_weight_sos`] with the indices computed only on a tie, for callers to whom they cost lookups.
///
/// ```
/// use monge_predicates::{power_insphere_weight_sos, power_insphere_weight_sos_lazy};
/// let p = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
/// let lazy = power_insphere_weight_sos_lazy(p[0], p[1], p[2], p[3], p[4], || [4, 3, 2, 1, 0]);
/// assert_eq!(lazy, power_insphere_weight_sos(p[0], p[1], p[2], p[3], p[4], [4, 3, 2, 1, 0]));
/// ```
#[inline]
pub fn power_insphere_weight_sos_lazy(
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
    order.sort_unstable_by_key(|&i| std::cmp::Reverse(ids[i]));
    for i in order {
        let mut rest = [[0.0; 3]; 4];
        for (slot, j) in rest.iter_mut().zip((0..5).filter(|&j| j != i)) {
            *slot = [points[j][0], points[j][1], points[j][2]];
        }
        let o = orient3d(rest[0], rest[1], rest[2], rest[3]);
        if o != Sign::Zero {
            return if i % 2 == 0 { o } else { -o };
        }
    }
    Sign::Zero
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tie_break_is_the_sign_of_a_small_weight_increase() {
        // Cospherical integer points (radius 13) with zero weights: increase one weight by 2^-30 at a time (exact)
        // and compare with the derivative the perturbation uses.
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
            q[i][3] += 2f64.powi(-30);
            let bumped = power_insphere(q[0], q[1], q[2], q[3], q[4]);
            // Give point i the largest index: it is perturbed first.
            let mut ids = [0, 1, 2, 3, 4];
            ids[i] = 10;
            assert_eq!(power_insphere_weight_sos(p[0], p[1], p[2], p[3], p[4], ids), bumped, "point {i}");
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
        assert_eq!(power_insphere_weight_sos(flat[0], flat[1], flat[2], flat[3], flat[4], [0, 1, 2, 3, 4]), Sign::Zero);
        let cube: Vec<[f64; 4]> = (0..8).map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64, 0.0]).collect();
        // A tetrahedron of the cube and a fifth cube vertex: cospherical, never coplanar.
        let (t, e) = ([cube[0], cube[1], cube[2], cube[4]], cube[7]);
        let s = power_insphere_weight_sos(t[0], t[1], t[2], t[3], e, [0, 1, 2, 4, 7]);
        assert_ne!(s, Sign::Zero);
        assert_eq!(power_insphere_weight_sos(t[1], t[0], t[2], t[3], e, [1, 0, 2, 4, 7]), -s);
        assert_eq!(power_insphere_weight_sos(t[1], t[2], t[0], t[3], e, [1, 2, 0, 4, 7]), s);
    }
}
