//! Re-triangulation when only the weights change, warm-started from the old triangulation and repaired by flips.
//!
//! The semi-discrete OT loop changes weights, never points, and a Newton step moves them little, so the regular
//! triangulation for the new weights differs from the old one in few places. Instead of rebuilding, we keep the old
//! topology, replace the weights and repair it by the flips of Edelsbrunner and Shah ("Incremental topological
//! flipping works for regular triangulations", Algorithmica 15, 1996):
//!
//! 1. Every facet shared by two cells is tested for local regularity under the new weights with the same predicate
//!    the insertion uses ([`RegularTriangulation::in_conflict`]: the opposite vertex of one cell against the power
//!    sphere of the other, perturbed weights, CGAL's coplanar rule on the hull), so the fixed point is the very
//!    triangulation a fresh build gives. Facets between a finite and an infinite cell are always regular (the
//!    points do not move, so the opposite vertex of the finite cell stays strictly inside); facets between two
//!    infinite cells are tested like the others.
//! 2. A non-regular facet `xyz` between cells `xyzd` and `xyze` is flipped according to where the segment `de`
//!    crosses the plane of `xyz`, decided by the three exact orientations of `e` against the planes through `d`
//!    and an edge of the facet (the vertex of `xyzd` replaced by `e`):
//!    - all positive: `de` crosses the facet, the five points are in convex position: 2-3 flip;
//!    - one negative (at `x`): `de` passes outside the edge `yz`; if that edge has degree 3 (the cell `yzde`
//!      exists) a 3-2 flip, else the facet waits;
//!    - two negative (at `x`, `y`): `z` lies inside the tetrahedron `xyde`; if its star is exactly the four cells
//!      `xyzd, xyze, xzde, yzde`, a 4-1 flip removes it (it becomes hidden: redundant among these five points, so
//!      redundant in the whole set), else the facet waits;
//!    - a zero (a coplanar configuration, which would need a 4-4 or 2-2 flip): the facet waits.
//!
//!    Each new cell is a cell of `xyzd` with one vertex replaced by `e`, whose orientation is the sign just
//!    computed, so every new cell is positive without another predicate. The new cells' facets are queued. For the
//!    new weights a flip replaces the upper of the two triangulations of five lifted points by the lower one, so
//!    the lifted surface only goes down and flips cannot cycle (a step limit guards anyway).
//! 3. When the queue is empty every facet that waited is tested again. One still not regular means the flips are
//!    stuck (possible in 3D: Edelsbrunner and Shah prove flipping for a point insertion, not for a weight change;
//!    it happens for weight moves larger than the weights themselves). Then the region around it (every finite
//!    cell incident to a vertex within a few rings of the facet) is re-triangulated from scratch: the regular
//!    triangulation of the region's vertices, built with their relative index order (same tie-breaking), whose
//!    cells inside the region's boundary faces replace the region when all those faces are in it (a cell of the
//!    global result whose vertices are in a subset is a cell of the subset's; and the new surface lies below the
//!    old one, so the flips continue to go down). The region's faces are queued and flipping goes on; a few
//!    rounds with growing regions, then a fresh build in the old insertion order. Otherwise every facet is
//!    locally regular, so the triangulation is the regular triangulation of its vertex set.
//! 4. The points hidden before are inserted by [`RegularTriangulation::insert`] (Bowyer–Watson into a regular
//!    triangulation gives the regular triangulation of the larger set, whatever the order; a point still hidden
//!    stays so, and a vertex whose star is swallowed becomes hidden), then `settle_vertices` fixes the per-vertex
//!    records.
//!
//! With the symbolic weight perturbation no five lifted points of a tetrahedron and a fifth point are
//! cohyperplanar, so the regular triangulation is unique and the result is identical to a fresh build's: same
//! finite tetrahedra, same hidden points. Nothing is decided by anything but the exact predicates.
//!
//! When the old triangulation has more than `MAX_NON_REGULAR_PER_VERTEX` non-regular facets per vertex under the
//! new weights (weights moved by more than their own size), the flips would cost more than a fresh build, which is
//! done instead.
//!
//! Duplicates are resolved by weight (the heaviest copy is the vertex): if a new weight changes which copy wins,
//! the old insertion order lacks the new winner, so that case is rebuilt from scratch with a new order.

use super::error::TriangulationError;
use super::parallel::PARALLEL_ROUND;
use super::regular::{PointStatus, RegularTriangulation};
use super::tds::{face_key, INFINITE, NO_CELL};
use monge_predicates::filter::BoxFilter;
use monge_predicates::{power_insphere_laguerre_sos_lazy, Sign};
use rayon::prelude::*;

/// Why [`RegularTriangulation::with_weights_stats`] built afresh instead of repairing the old triangulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// Among points with equal coordinates another one now has the largest weight (the kept copy changes):
    /// rebuilt with a new insertion order.
    DuplicateWinner,
    /// A facet stayed not locally regular with none of the handled flips (2-3, 3-2, 4-1 between finite cells)
    /// possible, and no local rebuild around it either: rebuilt in the old insertion order.
    Unflippable,
    /// So many facets are not regular under the new weights that the flips would cost more than a fresh build
    /// (a measured threshold, not a correctness limit): rebuilt in the old insertion order.
    TooManyChanges,
    /// More flips than the step limit (a safeguard: flips cannot cycle): rebuilt in the old insertion order.
    StepLimit,
}

/// What [`RegularTriangulation::with_weights_stats`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReweightStats {
    /// Facets of the old triangulation not locally regular under the new weights.
    pub non_regular: usize,
    /// 2-3 flips (a facet replaced by an edge).
    pub flips_23: usize,
    /// 3-2 flips (an edge of degree 3 replaced by a facet).
    pub flips_32: usize,
    /// 4-1 flips (a vertex of degree 4 removed: it became hidden).
    pub flips_41: usize,
    /// Points hidden before, inserted again.
    pub reinserted: usize,
    /// Of those, how many became vertices.
    pub unhidden: usize,
    /// Local rebuilds: regions around facets the flips could not repair, re-triangulated afresh.
    pub rebuilds: usize,
    /// `Some(reason)` when the repair gave up and the result is a fresh build; `None` for the warm path.
    pub fallback: Option<Fallback>,
}

/// How many rounds of local rebuilds around stuck facets (each with one more ring of vertices) before giving up.
const REBUILD_ROUNDS: usize = 3;

/// The largest region a local rebuild takes on. A vertex can have a huge star (the far auxiliary sites around a
/// planar site set are incident to nearly every cell), and a region that large is cheaper built afresh whole.
const MAX_REBUILD_CELLS: usize = 4096;

/// Above this many non-regular facets per vertex the flips cost more than a fresh build (a measured threshold:
/// BENCHMARKS.md, 'Figures moved from the code').
const MAX_NON_REGULAR_PER_VERTEX: f64 = 2.5;

/// A queued facet: a cell and the index of the vertex opposite the facet.
type Facet = (u32, u8);

/// Why a repair stopped before the end.
enum Stop {
    /// Rebuild afresh, for this reason.
    Fallback(Fallback),
    /// A point the caller keeps was hidden ([`RegularTriangulation::with_weights_unless_hiding`]).
    Hides,
}

/// What [`RegularTriangulation::flip`] did.
enum Flip {
    /// No handled flip applies.
    Stuck,
    /// A 2-3 or 3-2 flip.
    Done,
    /// A 4-1 flip, hiding the point with this input index.
    Hid(u32),
}

impl RegularTriangulation {
    /// [`with_weights`](Self::with_weights), also reporting how the result was obtained: the flips of the warm
    /// start, or why it fell back to a fresh build.
    ///
    /// ```
    /// use monge_geometry::triangulation::RegularTriangulation;
    /// let points: Vec<[f64; 3]> = (0..200u32)
    ///     .map(|i| [(i * 37 % 101) as f64 / 101.0, (i * 53 % 103) as f64 / 103.0, (i * 71 % 107) as f64 / 107.0])
    ///     .collect();
    /// let t = RegularTriangulation::new(&points, None).unwrap();
    /// let w: Vec<f64> = (0..200).map(|i| 1e-4 * (i % 7) as f64).collect();
    /// let (warm, stats) = t.with_weights_stats(&w).unwrap();
    /// assert_eq!(stats.fallback, None);
    /// let fresh = RegularTriangulation::new(&points, Some(&w)).unwrap();
    /// assert_eq!(warm.finite_tets(), fresh.finite_tets());
    /// assert_eq!(warm.hidden(), fresh.hidden());
    /// ```
    pub fn with_weights_stats(&self, weights: &[f64]) -> Result<(Self, ReweightStats), TriangulationError> {
        Ok(self.reweight(weights, 0)?.expect("nothing to refuse"))
    }

    /// [`with_weights`](Self::with_weights), or `None` as soon as one of the points `0..keep` (input indices) is
    /// hidden under the new weights. The repair stops at the first flip that hides one: a 4-1 flip removes a vertex
    /// lying above the lifted plane of the tetrahedron around it, which is above the lower hull of the lifted
    /// points, so it is hidden in the regular triangulation too, whatever the other flips do.
    pub fn with_weights_unless_hiding(&self, weights: &[f64], keep: usize) -> Result<Option<Self>, TriangulationError> {
        let keep = keep.min(self.points.len());
        Ok(self
            .reweight(weights, keep)?
            .map(|(t, _)| t)
            .filter(|t| (0..keep).all(|i| t.status[i] == PointStatus::Vertex)))
    }

    fn reweight(&self, weights: &[f64], keep: usize) -> Result<Option<(Self, ReweightStats)>, TriangulationError> {
        self.check_weights(weights)?;
        let mut t = self.clone();
        let (kept, stats) = t.reweight_in_place(weights, keep)?;
        Ok(kept.then_some((t, stats)))
    }

    fn check_weights(&self, weights: &[f64]) -> Result<(), TriangulationError> {
        let n = self.points.len();
        if weights.len() != n {
            return Err(TriangulationError::WeightCount { points: n, weights: weights.len() });
        }
        match weights.iter().position(|w| !w.is_finite()) {
            Some(index) => Err(TriangulationError::NonFinite { index }),
            None => Ok(()),
        }
    }

    /// [`with_weights_unless_hiding`](Self::with_weights_unless_hiding) in place, so that one triangulation is in
    /// memory, not two (the OT loop keeps only the last one). `Ok((false, _))` when one of the points `0..keep` is
    /// hidden: the repair may then have stopped halfway, leaving a valid triangulation of the points (every cell
    /// positive, neighbours mutual, `vertex_cell` and the statuses up to date) that is regular for no weights, and
    /// that only another call of this function may read; it repairs from any valid triangulation. The weights are
    /// checked before anything changes.
    pub(crate) fn reweight_in_place(
        &mut self,
        weights: &[f64],
        keep: usize,
    ) -> Result<(bool, ReweightStats), TriangulationError> {
        self.check_weights(weights)?;
        let keep = keep.min(self.points.len());
        let mut stats = ReweightStats::default();
        if !self.duplicate_winners_kept(weights) {
            stats.fallback = Some(Fallback::DuplicateWinner);
            self.build_afresh(weights, false)?;
        } else {
            self.stats = Default::default();
            self.weights.copy_from_slice(weights);
            for (q, &input) in self.weighted.iter_mut().zip(&self.order) {
                q[3] = weights[input as usize];
            }
            self.filter = BoxFilter::of(&self.weighted).unwrap_or(self.filter);
            match self.repair(&mut stats, keep) {
                Ok(()) => {}
                Err(Stop::Hides) => return Ok((false, stats)),
                Err(Stop::Fallback(reason)) => {
                    stats.fallback = Some(reason);
                    self.build_afresh(weights, true)?;
                }
            }
        }
        Ok(((0..keep).all(|i| self.status[i] == PointStatus::Vertex), stats))
    }

    /// Replace this triangulation by a fresh build under `weights`, in the same insertion order or a new one. The
    /// cells are freed first, so that the two are never in memory together.
    fn build_afresh(&mut self, weights: &[f64], same_order: bool) -> Result<(), TriangulationError> {
        self.tds = Default::default();
        self.scratch = Default::default();
        let order = std::mem::take(&mut self.order);
        *self =
            Self::build(&self.points, Some(weights), same_order.then_some(&order[..]), PARALLEL_ROUND, &mut |_| {})?;
        Ok(())
    }

    /// Whether every duplicate's winner still wins under `weights` (heavier weight, ties to the smaller index, in
    /// the total order the construction sorts by).
    fn duplicate_winners_kept(&self, weights: &[f64]) -> bool {
        self.status.iter().enumerate().all(|(i, s)| match *s {
            PointStatus::Duplicate(w) => match weights[w as usize].total_cmp(&weights[i]) {
                std::cmp::Ordering::Greater => true,
                std::cmp::Ordering::Equal => (w as usize) < i,
                std::cmp::Ordering::Less => false,
            },
            _ => true,
        })
    }

    /// Repair the topology (weights already replaced) into the regular triangulation of the new weights; stops
    /// when a flip hides one of the points `0..keep`.
    fn repair(&mut self, stats: &mut ReweightStats, keep: usize) -> Result<(), Stop> {
        // Vertex handles (positions in the insertion order) of the points hidden before (Hidden, not Duplicate), for
        // step 4.
        let hidden: Vec<usize> =
            (0..self.order.len()).filter(|&k| self.status[self.order[k] as usize] == PointStatus::Hidden).collect();

        let mut queue = self.non_regular_facets();
        stats.non_regular = queue.len();
        let vertices = self.status.iter().filter(|&&s| s == PointStatus::Vertex).count();
        if queue.len() as f64 > MAX_NON_REGULAR_PER_VERTEX * vertices as f64 {
            return Err(Stop::Fallback(Fallback::TooManyChanges));
        }
        let mut waiting: Vec<Facet> = Vec::new();
        let limit = 8 * self.tds.live_cells() + 1024;
        let mut flips = 0usize;
        for round in 0..=REBUILD_ROUNDS {
            while let Some((c, i)) = queue.pop() {
                if !self.tds.alive[c as usize] || self.facet_regular(c, i as usize) {
                    continue;
                }
                if flips >= limit {
                    return Err(Stop::Fallback(Fallback::StepLimit));
                }
                match self.flip(c, i as usize, &mut queue, stats) {
                    Flip::Done => flips += 1,
                    Flip::Hid(input) if (input as usize) < keep => return Err(Stop::Hides),
                    Flip::Hid(_) => flips += 1,
                    Flip::Stuck => waiting.push((c, i)),
                }
            }
            // A facet that waited and is still there unchanged would have been queued again had a cell of it
            // changed: those still not regular are where the flips are stuck.
            let mut stuck = std::mem::take(&mut waiting);
            stuck.retain(|&(c, i)| self.tds.alive[c as usize] && !self.facet_regular(c, i as usize));
            if stuck.is_empty() {
                break;
            }
            if round == REBUILD_ROUNDS {
                return Err(Stop::Fallback(Fallback::Unflippable));
            }
            for (c, i) in stuck {
                // An earlier rebuild in this round may have repaired it already.
                if self.tds.alive[c as usize] && !self.facet_regular(c, i as usize) {
                    if !self.rebuild_around(c, i as usize, round + 1, &mut queue) {
                        return Err(Stop::Fallback(Fallback::Unflippable));
                    }
                    stats.rebuilds += 1;
                }
            }
        }

        let mut hint = self.any_cell();
        for k in hidden {
            if k > 0 {
                let before = (k - 1) as u32;
                let c = self.vertex_cell[before as usize];
                if self.status[self.input(before) as usize] == PointStatus::Vertex
                    && c != NO_CELL
                    && self.tds.alive[c as usize]
                    && self.tds.cells[c as usize].v.contains(&before)
                {
                    hint = c;
                }
            }
            stats.reinserted += 1;
            if let Some(c) = self.insert(k as u32, hint) {
                let input = self.input(k as u32);
                self.status[input as usize] = PointStatus::Vertex;
                stats.unhidden += 1;
                hint = c;
            }
        }
        self.settle_vertices();
        Ok(())
    }

    /// The facets not locally regular under the current weights, each once.
    ///
    /// The scan is bound by loading the neighbour across each facet (a cache miss, the cell array being tens of
    /// megabytes), so it runs in blocks of cells: first only the loads, collecting the vertex across each facet
    /// (independent loads the processor overlaps), then the predicates on what was collected.
    fn non_regular_facets(&self) -> Vec<Facet> {
        // Blocks of cells scanned in parallel (the scan was a measurable share of an evaluation of the restricted
        // cells; measured: BENCHMARKS.md, 'Figures moved from the code'), their facets concatenated in block order:
        // the same list for any thread count.
        const BLOCK: u32 = 256;
        const BLOCKS_PER_TASK: u32 = 64;
        let capacity = self.tds.capacity() as u32;
        let span = BLOCK * BLOCKS_PER_TASK;
        let parts: Vec<Vec<Facet>> = (0..capacity.div_ceil(span))
            .into_par_iter()
            .map(|task| {
                let mut out = Vec::new();
                let mut across = vec![(0u32, 0u8, 0u32); 4 * BLOCK as usize];
                let end = capacity.min((task + 1) * span);
                for start in (task * span..end).step_by(BLOCK as usize) {
                    self.scan_block(start, end.min(start + BLOCK), &mut across, &mut out);
                }
                out
            })
            .collect();
        parts.concat()
    }

    /// The non-regular facets of the live cells `start..end` (at most `BLOCK`), each once, appended to `out`.
    fn scan_block(&self, start: u32, end: u32, across: &mut [(u32, u8, u32)], out: &mut Vec<Facet>) {
        let cells = &self.tds.cells;
        let mut count = 0;
        for c in start..end {
            if !self.tds.alive[c as usize] {
                continue;
            }
            let cell = &cells[c as usize];
            if cell.v.contains(&INFINITE) {
                for i in 0..4 {
                    let n = cell.n[i];
                    if n > c && self.tds.is_infinite(n) && !self.facet_regular(c, i) {
                        out.push((c, i as u8));
                    }
                }
                continue;
            }
            // Each facet once, from the smaller handle; finite-infinite facets are always regular (their vertex
            // across is the infinite one, skipped below). Written without branches on the loaded cell, so that the
            // loads of one block overlap.
            for i in 0..4 {
                let n = cell.n[i];
                let other = &cells[n as usize];
                let j =
                    usize::from(other.n[1] == c) + 2 * usize::from(other.n[2] == c) + 3 * usize::from(other.n[3] == c);
                across[count] = (c, i as u8, other.v[j]);
                count += usize::from(n > c);
            }
        }
        for &(c, i, e) in &across[..count] {
            if e == INFINITE {
                continue;
            }
            let v = cells[c as usize].v;
            // The test `in_conflict` makes for a finite cell (ties broken by input index).
            let w = |x: u32| self.wp(x);
            let (p0, p1, p2, p3, p4) = (w(v[0]), w(v[1]), w(v[2]), w(v[3]), w(e));
            let ids = || [v[0], v[1], v[2], v[3], e].map(|x| self.input(x));
            let sign = power_insphere_laguerre_sos_lazy(p0, p1, p2, p3, p4, ids);
            if sign == Sign::Negative {
                out.push((c, i));
            }
        }
    }

    /// Whether facet `i` (opposite vertex `i`) of the live cell `c` is locally regular: neither cell's opposite
    /// vertex in conflict with the other cell, by the insertion's predicate.
    fn facet_regular(&self, c: u32, i: usize) -> bool {
        let n = self.tds.cells[c as usize].n[i];
        let (ci, ni) = (self.tds.is_infinite(c), self.tds.is_infinite(n));
        if ci != ni {
            // The finite cell's opposite vertex is strictly inside the hull facet (points never move), and the
            // infinite vertex is in conflict with no finite cell.
            return true;
        }
        let j = self.tds.index_of_neighbor(n, c).expect("mutual neighbours");
        let e = self.tds.cells[n as usize].v[j];
        if !ci {
            // The perturbed power test is one determinant's sign: the test is the same from either side.
            !self.in_conflict(c, e)
        } else {
            let d = self.tds.cells[c as usize].v[i];
            !self.in_conflict(c, e) && !self.in_conflict(n, d)
        }
    }

    /// Flip the non-regular facet `i` of the finite cell `c1` (its neighbour there finite too) if one of the
    /// handled flips applies (module documentation); returns what it did.
    fn flip(&mut self, c1: u32, i: usize, queue: &mut Vec<Facet>, stats: &mut ReweightStats) -> Flip {
        let tds = &self.tds;
        let v = tds.cells[c1 as usize].v;
        let c2 = tds.cells[c1 as usize].n[i];
        if tds.is_infinite(c1) || tds.is_infinite(c2) {
            return Flip::Stuck;
        }
        let j = tds.index_of_neighbor(c2, c1).expect("mutual neighbours");
        let e = tds.cells[c2 as usize].v[j];
        let pe = self.p(e);
        // Sign at facet position m: is e on the same side as v[m] of the plane through d and the other two?
        let mut negative = [0usize; 3];
        let mut positive = [0usize; 3];
        let (mut nn, mut np) = (0, 0);
        for m in (0..4).filter(|&m| m != i) {
            match self.orientation_replacing(c1, m, pe) {
                Sign::Zero => return Flip::Stuck,
                Sign::Negative => {
                    negative[nn] = m;
                    nn += 1;
                }
                Sign::Positive => {
                    positive[np] = m;
                    np += 1;
                }
            }
        }
        // The cell of c1 opposite facet position m, if it is finite and its vertex across is e.
        let across_to_e = |m: usize| {
            let c = tds.cells[c1 as usize].n[m];
            let k = tds.index_of_neighbor(c, c1).expect("mutual neighbours");
            (!tds.is_infinite(c) && tds.cells[c as usize].v[k] == e).then_some(c)
        };
        let replaced = |m: usize| {
            let mut w = v;
            w[m] = e;
            w
        };
        match nn {
            0 => {
                let new = [replaced(positive[0]), replaced(positive[1]), replaced(positive[2])];
                self.replace(&[c1, c2], &new, queue);
                stats.flips_23 += 1;
            }
            1 => {
                let Some(c3) = across_to_e(negative[0]) else { return Flip::Stuck };
                let new = [replaced(positive[0]), replaced(positive[1])];
                self.replace(&[c1, c2, c3], &new, queue);
                stats.flips_32 += 1;
            }
            2 => {
                let (Some(c3), Some(c4)) = (across_to_e(negative[0]), across_to_e(negative[1])) else {
                    return Flip::Stuck;
                };
                let z = v[positive[0]];
                self.replace(&[c1, c2, c3, c4], &[replaced(positive[0])], queue);
                let input = self.input(z);
                self.status[input as usize] = PointStatus::Hidden;
                self.vertex_cell[z as usize] = NO_CELL;
                stats.flips_41 += 1;
                return Flip::Hid(input);
            }
            // e beyond all three planes through d would put it on d's side of the facet.
            _ => return Flip::Stuck,
        }
        Flip::Done
    }

    /// Re-triangulate the region around the stuck facet `i` of cell `c` afresh: the region R is every cell
    /// incident to a vertex within `rings` rings of the facet's two cells, and R is replaced by the cells inside
    /// it of the regular triangulation of R's vertices, built from scratch with the same relative index order (so
    /// the perturbation breaks ties the same way). A cell of the global regular triangulation with all vertices
    /// in a subset is a cell of the subset's, so when R's boundary faces are all faces of the local triangulation
    /// its cells inside them are what R must become (or lie below the old surface, which is all the flips need:
    /// the lifted surface only goes down). The faces around R are queued. R holds finite cells only: a hull
    /// facet of R is a hull facet of the local problem too. Returns `false` (nothing changed) when, even with two
    /// more rings, R's boundary faces are not faces of the local triangulation.
    fn rebuild_around(&mut self, c: u32, i: usize, rings: usize, queue: &mut Vec<Facet>) -> bool {
        // A larger region when the boundary of a smaller one is not yet regular.
        (rings..rings + 3).any(|r| self.try_rebuild_around(c, i, r, queue))
    }

    /// One try of [`rebuild_around`](Self::rebuild_around) with the given number of rings.
    fn try_rebuild_around(&mut self, c: u32, i: usize, rings: usize, queue: &mut Vec<Facet>) -> bool {
        use std::collections::{HashMap, HashSet};
        let tds = &self.tds;
        let n = tds.cells[c as usize].n[i];
        let mut inner: HashSet<u32> = tds.cells[c as usize].v.iter().chain(&tds.cells[n as usize].v).copied().collect();
        let mut region: HashSet<u32> = HashSet::new();
        for ring in 0..=rings {
            region.clear();
            for &v in &inner {
                if v != INFINITE && !self.star(v, &mut region) {
                    return false;
                }
            }
            if ring < rings {
                inner = region.iter().flat_map(|&r| tds.cells[r as usize].v).collect();
            }
        }
        // The local problem: R's vertices in increasing input index, the order the perturbation breaks ties by.
        let mut ids: Vec<u32> = region.iter().flat_map(|&r| tds.cells[r as usize].v).collect();
        ids.sort_unstable_by_key(|&v| self.input(v));
        ids.dedup();
        let points: Vec<[f64; 3]> = ids.iter().map(|&v| self.p(v)).collect();
        let weights: Vec<f64> = ids.iter().map(|&v| self.wp(v)[3]).collect();
        let Ok(local) = RegularTriangulation::new(&points, Some(&weights)) else { return false };
        // A local vertex handle -> its local input index -> the global handle.
        let global = |v: u32| if v == INFINITE { INFINITE } else { ids[local.input(v) as usize] };
        // R's boundary faces: sorted global vertices -> (cell of R, face index, cell across, its face index).
        let mut boundary: HashMap<[u32; 3], (u32, usize, u32, usize)> = HashMap::new();
        for &r in &region {
            for k in 0..4 {
                let out = tds.cells[r as usize].n[k];
                if !region.contains(&out) {
                    let j = tds.index_of_neighbor(out, r).expect("mutual neighbours");
                    boundary.insert(face_key(tds.cells[r as usize].v, k), (r, k, out, j));
                }
            }
        }
        // Every face of the local triangulation, to find the boundary faces in it.
        let mut faces: HashMap<[u32; 3], (u32, usize)> = HashMap::new();
        for lc in local.tds.cells() {
            let v = local.tds.cells[lc as usize].v.map(global);
            for k in 0..4 {
                let key = face_key(v, k);
                if boundary.contains_key(&key) {
                    // Keep the cell on R's side: its vertex across the face on the side of R's cell's.
                    let (r, rk, _, _) = boundary[&key];
                    if v[k] != INFINITE && self.orientation_replacing(r, rk, self.p(v[k])) == Sign::Positive {
                        faces.insert(key, (lc, k));
                    }
                }
            }
        }
        if faces.len() != boundary.len() {
            return false;
        }
        // The local cells inside R: flood from the boundary faces inwards, never crossing them.
        let mut inside: HashMap<u32, u32> = HashMap::new();
        let mut stack: Vec<u32> = faces.values().map(|&(lc, _)| lc).collect();
        while let Some(lc) = stack.pop() {
            if inside.contains_key(&lc) {
                continue;
            }
            if local.tds.is_infinite(lc) {
                return false;
            }
            inside.insert(lc, NO_CELL);
            let v = local.tds.cells[lc as usize].v.map(global);
            for k in 0..4 {
                if !boundary.contains_key(&face_key(v, k)) {
                    stack.push(local.tds.cells[lc as usize].n[k]);
                }
            }
        }
        // The flooded cells are bounded by exactly R's boundary faces, from the inside, so they tile R.
        if faces.values().any(|&(lc, k)| inside.contains_key(&local.tds.cells[lc as usize].n[k])) {
            return false;
        }
        // Splice: R out, the local cells in (same points, so the same positive orientation).
        for &r in &region {
            self.tds.delete(r);
        }
        let cells: Vec<u32> = inside.keys().copied().collect();
        for &lc in &cells {
            let v = local.tds.cells[lc as usize].v.map(global);
            let nc = self.tds.create(v);
            inside.insert(lc, nc);
            for x in v {
                self.vertex_cell[x as usize] = nc;
            }
        }
        for &lc in &cells {
            let nc = inside[&lc];
            let v = local.tds.cells[lc as usize].v.map(global);
            for k in 0..4 {
                if let Some(&(_, _, out, j)) = boundary.get(&face_key(v, k)) {
                    self.tds.link(nc, k, out, j);
                    queue.push((nc, k as u8));
                    if self.tds.is_infinite(out) {
                        queue.extend((0..4).map(|l| (out, l as u8)));
                    }
                } else {
                    let ln = local.tds.cells[lc as usize].n[k];
                    let lj = local.tds.index_of_neighbor(ln, lc).expect("mutual neighbours");
                    self.tds.link(nc, k, inside[&ln], lj);
                }
            }
        }
        for (k, &v) in ids.iter().enumerate() {
            if local.status(k as u32) != PointStatus::Vertex {
                let input = self.input(v);
                self.status[input as usize] = PointStatus::Hidden;
                self.vertex_cell[v as usize] = NO_CELL;
            }
        }
        true
    }

    /// Add the finite cells incident to vertex `v` to `region` (they are connected through faces at `v`, on the
    /// hull too); `false` if its recorded cell is stale or the region would exceed [`MAX_REBUILD_CELLS`].
    fn star(&self, v: u32, region: &mut std::collections::HashSet<u32>) -> bool {
        let start = self.vertex_cell[v as usize];
        if start == NO_CELL || !self.tds.alive[start as usize] || !self.tds.cells[start as usize].v.contains(&v) {
            return false;
        }
        let mut seen = std::collections::HashSet::from([start]);
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            if self.tds.is_infinite(c) {
                continue;
            }
            region.insert(c);
            if region.len() > MAX_REBUILD_CELLS {
                return false;
            }
            let cell = &self.tds.cells[c as usize];
            for k in 0..4 {
                if cell.v[k] != v && seen.insert(cell.n[k]) {
                    stack.push(cell.n[k]);
                }
            }
        }
        true
    }

    /// Replace the cells `old` (a connected set) by cells with the vertices `new` (positively oriented, covering
    /// the same region: the lower triangulation of the same five points), linking them to each other and to the
    /// cells around, and queue the facets shared with the cells around (those between new cells are regular).
    fn replace(&mut self, old: &[u32], new: &[[u32; 4]], queue: &mut Vec<Facet>) {
        // The outer faces of the old cells: (sorted vertices, the cell across, its face index).
        let mut outer = [([0u32; 3], 0u32, 0usize); 6];
        let mut count = 0;
        for &c in old {
            let cell = self.tds.cells[c as usize];
            for k in 0..4 {
                let n = cell.n[k];
                if !old.contains(&n) {
                    let j = self.tds.index_of_neighbor(n, c).expect("mutual neighbours");
                    outer[count] = (face_key(cell.v, k), n, j);
                    count += 1;
                }
            }
        }
        for &c in old {
            self.tds.delete(c);
        }
        let mut created = [NO_CELL; 3];
        let mut keys = [[[0u32; 3]; 4]; 3];
        for (a, &w) in new.iter().enumerate() {
            created[a] = self.tds.create(w);
            for k in 0..4 {
                keys[a][k] = face_key(w, k);
                self.vertex_cell[w[k] as usize] = created[a];
            }
        }
        for a in 0..new.len() {
            for k in 0..4 {
                let key = keys[a][k];
                if let Some(&(_, n, j)) = outer[..count].iter().find(|o| o.0 == key) {
                    self.tds.link(created[a], k, n, j);
                    queue.push((created[a], k as u8));
                    // An infinite neighbour's facets with other infinite cells depend on the finite cell across its
                    // hull facet when a point is coplanar with it (the coplanar rule): test them again.
                    if self.tds.is_infinite(n) {
                        queue.extend((0..4).map(|l| (n, l as u8)));
                    }
                    continue;
                }
                for b in a + 1..new.len() {
                    if let Some(l) = (0..4).find(|&l| keys[b][l] == key) {
                        self.tds.link(created[a], k, created[b], l);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A repair refused halfway (a kept point hidden by a 4-1 flip) leaves a triangulation that the next repair
    /// starts from: refused again and again in place, then repaired for weights that hide nothing or that hide
    /// points, it ends as the fresh build under the last weights.
    #[test]
    fn a_repair_resumed_from_a_refused_one_ends_as_a_fresh_build() {
        let n = 4000u32;
        // A fixed pseudo-random sequence (splitmix64).
        let unit = |i: u32, k: u32| {
            let mut z = (i as u64 * 3 + k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            (z ^ (z >> 31)) as f64 / u64::MAX as f64
        };
        let points: Vec<[f64; 3]> = (0..n).map(|i| [unit(i, 0), unit(i, 1), unit(i, 2)]).collect();
        let hiding = |scale: f64| -> Vec<f64> {
            (0..n).map(|i| if i % 53 == 0 { -scale } else { 1e-5 * unit(i + n, 0) }).collect()
        };
        let mut t = RegularTriangulation::new(&points, None).unwrap();
        for scale in [2e-2, 3e-2, 1.5e-2] {
            let (kept, stats) = t.reweight_in_place(&hiding(scale), n as usize).unwrap();
            // Stopped by the flip that hid a point, not rebuilt.
            assert!(!kept && stats.flips_41 == 1 && stats.fallback.is_none(), "{scale}: {stats:?}");
        }
        for (w, label) in [(hiding(0.0), "nothing hidden"), (hiding(2.5e-2), "points hidden")] {
            let (kept, _) = t.reweight_in_place(&w, 0).unwrap();
            assert!(kept);
            t.check().unwrap();
            let fresh = RegularTriangulation::new(&points, Some(&w)).unwrap();
            assert_eq!(t.finite_tets(), fresh.finite_tets(), "{label}");
            assert_eq!(t.hidden(), fresh.hidden(), "{label}");
            assert_eq!(label == "points hidden", !fresh.hidden().is_empty());
        }
        // Bad weights change nothing.
        let before = t.finite_tets();
        assert!(t.reweight_in_place(&vec![f64::NAN; n as usize], 0).is_err());
        assert_eq!(t.finite_tets(), before);
    }
}
