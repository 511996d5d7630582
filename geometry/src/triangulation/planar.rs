//! The regular triangulation of weighted points in the plane, inside four enclosing corner points.
//!
//! The planar case of the restricted Laguerre diagram (simplex-soup paper, Section 6.1: a planar soup, its sites in
//! its plane) needs the neighbours of each site in the power diagram, which are the edges of the 2D regular
//! triangulation. Building it in 3D from coplanar sites closed by off-plane auxiliary points made every power test
//! a near-degenerate one and every reweighting a fresh build; in the plane it is a plain Bowyer–Watson insertion:
//!
//! - the four corners form a convex quadrilateral strictly containing every other point, so they are extreme points
//!   of the whole set, never hidden, and the triangulation needs no vertex at infinity;
//! - a point is located by a stochastic visibility walk from the last insertion (exact [`orient2d`]);
//! - the triangles in conflict with it (its power against their orthogonal circle is negative) form a region
//!   star-shaped from it, replaced by the fan from the point to the region's boundary; vertices inside the region
//!   become hidden, and a point in conflict with no triangle is hidden itself;
//! - every power test is [`power_incircle_laguerre_sos`]: weights perturbed as `w_k - ε^(k+1)`, the perturbation
//!   of the Laguerre side tests, so the triangulation is unique and exactly dual to the diagram they clip.
//!
//! Points are inserted in BRIO rounds along a Hilbert curve (the order of the 3D triangulation). A new weight vector
//! is mostly taken by flips from the old triangulation (module `flips`), else triangulated again in the same order,
//! which skips the sort.

use super::error::TriangulationError;
use super::order::brio_order;
use super::regular::PointStatus;
use monge_predicates::{orient2d, power_incircle_laguerre_sos, Sign};
use thiserror::Error;

mod flips;

/// No triangle: an outer side of the enclosing quadrilateral, or a deleted slot.
const NONE: u32 = u32::MAX;

/// A violated invariant found by [`PlanarTriangulation::check`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanarValidityError {
    /// Triangle `triangle`'s neighbour across its side `side` does not point back through the same edge.
    #[error("triangle {triangle:?}: its neighbour across side {side} does not share that edge back")]
    Adjacency {
        /// The triangle (input indices of its corners).
        triangle: [u32; 3],
        /// The side (opposite that corner).
        side: usize,
    },
    /// A triangle is not strictly counter-clockwise.
    #[error("triangle {0:?} is not strictly counter-clockwise")]
    Orientation([u32; 3]),
    /// The vertex opposite an edge is in conflict with the power circle of the triangle across it.
    #[error("the edge of triangle {triangle:?} opposite corner {side} is not locally regular")]
    NotLocallyRegular {
        /// The triangle.
        triangle: [u32; 3],
        /// The side (opposite that corner).
        side: usize,
    },
    /// A point marked hidden is in conflict with the triangle containing it.
    #[error("point {0} is marked hidden but is in conflict with the triangle that contains it")]
    NotHidden(u32),
    /// A point marked as a vertex is a corner of no triangle, or the triangles' area is not the quadrilateral's.
    #[error("point {0} is marked as a vertex but no triangle has it, or the triangles do not tile the corners")]
    Missing(u32),
}

/// The regular triangulation of weighted points `[x, y]` (power `|x - p|^2 - w`) whose convex hull is the
/// quadrilateral of four of them, the corners.
///
/// ```
/// use monge_geometry::triangulation::{PlanarTriangulation, PointStatus};
/// // A square of corners around three points; the middle one is so light that its power cell is empty.
/// let points = [[-4.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-4.0, 4.0], [-1.0, 0.0], [1.0, 0.0], [0.0, 0.0]];
/// let weights = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -2.0];
/// let t = PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).unwrap();
/// assert_eq!(t.status(6), PointStatus::Hidden);
/// assert_eq!(t.triangles().count(), 2 * 6 - 2 - 4); // 2n - 2 - h for n = 6 vertices, h = 4 on the hull
/// t.check().unwrap();
/// ```
#[derive(Clone, Debug)]
pub struct PlanarTriangulation {
    /// `[x, y, w]` per input point.
    weighted: Vec<[f64; 3]>,
    corners: [u32; 4],
    /// Corners of each triangle slot (input indices, counter-clockwise); `[NONE; 3]` for a free slot.
    triangles: Vec<[u32; 3]>,
    /// The triangle across the side opposite each corner (`NONE` beyond the quadrilateral).
    adjacent: Vec<[u32; 3]>,
    free: Vec<u32>,
    status: Vec<PointStatus>,
    order: Vec<u32>,
    scratch: Scratch,
}

/// Per-insertion work space, kept between insertions.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// `stamp[t] == epoch`: triangle `t` is in the current cavity.
    stamp: Vec<u32>,
    /// `vertex_stamp[v] == epoch`: vertex `v` is on the current cavity's boundary.
    vertex_stamp: Vec<u32>,
    epoch: u32,
    stack: Vec<u32>,
    cavity: Vec<u32>,
    /// Boundary edges `(from, to, outside triangle)`, counter-clockwise around the cavity.
    boundary: Vec<(u32, u32, u32)>,
    created: Vec<u32>,
}

impl PlanarTriangulation {
    /// The regular triangulation of `points` with weights `weights`, enclosed by the points `corners` (given
    /// counter-clockwise; every other point must lie strictly inside their quadrilateral).
    pub fn new(points: &[[f64; 2]], weights: &[f64], corners: [u32; 4]) -> Result<Self, TriangulationError> {
        let weighted = validate(points, weights, corners)?;
        let inner: Vec<u32> = (0..points.len() as u32).filter(|i| !corners.contains(i)).collect();
        let lifted: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], 0.0]).collect();
        let order = brio_order(&lifted, inner, 0x5eed);
        Ok(Self::build(weighted, corners, order))
    }

    /// The same points with new weights: repaired by flips from these, or inserted again in the same order (no new
    /// sort) when the change is large.
    pub fn with_weights(&self, weights: &[f64]) -> Result<Self, TriangulationError> {
        if weights.len() != self.weighted.len() {
            return Err(TriangulationError::WeightCount { points: self.weighted.len(), weights: weights.len() });
        }
        if let Some(index) = weights.iter().position(|w| !w.is_finite()) {
            return Err(TriangulationError::NonFinite { index });
        }
        let weighted: Vec<[f64; 3]> = self.weighted.iter().zip(weights).map(|(p, &w)| [p[0], p[1], w]).collect();
        // By flips from this triangulation where they suffice (module `flips`), else afresh in the same order.
        Ok(self.repaired(&weighted).unwrap_or_else(|| Self::build(weighted, self.corners, self.order.clone())))
    }

    fn build(weighted: Vec<[f64; 3]>, corners: [u32; 4], order: Vec<u32>) -> Self {
        let n = weighted.len();
        let mut t = PlanarTriangulation {
            weighted,
            corners,
            triangles: Vec::with_capacity(2 * n),
            adjacent: Vec::with_capacity(2 * n),
            free: Vec::new(),
            status: vec![PointStatus::Vertex; n],
            order,
            scratch: Scratch { vertex_stamp: vec![0; n], ..Default::default() },
        };
        // The quadrilateral as two triangles, split along the diagonal its perturbed power test prefers.
        let [a, b, c, d] = corners;
        let (first, second) = if t.conflict([a, b, c], d) { ([b, c, d], [d, a, b]) } else { ([a, b, c], [c, d, a]) };
        t.triangles.push(first);
        t.triangles.push(second);
        t.adjacent.push([NONE, 1, NONE]);
        t.adjacent.push([NONE, 0, NONE]);
        let mut hint = 0;
        let order = std::mem::take(&mut t.order);
        for &p in &order {
            if let Some(h) = t.insert(p, hint) {
                hint = h;
            }
        }
        t.order = order;
        t.scratch = Scratch::default();
        t
    }

    /// Whether point `p` is in conflict with the power circle of the triangle with corners `v`.
    #[inline]
    fn conflict(&self, v: [u32; 3], p: u32) -> bool {
        let w = |i: u32| self.weighted[i as usize];
        power_incircle_laguerre_sos(w(v[0]), w(v[1]), w(v[2]), w(p), [v[0], v[1], v[2], p]) == Sign::Positive
    }

    #[inline]
    fn xy(&self, i: u32) -> [f64; 2] {
        let w = self.weighted[i as usize];
        [w[0], w[1]]
    }

    /// A triangle containing point `p` (closed), by a stochastic visibility walk from `start`: every step crosses an
    /// edge that separates the current triangle from `p`, starting at a varying side so that the walk cannot cycle.
    fn locate(&self, p: [f64; 2], start: u32) -> u32 {
        let mut t = start;
        let mut rng = 0x9e37_79b9u32 ^ start;
        'walk: loop {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            let v = self.triangles[t as usize];
            let first = (rng % 3) as usize;
            for k in (0..3).map(|j| (first + j) % 3) {
                let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
                if orient2d(self.xy(a), self.xy(b), p) == Sign::Negative {
                    t = self.adjacent[t as usize][k];
                    debug_assert_ne!(t, NONE, "points lie inside the corners' quadrilateral");
                    continue 'walk;
                }
            }
            return t;
        }
    }

    /// Inserts point `p`; returns a triangle incident to it, or `None` when it is hidden.
    fn insert(&mut self, p: u32, hint: u32) -> Option<u32> {
        let located = self.locate(self.xy(p), hint);
        if !self.conflict(self.triangles[located as usize], p) {
            self.status[p as usize] = PointStatus::Hidden;
            return None;
        }
        let mut sc = std::mem::take(&mut self.scratch);
        sc.epoch = sc.epoch.wrapping_add(1);
        if sc.epoch == 0 {
            sc.stamp.iter_mut().for_each(|s| *s = 0);
            sc.vertex_stamp.iter_mut().for_each(|s| *s = 0);
            sc.epoch = 1;
        }
        if sc.stamp.len() < self.triangles.len() {
            sc.stamp.resize(self.triangles.len(), 0);
        }
        // The conflict region, grown across edges from the located triangle; its boundary edges in the order found.
        sc.cavity.clear();
        sc.boundary.clear();
        sc.stack.clear();
        sc.stack.push(located);
        sc.stamp[located as usize] = sc.epoch;
        while let Some(t) = sc.stack.pop() {
            sc.cavity.push(t);
            let v = self.triangles[t as usize];
            for k in 0..3 {
                let u = self.adjacent[t as usize][k];
                if u != NONE && sc.stamp[u as usize] == sc.epoch {
                    continue;
                }
                if u != NONE && self.conflict(self.triangles[u as usize], p) {
                    sc.stamp[u as usize] = sc.epoch;
                    sc.stack.push(u);
                } else {
                    sc.boundary.push((v[(k + 1) % 3], v[(k + 2) % 3], u));
                }
            }
        }
        for &(a, _, _) in &sc.boundary {
            sc.vertex_stamp[a as usize] = sc.epoch;
        }
        // Vertices of the region not on its boundary lose their whole star: their power cells are now empty.
        for &t in &sc.cavity {
            for v in self.triangles[t as usize] {
                if sc.vertex_stamp[v as usize] != sc.epoch {
                    self.status[v as usize] = PointStatus::Hidden;
                }
            }
            self.triangles[t as usize] = [NONE; 3];
            self.free.push(t);
        }
        // The fan: one triangle (p, a, b) per boundary edge a -> b, linked to the triangle outside and to its two
        // fan neighbours (through `vertex_stamp`'s slots: the triangle starting at each boundary vertex).
        sc.created.clear();
        for &(a, b, outside) in &sc.boundary {
            let t = match self.free.pop() {
                Some(t) => {
                    self.triangles[t as usize] = [p, a, b];
                    t
                }
                None => {
                    self.triangles.push([p, a, b]);
                    self.adjacent.push([NONE; 3]);
                    self.triangles.len() as u32 - 1
                }
            };
            debug_assert_eq!(orient2d(self.xy(p), self.xy(a), self.xy(b)), Sign::Positive);
            self.adjacent[t as usize] = [outside, NONE, NONE];
            if outside != NONE {
                let back = self.triangles[outside as usize]
                    .iter()
                    .position(|&x| x != a && x != b)
                    .expect("a triangle has a corner off each of its edges");
                self.adjacent[outside as usize][back] = t;
            }
            sc.created.push(t);
        }
        self.link_fan(&mut sc);
        let hint = sc.created[0];
        self.scratch = sc;
        Some(hint)
    }

    /// Links the fan's triangles `(p, a, b)` to each other: the one starting at `b` follows the one ending there.
    fn link_fan(&mut self, sc: &mut Scratch) {
        let k = sc.created.len();
        if k <= 16 {
            for i in 0..k {
                let b = sc.boundary[i].1;
                let j = (0..k).find(|&j| sc.boundary[j].0 == b).expect("the cavity boundary is a closed cycle");
                let (ti, tj) = (sc.created[i], sc.created[j]);
                self.adjacent[ti as usize][1] = tj; // across (b, p), opposite a
                self.adjacent[tj as usize][2] = ti; // across (p, a'), opposite b' (a' = b)
            }
            return;
        }
        let mut by_start: Vec<(u32, usize)> = sc.boundary.iter().enumerate().map(|(j, e)| (e.0, j)).collect();
        by_start.sort_unstable();
        for i in 0..k {
            let b = sc.boundary[i].1;
            let j = by_start[by_start.partition_point(|e| e.0 < b)].1;
            let (ti, tj) = (sc.created[i], sc.created[j]);
            self.adjacent[ti as usize][1] = tj;
            self.adjacent[tj as usize][2] = ti;
        }
    }

    /// The triangles as counter-clockwise corner triples (input indices), in storage order.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.triangles.iter().copied().filter(|t| t[0] != NONE)
    }

    /// What became of input point `i` ([`PointStatus::Hidden`] also for a copy of another point that lost).
    pub fn status(&self, i: u32) -> PointStatus {
        self.status[i as usize]
    }

    /// Input indices of the points that are not vertices, sorted.
    pub fn hidden(&self) -> Vec<u32> {
        (0..self.status.len() as u32).filter(|&i| self.status[i as usize] != PointStatus::Vertex).collect()
    }

    /// The number of input points.
    pub fn len(&self) -> usize {
        self.weighted.len()
    }

    /// Whether there are no points (never: the four corners are points).
    pub fn is_empty(&self) -> bool {
        self.weighted.is_empty()
    }

    /// Checks every invariant exactly: symmetric adjacency, counter-clockwise triangles, every interior edge
    /// locally regular (then the triangulation is regular, as in 3D), every hidden point in conflict with no
    /// triangle containing it, every vertex used, and the triangles tiling the quadrilateral (their doubled
    /// areas summed against its own, which holds to rounding only: compared at a relative 1e-9).
    pub fn check(&self) -> Result<(), PlanarValidityError> {
        let mut used = vec![false; self.weighted.len()];
        let mut area = 0.0;
        for (t, v) in self.triangles.iter().enumerate() {
            if v[0] == NONE {
                continue;
            }
            if orient2d(self.xy(v[0]), self.xy(v[1]), self.xy(v[2])) != Sign::Positive {
                return Err(PlanarValidityError::Orientation(*v));
            }
            area += doubled_area(self.xy(v[0]), self.xy(v[1]), self.xy(v[2]));
            v.iter().for_each(|&x| used[x as usize] = true);
            for k in 0..3 {
                let u = self.adjacent[t][k];
                let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
                if u == NONE {
                    let on_hull = (0..4).any(|c| self.corners[c] == a && self.corners[(c + 1) % 4] == b);
                    if !on_hull {
                        return Err(PlanarValidityError::Adjacency { triangle: *v, side: k });
                    }
                    continue;
                }
                let w = self.triangles[u as usize];
                let back = (0..3).find(|&j| self.adjacent[u as usize][j] == t as u32);
                let shares = back.is_some_and(|j| w[(j + 1) % 3] == b && w[(j + 2) % 3] == a);
                if !shares {
                    return Err(PlanarValidityError::Adjacency { triangle: *v, side: k });
                }
                if self.conflict(*v, w[back.expect("checked")]) {
                    return Err(PlanarValidityError::NotLocallyRegular { triangle: *v, side: k });
                }
            }
        }
        for i in 0..self.weighted.len() as u32 {
            match self.status[i as usize] {
                PointStatus::Vertex if !used[i as usize] => return Err(PlanarValidityError::Missing(i)),
                PointStatus::Vertex => {}
                _ => {
                    let t = self.locate(self.xy(i), self.first_live());
                    if self.conflict(self.triangles[t as usize], i) {
                        return Err(PlanarValidityError::NotHidden(i));
                    }
                }
            }
        }
        let c = self.corners.map(|i| self.xy(i));
        let quad = doubled_area(c[0], c[1], c[2]) + doubled_area(c[0], c[2], c[3]);
        if (area - quad).abs() > 1e-9 * quad {
            return Err(PlanarValidityError::Missing(self.corners[0]));
        }
        Ok(())
    }

    fn first_live(&self) -> u32 {
        self.triangles.iter().position(|t| t[0] != NONE).expect("a triangulation has triangles") as u32
    }
}

fn doubled_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn validate(points: &[[f64; 2]], weights: &[f64], corners: [u32; 4]) -> Result<Vec<[f64; 3]>, TriangulationError> {
    let n = points.len();
    if weights.len() != n {
        return Err(TriangulationError::WeightCount { points: n, weights: weights.len() });
    }
    if n >= NONE as usize {
        return Err(TriangulationError::TooManyPoints(n));
    }
    if let Some(index) = (0..n).find(|&i| points[i].iter().chain([&weights[i]]).any(|x| !x.is_finite())) {
        return Err(TriangulationError::NonFinite { index });
    }
    for (k, &c) in corners.iter().enumerate() {
        if c as usize >= n || corners[..k].contains(&c) {
            return Err(TriangulationError::BadCorner { corner: c, points: n });
        }
    }
    let q = corners.map(|c| points[c as usize]);
    if (0..4).any(|k| orient2d(q[k], q[(k + 1) % 4], q[(k + 2) % 4]) != Sign::Positive) {
        return Err(TriangulationError::CornersNotConvex { corners });
    }
    for (index, &p) in points.iter().enumerate() {
        if corners.contains(&(index as u32)) {
            continue;
        }
        if (0..4).any(|k| orient2d(q[k], q[(k + 1) % 4], p) != Sign::Positive) {
            return Err(TriangulationError::NotEnclosed { index, position: p });
        }
    }
    Ok(points.iter().zip(weights).map(|(p, &w)| [p[0], p[1], w]).collect())
}
