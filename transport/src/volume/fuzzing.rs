//! Fuzzing entry point: [`check`] decodes bytes into a small tet mesh (a perturbed block of Kuhn-split cubes with
//! cells dropped, tets flipped or duplicated, vertices moved) and runs VSEM on it. Any input must give either a
//! map with finite figures or a typed [`super::BallError`], never a panic. Used by `fuzz/fuzz_targets/ball_vsem.rs`
//! and replayed by `tests/ball_fuzz_corpus.rs`.

use super::{map_to_ball, BallOptions};
use crate::sphere::SphereOptions;
use monge_geometry::mesh::TetMesh;
use std::collections::HashMap;

fn mesh_from(data: &[u8]) -> TetMesh {
    let byte = |i: usize| data.get(i).copied().unwrap_or(0);
    let n = 2 + (byte(0) % 3) as i32; // 2..4 cubes per side
    let mask = u64::from_le_bytes([byte(1), byte(2), byte(3), byte(4), byte(5), byte(6), byte(7), byte(8)]);
    let mut index: HashMap<[i32; 3], u32> = HashMap::new();
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut tets = Vec::new();
    let mut id = |p: [i32; 3], vertices: &mut Vec<[f64; 3]>| {
        *index.entry(p).or_insert_with(|| {
            vertices.push([p[0] as f64, p[1] as f64, p[2] as f64]);
            (vertices.len() - 1) as u32
        })
    };
    let mut cell = 0;
    for x in 0..n {
        for y in 0..n {
            for z in 0..n {
                cell += 1;
                // Drop a cell when its mask bit is set (only the first 64 cells can be dropped).
                if cell <= 64 && mask >> (cell - 1) & 1 == 1 && byte(9) & 1 == 1 {
                    continue;
                }
                for perm in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
                    let mut p = [x, y, z];
                    let mut t = [id(p, &mut vertices), 0, 0, 0];
                    for (k, &axis) in perm.iter().enumerate() {
                        p[axis] += 1;
                        t[k + 1] = id(p, &mut vertices);
                    }
                    tets.push(t);
                }
            }
        }
    }
    let mut m = TetMesh { vertices, tets, ..Default::default() };
    m.repair_orientation();
    // Edits driven by the remaining bytes, three bytes each: kind, target, amount.
    for chunk in data.get(10..).unwrap_or(&[]).chunks(3).take(16) {
        let (kind, target, amount) = (chunk[0], *chunk.get(1).unwrap_or(&0) as usize, *chunk.get(2).unwrap_or(&0));
        let (nt, nv) = (m.tets.len(), m.vertices.len());
        if nt == 0 || nv == 0 {
            break;
        }
        match kind % 5 {
            0 => m.tets[target % nt].swap(0, 1),
            1 => {
                let t = m.tets[target % nt];
                m.tets.push(t);
            }
            2 => {
                let v = &mut m.vertices[target % nv];
                v[(amount % 3) as usize] += (amount as f64 - 128.0) / 64.0;
            }
            3 => {
                m.tets.remove(target % nt);
            }
            _ => {
                let v = &mut m.vertices[target % nv];
                *v = [v[0] * 1e-9, v[1], v[2]];
            }
        }
    }
    m
}

/// Decodes `data` into a tet mesh and maps it; panics only if the library misbehaves (non-finite figures on
/// success). Returns whether the map succeeded.
pub fn check(data: &[u8]) -> bool {
    let m = mesh_from(data);
    let opts = BallOptions {
        vsem_iterations: 2,
        sphere: SphereOptions { cem_iterations: 3, sem_iterations: 3, ..Default::default() },
        ..Default::default()
    };
    match map_to_ball(&m, &opts) {
        Ok(r) => {
            assert!(r.positions.iter().all(|p| p.iter().all(|x| x.is_finite())), "non-finite image");
            assert!(r.energy.is_finite() && r.energy > 0.0, "energy {}", r.energy);
            assert!(r.stretch_mean.is_finite());
            // The unfolding stage never leaves more folds than the raw map had.
            assert!(
                r.folded_tets <= r.folded_tets_raw,
                "{} folds after unfolding, {} before",
                r.folded_tets,
                r.folded_tets_raw
            );
            true
        }
        Err(e) => {
            let _ = e.to_string();
            false
        }
    }
}
