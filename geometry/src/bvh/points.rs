//! Nearest neighbours among points: a balanced k-d tree (J. L. Bentley, "Multidimensional binary search trees used
//! for associative searching", Commun. ACM 18(9), 1975, DOI 10.1145/361002.361007), stored implicitly as the points
//! in tree order.
//!
//! Every node is a range `lo..hi` of that order, split at its median `mid = lo + (hi - lo) / 2` along the axis where
//! the range is widest: `lo..mid` holds the points at or below the median on that axis, `mid + 1..hi` those at or
//! above. The axis is kept at index `mid`, so the tree costs one byte a point beyond the points and their ids (29
//! bytes a point in all; the R*-tree it replaced took about 144, and the restricted Laguerre diagram keeps one for
//! as long as the OT loop runs). Ties in distance go to the smaller id, so every query has one answer.

use crate::mesh::Point3;
use rayon::join;
use std::collections::BinaryHeap;

/// Ranges of at most this many points are scanned, not split.
const LEAF: usize = 8;

/// Subtrees of more points than this are built in parallel (the tree is the same for any thread count).
const PARALLEL: usize = 1 << 15;

/// A static index of points for nearest-neighbour queries.
///
/// ```
/// use monge_geometry::bvh::PointIndex;
/// let idx = PointIndex::new(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [5.0, 5.0, 5.0]]);
/// assert_eq!(idx.nearest([0.75, 0.5, 0.0]), Some((1, 0.3125)));
/// assert_eq!(idx.k_nearest([0.0, 0.0, 0.0], 2).iter().map(|x| x.0).collect::<Vec<_>>(), vec![0, 1]);
/// ```
pub struct PointIndex {
    /// The points in tree order.
    points: Vec<Point3>,
    /// Their ids (positions in the slice given to [`PointIndex::new`]).
    ids: Vec<u32>,
    /// At a node's median index, its split axis (unused elsewhere).
    axes: Vec<u8>,
}

impl PointIndex {
    /// Builds the tree of the points (their positions in the slice are their ids).
    pub fn new(points: &[Point3]) -> PointIndex {
        let mut items: Vec<(Point3, u32)> = points.iter().enumerate().map(|(i, p)| (*p, i as u32)).collect();
        let mut axes = vec![0u8; items.len()];
        build(&mut items, &mut axes);
        let ids = items.iter().map(|x| x.1).collect();
        let points = items.into_iter().map(|x| x.0).collect();
        PointIndex { points, ids, axes }
    }

    /// The nearest point `(id, squared distance)`.
    pub fn nearest(&self, p: Point3) -> Option<(u32, f64)> {
        let mut best = Nearest { best: None };
        self.search(0, self.points.len(), p, &mut best);
        best.best.map(|(d, id)| (id, d))
    }

    /// The `k` nearest points, nearest first.
    pub fn k_nearest(&self, p: Point3, k: usize) -> Vec<(u32, f64)> {
        if k == 0 {
            return Vec::new();
        }
        let mut heap = KNearest { k, heap: BinaryHeap::with_capacity(k + 1) };
        self.search(0, self.points.len(), p, &mut heap);
        heap.heap.into_sorted_vec().into_iter().map(|c| (c.1, c.0)).collect()
    }

    /// All points within distance `r` (squared distance `<= r * r`), in no particular order.
    pub fn within(&self, p: Point3, r: f64) -> Vec<(u32, f64)> {
        let mut found = Within { r2: r * r, found: Vec::new() };
        self.search(0, self.points.len(), p, &mut found);
        found.found
    }

    /// Offers every point of the range `lo..hi` that may still matter to `c`, nearer subtrees first.
    fn search<C: Collector>(&self, lo: usize, hi: usize, p: Point3, c: &mut C) {
        if hi - lo <= LEAF {
            for k in lo..hi {
                c.offer(self.ids[k], d2(p, self.points[k]));
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let axis = self.axes[mid] as usize;
        let delta = p[axis] - self.points[mid][axis];
        let (near, far) = if delta <= 0.0 { ((lo, mid), (mid + 1, hi)) } else { ((mid + 1, hi), (lo, mid)) };
        self.search(near.0, near.1, p, c);
        c.offer(self.ids[mid], d2(p, self.points[mid]));
        // The far side lies beyond the splitting plane, at least |delta| away.
        if delta * delta <= c.bound() {
            self.search(far.0, far.1, p, c);
        }
    }
}

/// Splits `items` at its median along its widest axis, recording the axis at the median's index, and so on below.
fn build(items: &mut [(Point3, u32)], axes: &mut [u8]) {
    if items.len() <= LEAF {
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (p, _) in items.iter() {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let axis = (0..3).fold(0, |best, a| if hi[a] - lo[a] > hi[best] - lo[best] { a } else { best });
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |x, y| x.0[axis].total_cmp(&y.0[axis]).then(x.1.cmp(&y.1)));
    axes[mid] = axis as u8;
    let (left, rest) = items.split_at_mut(mid);
    let (left_axes, rest_axes) = axes.split_at_mut(mid);
    let (right, right_axes) = (&mut rest[1..], &mut rest_axes[1..]);
    if left.len() + right.len() > PARALLEL {
        join(|| build(left, left_axes), || build(right, right_axes));
    } else {
        build(left, left_axes);
        build(right, right_axes);
    }
}

/// What a query keeps of the points offered to it.
trait Collector {
    fn offer(&mut self, id: u32, d2: f64);
    /// The squared distance beyond which no point can matter any more.
    fn bound(&self) -> f64;
}

struct Nearest {
    best: Option<(f64, u32)>,
}

impl Collector for Nearest {
    fn offer(&mut self, id: u32, d2: f64) {
        if self.best.is_none_or(|(d, i)| d2 < d || (d2 == d && id < i)) {
            self.best = Some((d2, id));
        }
    }

    fn bound(&self) -> f64 {
        self.best.map_or(f64::INFINITY, |b| b.0)
    }
}

/// A candidate of a k-nearest query, ordered by distance then id (the largest on top of the heap).
#[derive(PartialEq)]
struct Candidate(f64, u32);

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

struct KNearest {
    k: usize,
    heap: BinaryHeap<Candidate>,
}

impl Collector for KNearest {
    fn offer(&mut self, id: u32, d2: f64) {
        let c = Candidate(d2, id);
        if self.heap.len() < self.k {
            self.heap.push(c);
        } else if self.heap.peek().is_some_and(|top| c < *top) {
            self.heap.pop();
            self.heap.push(c);
        }
    }

    fn bound(&self) -> f64 {
        if self.heap.len() < self.k {
            f64::INFINITY
        } else {
            self.heap.peek().map_or(f64::INFINITY, |top| top.0)
        }
    }
}

struct Within {
    r2: f64,
    found: Vec<(u32, f64)>,
}

impl Collector for Within {
    fn offer(&mut self, id: u32, d2: f64) {
        if d2 <= self.r2 {
            self.found.push((id, d2));
        }
    }

    fn bound(&self) -> f64 {
        self.r2
    }
}

fn d2(a: Point3, b: Point3) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a plane (one axis never splits usefully) and with many equal distances: every query agrees with
    /// brute force, ties to the smaller id.
    #[test]
    fn flat_and_tied_points_match_brute_force() {
        let pts: Vec<Point3> = (0..3000).map(|i| [(i % 50) as f64, (i / 50) as f64, 0.0]).collect();
        let idx = PointIndex::new(&pts);
        for q in [[0.5, 0.5, 0.0], [10.0, 20.0, 3.0], [-4.0, 70.0, 0.0], [24.5, 29.5, -1.0]] {
            let mut all: Vec<(u32, f64)> = pts.iter().enumerate().map(|(i, p)| (i as u32, d2(q, *p))).collect();
            all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            assert_eq!(idx.nearest(q), Some(all[0]));
            assert_eq!(idx.k_nearest(q, 7), all[..7].to_vec());
            let mut w = idx.within(q, 3.0);
            w.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            assert_eq!(w, all.iter().copied().filter(|x| x.1 <= 9.0).collect::<Vec<_>>());
        }
        assert_eq!(PointIndex::new(&[]).nearest([0.0; 3]), None);
        assert!(idx.k_nearest([0.0; 3], 0).is_empty());
    }
}
