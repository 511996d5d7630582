//! Power cells clipped to a box against independent oracles: they tile the box (volumes sum to its volume),
//! sampled points fall in the cell of their power-nearest site (brute force), and power vertices are
//! equidistant in power from their tetrahedron's four weighted vertices.

use monge_geometry::power::PowerDiagram;
use monge_geometry::triangulation::RegularTriangulation;
use monge_predicates::families::SplitMix64;

fn sites(n: usize, seed: u64, weight: f64) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut rng = SplitMix64::new(seed);
    let p = (0..n).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
    let w = (0..n).map(|_| weight * rng.unit()).collect();
    (p, w)
}

fn power_distance(x: [f64; 3], p: [f64; 3], w: f64) -> f64 {
    (x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2) + (x[2] - p[2]).powi(2) - w
}

#[test]
fn clipped_cells_tile_the_box_and_match_brute_force_membership() {
    for (n, weight, seed) in [(60usize, 0.0, 1u64), (60, 0.02, 2), (400, 0.002, 3)] {
        let (p, w) = sites(n, seed, weight);
        let t = RegularTriangulation::new(&p, Some(&w)).unwrap();
        let d = PowerDiagram::new(&t);
        let (lo, hi) = ([-0.1, 0.0, 0.05], [1.1, 1.0, 0.95]);
        let box_volume = 1.2 * 1.0 * 0.9;
        let cells: Vec<_> = (0..n as u32).map(|i| d.cell_in_box(i, lo, hi)).collect();
        let volumes: Vec<f64> = cells.iter().map(|c| c.volume()).collect();
        let total: f64 = volumes.iter().sum();
        assert!((total - box_volume).abs() < 1e-12 * box_volume, "n = {n}: cells cover {total}, box {box_volume}");
        for h in t.hidden() {
            assert_eq!(volumes[h as usize], 0.0, "hidden site {h} has an empty cell");
        }
        // Monte Carlo: the fraction of samples whose power-nearest site is i estimates cell i's volume.
        let mut rng = SplitMix64::new(99 + seed);
        let samples = 200_000;
        let mut counts = vec![0usize; n];
        for _ in 0..samples {
            let x = [lo[0] + (hi[0] - lo[0]) * rng.unit(), lo[1] + (hi[1] - lo[1]) * rng.unit(), lo[2] + (hi[2] - lo[2]) * rng.unit()];
            let nearest = (0..n).min_by(|&a, &b| power_distance(x, p[a], w[a]).total_cmp(&power_distance(x, p[b], w[b]))).unwrap();
            counts[nearest] += 1;
        }
        for i in 0..n {
            let estimate = counts[i] as f64 / samples as f64 * box_volume;
            let sigma = (volumes[i] / box_volume * (1.0 - volumes[i] / box_volume) / samples as f64).sqrt() * box_volume;
            assert!((estimate - volumes[i]).abs() <= 6.0 * sigma + 1e-9, "site {i}: volume {} vs sampled {estimate}", volumes[i]);
        }
    }
}

#[test]
fn power_vertices_are_equidistant_from_their_tetrahedra() {
    let (p, w) = sites(300, 4, 0.01);
    let t = RegularTriangulation::new(&p, Some(&w)).unwrap();
    let d = PowerDiagram::new(&t);
    for tet in t.finite_tets() {
        let c = d.power_vertex(tet);
        let pd: Vec<f64> = tet.iter().map(|&v| power_distance(c, p[v as usize], w[v as usize])).collect();
        for x in &pd[1..] {
            assert!((x - pd[0]).abs() < 1e-9, "tet {tet:?}: {pd:?}");
        }
        // And no other site is nearer in power (the empty power sphere), up to rounding.
        for (j, q) in p.iter().enumerate() {
            assert!(power_distance(c, *q, w[j]) >= pd[0] - 1e-9);
        }
    }
    // Neighbour lists are symmetric.
    for i in 0..300u32 {
        for &j in d.neighbours(i) {
            assert!(d.neighbours(j).contains(&i));
        }
    }
}
