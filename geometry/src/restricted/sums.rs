//! The integrals of the pieces: per piece its mass, first moment and cost, per bisector facet its Hessian coefficient
//! (formula (3.4)), summed per chunk ([`Sums`]) and merged in chunk order, so that the result does not depend on the
//! number of threads.

use super::clip::Clippable;
use super::diagram::LaguerreDiagram;
use super::integrals::{CellIntegrals, Interface};
use super::polygon::{triangle_integrals, uniform_polygon_integrals, AffineDensity, Label, Polygon, Sites};
use super::polyhedron::{polygon_area, site_of, tet_density, tet_integrals, Polyhedron};
use super::soup::{cross, dot, norm, sub};
use super::whole::{WholeCellState, WholeCells};
use crate::mesh::Point3;
use rayon::prelude::*;

/// One chunk's contributions: per piece `(owner, mass, moment, cost)`, per interface `(i, j, coefficient)`.
#[derive(Default)]
pub(super) struct Sums {
    pub cells: Vec<(u32, f64, Point3, f64)>,
    pub interfaces: Vec<(u32, u32, f64)>,
    /// Reused buffers for the faces of polyhedral pieces.
    face_buffers: (Vec<(u32, usize, usize)>, Vec<usize>),
}

impl<'s> LaguerreDiagram<'s> {
    /// Integrates every piece with `integrate`, the cells of `whole` certified inside a simplex taken whole (and with
    /// `load`, the other cells of a volume soup clipped from the triangulation's where they can be); the chunks'
    /// sums, how many cells were taken whole and how many pieces were clipped from the triangulation's cells.
    pub(super) fn sum_pieces<'d, C: Clippable<'d>, W: WholeCells>(
        &'d self,
        sites: &'d Sites<'d>,
        load: bool,
        whole: Option<&W>,
        integrate: impl Fn(&Self, &mut Sums, usize, &C) + Sync,
    ) -> (Vec<Sums>, usize, usize) {
        let (parts, from_cells) = self.for_each_piece(
            sites,
            load,
            || (Sums::default(), WholeCellState::<W>::default()),
            |(sums, state): &mut (Sums, WholeCellState<W>), s, i, next: &mut Vec<u32>| match whole {
                Some(cells) => state.take(cells, self, s, i, sums, next),
                None => false,
            },
            |(sums, _): &mut (Sums, WholeCellState<W>), s, piece: &C| integrate(self, sums, s, piece),
        );
        let taken = parts.iter().map(|p| p.1.taken).sum();
        (parts.into_iter().map(|p| p.0).collect(), taken, from_cells)
    }

    /// The chunks' sums as the cells' integrals.
    pub(super) fn collect(&self, mut parts: Vec<Sums>) -> CellIntegrals {
        let mut result = CellIntegrals::zeros(self.real);
        result.hessian = merge_interfaces(&mut parts, self.real);
        for part in parts {
            for (i, m, c, q) in part.cells {
                let i = i as usize;
                debug_assert!(i < self.real, "an auxiliary site's cell reached the soup");
                if i >= self.real {
                    continue;
                }
                result.mass[i] += m;
                result.cost[i] += q;
                for a in 0..3 {
                    result.moment[i][a] += c[a];
                }
            }
        }
        result
    }

    /// Adds the integrals of a piece of triangle `s` and its interfaces.
    pub(super) fn integrate_polygon(&self, out: &mut Sums, s: usize, polygon: &Polygon<'_>) {
        let corners = self.soup.corners(s);
        let t = [corners[0], corners[1], corners[2]];
        let d = self.soup.corner_densities(s);
        let rho = AffineDensity::on_triangle(&t, [d[0], d[1], d[2]]);
        let i = polygon.owner();
        let y = self.points[i as usize];
        let v = &polygon.vertices;
        let normal = cross(sub(t[1], t[0]), sub(t[2], t[0]));
        let nn = dot(normal, normal);
        let (mut mass, mut moment, mut cost) = (0.0, [0.0; 3], 0.0);
        if d[1] == d[0] && d[2] == d[0] {
            (mass, moment, cost) = uniform_polygon_integrals(v, normal, nn.sqrt(), d[0], y);
        } else {
            for k in 1..v.len().saturating_sub(1) {
                let (m, c, q) = triangle_integrals([v[0].pos, v[k].pos, v[k + 1].pos], &rho, y);
                mass += m;
                cost += q;
                for a in 0..3 {
                    moment[a] += c[a];
                }
            }
        }
        out.cells.push((i, mass, moment, cost));
        for k in 0..v.len() {
            if let Label::Bisector(m) = v[k].out {
                if i < m {
                    let (p, q) = (v[k].pos, v[(k + 1) % v.len()].pos);
                    let length = norm(sub(q, p));
                    let mid = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0];
                    // |Pi_sigma(y_i - y_m)|: the component of y_i - y_m in the triangle's plane.
                    let d = sub(y, self.points[m as usize]);
                    let along = dot(d, normal);
                    let projected = (dot(d, d) - along * along / nn).max(0.0).sqrt();
                    if projected > 0.0 && length > 0.0 {
                        out.interfaces.push((i, m, length * rho.at(mid) / (2.0 * projected)));
                    }
                }
            }
        }
    }

    /// Adds the integrals of a piece of tetrahedron `s` and its interfaces.
    pub(super) fn integrate_polyhedron(&self, out: &mut Sums, s: usize, piece: &Polyhedron<'_>) {
        let t = self.soup.corners(s);
        let r = self.soup.corner_densities(s);
        let i = piece.owner();
        let y = self.points[i as usize];
        let v = &piece.vertices;
        let apex = v[0].pos;
        let (mut mass, mut moment, mut cost) = (0.0, [0.0; 3], 0.0);
        // A uniform density is the same at every point (`tet_density` answers its corner value).
        let uniform = r[1] == r[0] && r[2] == r[0] && r[3] == r[0];
        let (faces, order) = &mut out.face_buffers;
        piece.faces_into(faces, order);
        for &(plane, a, b) in faces.iter() {
            let face = &order[a..b];
            let point = |k: usize| v[face[k]].pos;
            let n = face.len();
            if !face.contains(&0) {
                for k in 1..n - 1 {
                    let tet = [apex, point(0), point(k), point(k + 1)];
                    let rho = if uniform { r } else { tet.map(|x| tet_density(&t, r, x)) };
                    let (m, c, q) = tet_integrals(tet, rho, y);
                    mass += m;
                    cost += q;
                    for a in 0..3 {
                        moment[a] += c[a];
                    }
                }
            }
            if let Some(m) = site_of(plane) {
                if i < m {
                    let distance = norm(sub(y, self.points[m as usize]));
                    let mut weighted = 0.0;
                    for k in 1..n - 1 {
                        let tri = [point(0), point(k), point(k + 1)];
                        let centroid = std::array::from_fn(|a| (tri[0][a] + tri[1][a] + tri[2][a]) / 3.0);
                        weighted += polygon_area(&tri) * tet_density(&t, r, centroid);
                    }
                    if weighted > 0.0 {
                        out.interfaces.push((i, m, weighted / (2.0 * distance)));
                    }
                }
            }
        }
        out.cells.push((i, mass, moment, cost));
    }
}

/// The parts' interfaces `(i, j, c)` with `i < j < real`, summed per pair and sorted by `(i, j)`; the parts'
/// lists are emptied. They are bucketed by `i` in part order (a counting sort), each part's list freed once it is
/// copied, then each bucket is sorted by `j` (stably) and summed in place, in parallel over fixed blocks of sites:
/// each sum runs in part order whatever the number of threads. A comparison sort of all the entries was a measurable
/// share of an evaluation (measured: BENCHMARKS.md, 'Figures moved from the code'). The buckets are the result's
/// own array: the summed rows are moved down over the entries they merged, so the list is held once, not twice (nor
/// three times, as the first version did).
fn merge_interfaces(parts: &mut [Sums], real: usize) -> Vec<Interface> {
    let mut start = vec![0usize; real + 1];
    for p in parts.iter() {
        for &(i, j, _) in &p.interfaces {
            if (j as usize) < real {
                start[i as usize + 1] += 1;
            }
        }
    }
    for i in 0..real {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut entries = vec![Interface { i: 0, j: 0, coefficient: 0.0 }; start[real]];
    for p in parts.iter_mut() {
        for (i, j, coefficient) in std::mem::take(&mut p.interfaces) {
            if (j as usize) < real {
                entries[fill[i as usize]] = Interface { i, j, coefficient };
                fill[i as usize] += 1;
            }
        }
    }
    drop(fill);
    // Each row sorted and summed in place; `unique[i]` is the length of row `i`'s merged prefix.
    const BLOCK: usize = 1024;
    let mut unique = vec![0u32; real];
    let mut rest: &mut [Interface] = &mut entries;
    let mut blocks = Vec::with_capacity(real.div_ceil(BLOCK));
    for (b, counts) in unique.chunks_mut(BLOCK).enumerate() {
        let (lo, hi) = (b * BLOCK, (b * BLOCK + counts.len()));
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(start[hi] - start[lo]);
        rest = tail;
        blocks.push((lo, head, counts));
    }
    blocks.into_par_iter().for_each(|(lo, block, counts)| {
        for (k, count) in counts.iter_mut().enumerate() {
            let i = lo + k;
            let row = &mut block[start[i] - start[lo]..start[i + 1] - start[lo]];
            row.sort_by_key(|e| e.j);
            let mut len = 0;
            for r in 0..row.len() {
                if len > 0 && row[len - 1].j == row[r].j {
                    row[len - 1].coefficient += row[r].coefficient;
                } else {
                    row[len] = row[r];
                    len += 1;
                }
            }
            *count = len as u32;
        }
    });
    // Every row's merged prefix moves down to the end of the last one (never past its own start).
    let mut at = 0;
    for i in 0..real {
        let len = unique[i] as usize;
        entries.copy_within(start[i]..start[i] + len, at);
        at += len;
    }
    entries.truncate(at);
    entries.shrink_to_fit();
    entries
}
