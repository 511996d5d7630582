//! Times a rebuild after a weight change of the OT kind (every weight moved by a small random amount) against a
//! fresh build of the same input: `cargo run --release -p monge-geometry --example retriangulate [N]`.
use monge_geometry::triangulation::RegularTriangulation;
use std::time::Instant;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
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
    let mut reuse = Vec::new();
    for _ in 0..5 {
        let w: Vec<f64> = w0.iter().map(|w| w + 1e-6 * (unit() - 0.5)).collect();
        let s = Instant::now();
        let a = RegularTriangulation::new(&points, Some(&w)).expect("3D input");
        fresh.push(s.elapsed().as_secs_f64());
        let s = Instant::now();
        let b = t0.with_weights(&w).expect("3D input");
        reuse.push(s.elapsed().as_secs_f64());
        assert_eq!(a.finite_tets().len(), b.finite_tets().len());
    }
    fresh.sort_by(f64::total_cmp);
    reuse.sort_by(f64::total_cmp);
    println!("n = {n}: fresh build {:.3} s, rebuild with new weights {:.3} s (median of 5), ratio {:.2}", fresh[2], reuse[2], reuse[2] / fresh[2]);
}
