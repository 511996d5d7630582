//! The restricted Laguerre cells of a [`SimplexSoup`] as a [`CellOracle`] (simplex-soup paper, Section 6.1).
//!
//! Cells come from [`monge_geometry::restricted::LaguerreDiagram`] (exact combinatorics); the squared distance
//! of Proposition 25 from a BVH over the soup's triangles (for tetrahedra: their faces, and zero inside a tet);
//! the components of Definition 5 by joining simplices that share a facet (an edge of a triangle, a face of a
//! tet), with vertices identified by their coordinates, so that a soup with duplicated vertices is judged by
//! its geometry. The last triangulation is kept and repaired in place for the next weight vector of the same
//! sites ([`Reweightable::into_diagram`]), so that one triangulation is in memory at a time.

use super::error::SupportComponent;
use super::oracle::CellOracle;
use monge_geometry::bvh::{TetBvh, TriangleBvh};
use monge_geometry::mesh::{TetMesh, TriMesh};
use monge_geometry::restricted::{
    CellIntegrals, LaguerreDiagram, Pieces, RestrictedError, Reweightable, Reweighted, SimplexSoup, SoupKind,
};
use rayon::prelude::*;
use std::sync::Mutex;

/// A simplex soup with its BVH, ready for [`super::solve`].
pub struct SoupSource<'s> {
    soup: &'s SimplexSoup,
    triangles: TriangleBvh,
    tets: Option<TetBvh>,
    diameter: f64,
    cache: Mutex<Option<Reweightable<'s>>>,
}

impl<'s> SoupSource<'s> {
    /// Wrap `soup` (builds the BVH).
    pub fn new(soup: &'s SimplexSoup) -> SoupSource<'s> {
        let vertices = soup.vertices().to_vec();
        let (triangles, tets) = match soup.kind() {
            SoupKind::Volume => {
                let tets: Vec<[u32; 4]> = (0..soup.len())
                    .map(|s| {
                        let t = soup.simplex(s);
                        [t[0], t[1], t[2], t[3]]
                    })
                    .collect();
                let faces: Vec<[u32; 3]> = tets
                    .iter()
                    .flat_map(|t| [[t[1], t[2], t[3]], [t[0], t[3], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[1]]])
                    .collect();
                let tm = TetMesh { vertices: vertices.clone(), tets, ..Default::default() };
                (TriMesh { vertices, triangles: faces, ..Default::default() }, Some(TetBvh::new(&tm)))
            }
            _ => {
                let tris = (0..soup.len())
                    .map(|s| {
                        let t = soup.simplex(s);
                        [t[0], t[1], t[2]]
                    })
                    .collect();
                (TriMesh { vertices, triangles: tris, ..Default::default() }, None)
            }
        };
        let diameter = match triangles.bounding_box() {
            Some((lo, hi)) => ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt(),
            None => 0.0,
        };
        SoupSource { soup, triangles: TriangleBvh::new(&triangles), tets, diameter, cache: Mutex::new(None) }
    }

    /// The soup.
    pub fn soup(&self) -> &'s SimplexSoup {
        self.soup
    }

    /// The closest point of the support's triangles (or tet faces) to `p`.
    pub fn closest_point(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        self.triangles.closest_point(p).map(|c| c.point)
    }

    /// The closest point of the support's triangles (or tet faces) to `p`, with the unit normal of the triangle
    /// it lies on (`None` for a triangle of zero area): the tangent plane of point-to-plane registration.
    pub fn closest_point_with_normal(&self, p: [f64; 3]) -> Option<([f64; 3], Option<[f64; 3]>)> {
        let c = self.triangles.closest_point(p)?;
        let t = c.triangle as usize;
        let [a, b, d] = match self.tets {
            // A volume's triangles are its tets' faces, four per tet, in the order built by `new`.
            Some(_) => {
                let k = self.soup.corners(t / 4);
                [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]][t % 4].map(|i| k[i])
            }
            None => {
                let k = self.soup.corners(t);
                [k[0], k[1], k[2]]
            }
        };
        let (u, v) = ([0, 1, 2].map(|i| b[i] - a[i]), [0, 1, 2].map(|i| d[i] - a[i]));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        Some((c.point, (len > 0.0 && len.is_finite()).then(|| n.map(|x| x / len))))
    }

    /// `f` of the diagram at `psi`, repaired in place from the cached triangulation of the same sites when there is
    /// one; the new diagram's triangulation is kept for the next call ([`Reweightable`]: without the power diagram
    /// and the neighbour lists, which only `f` reads). With `refuse_hidden`, `None` as soon as some site is known to
    /// be hidden; the triangulation as the repair left it is kept then, and the next trial (a shorter step) repairs
    /// from it.
    fn diagram<T>(
        &self,
        sites: &[[f64; 3]],
        psi: &[f64],
        refuse_hidden: bool,
        f: impl FnOnce(&LaguerreDiagram<'s>) -> T,
    ) -> Result<Option<T>, RestrictedError> {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        // A cache of other sites is dropped (by `take`) before the new diagram is built, so that its memory is free.
        let diagram = match cache.take() {
            Some(old) if old.sites() == sites => match old.into_diagram(psi, refuse_hidden)? {
                Reweighted::Diagram(d) => d,
                Reweighted::Hidden(kept) => {
                    *cache = Some(kept);
                    return Ok(None);
                }
            },
            _ => LaguerreDiagram::new(self.soup, sites, psi)?,
        };
        let out = (!refuse_hidden || !diagram.has_hidden_sites()).then(|| f(&diagram));
        *cache = Some(diagram.into_reweightable());
        Ok(out)
    }

    /// The pieces of the restricted diagram at `psi` (polygons with owners, dual triangles).
    pub fn pieces(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<Pieces, RestrictedError> {
        Ok(self.diagram(sites, psi, false, |d| d.pieces())?.expect("nothing refused"))
    }
}

impl CellOracle for SoupSource<'_> {
    type Error = RestrictedError;

    fn integrate(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, RestrictedError> {
        Ok(self.diagram(sites, psi, false, |d| d.integrate())?.expect("nothing refused"))
    }

    fn integrate_unless_empty(
        &self,
        sites: &[[f64; 3]],
        psi: &[f64],
    ) -> Result<Option<CellIntegrals>, RestrictedError> {
        self.diagram(sites, psi, true, |d| d.integrate())
    }

    fn total_mass(&self) -> f64 {
        self.soup.total_mass()
    }

    fn squared_distance_to_support(&self, p: [f64; 3]) -> f64 {
        if let Some(tets) = &self.tets {
            if tets.locate(p).is_some() {
                return 0.0;
            }
        }
        self.triangles.closest_point(p).map(|c| c.dist2).unwrap_or(f64::INFINITY)
    }

    fn closest_point(&self, p: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let centroid = |s: usize| {
            let (c, k) = (self.soup.corners(s), self.soup.corners_per_simplex());
            std::array::from_fn(|a| c[..k].iter().map(|x| x[a]).sum::<f64>() / k as f64)
        };
        if let Some(tets) = &self.tets {
            if let Some(at) = tets.locate(p) {
                return Some((p, centroid(at.tet as usize)));
            }
        }
        let c = self.triangles.closest_point(p)?;
        // A volume's triangles are its tets' faces, four per tet.
        let simplex = if self.tets.is_some() { c.triangle as usize / 4 } else { c.triangle as usize };
        Some((c.point, centroid(simplex)))
    }

    fn support_points(&self) -> Option<Vec<[f64; 3]>> {
        let k = self.soup.corners_per_simplex();
        let centroid = |s: usize| {
            let c = self.soup.corners(s);
            std::array::from_fn(|a| c[..k].iter().map(|x| x[a]).sum::<f64>() / k as f64)
        };
        // Small simplices (and slivers) would give their centroid a tiny cell, which Algorithm 1 starts badly from
        // (its damping constants degrade with the smallest mass): only those of a tenth of the mean measure or more.
        let mean = (0..self.soup.len()).map(|s| self.soup.measure(s)).sum::<f64>() / self.soup.len().max(1) as f64;
        Some((0..self.soup.len()).filter(|&s| self.soup.measure(s) >= 0.1 * mean).map(centroid).collect())
    }

    fn support_components(&self) -> Option<Vec<SupportComponent>> {
        Some(facet_components(self.soup))
    }

    fn diameter(&self) -> f64 {
        self.diameter
    }

    fn volumetric(&self) -> bool {
        self.soup.kind() == SoupKind::Volume
    }
}

/// Components of the soup's simplices joined through shared facets (vertices compared by coordinates), largest
/// first. Zero-measure simplices are left out (they carry no mass).
///
/// Vertices are welded and facets matched by sorting, not hashing: one hashed `Vec` per facet took longer than the
/// sort (the facets in parallel; measured: BENCHMARKS.md, 'Figures moved from the code').
pub fn facet_components(soup: &SimplexSoup) -> Vec<SupportComponent> {
    let n = soup.len();
    let k = soup.corners_per_simplex();
    let verts = soup.vertices();
    // Weld vertices by coordinates (`+ 0.0` makes -0 and 0 one key).
    let key = |v: usize| verts[v].map(|x| (x + 0.0).to_bits());
    let mut by_position: Vec<u32> = (0..verts.len() as u32).collect();
    by_position.sort_unstable_by_key(|&v| (key(v as usize), v));
    let mut welded = vec![0u32; verts.len()];
    for (rank, w) in by_position.iter().enumerate() {
        let same = rank > 0 && key(by_position[rank - 1] as usize) == key(*w as usize);
        welded[*w as usize] = if same { welded[by_position[rank - 1] as usize] } else { *w };
    }
    let live: Vec<bool> = (0..n).map(|s| soup.measure(s) > 0.0).collect();
    // Every facet of every live simplex as its sorted welded vertices (unused slots `u32::MAX`) and its simplex.
    let mut facets: Vec<([u32; 3], u32)> = Vec::with_capacity(n * k);
    for s in (0..n).filter(|&s| live[s]) {
        let v = &soup.simplex(s)[..k];
        for skip in 0..k {
            let mut f = [u32::MAX; 3];
            for (slot, c) in (0..k).filter(|&c| c != skip).enumerate() {
                f[slot] = welded[v[c] as usize];
            }
            f.sort_unstable();
            facets.push((f, s as u32));
        }
    }
    facets.par_sort_unstable();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for w in facets.windows(2) {
        if w[0].0 == w[1].0 {
            let (a, b) = (find(&mut parent, w[0].1 as usize), find(&mut parent, w[1].1 as usize));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    // Each root is its component's smallest simplex (unions keep the smaller root), so a component is first met at
    // its root.
    let mut index = vec![usize::MAX; n];
    let mut out: Vec<SupportComponent> = Vec::new();
    for s in (0..n).filter(|&s| live[s]) {
        let r = find(&mut parent, s);
        if index[r] == usize::MAX {
            index[r] = out.len();
            out.push(SupportComponent { simplices: 0, mass: 0.0, first_simplex: s });
        }
        let c = &mut out[index[r]];
        c.simplices += 1;
        c.mass += soup.simplex_mass(s);
    }
    out.sort_by(|a, b| b.simplices.cmp(&a.simplices).then(a.first_simplex.cmp(&b.first_simplex)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The components by brute force: simplices joined when they share a facet, vertices compared by coordinates,
    /// grown from the smallest unassigned simplex; sorted as `facet_components` sorts them.
    fn brute_force(soup: &SimplexSoup) -> Vec<(usize, usize, f64)> {
        let (n, k) = (soup.len(), soup.corners_per_simplex());
        let corners = |s: usize| -> Vec<[u64; 3]> {
            soup.simplex(s)[..k].iter().map(|&v| soup.vertices()[v as usize].map(|x| (x + 0.0).to_bits())).collect()
        };
        let share_facet = |a: usize, b: usize| {
            let (ca, cb) = (corners(a), corners(b));
            ca.iter().filter(|p| cb.contains(p)).count() >= k - 1
        };
        let live: Vec<bool> = (0..n).map(|s| soup.measure(s) > 0.0).collect();
        let mut assigned = vec![false; n];
        let mut out = Vec::new();
        for first in 0..n {
            if !live[first] || assigned[first] {
                continue;
            }
            let (mut members, mut queue) = (vec![], vec![first]);
            assigned[first] = true;
            while let Some(s) = queue.pop() {
                members.push(s);
                for t in 0..n {
                    if live[t] && !assigned[t] && share_facet(s, t) {
                        assigned[t] = true;
                        queue.push(t);
                    }
                }
            }
            members.sort_unstable();
            out.push((members.len(), first, members.iter().map(|&s| soup.simplex_mass(s)).sum()));
        }
        out.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        out
    }

    /// Random triangles on a 4 x 4 lattice of positions, each vertex listed once per use (so that only welding by
    /// coordinates joins them), some of them flat; and the same for tetrahedra on a 3 x 3 x 3 lattice.
    #[test]
    fn facet_components_match_a_brute_force_search() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut several = [0; 2];
        for case in 0..60 {
            let volume = case % 2 == 1;
            let (k, side) = if volume { (4, 3) } else { (3, 4) };
            let count = rng.gen_range(1..25);
            let mut vertices = Vec::new();
            let mut simplices = Vec::new();
            for _ in 0..count {
                let mut simplex = Vec::new();
                for _ in 0..k {
                    let mut p = [0.0; 3];
                    for a in 0..if volume { 3 } else { 2 } {
                        // Signed, so that -0 and 0 both occur (one point).
                        let sign: f64 = if rng.gen() { 1.0 } else { -1.0 };
                        p[a] = rng.gen_range(0..side) as f64 * sign;
                    }
                    simplex.push(vertices.len() as u32);
                    vertices.push(p);
                }
                simplices.push(simplex);
            }
            let soup = if volume {
                // Positively oriented (flat ones as they come).
                let volume6 = |t: &[u32]| {
                    let p = |i: usize| vertices[t[i] as usize];
                    let d = |i: usize| [p(i)[0] - p(0)[0], p(i)[1] - p(0)[1], p(i)[2] - p(0)[2]];
                    let (a, b, c) = (d(1), d(2), d(3));
                    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0])
                };
                let tets = simplices
                    .iter()
                    .map(|s| if volume6(s) < 0.0 { [s[1], s[0], s[2], s[3]] } else { [s[0], s[1], s[2], s[3]] })
                    .collect();
                SimplexSoup::from_tet_mesh(&TetMesh { vertices, tets, ..Default::default() }).unwrap()
            } else {
                let triangles = simplices.iter().map(|s| [s[0], s[1], s[2]]).collect();
                SimplexSoup::from_tri_mesh(&TriMesh { vertices, triangles, ..Default::default() }).unwrap()
            };
            let fast: Vec<(usize, usize, f64)> =
                facet_components(&soup).iter().map(|c| (c.simplices, c.first_simplex, c.mass)).collect();
            assert_eq!(fast, brute_force(&soup), "case {case}");
            several[volume as usize] += (fast.len() > 1) as usize;
        }
        assert!(several[0] > 10 && several[1] > 10, "{several:?}");
    }

    #[test]
    fn a_closed_torus_is_one_component() {
        let soup = SimplexSoup::from_tri_mesh(&TriMesh::torus(40, 16)).unwrap();
        let components = facet_components(&soup);
        assert_eq!(components.len(), 1);
        assert_eq!(components[0].simplices, soup.len());
        assert_eq!(components[0].first_simplex, 0);
    }
}
