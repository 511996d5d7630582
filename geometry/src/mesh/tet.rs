//! Tetrahedral meshes: storage, volumes, exact orientation check and repair, face adjacency and boundary.

use super::tri::{bounding_box, check_elements, check_vertices};
use super::{cross, dot, sub, Attributes, Csr, MeshError, Point3, Sum, TriMesh, NONE};
use monge_predicates::{orient3d, Sign};

/// The four faces of a tet `[v0, v1, v2, v3]`: face `i` is opposite vertex `i`, and is counter-clockwise
/// seen from outside when the tet is positively oriented.
pub const TET_FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// A tetrahedral mesh: `f64` vertices and `u32` tets.
///
/// The fields are public; the methods assume the mesh passes [`TetMesh::validate`] (as every mesh built by
/// [`TetMesh::new`] or read from a file does) and may panic on out-of-range indices otherwise.
///
/// A tet `[a, b, c, d]` is *positively oriented* when `det[b - a, c - a, d - a] > 0` (equivalently
/// `orient3d(a, b, c, d)` is `Negative` in Shewchuk's convention), decided exactly.
///
/// ```
/// use monge_geometry::mesh::TetMesh;
/// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let mut m = TetMesh::new(v, vec![[0, 2, 1, 3]]).unwrap(); // inverted
/// let report = m.repair_orientation();
/// assert_eq!(report.inverted, vec![0]);
/// assert!((m.volume() - 1.0 / 6.0).abs() < 1e-15);
/// assert_eq!(m.boundary().mesh.triangles.len(), 4);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetMesh {
    /// Vertex coordinates.
    pub vertices: Vec<Point3>,
    /// Tets as vertex index quadruples.
    pub tets: Vec<[u32; 4]>,
    /// Per-vertex data.
    pub vertex_data: Attributes,
    /// Per-tet data.
    pub cell_data: Attributes,
}

/// Result of the exact orientation check of every tet.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OrientationReport {
    /// Tets with negative orientation (flipped by [`TetMesh::repair_orientation`]).
    pub inverted: Vec<u32>,
    /// Tets with four coplanar vertices (never flipped).
    pub degenerate: Vec<u32>,
}

/// Face adjacency of a tet mesh.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TetAdjacency {
    /// `neighbours[t][i]`: the tet across face `i` of `t` (opposite local vertex `i`), or [`NONE`] on the
    /// boundary and on faces shared by more than two tets.
    pub neighbours: Vec<[u32; 4]>,
    /// Faces shared by more than two tets.
    pub nonmanifold_faces: usize,
    /// Boundary faces `(tet, local face)` in increasing order.
    pub boundary_faces: Vec<(u32, u8)>,
}

/// The boundary of a tet mesh as a triangle mesh on its own, compact, vertex set.
#[derive(Clone, Debug, PartialEq)]
pub struct TetBoundary {
    /// The boundary surface (outward oriented when the tets are positively oriented).
    pub mesh: TriMesh,
    /// `vertex_map[i]`: the tet-mesh vertex of boundary vertex `i`.
    pub vertex_map: Vec<u32>,
    /// The `(tet, local face)` each boundary triangle comes from.
    pub faces: Vec<(u32, u8)>,
}

impl TetMesh {
    /// Builds a mesh after checking indices and coordinates.
    pub fn new(vertices: Vec<Point3>, tets: Vec<[u32; 4]>) -> Result<TetMesh, MeshError> {
        let m = TetMesh { vertices, tets, ..Default::default() };
        m.validate()?;
        Ok(m)
    }

    /// Checks indices, coordinates and attribute lengths.
    pub fn validate(&self) -> Result<(), MeshError> {
        check_vertices(&self.vertices)?;
        check_elements("tet", &self.tets, self.vertices.len())?;
        self.vertex_data.check_len(self.vertices.len()).map_err(MeshError::AttributeLength)?;
        self.cell_data.check_len(self.tets.len()).map_err(MeshError::AttributeLength)
    }

    /// The four corners of tet `t`.
    pub fn corners(&self, t: usize) -> [Point3; 4] {
        let e = self.tets[t];
        [0, 1, 2, 3].map(|k| self.vertices[e[k] as usize])
    }

    /// Signed volume of tet `t`: `det[b - a, c - a, d - a] / 6`.
    pub fn tet_volume(&self, t: usize) -> f64 {
        let [a, b, c, d] = self.corners(t);
        dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0
    }

    /// Sum of the signed tet volumes.
    pub fn volume(&self) -> f64 {
        let mut s = Sum::default();
        for t in 0..self.tets.len() {
            s.add(self.tet_volume(t));
        }
        s.value()
    }

    /// Axis-aligned bounding box of the vertices.
    pub fn bounding_box(&self) -> Option<(Point3, Point3)> {
        bounding_box(&self.vertices)
    }

    /// Exact orientation of tet `t`: `Positive`, `Negative` (inverted) or `Zero` (degenerate).
    pub fn orientation(&self, t: usize) -> Sign {
        let [a, b, c, d] = self.corners(t);
        match orient3d(a, b, c, d) {
            Sign::Negative => Sign::Positive,
            Sign::Positive => Sign::Negative,
            Sign::Zero => Sign::Zero,
        }
    }

    /// Checks the orientation of every tet exactly, changing nothing.
    pub fn orientation_report(&self) -> OrientationReport {
        let mut r = OrientationReport::default();
        for t in 0..self.tets.len() {
            match self.orientation(t) {
                Sign::Negative => r.inverted.push(t as u32),
                Sign::Zero => r.degenerate.push(t as u32),
                Sign::Positive => {}
            }
        }
        r
    }

    /// Flips every inverted tet (swapping its last two vertices) and reports what it found.
    pub fn repair_orientation(&mut self) -> OrientationReport {
        let r = self.orientation_report();
        for &t in &r.inverted {
            self.tets[t as usize].swap(2, 3);
        }
        r
    }

    /// Vertex -> tets incidence.
    pub fn vertex_tets(&self) -> Csr {
        Csr::from_elements(self.vertices.len(), &self.tets)
    }

    /// Sorted undirected edges, each once.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e = Vec::with_capacity(self.tets.len() * 6);
        for t in &self.tets {
            for i in 0..4 {
                for j in i + 1..4 {
                    e.push([t[i].min(t[j]), t[i].max(t[j])]);
                }
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Face neighbours, found by sorting the `4 n` faces by their vertex sets.
    pub fn adjacency(&self) -> TetAdjacency {
        let mut faces: Vec<([u32; 3], u32)> = Vec::with_capacity(self.tets.len() * 4);
        for (t, tet) in self.tets.iter().enumerate() {
            for (i, f) in TET_FACES.iter().enumerate() {
                let mut k = [tet[f[0]], tet[f[1]], tet[f[2]]];
                k.sort_unstable();
                faces.push((k, (t * 4 + i) as u32));
            }
        }
        faces.sort_unstable();
        let mut neighbours = vec![[NONE; 4]; self.tets.len()];
        let mut boundary_faces = Vec::new();
        let mut nonmanifold_faces = 0;
        let mut i = 0;
        while i < faces.len() {
            let mut j = i;
            while j < faces.len() && faces[j].0 == faces[i].0 {
                j += 1;
            }
            match j - i {
                1 => {
                    let h = faces[i].1;
                    boundary_faces.push((h / 4, (h % 4) as u8));
                }
                2 => {
                    let (h1, h2) = (faces[i].1, faces[i + 1].1);
                    neighbours[(h1 / 4) as usize][(h1 % 4) as usize] = h2 / 4;
                    neighbours[(h2 / 4) as usize][(h2 % 4) as usize] = h1 / 4;
                }
                _ => nonmanifold_faces += 1,
            }
            i = j;
        }
        boundary_faces.sort_unstable();
        TetAdjacency { neighbours, nonmanifold_faces, boundary_faces }
    }

    /// The boundary surface: faces that belong to exactly one tet, oriented outward (for positively
    /// oriented tets), on a compact vertex set numbered in increasing tet-vertex order.
    pub fn boundary(&self) -> TetBoundary {
        let adj = self.adjacency();
        let mut map = vec![NONE; self.vertices.len()];
        let mut faces_v = Vec::with_capacity(adj.boundary_faces.len());
        for &(t, i) in &adj.boundary_faces {
            let tet = self.tets[t as usize];
            let f = TET_FACES[i as usize];
            let tri = [tet[f[0]], tet[f[1]], tet[f[2]]];
            for &v in &tri {
                map[v as usize] = 0;
            }
            faces_v.push(tri);
        }
        let mut vertex_map = Vec::new();
        let mut vertices = Vec::new();
        for (v, slot) in map.iter_mut().enumerate() {
            if *slot != NONE {
                *slot = vertex_map.len() as u32;
                vertex_map.push(v as u32);
                vertices.push(self.vertices[v]);
            }
        }
        let triangles = faces_v.iter().map(|t| t.map(|v| map[v as usize])).collect();
        TetBoundary {
            mesh: TriMesh { vertices, triangles, ..Default::default() },
            vertex_map,
            faces: adj.boundary_faces,
        }
    }

    /// Connected components (tets sharing a vertex are connected): `(count, label of every tet)`.
    pub fn components(&self) -> (usize, Vec<u32>) {
        super::element_components(self.vertices.len(), &self.tets)
    }

    /// Tets whose four vertices all lie on the boundary surface.
    pub fn tets_with_all_vertices_on_boundary(&self) -> Vec<u32> {
        let b = self.boundary();
        let mut on = vec![false; self.vertices.len()];
        for &v in &b.vertex_map {
            on[v as usize] = true;
        }
        (0..self.tets.len() as u32)
            .filter(|&t| self.tets[t as usize].iter().all(|&v| on[v as usize]))
            .collect()
    }
}
