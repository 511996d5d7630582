//! Incremental construction of the 3D regular triangulation (Bowyer–Watson with a visibility walk).
//!
//! Insertion of a weighted point p: locate the cell containing p by a stochastic visibility walk (exact
//! orientations), grow the conflict cavity from it, and star the cavity's boundary from p. Conflict is decided
//! only by exact predicates: for a finite cell by [`power_insphere_weight_sos_lazy`] (ties broken by perturbing the
//! weights by input index, Devillers–Teillaud, so no answer is ever a tie and no orientation is perturbed); for an
//! infinite cell by the exact orientation of p against its hull facet,
//! and when p is exactly coplanar with that facet, by the finite cell across it (any sphere orthogonal to the facet's
//! three weighted points cuts its plane in their power circle, so that is CGAL's coplanar rule, and it never creates
//! a flat tetrahedron on the hull). A cavity that swallows every cell of a vertex removes that vertex: it becomes
//! hidden, as does a point in conflict with no cell.
//!
//! Vertex handles are ranks in the insertion order (the weighted points are stored in that order), so the points a
//! cavity reads are neighbours in memory as they are in space; the public accessors map them back to input indices.
//! The star's new cells are linked to each other through a small table indexed by per-cavity vertex ids (by
//! sorting, for the rare cavity with more than [`MAX_TABLE_IDS`] boundary vertices).

use super::error::TriangulationError;
use super::order::brio_order;
use super::tds::{face_key, Tds, INFINITE, NO_CELL};
use monge_predicates::{orient3d, power_insphere_weight_sos_lazy, Sign};

/// What became of an input point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointStatus {
    /// A vertex of the triangulation.
    Vertex,
    /// Hidden (redundant): its power cell is empty.
    Hidden,
    /// Hidden because another input point has the same coordinates and a larger weight (or the same weight and a
    /// smaller index): that point's index.
    Duplicate(u32),
}

/// Sign of `det[b - a, c - a, d - a]`: `Positive` for a positively oriented tetrahedron (CGAL's orientation;
/// Shewchuk's `orient3d` has the opposite sign).
#[inline]
pub(crate) fn orientation(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    -orient3d(a, b, c, d)
}

/// A 3D regular (weighted Delaunay) triangulation of weighted points, with an infinite vertex closing the hull.
#[derive(Clone, Debug)]
pub struct RegularTriangulation {
    pub(crate) points: Vec<[f64; 3]>,
    pub(crate) weights: Vec<f64>,
    /// `[x, y, z, w]` of each vertex handle. A handle is the point's rank in the insertion order, not its input
    /// index: consecutive insertions are close in space, so the predicates' reads then stay in cache too.
    pub(crate) weighted: Vec<[f64; 4]>,
    pub(crate) tds: Tds,
    /// Per vertex handle: a live cell incident to it while it is a vertex.
    pub(crate) vertex_cell: Vec<u32>,
    pub(crate) status: Vec<PointStatus>,
    /// The insertion order: the input index of each vertex handle (reused when only the weights change).
    pub(crate) order: Vec<u32>,
    scratch: Scratch,
}

/// Per-insertion work space, reused across insertions.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// `2 * generation` for cells in the cavity, `2 * generation + 1` for cells known not in conflict.
    stamp: Vec<u32>,
    generation: u32,
    cavity: Vec<u32>,
    boundary: Vec<(u32, usize)>,
    stack: Vec<u32>,
    /// The cells of the star, one per boundary facet.
    new_cells: Vec<u32>,
    /// Per vertex handle: `(generation << 32) | id`, a small id among the cavity boundary's vertices (0 is the
    /// infinite vertex).
    local: Vec<u64>,
    /// Per pair of boundary-vertex ids `(lo, hi)` at `lo * ids + hi`: the first new cell met with that boundary edge
    /// and its face through the edge, tagged with the generation (so the table is never cleared).
    pairs: Vec<EdgeSlot>,
    rng: u64,
}

/// The most boundary-vertex ids whose pair table ([`Scratch::pairs`]) is used (4096 slots, 48 KiB).
const MAX_TABLE_IDS: usize = 64;

/// See [`Scratch::pairs`].
#[derive(Clone, Copy, Debug, Default)]
struct EdgeSlot {
    generation: u32,
    cell: u32,
    face: u32,
}

/// Where a point was found by the walk.
pub(crate) enum Location {
    /// In the closure of this finite cell.
    Inside(u32),
    /// Strictly outside the hull, beyond the finite facet of this infinite cell.
    Outside(u32),
}

impl RegularTriangulation {
    /// The regular triangulation of `points` with `weights` (power distance `|x - p|^2 - w`; `None` for all zero,
    /// which gives the Delaunay triangulation).
    ///
    /// ```
    /// use monge_geometry::triangulation::RegularTriangulation;
    /// let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.2, 0.2, 0.2]];
    /// let t = RegularTriangulation::new(&points, None).unwrap();
    /// assert_eq!(t.finite_tets().len(), 4);
    /// t.check().unwrap();
    /// // A heavy weight on the centre point does not hide it; a very negative one does.
    /// let t = RegularTriangulation::new(&points, Some(&[0.0, 0.0, 0.0, 0.0, -1.0])).unwrap();
    /// assert_eq!(t.hidden(), vec![4]);
    /// ```
    pub fn new(points: &[[f64; 3]], weights: Option<&[f64]>) -> Result<Self, TriangulationError> {
        Self::build(points, weights, None, &mut |_| {})
    }

    /// [`new`](Self::new), calling `progress(inserted)` every 65536 insertions (for progress bars).
    pub fn new_with_progress(
        points: &[[f64; 3]],
        weights: Option<&[f64]>,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Self, TriangulationError> {
        Self::build(points, weights, None, progress)
    }

    /// The same points with new weights: the semi-discrete OT loop changes weights, never points, so this starts
    /// from this triangulation and repairs it by flips (see `reweight.rs`), falling back to a fresh build in this
    /// triangulation's insertion order when the repair cannot go on. The result is the one
    /// [`new`](Self::new) gives for the new weights.
    pub fn with_weights(&self, weights: &[f64]) -> Result<Self, TriangulationError> {
        Ok(self.with_weights_stats(weights)?.0)
    }

    pub(crate) fn build(
        points: &[[f64; 3]],
        weights: Option<&[f64]>,
        order: Option<&[u32]>,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Self, TriangulationError> {
        let n = points.len();
        if n >= INFINITE as usize {
            return Err(TriangulationError::TooManyPoints(n));
        }
        let weights: Vec<f64> = match weights {
            Some(w) if w.len() != n => return Err(TriangulationError::WeightCount { points: n, weights: w.len() }),
            Some(w) => w.to_vec(),
            None => vec![0.0; n],
        };
        for (i, (p, w)) in points.iter().zip(&weights).enumerate() {
            if !(p.iter().all(|x| x.is_finite()) && w.is_finite()) {
                return Err(TriangulationError::NonFinite { index: i });
            }
        }
        let mut t = RegularTriangulation {
            points: points.to_vec(),
            weights,
            weighted: Vec::new(),
            tds: Tds::default(),
            vertex_cell: Vec::new(),
            status: vec![PointStatus::Hidden; n],
            order: Vec::new(),
            scratch: Scratch { rng: 0x2545_f491_4f6c_dd1d, ..Scratch::default() },
        };
        let distinct = t.resolve_duplicates();
        // Every distinct point starts as a vertex: the few found hidden are marked as they are met, and those hidden
        // by later cavities at the end (`settle_vertices`), which saves a scattered write per insertion.
        for s in t.status.iter_mut().filter(|s| **s == PointStatus::Hidden) {
            *s = PointStatus::Vertex;
        }
        t.order = match order {
            Some(o) => {
                o.iter().copied().filter(|&i| !matches!(t.status[i as usize], PointStatus::Duplicate(_))).collect()
            }
            None => brio_order(points, distinct, 0x006d_6f6e_6765),
        };
        t.weighted = t
            .order
            .iter()
            .map(|&i| (points[i as usize], t.weights[i as usize]))
            .map(|(p, w)| [p[0], p[1], p[2], w])
            .collect();
        t.vertex_cell = vec![NO_CELL; t.order.len()];
        // About 6.7 finite cells per point for uniform input (and fewer with hidden points): reserving it up front
        // avoids copying hundreds of megabytes as the cell array grows; untouched capacity costs no memory.
        t.tds.reserve(t.order.len() * 27 / 4 + 64);
        let first = t.initial_simplex()?;
        let mut hint = t.vertex_cell[first[0] as usize];
        for k in 0..t.order.len() {
            if k % 65536 == 0 {
                progress(k);
            }
            let p = k as u32;
            if first.contains(&p) {
                continue;
            }
            if let Some(c) = t.insert(p, hint) {
                hint = c;
            }
        }
        progress(t.order.len());
        t.settle_vertices();
        Ok(t)
    }

    /// Mark every point whose coordinates repeat an earlier-winning point's as [`PointStatus::Duplicate`]: the
    /// heavier weight wins, ties go to the smaller index. Returns the remaining indices.
    fn resolve_duplicates(&mut self) -> Vec<u32> {
        // One hash table over the coordinates, O(n): a sort by position cost more than the rest of the ordering.
        let key = |p: [f64; 3]| p.map(|x| if x == 0.0 { 0u64 } else { x.to_bits() }); // +0 and -0 are one point
        let n = self.points.len();
        let bits = (2 * n).next_power_of_two().max(16).trailing_zeros();
        let mask = (1usize << bits) - 1;
        let home = |k: [u64; 3]| {
            let h = (k[0].wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ k[1]).wrapping_mul(0xbf58_476d_1ce4_e5b9) ^ k[2];
            (h.wrapping_mul(0x94d0_49bb_1331_11eb) >> (64 - bits)) as usize
        };
        // Each slot ends up holding its position's winner: the heavier weight, then the smaller index.
        let mut table = vec![u32::MAX; mask + 1];
        let mut slot_of = vec![0u32; n];
        for i in 0..n {
            let k = key(self.points[i]);
            let mut h = home(k);
            loop {
                let held = table[h];
                if held == u32::MAX {
                    table[h] = i as u32;
                    break;
                }
                if key(self.points[held as usize]) == k {
                    if self.weights[i] > self.weights[held as usize] {
                        table[h] = i as u32;
                    }
                    break;
                }
                h = (h + 1) & mask;
            }
            slot_of[i] = h as u32;
        }
        let mut distinct = Vec::with_capacity(n);
        for (i, &h) in slot_of.iter().enumerate() {
            let winner = table[h as usize];
            if winner as usize == i {
                distinct.push(winner);
            } else {
                self.status[i] = PointStatus::Duplicate(winner);
            }
        }
        distinct
    }

    /// Recompute, from the live cells, one incident cell per vertex and which inserted points were hidden by later
    /// cavities (a vertex that is on no live cell): cheaper once at the end than per cavity during insertion.
    pub(crate) fn settle_vertices(&mut self) {
        self.vertex_cell.iter_mut().for_each(|c| *c = NO_CELL);
        for (c, cell) in self.tds.cells.iter().enumerate() {
            if self.tds.alive[c] {
                for &v in &cell.v {
                    if v != INFINITE {
                        self.vertex_cell[v as usize] = c as u32;
                    }
                }
            }
        }
        for (&input, &cell) in self.order.iter().zip(&self.vertex_cell) {
            let status = &mut self.status[input as usize];
            if *status == PointStatus::Vertex && cell == NO_CELL {
                *status = PointStatus::Hidden;
            }
        }
    }

    #[inline]
    pub(crate) fn p(&self, v: u32) -> [f64; 3] {
        let q = self.weighted[v as usize];
        [q[0], q[1], q[2]]
    }

    #[inline]
    pub(crate) fn wp(&self, v: u32) -> [f64; 4] {
        self.weighted[v as usize]
    }

    /// The first four affinely independent points in insertion order, made into one positive tetrahedron and
    /// the four infinite cells around it.
    fn initial_simplex(&mut self) -> Result<[u32; 4], TriangulationError> {
        let distinct = self.order.len();
        let degenerate = |dimension| TriangulationError::Degenerate { dimension, distinct };
        let ranks = 0..distinct as u32;
        if distinct < 2 {
            return Err(degenerate(0));
        }
        let (a, b) = (0, 1);
        let (pa, pb) = (self.p(a), self.p(b));
        let collinear = |q: [f64; 3]| {
            // a, b, q collinear iff every coordinate projection is.
            use monge_predicates::orient2d;
            let proj = |p: [f64; 3], i: usize, j: usize| [p[i], p[j]];
            [(0, 1), (1, 2), (0, 2)]
                .iter()
                .all(|&(i, j)| orient2d(proj(pa, i, j), proj(pb, i, j), proj(q, i, j)) == Sign::Zero)
        };
        let c = ranks.clone().find(|&c| !collinear(self.p(c))).ok_or(degenerate(1))?;
        let pc = self.p(c);
        let d = ranks.clone().find(|&d| orientation(pa, pb, pc, self.p(d)) != Sign::Zero).ok_or(degenerate(2))?;
        let (b, c) = if orientation(pa, pb, pc, self.p(d)) == Sign::Positive { (b, c) } else { (c, b) };
        let finite = [a, b, c, d];
        let cell = self.tds.create(finite);
        let mut cells = vec![cell];
        for i in 0..4 {
            // Replacing vertex i by the infinite vertex, with two others swapped: a point beyond face i then makes
            // a positive tetrahedron with the facet, which is the orientation convention of infinite cells.
            let mut v = finite;
            v[i] = INFINITE;
            let (j, k) = match i {
                0 => (1, 2),
                _ => (0, if i == 1 { 2 } else { 1 }),
            };
            v.swap(j, k);
            cells.push(self.tds.create(v));
        }
        self.link_by_faces(&cells);
        for v in finite {
            self.vertex_cell[v as usize] = cell;
            self.status[self.order[v as usize] as usize] = PointStatus::Vertex;
        }
        Ok(finite)
    }

    /// Link a small set of cells by matching their faces (for the initial simplex).
    fn link_by_faces(&mut self, cells: &[u32]) {
        for (x, &a) in cells.iter().enumerate() {
            for &b in &cells[x + 1..] {
                for i in 0..4 {
                    for j in 0..4 {
                        if face_key(self.tds.cells[a as usize].v, i) == face_key(self.tds.cells[b as usize].v, j) {
                            self.tds.link(a, i, b, j);
                        }
                    }
                }
            }
        }
    }

    /// Orientation of cell `c` with vertex `i` replaced by the point `p` (all other vertices finite).
    #[inline]
    pub(crate) fn orientation_replacing(&self, c: u32, i: usize, p: [f64; 3]) -> Sign {
        let v = self.tds.cells[c as usize].v;
        let q = |k: usize| if k == i { p } else { self.p(v[k]) };
        orientation(q(0), q(1), q(2), q(3))
    }

    /// Stochastic visibility walk from `start` to the cell containing `p`; `rng` is the walk's xorshift state.
    pub(crate) fn locate(&self, p: [f64; 3], start: u32, rng: &mut u64) -> Location {
        let mut c = start;
        if self.tds.is_infinite(c) {
            let k = self.tds.cells[c as usize].v.iter().position(|&v| v == INFINITE).expect("infinite cell");
            c = self.tds.cells[c as usize].n[k];
        }
        let mut previous = NO_CELL;
        let limit = 4 * self.tds.capacity() + 16;
        for _ in 0..limit {
            *rng ^= *rng << 13;
            *rng ^= *rng >> 7;
            *rng ^= *rng << 17;
            let first = (*rng % 4) as usize;
            let mut moved = false;
            for s in 0..4 {
                let i = (first + s) % 4;
                let n = self.tds.cells[c as usize].n[i];
                if n == previous {
                    continue;
                }
                if self.orientation_replacing(c, i, p) == Sign::Negative {
                    if self.tds.is_infinite(n) {
                        return Location::Outside(n);
                    }
                    previous = c;
                    c = n;
                    moved = true;
                    break;
                }
            }
            if !moved {
                // The face back to `previous` was skipped: p may still be beyond it (a cycle of the walk). Check it.
                if previous != NO_CELL {
                    let i = self.tds.index_of_neighbor(c, previous).expect("neighbour");
                    if self.orientation_replacing(c, i, p) == Sign::Negative {
                        previous = NO_CELL;
                        continue;
                    }
                }
                return Location::Inside(c);
            }
        }
        // The walk cycled (possible in regular triangulations only with astronomically unlucky choices): scan.
        self.locate_by_scan(p)
    }

    fn locate_by_scan(&self, p: [f64; 3]) -> Location {
        for c in self.tds.cells() {
            if self.tds.is_infinite(c) {
                continue;
            }
            if (0..4).all(|i| self.orientation_replacing(c, i, p) != Sign::Negative) {
                return Location::Inside(c);
            }
        }
        for c in self.tds.cells() {
            let v = self.tds.cells[c as usize].v;
            if let Some(k) = v.iter().position(|&x| x == INFINITE) {
                if self.orientation_replacing(c, k, p) == Sign::Positive {
                    return Location::Outside(c);
                }
            }
        }
        unreachable!("every point is inside the hull or beyond one of its facets")
    }

    /// Whether the power sphere of cell `c` is in conflict with point `p` (see the module documentation).
    pub(crate) fn in_conflict(&self, c: u32, p: u32) -> bool {
        let v = self.tds.cells[c as usize].v;
        if let Some(k) = v.iter().position(|&x| x == INFINITE) {
            match self.orientation_replacing(c, k, self.p(p)) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => self.in_conflict(self.tds.cells[c as usize].n[k], p),
            }
        } else {
            // For a positively oriented cell, conflict is a negative power_insphere (Shewchuk's sign convention).
            let (a, b, c, d, e) = (self.wp(v[0]), self.wp(v[1]), self.wp(v[2]), self.wp(v[3]), self.wp(p));
            // Ties are broken by input index, so every build of the same input decides them alike.
            let ids = || [v[0], v[1], v[2], v[3], p].map(|x| self.input(x));
            let sign = power_insphere_weight_sos_lazy(a, b, c, d, e, ids);
            sign == Sign::Negative
        }
    }

    /// The input index of vertex handle `v` ([`INFINITE`] stays itself).
    #[inline]
    pub(crate) fn input(&self, v: u32) -> u32 {
        if v == INFINITE {
            v
        } else {
            self.order[v as usize]
        }
    }

    /// [`input`](Self::input) of each vertex of a cell.
    #[inline]
    pub(crate) fn input_cell(&self, v: [u32; 4]) -> [u32; 4] {
        v.map(|x| self.input(x))
    }

    /// Insert point `p`, walking from `hint`. Returns a cell incident to the new vertex, or `None` if p is hidden.
    pub(crate) fn insert(&mut self, p: u32, hint: u32) -> Option<u32> {
        let start = if self.tds.alive[hint as usize] { hint } else { self.any_cell() };
        let mut rng = self.scratch.rng;
        let location = self.locate(self.p(p), start, &mut rng);
        self.scratch.rng = rng;
        let seed = match location {
            Location::Outside(c) => Some(c),
            Location::Inside(c) => self.conflict_seed(c, p),
        };
        let Some(seed) = seed else {
            self.status[self.order[p as usize] as usize] = PointStatus::Hidden;
            return None;
        };
        Some(self.star_cavity(seed, p))
    }

    pub(crate) fn any_cell(&self) -> u32 {
        self.tds.cells().next().expect("a triangulation has cells")
    }

    /// A cell in conflict with `p` among those whose closure contains it (p may lie on a face, edge or vertex of
    /// the located cell `c`); `None` if there is none, and then p is hidden.
    fn conflict_seed(&self, c: u32, p: u32) -> Option<u32> {
        if self.in_conflict(c, p) {
            return Some(c);
        }
        let pp = self.p(p);
        let mut seen = vec![c];
        let mut stack = vec![c];
        while let Some(x) = stack.pop() {
            for i in 0..4 {
                if self.orientation_replacing(x, i, pp) != Sign::Zero {
                    continue;
                }
                let n = self.tds.cells[x as usize].n[i];
                if seen.contains(&n) {
                    continue;
                }
                seen.push(n);
                if self.in_conflict(n, p) {
                    return Some(n);
                }
                if !self.tds.is_infinite(n) {
                    stack.push(n);
                }
            }
        }
        None
    }

    /// Grow the cavity of cells in conflict with `p` from `seed`, replace it by the star of `p`, and return one
    /// of the new cells.
    fn star_cavity(&mut self, seed: u32, p: u32) -> u32 {
        let mut sc = std::mem::take(&mut self.scratch);
        sc.generation = sc.generation.wrapping_add(1);
        if sc.generation == u32::MAX / 2 || sc.generation == 0 {
            sc.stamp.iter_mut().for_each(|s| *s = 0);
            sc.local.iter_mut().for_each(|s| *s = 0);
            sc.pairs.iter_mut().for_each(|s| s.generation = 0);
            sc.generation = 1;
        }
        let (in_cavity, outside) = (2 * sc.generation, 2 * sc.generation + 1);
        sc.stamp.resize(self.tds.capacity(), 0);
        sc.cavity.clear();
        sc.boundary.clear();
        sc.stack.clear();
        sc.stamp[seed as usize] = in_cavity;
        sc.stack.push(seed);
        sc.cavity.push(seed);
        while let Some(c) = sc.stack.pop() {
            for i in 0..4 {
                let n = self.tds.cells[c as usize].n[i];
                let s = sc.stamp[n as usize];
                if s == in_cavity {
                    continue;
                }
                if s != outside && self.in_conflict(n, p) {
                    sc.stamp[n as usize] = in_cavity;
                    sc.stack.push(n);
                    sc.cavity.push(n);
                } else {
                    sc.stamp[n as usize] = outside;
                    sc.boundary.push((c, i));
                }
            }
        }

        // Star the boundary: each boundary facet (c, i) gives cell c with vertex i replaced by p, which keeps its
        // orientation because p sees the facet from the same side as the vertex it replaces.
        sc.new_cells.clear();
        sc.local.resize(self.weighted.len(), 0);
        let tag = u64::from(sc.generation) << 32;
        let mut ids = 1u64;
        for &(c, i) in &sc.boundary {
            let mut v = self.tds.cells[c as usize].v;
            v[i] = p;
            let outer = self.tds.cells[c as usize].n[i];
            let nc = self.tds.create(v);
            sc.new_cells.push(nc);
            let j = self.tds.index_of_neighbor(outer, c).expect("mutual neighbours");
            self.tds.link(nc, i, outer, j);
            for (k, &x) in v.iter().enumerate() {
                if k != i && x != INFINITE && sc.local[x as usize] & !0xffff_ffff != tag {
                    sc.local[x as usize] = tag | ids;
                    ids += 1;
                }
            }
        }
        // Each edge of the cavity boundary is on exactly two new cells: pair them by the edge's two small ids, in a
        // table of ids^2 slots; a huge cavity (far auxiliary sites around a planar site set make them) would make
        // that table quadratic, so it pairs its edges by sorting instead.
        let ids = ids as usize;
        let id = |x: u32| if x == INFINITE { 0 } else { (sc.local[x as usize] & 0xffff_ffff) as u32 };
        if ids <= MAX_TABLE_IDS {
            if sc.pairs.len() < ids * ids {
                sc.pairs.resize(ids * ids, EdgeSlot::default());
            }
            let sink = self.tds.sink();
            for (&nc, &(_, i)) in sc.new_cells.iter().zip(&sc.boundary) {
                let v = self.tds.cells[nc as usize].v;
                for k in (0..4).filter(|&k| k != i) {
                    // Face k of the new cell holds p and the two old vertices other than v[k]. The second cell to
                    // meet an edge links both; the first links itself to the sink, overwritten by the second.
                    // Written without a branch on which one comes first: that is a coin toss the processor mispredicts.
                    let (x, y) = other_two(v, i, k);
                    let (a, b) = (id(x) as usize, id(y) as usize);
                    let slot = &mut sc.pairs[a.min(b) * ids + a.max(b)];
                    let first = slot.generation != sc.generation;
                    let (cell, face) = if first { (sink, 0) } else { (slot.cell, slot.face as usize) };
                    *slot = EdgeSlot { generation: sc.generation, cell: nc, face: k as u32 };
                    self.tds.link(nc, k, cell, face);
                }
            }
        } else {
            let mut edges: Vec<(u32, u32, u32, u32)> = Vec::with_capacity(3 * sc.new_cells.len());
            for (&nc, &(_, i)) in sc.new_cells.iter().zip(&sc.boundary) {
                let v = self.tds.cells[nc as usize].v;
                for k in (0..4).filter(|&k| k != i) {
                    let (x, y) = other_two(v, i, k);
                    let (a, b) = (id(x), id(y));
                    edges.push((a.min(b), a.max(b), nc, k as u32));
                }
            }
            edges.sort_unstable();
            for pair in edges.chunks_exact(2) {
                debug_assert_eq!((pair[0].0, pair[0].1), (pair[1].0, pair[1].1), "each boundary edge twice");
                self.tds.link(pair[0].2, pair[0].3 as usize, pair[1].2, pair[1].3 as usize);
            }
        }
        let first_new = sc.new_cells[0];
        for &c in &sc.cavity {
            self.tds.delete(c);
        }
        self.scratch = sc;
        first_new
    }

    /// Number of live cells, infinite ones included.
    pub fn cell_count(&self) -> usize {
        self.tds.live_cells()
    }
}

/// The two vertices of `v` at positions other than `i` and `k`.
#[inline]
fn other_two(v: [u32; 4], i: usize, k: usize) -> (u32, u32) {
    // OTHER[i][k]: the two positions other than i and k (i != k), smaller first.
    const OTHER: [[(usize, usize); 4]; 4] = [
        [(2, 3), (2, 3), (1, 3), (1, 2)],
        [(2, 3), (0, 3), (0, 3), (0, 2)],
        [(1, 3), (0, 3), (0, 1), (0, 1)],
        [(1, 2), (0, 2), (0, 1), (0, 1)],
    ];
    let (a, b) = OTHER[i][k];
    (v[a], v[b])
}
