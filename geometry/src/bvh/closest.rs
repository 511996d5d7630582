//! Closest point on a triangle soup.

use super::tree::{Box3, Tree};
use crate::mesh::{dot, sub, Point3, TriMesh};

/// The closest point of a triangle soup to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The triangle it lies on (the smallest id among equally close triangles).
    pub triangle: u32,
    /// Barycentric coordinates of the point in that triangle (they sum to 1).
    pub barycentric: [f64; 3],
    /// The point.
    pub point: Point3,
    /// Squared distance to the query.
    pub dist2: f64,
}

/// Closest point of triangle `abc` to `p` (Ericson's region walk), with its barycentric coordinates.
pub fn closest_point_on_triangle(p: Point3, a: Point3, b: Point3, c: Point3) -> (Point3, [f64; 3]) {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (lerp(a, ab, v), [1.0 - v, v, 0.0]);
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (lerp(a, ac, w), [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (lerp(b, sub(c, b), w), [0.0, 1.0 - w, w]);
    }
    let denom = va + vb + vc;
    if denom.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !denom.is_finite() {
        // Degenerate (collinear) triangle: the closest of its three edges.
        let mut best = (a, [1.0, 0.0, 0.0]);
        let mut bd = f64::INFINITY;
        for (q, bary) in [edge(p, a, b, 0, 1), edge(p, b, c, 1, 2), edge(p, a, c, 0, 2)] {
            let d = dist2(p, q);
            if d < bd {
                bd = d;
                best = (q, bary);
            }
        }
        return best;
    }
    let v = vb / denom;
    let w = vc / denom;
    ([a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w], [1.0 - v - w, v, w])
}

fn edge(p: Point3, a: Point3, b: Point3, i: usize, j: usize) -> (Point3, [f64; 3]) {
    let ab = sub(b, a);
    let l = dot(ab, ab);
    let t = if l > 0.0 { (dot(sub(p, a), ab) / l).clamp(0.0, 1.0) } else { 0.0 };
    let mut bary = [0.0; 3];
    bary[i] = 1.0 - t;
    bary[j] += t;
    (lerp(a, ab, t), bary)
}

fn lerp(a: Point3, d: Point3, t: f64) -> Point3 {
    [a[0] + d[0] * t, a[1] + d[1] * t, a[2] + d[2] * t]
}

pub(crate) fn dist2(p: Point3, q: Point3) -> f64 {
    let d = sub(p, q);
    dot(d, d)
}

/// A BVH over the triangles of a soup: closest point and ray casts.
///
/// ```
/// use monge_geometry::{bvh::TriangleBvh, mesh::TriMesh};
/// let m = TriMesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]).unwrap();
/// let bvh = TriangleBvh::new(&m);
/// let c = bvh.closest_point([0.25, 0.25, 2.0]).unwrap();
/// assert_eq!((c.triangle, c.dist2), (0, 4.0));
/// assert_eq!(c.barycentric, [0.5, 0.25, 0.25]);
/// let hit = bvh.ray_cast([0.25, 0.25, 1.0], [0.0, 0.0, -1.0], f64::INFINITY).unwrap();
/// assert_eq!(hit.t, 1.0);
/// ```
pub struct TriangleBvh {
    pub(crate) vertices: Vec<Point3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) tree: Tree,
}

impl TriangleBvh {
    /// Builds the hierarchy over the triangles of `mesh` (coordinates are copied).
    pub fn new(mesh: &TriMesh) -> TriangleBvh {
        let boxes: Vec<Box3> = (0..mesh.triangles.len()).map(|t| Box3::of(&mesh.corners(t))).collect();
        TriangleBvh { vertices: mesh.vertices.clone(), triangles: mesh.triangles.clone(), tree: Tree::new(&boxes) }
    }

    pub(crate) fn corners(&self, t: u32) -> [Point3; 3] {
        self.triangles[t as usize].map(|v| self.vertices[v as usize])
    }

    fn candidate(&self, p: Point3, t: u32, best: &mut Option<ClosestPoint>) {
        let [a, b, c] = self.corners(t);
        let (q, bary) = closest_point_on_triangle(p, a, b, c);
        let d = dist2(p, q);
        let better = match best {
            None => true,
            Some(bb) => d < bb.dist2 || (d == bb.dist2 && t < bb.triangle),
        };
        if better {
            *best = Some(ClosestPoint { triangle: t, barycentric: bary, point: q, dist2: d });
        }
    }

    /// The closest point to `p` (`None` for an empty soup or a non-finite query).
    pub fn closest_point(&self, p: Point3) -> Option<ClosestPoint> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        let mut best: Option<ClosestPoint> = None;
        let best_cell = std::cell::Cell::new(f64::INFINITY);
        self.tree.best_first(
            |b| b.dist2(p),
            // Conservative: the factor only makes pruning rarer, never changes an answer.
            |lb| lb * (1.0 - 1e-12) <= best_cell.get(),
            |t| {
                self.candidate(p, t, &mut best);
                if let Some(b) = &best {
                    best_cell.set(b.dist2);
                }
            },
        );
        best
    }

    /// The same answer as [`TriangleBvh::closest_point`], by scanning every triangle.
    pub fn closest_point_brute(&self, p: Point3) -> Option<ClosestPoint> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        let mut best = None;
        for t in 0..self.triangles.len() as u32 {
            self.candidate(p, t, &mut best);
        }
        best
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there is no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}
