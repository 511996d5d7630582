//! Removal of tets whose four vertices lie on the boundary, as VSEM needs (such tets cannot be mapped
//! volume-preservingly once their vertices are pinned to the sphere), done only where the boundary stays a
//! closed 2-manifold and no vertex is orphaned.

use super::{TetMesh, TET_FACES};
use std::collections::HashSet;

fn key(tet: [u32; 4], f: usize) -> [u32; 3] {
    let g = TET_FACES[f];
    let mut k = [tet[g[0]], tet[g[1]], tet[g[2]]];
    k.sort_unstable();
    k
}

impl TetMesh {
    /// Repeatedly removes tets whose four vertices are all on the boundary, in increasing index order,
    /// whenever the removal keeps the boundary a closed 2-manifold around each of the tet's vertices and
    /// leaves every vertex in some tet; stops when a full pass removes nothing. Returns the number removed.
    /// Tets with no boundary face (removal would open an inner cavity) or four (an isolated tet) are kept.
    /// Per-tet data follow the tets.
    ///
    /// ```
    /// use monge_geometry::mesh::TetMesh;
    /// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let mut m = TetMesh::new(v, vec![[0, 1, 2, 3]]).unwrap();
    /// assert_eq!(m.remove_boundary_tets(), 0); // an isolated tet stays
    /// ```
    pub fn remove_boundary_tets(&mut self) -> usize {
        let vt = self.vertex_tets();
        let mut alive = vec![true; self.tets.len()];
        let mut boundary: HashSet<[u32; 3]> = HashSet::new();
        for f in self.adjacency().boundary_faces {
            boundary.insert(key(self.tets[f.0 as usize], f.1 as usize));
        }
        let mut bcount = vec![0u32; self.vertices.len()];
        for k in &boundary {
            for &v in k {
                bcount[v as usize] += 1;
            }
        }
        let mut removed = 0;
        loop {
            let mut changed = false;
            for t in 0..self.tets.len() {
                let tet = self.tets[t];
                if !alive[t] || tet.iter().any(|&v| bcount[v as usize] == 0) {
                    continue;
                }
                let keys: Vec<[u32; 3]> = (0..4).map(|f| key(tet, f)).collect();
                let on: Vec<bool> = keys.iter().map(|k| boundary.contains(k)).collect();
                let k = on.iter().filter(|&&b| b).count();
                if k == 0 || k == 4 {
                    continue;
                }
                // Boundary after removal: drop the tet's boundary faces, add its inner faces.
                let is_bnd = |f: &[u32; 3]| {
                    if let Some(i) = keys.iter().position(|x| x == f) {
                        !on[i]
                    } else {
                        boundary.contains(f)
                    }
                };
                let ok = tet.iter().all(|&v| {
                    let mut link: Vec<(u32, u32)> = Vec::new();
                    let mut any_tet = false;
                    for &s in vt.row(v as usize) {
                        let s = s as usize;
                        if s == t || !alive[s] {
                            continue;
                        }
                        any_tet = true;
                        for f in 0..4 {
                            let kf = key(self.tets[s], f);
                            if kf.contains(&v) && is_bnd(&kf) {
                                let o: Vec<u32> = kf.iter().copied().filter(|&x| x != v).collect();
                                link.push((o[0], o[1]));
                            }
                        }
                    }
                    any_tet && single_cycle(&link)
                });
                if !ok {
                    continue;
                }
                alive[t] = false;
                for (i, kf) in keys.iter().enumerate() {
                    let delta: i32 = if on[i] {
                        boundary.remove(kf);
                        -1
                    } else {
                        boundary.insert(*kf);
                        1
                    };
                    for &v in kf {
                        bcount[v as usize] = (bcount[v as usize] as i32 + delta) as u32;
                    }
                }
                removed += 1;
                changed = true;
            }
            if !changed {
                break;
            }
        }
        if removed > 0 {
            let mut i = 0;
            self.tets.retain(|_| {
                i += 1;
                alive[i - 1]
            });
            self.cell_data.retain(&alive);
        }
        removed
    }
}

/// Do the link edges form exactly one cycle (every link vertex of degree 2, connected)?
fn single_cycle(link: &[(u32, u32)]) -> bool {
    if link.len() < 3 {
        return false;
    }
    let mut ids: Vec<u32> = link.iter().flat_map(|&(a, b)| [a, b]).collect();
    ids.sort_unstable();
    ids.dedup();
    if ids.len() != link.len() {
        return false;
    }
    let idx = |x: u32| ids.binary_search(&x).unwrap_or(0);
    let mut deg = vec![0u32; ids.len()];
    let mut uf = super::UnionFind::new(ids.len());
    for &(a, b) in link {
        deg[idx(a)] += 1;
        deg[idx(b)] += 1;
        uf.union(idx(a) as u32, idx(b) as u32);
    }
    let r = uf.find(0);
    deg.iter().all(|&d| d == 2) && (0..ids.len() as u32).all(|i| uf.find(i) == r)
}
