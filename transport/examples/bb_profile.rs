//! Solver A (Benamou–Brenier by Douglas–Rachford) on a Gaussian pair, for profiling and per-iteration timing.
//!
//! `cargo run --release -p monge-transport --example bb_profile -- [N=32] [NT=32] [ITERATIONS=200]`: N^2 space cells,
//! NT time cells.

use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::Problem;
use monge_transport::spacetime::Density;

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (n, nt, iterations) = (arg(1, 32), arg(2, 32), arg(3, 200));
    let g0 = Density::gaussian(&[n, n], &[0.35, 0.4], &[0.08, 0.06]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.65, 0.6], &[0.06, 0.09]).unwrap();
    let p = Problem::new(&g0, &g1, nt, None).unwrap();
    let t = std::time::Instant::now();
    let a = solve_bb(&p, &BbOptions { iterations, ..Default::default() }).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "{nt} x {n}^2, {iterations} iterations: {s:.2} s ({:.1} ms per iteration), W2^2 {:.6}, continuity {:.1e}",
        1e3 * s / iterations as f64,
        a.w2_squared,
        a.continuity_residual
    );
}
