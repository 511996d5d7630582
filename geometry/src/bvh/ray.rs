//! Ray casts against a triangle soup.

use super::closest::TriangleBvh;
use crate::mesh::{cross, dot, sub, Point3};

/// The first intersection of a ray with a triangle soup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// The triangle hit (the smallest id among hits at the same `t`).
    pub triangle: u32,
    /// Ray parameter of the hit: the point is `origin + t * direction`.
    pub t: f64,
    /// Barycentric coordinates of the hit in the triangle.
    pub barycentric: [f64; 3],
}

/// Möller–Trumbore in `f64`, edges included; `None` for parallel rays and degenerate triangles.
fn intersect(o: Point3, d: Point3, a: Point3, b: Point3, c: Point3) -> Option<(f64, [f64; 3])> {
    let (e1, e2) = (sub(b, a), sub(c, a));
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = sub(o, a);
    let u = dot(tv, pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = cross(tv, e1);
    let v = dot(d, qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = dot(e2, qv) * inv;
    Some((t, [1.0 - u - v, u, v]))
}

/// Parameter interval of the ray inside the box, widened slightly (candidates only).
fn slab(o: Point3, d: Point3, lo: Point3, hi: Point3) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k] < lo[k] || o[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        t0 = t0.max(a - a.abs() * 1e-9 - 1e-300);
        t1 = t1.min(b + b.abs() * 1e-9 + 1e-300);
    }
    (t0 <= t1).then_some((t0, t1))
}

impl TriangleBvh {
    fn ray_candidate(&self, o: Point3, d: Point3, t_max: f64, tri: u32, best: &mut Option<RayHit>) {
        let [a, b, c] = self.corners(tri);
        if let Some((t, bary)) = intersect(o, d, a, b, c) {
            if !(t >= 0.0 && t <= t_max) {
                return;
            }
            let better = match best {
                None => true,
                Some(h) => t < h.t || (t == h.t && tri < h.triangle),
            };
            if better {
                *best = Some(RayHit { triangle: tri, t, barycentric: bary });
            }
        }
    }

    /// First hit of the ray `origin + t * direction`, `0 <= t <= t_max`.
    pub fn ray_cast(&self, origin: Point3, direction: Point3, t_max: f64) -> Option<RayHit> {
        let mut best: Option<RayHit> = None;
        let best_t = std::cell::Cell::new(t_max);
        self.tree.traverse(
            |b| match slab(origin, direction, b.lo, b.hi) {
                Some((t0, t1)) if t1 >= 0.0 && t0 <= best_t.get() => Some(t0),
                _ => None,
            },
            |tri| {
                self.ray_candidate(origin, direction, t_max, tri, &mut best);
                if let Some(h) = &best {
                    best_t.set(h.t);
                }
            },
        );
        best
    }

    /// The same answer as [`TriangleBvh::ray_cast`], by testing every triangle.
    pub fn ray_cast_brute(&self, origin: Point3, direction: Point3, t_max: f64) -> Option<RayHit> {
        let mut best = None;
        for tri in 0..self.triangles.len() as u32 {
            self.ray_candidate(origin, direction, t_max, tri, &mut best);
        }
        best
    }
}
