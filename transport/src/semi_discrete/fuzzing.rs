//! The fuzz check of the solver (`fuzz/fuzz_targets/semi_discrete.rs`, replayed by `tests/semi_discrete_fuzz_corpus.rs`):
//! a small random triangle soup and point set decoded from bytes; the solve must end in a converged solution
//! whose masses match the targets and whose cells partition the soup, or in a typed error: never a panic, never
//! an unbounded loop (iterations and halvings are capped).

use super::{solve, SolveOptions, SoupSource};
use monge_geometry::restricted::SimplexSoup;

/// Decode and solve; panics only when the solver's contract is broken.
///
/// Layout: byte 0: number of triangles (1..=6), byte 1: number of sites (1..=10), byte 2: flags (bit 0: planar
/// soup, bit 1: non-uniform target masses), then coordinates as signed bytes / 16 (a coarse grid, so
/// duplicates, collinear and coplanar configurations are frequent).
pub fn check(data: &[u8]) {
    if data.len() < 3 {
        return;
    }
    let nt = 1 + data[0] as usize % 6;
    let ns = 1 + data[1] as usize % 10;
    let planar = data[2] & 1 == 1;
    let weighted = data[2] & 2 == 2;
    let mut bytes = data[3..].iter().copied().cycle().take(4096);
    let mut coord = || f64::from(bytes.next().unwrap_or(0) as i8) / 16.0;
    let dim = if planar { 2 } else { 3 };
    let vertices: Vec<[f64; 3]> = (0..3 * nt)
        .map(|_| {
            let x = coord();
            let y = coord();
            let z = if dim == 3 { coord() } else { 0.0 };
            [x, y, z]
        })
        .collect();
    let triangles: Vec<[u32; 3]> = (0..nt as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let soup = if planar {
        SimplexSoup::planar(vertices.iter().map(|p| [p[0], p[1]]).collect(), triangles)
    } else {
        let mesh = monge_geometry::mesh::TriMesh { vertices: vertices.clone(), triangles, ..Default::default() };
        SimplexSoup::from_tri_mesh(&mesh)
    };
    let Ok(soup) = soup else { return };
    let sites: Vec<[f64; 3]> =
        (0..ns).map(|_| { let x = coord(); let y = coord(); let z = if planar { 0.0 } else { coord() }; [x, y, z] }).collect();
    let masses: Option<Vec<f64>> = weighted.then(|| (0..ns).map(|_| 0.25 + coord().abs()).collect());
    let source = SoupSource::new(&soup);
    let options = SolveOptions { max_iterations: 60, max_halvings: 30, perturbation_rounds: 30, ..Default::default() };
    if let Ok(sol) = solve(&source, &sites, masses.as_deref(), &options) {
        assert!(sol.last().residual_l2 <= options.tol, "converged above the tolerance");
        assert!(sol.partition_error < 1e-9, "cells do not partition the soup: {}", sol.partition_error);
        assert!(sol.psi.iter().chain(&sol.masses).all(|x| x.is_finite()));
    }
}
