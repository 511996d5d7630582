//! Topology of triangle meshes: edge and vertex manifoldness, boundary loops, orientability, Euler
//! characteristic and genus.

use super::tri::half_edges;
use super::{TriMesh, UnionFind};

/// Topological summary of a triangle mesh (computed by [`TriMesh::topology`]).
///
/// Only vertices referenced by some triangle count. The genus is the sum over connected components of
/// `(2 - chi_i - b_i) / 2` (with `b_i` boundary loops), defined for orientable 2-manifolds only.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SurfaceTopology {
    /// Vertices referenced by at least one triangle.
    pub n_vertices: usize,
    /// Distinct undirected edges.
    pub n_edges: usize,
    /// Triangles.
    pub n_triangles: usize,
    /// Connected components (triangles sharing a vertex are connected).
    pub components: usize,
    /// Edges with exactly one incident triangle.
    pub boundary_edges: usize,
    /// Closed loops formed by the boundary edges (meaningful for manifolds).
    pub boundary_loops: usize,
    /// Edges with more than two incident triangles.
    pub nonmanifold_edges: usize,
    /// Vertices whose link is not a single path or cycle (e.g. two cones touching at a vertex).
    pub nonmanifold_vertices: usize,
    /// Every interior edge is traversed in opposite directions by its two triangles.
    pub consistently_oriented: bool,
    /// Some flips make the mesh consistently oriented.
    pub orientable: bool,
    /// No boundary edge.
    pub closed: bool,
    /// No non-manifold edge or vertex.
    pub manifold: bool,
    /// Euler characteristic `V - E + F`.
    pub euler: i64,
    /// Total genus, `None` unless the mesh is an orientable manifold.
    pub genus: Option<u64>,
}

impl TriMesh {
    /// Computes the [`SurfaceTopology`] of the mesh.
    pub fn topology(&self) -> SurfaceTopology {
        let nv = self.vertices.len();
        let (components, labels) = self.components();
        let half = half_edges(&self.triangles);
        let mut used = vec![false; nv];
        for t in &self.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let mut v_comp = vec![0i64; components];
        let mut e_comp = vec![0i64; components];
        let mut f_comp = vec![0i64; components];
        let mut b_comp = vec![0i64; components];
        let mut vert_label = vec![u32::MAX; nv];
        for (t, tri) in self.triangles.iter().enumerate() {
            f_comp[labels[t] as usize] += 1;
            for &v in tri {
                vert_label[v as usize] = labels[t];
            }
        }
        for &l in &vert_label {
            if l != u32::MAX {
                v_comp[l as usize] += 1;
            }
        }
        let (mut n_edges, mut boundary_edges, mut nonmanifold_edges) = (0, 0, 0);
        let mut consistent = true;
        let mut boundary_uf = UnionFind::new(nv);
        let mut on_boundary = vec![false; nv];
        let mut i = 0;
        while i < half.len() {
            let mut j = i;
            while j < half.len() && half[j].0 == half[i].0 {
                j += 1;
            }
            n_edges += 1;
            e_comp[labels[half[i].1 as usize] as usize] += 1;
            match j - i {
                1 => {
                    boundary_edges += 1;
                    let [a, b] = half[i].0;
                    boundary_uf.union(a, b);
                    on_boundary[a as usize] = true;
                    on_boundary[b as usize] = true;
                }
                2 => consistent &= half[i].2 != half[i + 1].2,
                _ => nonmanifold_edges += 1,
            }
            i = j;
        }
        let mut root_seen = vec![false; nv];
        let mut boundary_loops = 0;
        for v in 0..nv {
            if on_boundary[v] {
                let r = boundary_uf.find(v as u32) as usize;
                if !root_seen[r] {
                    root_seen[r] = true;
                    boundary_loops += 1;
                    b_comp[vert_label[v] as usize] += 1;
                }
            }
        }
        let nonmanifold_vertices = self.count_nonmanifold_vertices();
        let orientable = nonmanifold_edges == 0 && self.orientation_flips().is_ok();
        let manifold = nonmanifold_edges == 0 && nonmanifold_vertices == 0;
        let n_used = used.iter().filter(|&&u| u).count();
        let euler = n_used as i64 - n_edges as i64 + self.triangles.len() as i64;
        let genus = if manifold && orientable {
            let mut g = 0i64;
            let mut ok = true;
            for c in 0..components {
                let twice = 2 - (v_comp[c] - e_comp[c] + f_comp[c]) - b_comp[c];
                ok &= twice >= 0 && twice % 2 == 0;
                g += twice / 2;
            }
            if ok {
                Some(g as u64)
            } else {
                None
            }
        } else {
            None
        };
        SurfaceTopology {
            n_vertices: n_used,
            n_edges,
            n_triangles: self.triangles.len(),
            components,
            boundary_edges,
            boundary_loops,
            nonmanifold_edges,
            nonmanifold_vertices,
            consistently_oriented: consistent && nonmanifold_edges == 0,
            orientable,
            closed: boundary_edges == 0,
            manifold,
            euler,
            genus,
        }
    }

    /// Vertices whose link (the opposite edges of their triangles) is not one path or one cycle.
    fn count_nonmanifold_vertices(&self) -> usize {
        let vt = self.vertex_triangles();
        let mut count = 0;
        let mut ids: Vec<u32> = Vec::new();
        for v in 0..self.vertices.len() {
            let row = vt.row(v);
            if row.is_empty() {
                continue;
            }
            ids.clear();
            let mut link: Vec<(u32, u32)> = Vec::with_capacity(row.len());
            let mut bad = false;
            for &t in row {
                let tri = self.triangles[t as usize];
                let k = tri.iter().position(|&x| x == v as u32).unwrap_or(0);
                let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                if a == v as u32 || b == v as u32 || a == b {
                    bad = true; // repeated vertex in a triangle
                }
                link.push((a, b));
                ids.push(a);
                ids.push(b);
            }
            ids.sort_unstable();
            ids.dedup();
            let idx = |x: u32, ids: &[u32]| ids.binary_search(&x).unwrap_or(0) as u32;
            let mut deg = vec![0u32; ids.len()];
            let mut uf = UnionFind::new(ids.len());
            for &(a, b) in &link {
                let (ia, ib) = (idx(a, &ids), idx(b, &ids));
                deg[ia as usize] += 1;
                deg[ib as usize] += 1;
                uf.union(ia, ib);
            }
            bad |= deg.iter().any(|&d| d > 2);
            let r0 = uf.find(0);
            bad |= (1..ids.len() as u32).any(|i| uf.find(i) != r0);
            if bad {
                count += 1;
            }
        }
        count
    }
}
