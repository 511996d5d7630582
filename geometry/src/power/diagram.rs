//! The power diagram as the dual of the regular triangulation.
//!
//! The power cell of site i, `{x : |x - p_i|^2 - w_i <= |x - p_j|^2 - w_j for all j}`, is bounded by the bisectors
//! of its neighbours in the regular triangulation only; its vertices are the power centres (orthocentres) of the
//! tetrahedra around it. Hidden sites have empty cells. Cells are clipped to a box, which bounds the hull sites'.

use super::polyhedron::ConvexPolyhedron;
use crate::triangulation::{PointStatus, RegularTriangulation, INFINITE};

/// Neighbours of every site in the regular triangulation (compressed rows), and the triangulation.
#[derive(Debug)]
pub struct PowerDiagram<'a> {
    triangulation: &'a RegularTriangulation,
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
}

impl<'a> PowerDiagram<'a> {
    /// The dual of `triangulation`.
    ///
    /// ```
    /// use monge_geometry::power::PowerDiagram;
    /// use monge_geometry::triangulation::RegularTriangulation;
    /// let sites = [[0.25, 0.25, 0.25], [0.75, 0.25, 0.25], [0.25, 0.75, 0.25], [0.25, 0.25, 0.75], [0.7, 0.7, 0.7]];
    /// let t = RegularTriangulation::new(&sites, None).unwrap();
    /// let d = PowerDiagram::new(&t);
    /// let total: f64 = (0..5).map(|i| d.cell_in_box(i, [0.0; 3], [1.0; 3]).volume()).sum();
    /// assert!((total - 1.0).abs() < 1e-12);
    /// ```
    pub fn new(triangulation: &'a RegularTriangulation) -> Self {
        let n = triangulation.points().len();
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for v in triangulation.cells() {
            for a in 0..4 {
                for b in 0..4 {
                    if a != b && v[a] != INFINITE && v[b] != INFINITE {
                        pairs.push((v[a], v[b]));
                    }
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut offsets = vec![0u32; n + 1];
        for &(a, _) in &pairs {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        PowerDiagram { triangulation, offsets, neighbours: pairs.into_iter().map(|(_, b)| b).collect() }
    }

    /// The sites whose power cells share a facet with site `i`'s (its neighbours in the triangulation).
    pub fn neighbours(&self, i: u32) -> &[u32] {
        &self.neighbours[self.offsets[i as usize] as usize..self.offsets[i as usize + 1] as usize]
    }

    /// The power cell of site `i` intersected with the box `[lo, hi]` (empty for hidden sites).
    pub fn cell_in_box(&self, i: u32, lo: [f64; 3], hi: [f64; 3]) -> ConvexPolyhedron {
        let mut cell = ConvexPolyhedron::cuboid(lo, hi);
        if self.triangulation.status(i) != PointStatus::Vertex {
            cell.faces.clear();
            return cell;
        }
        let (p, w) = (self.triangulation.points(), self.triangulation.weights());
        let (pi, wi) = (p[i as usize], w[i as usize]);
        for &j in self.neighbours(i) {
            let (pj, wj) = (p[j as usize], w[j as usize]);
            // |x - pi|^2 - wi <= |x - pj|^2 - wj  <=>  2 (pj - pi) . x <= |pj|^2 - |pi|^2 - wj + wi, written about pi
            // for accuracy: 2 (pj - pi) . (x - pi) <= |pj - pi|^2 - (wj - wi).
            let d = [pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]];
            let normal = [2.0 * d[0], 2.0 * d[1], 2.0 * d[2]];
            let offset = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - (wj - wi) + normal[0] * pi[0] + normal[1] * pi[1] + normal[2] * pi[2];
            cell.clip(normal, offset);
        }
        cell
    }

    /// The power centre of the finite tetrahedron `tet` (input indices): the point with equal power distance to
    /// its four weighted vertices, the vertex of the power diagram dual to it.
    pub fn power_vertex(&self, tet: [u32; 4]) -> [f64; 3] {
        power_centre(tet.map(|v| {
            let p = self.triangulation.points()[v as usize];
            [p[0], p[1], p[2], self.triangulation.weights()[v as usize]]
        }))
    }
}

/// The orthocentre of four weighted points `[x, y, z, w]`: `2 (p_i - p_0) . y = |p_i - p_0|^2 - (w_i - w_0)` for
/// `y = x - p_0`, solved by Cramer's rule.
pub fn power_centre(q: [[f64; 4]; 4]) -> [f64; 3] {
    let d: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|c| q[i + 1][c] - q[0][c]));
    let r: [f64; 3] = std::array::from_fn(|i| d[i][0] * d[i][0] + d[i][1] * d[i][1] + d[i][2] * d[i][2] - (q[i + 1][3] - q[0][3]));
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let (c12, c20, c01) = (cross(d[1], d[2]), cross(d[2], d[0]), cross(d[0], d[1]));
    let det = d[0][0] * c12[0] + d[0][1] * c12[1] + d[0][2] * c12[2];
    std::array::from_fn(|c| q[0][c] + (r[0] * c12[c] + r[1] * c20[c] + r[2] * c01[c]) / (2.0 * det))
}
