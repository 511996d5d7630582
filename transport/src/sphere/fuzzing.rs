//! Fuzzing entry point: [`check`] decodes bytes into a small closed surface (an octahedron subdivided once or
//! twice, vertices pushed in or out along rays, moved off them, or collapsed, triangles flipped) and maps it by SEM
//! or AOMT with the default unfolding. Any input must give either a map onto the sphere with finite figures and no
//! more flipped triangles than the raw map had, or a typed [`super::SphereError`], never a panic. Used by
//! `fuzz/fuzz_targets/sphere_map.rs` and replayed by `tests/sphere_fuzz_corpus.rs`.

use super::{map_to_sphere, SphereMethod, SphereOptions};
use monge_geometry::mesh::TriMesh;
use std::collections::HashMap;

fn mesh_from(data: &[u8]) -> TriMesh {
    let byte = |i: usize| data.get(i).copied().unwrap_or(0);
    let mut v: Vec<[f64; 3]> =
        vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let mut t: Vec<[u32; 3]> =
        vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
    for _ in 0..1 + (byte(0) % 2) {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(4 * t.len());
        for tri in &t {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (pa, pb) = (v[a as usize], v[b as usize]);
                    let p = [0, 1, 2].map(|i| pa[i] + pb[i]);
                    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                    v.push(p.map(|x| x / l));
                    (v.len() - 1) as u32
                });
            }
            next.extend([[tri[0], m[0], m[2]], [tri[1], m[1], m[0]], [tri[2], m[2], m[1]], m]);
        }
        t = next;
    }
    // Edits driven by the remaining bytes, three bytes each: kind, target, amount.
    for chunk in data.get(2..).unwrap_or(&[]).chunks(3).take(24) {
        let (kind, target, amount) = (chunk[0], *chunk.get(1).unwrap_or(&0) as usize, *chunk.get(2).unwrap_or(&0));
        let (nv, nt) = (v.len(), t.len());
        match kind % 4 {
            // Along the ray: a radius from 0.05 to 4 (lobes and dents).
            0 => {
                let r = 0.05 + 3.95 * amount as f64 / 255.0;
                v[target % nv] = v[target % nv].map(|x| x * r);
            }
            // Off the ray: one coordinate moved by up to +-1.
            1 => v[target % nv][(amount % 3) as usize] += (amount as f64 - 128.0) / 128.0,
            // A vertex collapsed onto another (degenerate triangles).
            2 => v[target % nv] = v[amount as usize % nv],
            // A triangle flipped (an inconsistent orientation).
            _ => t[target % nt].swap(0, 1),
        }
    }
    TriMesh { vertices: v, triangles: t, ..Default::default() }
}

/// Decodes `data` into a closed surface and maps it; panics only if the library misbehaves. Returns whether the map
/// succeeded.
pub fn check(data: &[u8]) -> bool {
    let mesh = mesh_from(data);
    let method = if data.get(1).is_some_and(|b| b & 1 == 1) { SphereMethod::Aomt } else { SphereMethod::Sem };
    let opts = SphereOptions {
        method,
        cem_iterations: 5,
        sem_iterations: 5,
        aomt_iterations: 3,
        aomt_sem_iterations: 3,
        ..Default::default()
    };
    match map_to_sphere(&mesh, &opts) {
        Ok(r) => {
            assert!(
                r.positions.iter().all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-9),
                "a vertex off the unit sphere"
            );
            assert!(r.stretch_mean.is_finite() && r.stretch_std.is_finite(), "non-finite area ratios");
            assert!(
                r.folded_triangles <= r.folded_triangles_raw,
                "{} flipped after unfolding, {} before",
                r.folded_triangles,
                r.folded_triangles_raw
            );
            true
        }
        Err(e) => {
            let _ = e.to_string();
            false
        }
    }
}
