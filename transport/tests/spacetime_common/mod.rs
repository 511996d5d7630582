//! Helpers shared by the space-time test binaries (each uses some of them).
#![allow(dead_code)]

use monge_transport::spacetime::{Density, SpaceTimeGrid};

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Second moment about the centroid of a sampled density (unit mass): the discrete `E|x - m|^2`.
pub fn spread(d: &Density) -> f64 {
    let dv = d.cell_volume();
    let n = d.shape.len();
    let mut m = vec![0.0; n];
    for i in 0..d.values.len() {
        let x = d.centre(i);
        for a in 0..n {
            m[a] += d.values[i] * dv * x[a];
        }
    }
    (0..d.values.len())
        .map(|i| d.values[i] * dv * d.centre(i).iter().zip(&m).map(|(x, y)| (x - y) * (x - y)).sum::<f64>())
        .sum()
}

/// Whether the 2D point `x` lies strictly inside the disk of centre `c` and radius `r`.
pub fn in_disk(x: &[f64], c: [f64; 2], r: f64) -> bool {
    (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) < r * r
}

/// A disk of radius 0.12 moved from y = 0.25 to 0.75 on 32^2 x 8, and a wall across half its path (x < 0.5,
/// |y - 0.5| < 0.1) for 0.2 < t < 0.8, as forbidden cells: half the disk goes round the wall's end.
pub fn walled_path() -> (SpaceTimeGrid, Density, Density, Vec<bool>) {
    let (n, nt, r) = (32, 8, 0.12);
    let r0 = Density::ball(&[n, n], &[0.5, 0.25], r).unwrap();
    let r1 = Density::ball(&[n, n], &[0.5, 0.75], r).unwrap();
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let forbidden = (0..g.n_cells())
        .map(|c| {
            let x = g.centre(c);
            (x[2] - 0.5).abs() < 0.1 && x[1] < 0.5 && (x[0] - 0.5).abs() < 0.3
        })
        .collect();
    (g, r0, r1, forbidden)
}
