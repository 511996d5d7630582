//! Times one full evaluation of the restricted Laguerre cells (masses, centroids, Hessian): the surface
//! case (a ~100k-triangle torus, 10k sites near it) and volume case (a ~100k-tet cube, 10k sites), median of 5.
//!
//! `cargo run --release -p monge-geometry --example restricted_bench [-- --volume | --cube=K | --square=K |
//! --interior=N]` (`--interior=N`: N sites in the six-tet cube, cells from the triangulation against clipping every
//! piece, and the time to take new weights; with `ONLY_INTERIOR=1` in the environment the clipping runs are left out,
//! for profiling; `--cube=K`: the volume case on the unit cube as 6 K^3 tets instead; `--square=K`: the unit square
//! as 2 K^2 triangles, 10^5 sites)

use monge_geometry::mesh::TriMesh;
use monge_geometry::restricted::{LaguerreDiagram, SimplexSoup};
use monge_geometry::triangulation::hilbert_order;
use rand::{Rng, SeedableRng};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn time(label: &str, soup: &SimplexSoup, sites: &[[f64; 3]]) {
    let psi = vec![0.0; sites.len()];
    let (mut build, mut eval, mut total) = (Vec::new(), Vec::new(), Vec::new());
    let mut first = LaguerreDiagram::new(soup, sites, &psi).unwrap();
    for _ in 0..5 {
        let t0 = Instant::now();
        let d = first.with_weights(&psi).unwrap();
        let t1 = Instant::now();
        let cells = d.integrate();
        let t2 = Instant::now();
        std::hint::black_box(&cells);
        build.push((t1 - t0).as_secs_f64());
        eval.push((t2 - t1).as_secs_f64());
        total.push((t2 - t0).as_secs_f64());
        first = d;
    }
    println!(
        "{label}: {} simplices, {} sites: triangulation {:.3} s, cells {:.3} s, total {:.3} s (median of 5, {} threads)",
        soup.len(),
        sites.len(),
        median(build),
        median(eval),
        median(total),
        rayon::current_num_threads()
    );
}

/// The unit cube as its 6 tets with `n` random sites in Hilbert order (as the OT solver sorts them): the cells
/// integrated with the interior shortcut and by clipping every cell, alternated, median of 5 each, and the largest
/// difference between the two.
fn interior_against_clipping(n: usize, rng: &mut impl Rng) {
    let cube = SimplexSoup::unit_cube();
    let raw: Vec<[f64; 3]> = (0..n).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
    let sites: Vec<[f64; 3]> = hilbert_order(&raw).iter().map(|&k| raw[k as usize]).collect();
    let psi = vec![0.0; n];
    let t0 = Instant::now();
    let mut d = LaguerreDiagram::new(&cube, &sites, &psi).unwrap();
    println!("first diagram (triangulation built, neighbour lists, power centres): {:.3} s", t0.elapsed().as_secs_f64());
    let mut rebuild = Vec::new();
    for k in 0..5 {
        // Weights as a Newton step leaves them: small changes that flip some of the triangulation.
        let moved: Vec<f64> = (0..n).map(|i| 1e-6 * (((i * 7919 + k) % 101) as f64 / 101.0)).collect();
        let t0 = Instant::now();
        d = d.with_weights(&moved).unwrap();
        rebuild.push(t0.elapsed().as_secs_f64());
    }
    println!("new weights (triangulation repaired, neighbour lists, power centres): {:.3} s", median(rebuild));
    let (mut fast, mut slow) = (Vec::new(), Vec::new());
    let (mut a, mut b) = (d.integrate(), d.integrate_by_clipping());
    for _ in 0..5 {
        let t0 = Instant::now();
        a = d.integrate();
        let t1 = Instant::now();
        if std::env::var_os("ONLY_INTERIOR").is_none() {
            b = d.integrate_by_clipping();
        }
        let t2 = Instant::now();
        fast.push((t1 - t0).as_secs_f64());
        slow.push((t2 - t1).as_secs_f64());
    }
    let mass = a.mass.iter().zip(&b.mass).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    println!(
        "cube, 6 tets, {n} sites: interior shortcut {:.3} s, clipping {:.3} s, ratio {:.2} (median of 5); max mass \
         difference {mass:.2e}, Hessian entries {} vs {}",
        median(fast.clone()),
        median(slow.clone()),
        median(slow) / median(fast),
        a.hessian.len(),
        b.hessian.len()
    );
}

fn main() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    if let Some(n) = std::env::args().find_map(|a| a.strip_prefix("--interior=").and_then(|k| k.parse().ok())) {
        interior_against_clipping(n, &mut rng);
        return;
    }
    if let Some(k) = std::env::args().find_map(|a| a.strip_prefix("--cube=").and_then(|k| k.parse::<usize>().ok())) {
        // The unit cube as 6 k^3 tets (1: six tets, each holding ~1700 sites' cells), 10k sites.
        let cube = SimplexSoup::unit_cube_grid(k.max(1));
        let sites: Vec<[f64; 3]> = (0..10_000).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
        time(&format!("volume (cube, 6 * {k}^3 tets)"), &cube, &sites);
        count(&cube, &sites);
        return;
    }
    if let Some(k) = std::env::args().find_map(|a| a.strip_prefix("--square=").and_then(|k| k.parse::<usize>().ok())) {
        // The planar case of issue 6: the unit square as 2 k^2 triangles, 10^5 sites.
        let square = square_grid(k.max(1));
        let sites: Vec<[f64; 3]> = (0..100_000).map(|_| [rng.gen(), rng.gen(), 0.0]).collect();
        time(&format!("planar (square, 2 * {k}^2 triangles)"), &square, &sites);
        return;
    }
    if std::env::args().any(|a| a == "--small-volume") {
        run_small_volume(&mut rng);
        return;
    }
    if std::env::args().any(|a| a == "--small-surface") {
        // A small surface case for instruction counts: a 10k-triangle torus, 1000 sites near it.
        let torus = TriMesh::torus(100, 50);
        let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
        let sites: Vec<[f64; 3]> = (0..1000)
            .map(|_| {
                let v = torus.vertices[rng.gen_range(0..torus.vertices.len())];
                [
                    v[0] + rng.gen_range(-0.01..0.01),
                    v[1] + rng.gen_range(-0.01..0.01),
                    v[2] + rng.gen_range(-0.01..0.01),
                ]
            })
            .collect();
        let d = LaguerreDiagram::new(&soup, &sites, &vec![0.0; sites.len()]).unwrap();
        println!("small surface: mass {}", d.integrate().mass.iter().sum::<f64>());
        return;
    }
    let torus = TriMesh::torus(317, 158);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    let sites: Vec<[f64; 3]> = (0..10_000)
        .map(|_| {
            let v = torus.vertices[rng.gen_range(0..torus.vertices.len())];
            [v[0] + rng.gen_range(-0.01..0.01), v[1] + rng.gen_range(-0.01..0.01), v[2] + rng.gen_range(-0.01..0.01)]
        })
        .collect();
    time("surface (torus)", &soup, &sites);
    if std::env::args().any(|a| a == "--volume") {
        let cube = SimplexSoup::unit_cube_grid(26);
        let sites: Vec<[f64; 3]> = (0..10_000).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
        time("volume (cube)", &cube, &sites);
        count(&cube, &sites);
    }
}

#[allow(dead_code)]
fn count(soup: &SimplexSoup, sites: &[[f64; 3]]) {
    let d = LaguerreDiagram::new(soup, sites, &vec![0.0; sites.len()]).unwrap();
    let p = d.pieces();
    let faces: usize = p.pieces.iter().map(|x| x.faces.len()).sum();
    println!("{} pieces over {} simplices, {} faces", p.pieces.len(), soup.len(), faces);
}

/// A small volume case for instruction counts under valgrind: 10^3 * 6 tets, 1000 sites, one evaluation.
fn run_small_volume(rng: &mut impl Rng) {
    let k = if std::env::args().any(|a| a == "--big-tets") { 1 } else { 10 };
    let cube = SimplexSoup::unit_cube_grid(k);
    let sites: Vec<[f64; 3]> = (0..1000).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
    let d = LaguerreDiagram::new(&cube, &sites, &vec![0.0; sites.len()]).unwrap();
    let cells = d.integrate();
    println!(
        "small volume: {} tets, {} sites, mass {}, digest {:016x} (without costs {:016x})",
        cube.len(),
        sites.len(),
        cells.mass.iter().sum::<f64>(),
        digest(&cells, true),
        digest(&cells, false)
    );
}

/// A hash of every bit of the integrals (to check that a change of the clipping code leaves the results unchanged),
/// with or without the costs (a change of the cost formula alone leaves the rest).
fn digest(cells: &monge_geometry::restricted::CellIntegrals, with_costs: bool) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        h ^= x;
        h = h.wrapping_mul(0x1000_0000_01b3);
    };
    for i in 0..cells.mass.len() {
        eat(cells.mass[i].to_bits());
        if with_costs {
            eat(cells.cost[i].to_bits());
        }
        cells.moment[i].iter().for_each(|c| eat(c.to_bits()));
    }
    for e in &cells.hessian {
        eat(((e.i as u64) << 32) | e.j as u64);
        eat(e.coefficient.to_bits());
    }
    h
}

/// The unit square as a `k x k` grid of squares, two planar triangles each.
fn square_grid(k: usize) -> SimplexSoup {
    let id = |i: usize, j: usize| (j * (k + 1) + i) as u32;
    let vertices = (0..=k).flat_map(|j| (0..=k).map(move |i| [i as f64 / k as f64, j as f64 / k as f64])).collect();
    let mut triangles = Vec::with_capacity(2 * k * k);
    for j in 0..k {
        for i in 0..k {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    SimplexSoup::planar(vertices, triangles).expect("valid grid")
}
