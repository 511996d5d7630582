//! New weights for a planar regular triangulation by flips from the old one, instead of a fresh insertion of every
//! point (the Newton loop of the OT solver changes the weights by less and less: near convergence a handful of
//! edges, against the whole Bowyer–Watson build, which is sequential).
//!
//! Under the new weights, every edge whose two triangles are not locally regular (the vertex across it in conflict
//! with the other triangle's power circle, by the same perturbed test as the insertion) is flipped:
//! - 2-2, when the quadrilateral of its two triangles is strictly convex: the other diagonal;
//! - 3-1, when a corner of the edge is reflex and has exactly three triangles around it: that vertex lies above the
//!   lifted plane of the triangle of its three neighbours, so it is hidden in the regular triangulation, and the
//!   three triangles become that one.
//!
//! A triangulation in which every edge is locally regular is the regular triangulation of its vertices (its lifted
//! surface is locally convex over a convex domain). The points hidden before are then inserted again by the one
//! insertion algorithm, in their insertion order: those now in conflict come back and may hide others, as in a
//! fresh build. An edge no flip applies to (a reflex corner with more than three triangles, or collinear corners)
//! makes the caller build afresh, as does a change of more than [`MAX_NON_REGULAR_PER_POINT`] non-regular edges
//! per point, where flipping costs more than building. Either way the triangles are those of a fresh build (the
//! triangulation is unique under the perturbation); only their storage order differs.

use super::{PlanarTriangulation, Scratch, NONE};
use crate::triangulation::regular::PointStatus;
use monge_predicates::{orient2d, Sign};

/// Above this many non-regular edges per point, a fresh build is cheaper than the flips.
const MAX_NON_REGULAR_PER_POINT: f64 = 1.0;

/// An edge: a triangle slot and the corner opposite the edge.
type Edge = (u32, u8);

impl PlanarTriangulation {
    /// The triangulation of the same points under `weighted` (`[x, y, w]`, the same positions), repaired by flips;
    /// `None` when a fresh build is needed (see the module documentation).
    pub(super) fn repaired(&self, weighted: &[[f64; 3]]) -> Option<Self> {
        let mut t = self.clone();
        t.weighted.copy_from_slice(weighted);
        let hidden: Vec<u32> =
            t.order.iter().copied().filter(|&p| t.status[p as usize] != PointStatus::Vertex).collect();
        let mut queue = t.non_regular_edges();
        if queue.len() as f64 > MAX_NON_REGULAR_PER_POINT * t.weighted.len() as f64 {
            return None;
        }
        // Each flip lowers the lifted surface, so flips cannot cycle; the limit is a safeguard only.
        let mut budget = 16 * t.triangles.len() + 1024;
        let mut waiting = Vec::new();
        while let Some((c, k)) = queue.pop() {
            if t.triangles[c as usize][0] == NONE || t.edge_regular(c, k as usize) {
                continue;
            }
            budget = budget.checked_sub(1)?;
            if !t.flip(c, k as usize, &mut queue) {
                waiting.push((c, k));
            }
        }
        // An edge that could not flip was queued again whenever one of its triangles changed: still there, it is stuck.
        if waiting.iter().any(|&(c, k)| t.triangles[c as usize][0] != NONE && !t.edge_regular(c, k as usize)) {
            return None;
        }
        t.scratch = Scratch { vertex_stamp: vec![0; t.weighted.len()], ..Default::default() };
        let mut hint = t.first_live();
        for p in hidden {
            t.status[p as usize] = PointStatus::Vertex;
            if let Some(h) = t.insert(p, hint) {
                hint = h;
            }
        }
        t.scratch = Scratch::default();
        Some(t)
    }

    /// The interior edges not locally regular under the current weights, each once (from the smaller slot).
    fn non_regular_edges(&self) -> Vec<Edge> {
        let mut out = Vec::new();
        for (c, v) in self.triangles.iter().enumerate() {
            if v[0] == NONE {
                continue;
            }
            for k in 0..3 {
                let u = self.adjacent[c][k];
                if u != NONE && u > c as u32 && !self.edge_regular(c as u32, k) {
                    out.push((c as u32, k as u8));
                }
            }
        }
        out
    }

    /// The corner of triangle `u` across its side shared with triangle `c`.
    fn across(&self, c: u32, u: u32) -> usize {
        (0..3).find(|&j| self.adjacent[u as usize][j] == c).expect("mutual neighbours")
    }

    /// Whether the edge opposite corner `k` of triangle `c` is locally regular (an outer side always is). The
    /// perturbed power test is one determinant's sign, the same from either side.
    fn edge_regular(&self, c: u32, k: usize) -> bool {
        let u = self.adjacent[c as usize][k];
        if u == NONE {
            return true;
        }
        let e = self.triangles[u as usize][self.across(c, u)];
        !self.conflict(self.triangles[c as usize], e)
    }

    /// Flips the non-regular edge opposite corner `k` of triangle `c` if a 2-2 or 3-1 flip applies; whether it did.
    fn flip(&mut self, c: u32, k: usize, queue: &mut Vec<Edge>) -> bool {
        let v = self.triangles[c as usize];
        let (p, a, b) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
        let u = self.adjacent[c as usize][k];
        let e = self.triangles[u as usize][self.across(c, u)];
        let turn = |x: u32, y: u32, z: u32| orient2d(self.xy(x), self.xy(y), self.xy(z));
        match (turn(p, a, e), turn(p, e, b)) {
            (Sign::Positive, Sign::Positive) => {
                self.replace(&[c, u], &[[p, a, e], [p, e, b]], queue);
                true
            }
            // A reflex corner (a, or b) with three triangles around it: the third is across its other two sides.
            (Sign::Negative, _) => self.remove_degree_three(c, u, a, [p, e, b], queue),
            (_, Sign::Negative) => self.remove_degree_three(c, u, b, [p, a, e], queue),
            _ => false,
        }
    }

    /// Hides vertex `x` of the triangles `c` and `u` when a single third triangle completes its star, replacing the
    /// three by `triangle` (its three neighbours, counter-clockwise); whether it did.
    fn remove_degree_three(&mut self, c: u32, u: u32, x: u32, triangle: [u32; 3], queue: &mut Vec<Edge>) -> bool {
        if self.corners.contains(&x) {
            return false;
        }
        let side_without = |t: u32, other: u32| {
            // The neighbour of t across its side through x that is not shared with `other`.
            let v = self.triangles[t as usize];
            (0..3)
                .map(|j| self.adjacent[t as usize][j])
                .zip(v)
                .find(|&(n, corner)| corner != x && n != other)
                .map(|x| x.0)
        };
        let (Some(w1), Some(w2)) = (side_without(c, u), side_without(u, c)) else { return false };
        if w1 != w2 || w1 == NONE || !self.triangles[w1 as usize].contains(&x) {
            return false;
        }
        let t = triangle;
        if orient2d(self.xy(t[0]), self.xy(t[1]), self.xy(t[2])) != Sign::Positive {
            return false;
        }
        self.replace(&[c, u, w1], &[t], queue);
        self.status[x as usize] = PointStatus::Hidden;
        true
    }

    /// Replaces the triangles `old` (a region) by `new` (counter-clockwise, tiling the same region): new triangles
    /// take the old slots first, are linked to the triangles around the region and to each other, and their sides
    /// are queued.
    fn replace(&mut self, old: &[u32], new: &[[u32; 3]], queue: &mut Vec<Edge>) {
        // The region's boundary: (from, to) counter-clockwise, and the triangle outside.
        let mut boundary: Vec<(u32, u32, u32)> = Vec::with_capacity(5);
        for &t in old {
            let v = self.triangles[t as usize];
            for k in 0..3 {
                let n = self.adjacent[t as usize][k];
                if !old.contains(&n) {
                    boundary.push((v[(k + 1) % 3], v[(k + 2) % 3], n));
                }
            }
        }
        let mut slots: Vec<u32> = old.to_vec();
        for &t in old {
            self.triangles[t as usize] = [NONE; 3];
            self.adjacent[t as usize] = [NONE; 3];
        }
        let made: Vec<u32> = new
            .iter()
            .map(|&v| {
                let t = if slots.is_empty() {
                    self.triangles.push([NONE; 3]);
                    self.adjacent.push([NONE; 3]);
                    self.triangles.len() as u32 - 1
                } else {
                    slots.remove(0)
                };
                self.triangles[t as usize] = v;
                t
            })
            .collect();
        self.free.extend(slots);
        for (m, &t) in made.iter().enumerate() {
            let v = new[m];
            for k in 0..3 {
                let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
                let n = match boundary.iter().find(|e| e.0 == a && e.1 == b) {
                    Some(&(_, _, outside)) => {
                        if outside != NONE {
                            let ov = self.triangles[outside as usize];
                            let back =
                                (0..3).find(|&j| ov[(j + 1) % 3] == b && ov[(j + 2) % 3] == a).expect("shared side");
                            self.adjacent[outside as usize][back] = t;
                        }
                        outside
                    }
                    None => {
                        let shares = |w: &[u32; 3]| (0..3).any(|j| w[(j + 1) % 3] == b && w[(j + 2) % 3] == a);
                        let m = new.iter().position(shares).expect("an inner side is shared by two new triangles");
                        made[m]
                    }
                };
                self.adjacent[t as usize][k] = n;
                queue.push((t, k as u8));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangulation::fuzzing::sorted_triangles;
    use rand::{Rng, SeedableRng};

    /// Points inside the corners `(-4, -4)..(4, 4)` (indices 0..4, weight 0).
    fn triangulation(inner: &[[f64; 2]], weights: &[f64]) -> PlanarTriangulation {
        let corners = [[-4.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-4.0, 4.0]];
        let points: Vec<[f64; 2]> = corners.iter().chain(inner).copied().collect();
        let w: Vec<f64> = [0.0; 4].iter().chain(weights).copied().collect();
        PlanarTriangulation::new(&points, &w, [0, 1, 2, 3]).unwrap()
    }

    /// `t` under new inner weights by flips (asserting they sufficed when `by_flips`) against a fresh build: the
    /// same triangles, the same hidden points, and the exact checker.
    fn reweighted(t: &PlanarTriangulation, weights: &[f64], by_flips: bool, label: &str) -> PlanarTriangulation {
        let inner: Vec<[f64; 2]> = t.weighted[4..].iter().map(|p| [p[0], p[1]]).collect();
        let fresh = triangulation(&inner, weights);
        let flipped = t.repaired(&fresh.weighted);
        assert!(!by_flips || flipped.is_some(), "{label}: the flips did not suffice");
        let again = t.with_weights(&[0.0; 4].iter().chain(weights).copied().collect::<Vec<_>>()).unwrap();
        for got in flipped.iter().chain([&again]) {
            got.check().unwrap_or_else(|e| panic!("{label}: {e}"));
            assert_eq!(sorted_triangles(got), sorted_triangles(&fresh), "{label}");
            assert_eq!(got.hidden(), fresh.hidden(), "{label}");
        }
        flipped.unwrap_or(again)
    }

    #[test]
    fn flipped_triangulations_equal_fresh_builds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let n = 3000;
        let inner: Vec<[f64; 2]> = (0..n).map(|_| [rng.gen(), rng.gen()]).collect();
        let t0 = triangulation(&inner, &vec![0.0; n]);
        // A Newton-like small change: 2-2 flips only.
        let small: Vec<f64> = (0..n).map(|_| 1e-6 * rng.gen::<f64>()).collect();
        let t1 = reweighted(&t0, &small, true, "small");
        // Some points much lighter: hidden by 3-1 flips (or inside another's fan); then back, inserted again.
        let mut lighter = small.clone();
        for i in (0..n).step_by(37) {
            lighter[i] = -2e-3;
        }
        let t2 = reweighted(&t1, &lighter, true, "hiding");
        assert!(!t2.hidden().is_empty(), "points hidden");
        let t3 = reweighted(&t2, &small, true, "unhiding");
        assert!(t3.hidden().is_empty());
        // A large change: flips or a fresh build, the same triangulation either way.
        let large: Vec<f64> = (0..n).map(|_| 3e-3 * rng.gen::<f64>()).collect();
        reweighted(&t3, &large, false, "large");
    }

    #[test]
    fn degenerate_sets_flip_to_fresh_builds() {
        // A lattice with equal weights (every square cocircular), then weights keeping it cocircular, then tiny ones.
        let grid: Vec<[f64; 2]> =
            (0..144).map(|k| [(k % 12) as f64 / 4.0 - 1.5, (k / 12) as f64 / 4.0 - 1.5]).collect();
        let t = triangulation(&grid, &[0.0; 144]);
        let lifted: Vec<f64> = grid.iter().map(|p| p[0] * p[0] + p[1] * p[1] - 0.5 * p[0]).collect();
        let t = reweighted(&t, &lifted, false, "lattice on one plane");
        let tiny: Vec<f64> = (0..144).map(|k| 1e-9 * ((k * 7919) % 13) as f64).collect();
        reweighted(&t, &tiny, false, "lattice, tiny weights");
        // Duplicates whose winner changes, and collinear rows.
        let dup: Vec<[f64; 2]> =
            (0..40).map(|k| [((k / 2) as f64 * 0.37).sin(), ((k / 2) as f64 * 0.91).cos()]).collect();
        let first: Vec<f64> = (0..40).map(|k| if k % 2 == 0 { 0.01 } else { 0.0 }).collect();
        let t = triangulation(&dup, &first);
        let second: Vec<f64> = (0..40).map(|k| if k % 2 == 1 { 0.01 } else { 0.0 }).collect();
        reweighted(&t, &second, false, "duplicates");
        let rows: Vec<[f64; 2]> = (0..30).map(|k| [(k % 10) as f64 * 0.3 - 1.5, (k / 10) as f64 * 0.5]).collect();
        let t = triangulation(&rows, &[0.0; 30]);
        let w: Vec<f64> = (0..30).map(|k| 1e-3 * ((k * 31) % 7) as f64).collect();
        reweighted(&t, &w, false, "rows");
    }
}
