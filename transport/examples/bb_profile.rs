//! Solver A (Benamou–Brenier by Douglas–Rachford) on a Gaussian pair, for profiling and per-iteration timing.
//!
//! `cargo run --release -p monge-transport --example bb_profile -- [N=32] [NT=32] [ITERATIONS=200] [m]`: N^2 space
//! cells, NT time cells; `m` starts from the coarse levels ([`BbOptions::multilevel`]). Prints the time, W2^2
//! against the closed form and the relative L2 density error on the time faces against the exact interpolation.

use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::Problem;
use monge_transport::spacetime::Density;

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (n, nt, iterations) = (arg(1, 32), arg(2, 32), arg(3, 200));
    let multilevel = std::env::args().nth(4).as_deref() == Some("m");
    let (m0, m1, s0, s1): ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) =
        ([0.35, 0.4], [0.65, 0.6], [0.08, 0.06], [0.06, 0.09]);
    let exact: f64 = (0..2).map(|a| (m1[a] - m0[a]).powi(2) + (s0[a] - s1[a]).powi(2)).sum();
    let g0 = Density::gaussian(&[n, n], &m0, &s0).unwrap();
    let g1 = Density::gaussian(&[n, n], &m1, &s1).unwrap();
    let p = Problem::new(&g0, &g1, nt, None).unwrap();
    let t = std::time::Instant::now();
    let a = solve_bb(&p, &BbOptions { iterations, multilevel, ..Default::default() }).unwrap();
    let s = t.elapsed().as_secs_f64();
    // The exact interpolation of two axis-aligned Gaussians: means and standard deviations linear in t.
    let lerp = |t: f64, x: [f64; 2], y: [f64; 2]| [(1.0 - t) * x[0] + t * y[0], (1.0 - t) * x[1] + t * y[1]];
    let err = a.density_error(|t| Density::gaussian(&[n, n], &lerp(t, m0, m1), &lerp(t, s0, s1)).unwrap()).unwrap();
    println!(
        "{nt} x {n}^2, {iterations} iterations{}: {s:.2} s ({:.1} ms per iteration), W2^2 {:.6} ({:+.3}% of {exact:.6}), density error {:.3}%, continuity {:.1e}",
        if multilevel { " after the multilevel start" } else { "" },
        1e3 * s / iterations as f64,
        a.w2_squared,
        100.0 * (a.w2_squared - exact) / exact,
        100.0 * err,
        a.continuity_residual
    );
}
