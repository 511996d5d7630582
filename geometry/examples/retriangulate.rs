//! Times a re-triangulation after a weight change of the OT kind (every weight moved by a small random amount)
//! against a fresh build of the same input, and checks that both give the same triangulation:
//! `cargo run --release -p monge-geometry --example retriangulate [N] [MOVE] [ROUNDS]` (defaults 100000, 1e-6, 5;
//! weights in [0, 1e-4), each moved by MOVE * uniform(-1/2, 1/2)).
use monge_geometry::triangulation::RegularTriangulation;
use std::time::Instant;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let n: usize = arg(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let step: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(1e-6);
    let rounds: usize = arg(3).and_then(|s| s.parse().ok()).unwrap_or(5).max(1);
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut unit = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let points: Vec<[f64; 3]> = (0..n).map(|_| [unit(), unit(), unit()]).collect();
    let w0: Vec<f64> = (0..n).map(|_| 1e-4 * unit()).collect();
    let t0 = RegularTriangulation::new(&points, Some(&w0)).expect("3D input");
    let mut fresh = Vec::new();
    let mut warm = Vec::new();
    let mut fallbacks = 0;
    for _ in 0..rounds {
        let w: Vec<f64> = w0.iter().map(|w| w + step * (unit() - 0.5)).collect();
        let s = Instant::now();
        let a = RegularTriangulation::new(&points, Some(&w)).expect("3D input");
        fresh.push(s.elapsed().as_secs_f64());
        let s = Instant::now();
        let (b, stats) = t0.with_weights_stats(&w).expect("3D input");
        warm.push(s.elapsed().as_secs_f64());
        println!(
            "  non-regular facets {}, flips 2-3 {} 3-2 {} 4-1 {}, hidden reinserted {} (unhidden {}), rebuilds {}, fallback {:?}",
            stats.non_regular,
            stats.flips_23,
            stats.flips_32,
            stats.flips_41,
            stats.reinserted,
            stats.unhidden,
            stats.rebuilds,
            stats.fallback
        );
        fallbacks += usize::from(stats.fallback.is_some());
        assert_eq!(a.finite_tets(), b.finite_tets(), "warm and fresh tetrahedra differ");
        assert_eq!(a.hidden(), b.hidden(), "warm and fresh hidden sets differ");
    }
    fresh.sort_by(f64::total_cmp);
    warm.sort_by(f64::total_cmp);
    let (f, w) = (fresh[rounds / 2], warm[rounds / 2]);
    println!(
        "n = {n}, weight move {step:e}: fresh build {f:.3} s, warm re-triangulation {w:.3} s (medians of {rounds}), \
         ratio {:.2}, fallbacks {fallbacks}/{rounds}; identical tets and hidden sets",
        w / f
    );
}
