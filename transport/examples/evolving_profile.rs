//! The evolving-support solver (Solver B) on a disk translation, for profiling and timing.
//!
//! `cargo run --release -p monge-transport --example evolving_profile -- [N=32] [NT=8]`: N^2 space cells, NT time
//! cells; the disk (radius 0.2) moves by a quarter of the box, so `W2^2 = 0.0625`. A third argument `k` polishes
//! with the K-cycle instead of the evolving loop's V-cycle, `m` solves coarse to fine
//! ([`EvolvingOptions::multilevel`]). The support updates go to stderr.

use monge_transport::spacetime::evolving::{solve_evolving, EvolvingOptions};
use monge_transport::spacetime::poisson::Cycle;
use monge_transport::spacetime::Density;

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (n, nt) = (arg(1, 32), arg(2, 8));
    let r = 0.2;
    let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
    let r0 = Density::ball(&[n, n], &c(0), r).unwrap();
    let r1 = Density::ball(&[n, n], &c(nt), r).unwrap();
    let t = std::time::Instant::now();
    let mut opts = EvolvingOptions::default();
    match std::env::args().nth(3).as_deref() {
        Some("k") => opts.polish.cycle = Cycle::K,
        Some("m") => opts.multilevel = true,
        _ => {}
    }
    let e = solve_evolving(&r0, &r1, nt, &opts).unwrap();
    let s = t.elapsed().as_secs_f64();
    for (k, u) in e.history.iter().enumerate() {
        eprintln!("update {k}: action {:.6}, {} cells (+{} -{})", u.action, u.cells, u.added, u.removed);
    }
    println!(
        "{nt} x {n}^2, polish {:?}: {s:.2} s, {} updates, {} descent its, {} Poisson CG its, W2^2 {:+.3}% of 0.0625, continuity {:.1e}",
        opts.polish.cycle,
        e.history.len(),
        e.solution.iterations,
        e.solution.poisson_iterations,
        100.0 * (e.solution.w2_squared - 0.0625) / 0.0625,
        e.solution.continuity_residual
    );
}
