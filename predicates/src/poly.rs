//! The determinant and lifting polynomials every predicate is built from, written once and generic over [`Ring`].
//!
//! Every predicate is a determinant of rows translated to its last point (CGAL's and Shewchuk's form): the
//! orientation tests are `det2`/`det3` of the coordinate differences; the in-circle/in-sphere and power tests append
//! the lifted column `|p - q|^2 - (w_p - w_q)` and take `det3`/`det4` (see [`crate::predicate`]). The evaluation
//! order (2x2 minors of the first two columns, 3x3 minors, then the last column) is Shewchuk's: the 3x3 minors share
//! the 2x2 minors, which keeps both the filter's error bound and the exact stage's operation count small.

use crate::ring::Ring;

/// `a0 b1 - a1 b0`.
#[inline(always)]
fn minor2<R: Ring>(a0: &R, a1: &R, b0: &R, b1: &R) -> R {
    a0.mul(b1).sub(&a1.mul(b0))
}

/// The 3x3 minor of rows i < j < k from their third-column entries and the 2x2 minors of the first two columns:
/// `zi m_jk - zj m_ik + zk m_ij` (expansion along the third column).
#[inline(always)]
fn minor3<R: Ring>(zi: &R, zj: &R, zk: &R, mjk: &R, mik: &R, mij: &R) -> R {
    zi.mul(mjk).sub(&zj.mul(mik)).add(&zk.mul(mij))
}

/// Determinant of the 2x2 matrix with rows `r[0]`, `r[1]`.
#[inline(always)]
pub(crate) fn det2<R: Ring>(r: [[&R; 2]; 2]) -> R {
    minor2(r[0][0], r[0][1], r[1][0], r[1][1])
}

/// Determinant of the 3x3 matrix with rows `r[0..3]`.
#[inline(always)]
pub(crate) fn det3<R: Ring>(r: [[&R; 3]; 3]) -> R {
    let m01 = minor2(r[0][0], r[0][1], r[1][0], r[1][1]);
    let m02 = minor2(r[0][0], r[0][1], r[2][0], r[2][1]);
    let m12 = minor2(r[1][0], r[1][1], r[2][0], r[2][1]);
    minor3(r[0][2], r[1][2], r[2][2], &m12, &m02, &m01)
}

/// Determinant of the 4x4 matrix with rows `r[0..4]`, expanded along the last column.
#[inline(always)]
pub(crate) fn det4<R: Ring>(r: [[&R; 4]; 4]) -> R {
    let m = |i: usize, j: usize| minor2(r[i][0], r[i][1], r[j][0], r[j][1]);
    let (m01, m02, m03, m12, m13, m23) = (m(0, 1), m(0, 2), m(0, 3), m(1, 2), m(1, 3), m(2, 3));
    let z = |i: usize| r[i][2];
    let c0 = minor3(z(1), z(2), z(3), &m23, &m13, &m12);
    let c1 = minor3(z(0), z(2), z(3), &m23, &m03, &m02);
    let c2 = minor3(z(0), z(1), z(3), &m13, &m03, &m01);
    let c3 = minor3(z(0), z(1), z(2), &m12, &m02, &m01);
    let l = |i: usize| r[i][3];
    l(1).mul(&c1).sub(&l(0).mul(&c0)).add(&l(3).mul(&c3).sub(&l(2).mul(&c2)))
}

/// The lifted coordinate of a translated 2D point: `dx^2 + dy^2`.
#[inline(always)]
pub(crate) fn lift2<R: Ring>(dx: &R, dy: &R) -> R {
    dx.mul(dx).add(&dy.mul(dy))
}

/// The lifted coordinate of a translated 3D point: `(dx^2 + dy^2) + dz^2`.
#[inline(always)]
pub(crate) fn lift3<R: Ring>(dx: &R, dy: &R, dz: &R) -> R {
    lift2(dx, dy).add(&dz.mul(dz))
}

/// The power-lifted coordinate of a translated weighted 2D point: `(dx^2 + dy^2) - dw`.
#[inline(always)]
pub(crate) fn power_lift2<R: Ring>(dx: &R, dy: &R, dw: &R) -> R {
    lift2(dx, dy).sub(dw)
}

/// The power-lifted coordinate of a translated weighted 3D point: `((dx^2 + dy^2) + dz^2) - dw`.
#[inline(always)]
pub(crate) fn power_lift3<R: Ring>(dx: &R, dy: &R, dz: &R, dw: &R) -> R {
    lift3(dx, dy, dz).sub(dw)
}
