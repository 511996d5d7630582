//! Indexed triangle meshes: storage, validation, measures, edges and orientation repair.

use super::{cross, dot, sub, Attributes, Csr, MeshError, Point3, Sum};
use monge_predicates::{orient2d, Sign};

/// An indexed triangle mesh (a surface or a soup): `f64` vertices and `u32` triangles.
///
/// The fields are public; the methods assume the mesh passes [`TriMesh::validate`] (as every mesh built by
/// [`TriMesh::new`] or read from a file does) and may panic on out-of-range indices otherwise.
///
/// ```
/// use monge_geometry::mesh::TriMesh;
/// // The boundary of the unit tetrahedron, outward oriented.
/// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let t = vec![[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
/// let m = TriMesh::new(v, t).unwrap();
/// assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
/// let topo = m.topology();
/// assert!(topo.closed && topo.manifold);
/// assert_eq!(topo.genus, Some(0));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex coordinates.
    pub vertices: Vec<Point3>,
    /// Triangles as vertex index triples (counter-clockwise seen from outside for oriented surfaces).
    pub triangles: Vec<[u32; 3]>,
    /// Per-vertex data.
    pub vertex_data: Attributes,
    /// Per-triangle data.
    pub face_data: Attributes,
}

impl TriMesh {
    /// A torus (radii 2 and 1 about the z axis) sampled on an `nu x nv` grid: `nu nv` vertices, `2 nu nv`
    /// outward triangles, genus 1: a closed surface of any size for tests and benchmarks (`nu`, `nv` below 3 are raised
    /// to 3).
    ///
    /// ```
    /// use monge_geometry::mesh::TriMesh;
    /// let t = TriMesh::torus(12, 8);
    /// assert_eq!((t.vertices.len(), t.triangles.len()), (96, 192));
    /// ```
    pub fn torus(nu: u32, nv: u32) -> TriMesh {
        let (nu, nv) = (nu.max(3), nv.max(3));
        let mut vertices = Vec::with_capacity((nu * nv) as usize);
        for i in 0..nu {
            for j in 0..nv {
                let a = f64::from(i) / f64::from(nu) * std::f64::consts::TAU;
                let b = f64::from(j) / f64::from(nv) * std::f64::consts::TAU;
                vertices.push([(2.0 + b.cos()) * a.cos(), (2.0 + b.cos()) * a.sin(), b.sin()]);
            }
        }
        let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
        let mut triangles = Vec::with_capacity(2 * (nu * nv) as usize);
        for i in 0..nu {
            for j in 0..nv {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        TriMesh::new(vertices, triangles).expect("a torus grid is a valid mesh")
    }

    /// Builds a mesh after checking indices and coordinates (see [`TriMesh::validate`]).
    pub fn new(vertices: Vec<Point3>, triangles: Vec<[u32; 3]>) -> Result<TriMesh, MeshError> {
        let m = TriMesh { vertices, triangles, ..Default::default() };
        m.validate()?;
        Ok(m)
    }

    /// Checks that every index is in range, every coordinate is finite and attributes have the right lengths.
    pub fn validate(&self) -> Result<(), MeshError> {
        check_vertices(&self.vertices)?;
        check_elements("triangle", &self.triangles, self.vertices.len())?;
        self.vertex_data.check_len(self.vertices.len()).map_err(MeshError::AttributeLength)?;
        self.face_data.check_len(self.triangles.len()).map_err(MeshError::AttributeLength)
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        let n = cross(sub(b, a), sub(c, a));
        0.5 * dot(n, n).sqrt()
    }

    /// Total area.
    pub fn area(&self) -> f64 {
        let mut s = Sum::default();
        for t in 0..self.triangles.len() {
            s.add(self.triangle_area(t));
        }
        s.value()
    }

    /// Signed enclosed volume (divergence theorem): positive for a closed outward-oriented surface.
    pub fn signed_volume(&self) -> f64 {
        let mut s = Sum::default();
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.corners(t);
            s.add(dot(a, cross(b, c)) / 6.0);
        }
        s.value()
    }

    /// Axis-aligned bounding box `(min, max)` of the vertices, `None` when there are none.
    pub fn bounding_box(&self) -> Option<(Point3, Point3)> {
        bounding_box(&self.vertices)
    }

    /// Triangles whose three corners are collinear (or coincide), decided exactly.
    pub fn degenerate_triangles(&self) -> Vec<u32> {
        (0..self.triangles.len())
            .filter(|&t| {
                let [a, b, c] = self.corners(t);
                collinear(a, b, c)
            })
            .map(|t| t as u32)
            .collect()
    }

    /// Vertex -> triangles incidence.
    pub fn vertex_triangles(&self) -> Csr {
        Csr::from_elements(self.vertices.len(), &self.triangles)
    }

    /// Sorted list of undirected edges `[lo, hi]`, each once.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e: Vec<[u32; 2]> = Vec::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                e.push([a.min(b), a.max(b)]);
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Connected components of triangles (two triangles are connected when they share a vertex):
    /// `(count, label of every triangle)`, labels numbered by first triangle.
    pub fn components(&self) -> (usize, Vec<u32>) {
        super::element_components(self.vertices.len(), &self.triangles)
    }

    /// Flips triangles so that neighbours across every manifold edge agree, and so that every closed
    /// component encloses a positive volume. Returns the number of triangles flipped, or
    /// [`MeshError::NonOrientable`] (leaving the mesh unchanged) when no consistent orientation exists.
    pub fn orient_consistently(&mut self) -> Result<usize, MeshError> {
        let flips = self.orientation_flips()?;
        let mut n = 0;
        for (t, f) in flips.iter().enumerate() {
            if *f {
                self.triangles[t].swap(1, 2);
                n += 1;
            }
        }
        Ok(n)
    }

    /// The flips [`TriMesh::orient_consistently`] would make, without making them.
    pub fn orientation_flips(&self) -> Result<Vec<bool>, MeshError> {
        let nt = self.triangles.len();
        let half = half_edges(&self.triangles);
        // Pairs of triangles across manifold edges, and whether they traverse the edge the same way.
        let mut adj: Vec<Vec<(u32, bool)>> = vec![Vec::new(); nt];
        let mut i = 0;
        let mut closed_edge_ok = vec![true; nt];
        while i < half.len() {
            let mut j = i;
            while j < half.len() && half[j].0 == half[i].0 {
                j += 1;
            }
            if j - i == 2 {
                let (_, t1, d1) = half[i];
                let (_, t2, d2) = half[j - 1];
                adj[t1 as usize].push((t2, d1 == d2));
                adj[t2 as usize].push((t1, d1 == d2));
            } else {
                for h in &half[i..j] {
                    closed_edge_ok[h.1 as usize] = false;
                }
            }
            i = j;
        }
        let mut flip = vec![false; nt];
        let mut seen = vec![false; nt];
        let mut stack = Vec::new();
        for start in 0..nt {
            if seen[start] {
                continue;
            }
            let mut comp = vec![start as u32];
            seen[start] = true;
            stack.push(start as u32);
            let mut closed = true;
            while let Some(t) = stack.pop() {
                closed &= closed_edge_ok[t as usize];
                for &(u, same) in &adj[t as usize] {
                    let want = flip[t as usize] ^ same;
                    if seen[u as usize] {
                        if flip[u as usize] != want {
                            return Err(MeshError::NonOrientable);
                        }
                    } else {
                        seen[u as usize] = true;
                        flip[u as usize] = want;
                        stack.push(u);
                        comp.push(u);
                    }
                }
            }
            if closed {
                let mut s = Sum::default();
                for &t in &comp {
                    let [a, b, c] = self.corners(t as usize);
                    let v = dot(a, cross(b, c));
                    s.add(if flip[t as usize] { -v } else { v });
                }
                if s.value() < 0.0 {
                    for &t in &comp {
                        flip[t as usize] = !flip[t as usize];
                    }
                }
            }
        }
        Ok(flip)
    }
}

/// Half-edges `(undirected key, triangle, forward?)` sorted by key.
pub(crate) fn half_edges(triangles: &[[u32; 3]]) -> Vec<([u32; 2], u32, bool)> {
    let mut h = Vec::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            h.push(([a.min(b), a.max(b)], t as u32, a < b));
        }
    }
    h.sort_unstable();
    h
}

/// Exact test: are `a, b, c` collinear (all three coordinate-plane projections have zero orientation)?
pub(crate) fn collinear(a: Point3, b: Point3, c: Point3) -> bool {
    let p = |x: Point3, i: usize, j: usize| [x[i], x[j]];
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| orient2d(p(a, i, j), p(b, i, j), p(c, i, j)) == Sign::Zero)
}

pub(crate) fn check_vertices(v: &[Point3]) -> Result<(), MeshError> {
    if v.len() > u32::MAX as usize {
        return Err(MeshError::TooManyVertices(v.len()));
    }
    match v.iter().position(|p| !p.iter().all(|x| x.is_finite())) {
        Some(i) => Err(MeshError::NonFinite { vertex: i }),
        None => Ok(()),
    }
}

pub(crate) fn check_elements<const K: usize>(
    element: &'static str,
    elems: &[[u32; K]],
    n_vertices: usize,
) -> Result<(), MeshError> {
    for (i, e) in elems.iter().enumerate() {
        if let Some(&v) = e.iter().find(|&&v| v as usize >= n_vertices) {
            return Err(MeshError::IndexOutOfRange { element, index: i, vertex: v as u64, n_vertices });
        }
    }
    Ok(())
}

pub(crate) fn bounding_box(v: &[Point3]) -> Option<(Point3, Point3)> {
    let first = *v.first()?;
    let (mut lo, mut hi) = (first, first);
    for p in v {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    Some((lo, hi))
}
