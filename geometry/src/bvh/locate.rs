//! Point location in a tet mesh, with exact inside tests.

use super::tree::{Box3, Tree};
use crate::mesh::{cross, dot, sub, Point3, TetMesh};
use monge_predicates::{orient3d, Sign};

/// A located point: its tet and barycentric coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetLocation {
    /// The tet containing the point (closed tets; the smallest id when it lies on shared faces).
    pub tet: u32,
    /// Barycentric coordinates (computed in `f64`; the inside decision itself is exact).
    pub barycentric: [f64; 4],
}

/// A BVH over the tets of a mesh, for point location.
///
/// ```
/// use monge_geometry::{bvh::TetBvh, mesh::TetMesh};
/// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let bvh = TetBvh::new(&TetMesh::new(v, vec![[0, 1, 2, 3]]).unwrap());
/// assert_eq!(bvh.locate([0.25, 0.25, 0.25]).unwrap().tet, 0);
/// assert!(bvh.locate([0.5, 0.5, 0.5]).is_none()); // beyond the face x + y + z = 1
/// assert!(bvh.locate([0.5, 0.5, 0.0]).is_some()); // on it
/// ```
pub struct TetBvh {
    vertices: Vec<Point3>,
    tets: Vec<[u32; 4]>,
    tree: Tree,
}

impl TetBvh {
    /// Builds the hierarchy over the tets of `mesh` (coordinates are copied).
    pub fn new(mesh: &TetMesh) -> TetBvh {
        let boxes: Vec<Box3> = (0..mesh.tets.len()).map(|t| Box3::of(&mesh.corners(t))).collect();
        TetBvh { vertices: mesh.vertices.clone(), tets: mesh.tets.clone(), tree: Tree::new(&boxes) }
    }

    /// Exact closed-tet membership; degenerate tets contain nothing.
    pub fn contains(&self, t: u32, p: Point3) -> bool {
        let c = self.tets[t as usize].map(|v| self.vertices[v as usize]);
        let s = orient3d(c[0], c[1], c[2], c[3]);
        if s == Sign::Zero {
            return false;
        }
        (0..4).all(|i| {
            let mut q = c;
            q[i] = p;
            let si = orient3d(q[0], q[1], q[2], q[3]);
            si == s || si == Sign::Zero
        })
    }

    fn barycentric(&self, t: u32, p: Point3) -> [f64; 4] {
        let c = self.tets[t as usize].map(|v| self.vertices[v as usize]);
        let vol = |a: Point3, b: Point3, cc: Point3, d: Point3| dot(sub(b, a), cross(sub(cc, a), sub(d, a)));
        let total = vol(c[0], c[1], c[2], c[3]);
        let mut l = [0.0; 4];
        for (i, li) in l.iter_mut().enumerate() {
            let mut q = c;
            q[i] = p;
            *li = vol(q[0], q[1], q[2], q[3]) / total;
        }
        l
    }

    /// The tet containing `p` (`None` outside the mesh or for a non-finite query).
    pub fn locate(&self, p: Point3) -> Option<TetLocation> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        let mut best: Option<u32> = None;
        self.tree.traverse(
            |b| b.contains(p).then_some(0.0),
            |t| {
                if best.is_none_or(|b| t < b) && self.contains(t, p) {
                    best = Some(t);
                }
            },
        );
        best.map(|t| TetLocation { tet: t, barycentric: self.barycentric(t, p) })
    }

    /// The same answer as [`TetBvh::locate`], by testing every tet.
    pub fn locate_brute(&self, p: Point3) -> Option<TetLocation> {
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        (0..self.tets.len() as u32)
            .find(|&t| self.contains(t, p))
            .map(|t| TetLocation { tet: t, barycentric: self.barycentric(t, p) })
    }
}
