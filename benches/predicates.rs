//! Criterion bench of the exact predicates: monge vs `robust` vs `geometry-predicates`
//! (monge alone for the power tests), on uniform and near-degenerate input.
//!
//! `cargo bench --bench predicates [-- FILTER]`, e.g. `-- insphere/near-cospherical`.
//! The reported time is per predicate call: each iteration evaluates a batch of precomputed tuples
//! and the total is divided by the batch size. For the comparison against CGAL see
//! benches/compare_predicates.sh.

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use common::{eval, generate, Impl, Pred, Tuples};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// Tuples per iteration: amortises the timer and the dispatch.
const BATCH: usize = 1024;

/// Iterations walk through this many distinct tuples before any repeats. Replaying one small batch
/// lets the branch predictor learn its sequence of filter outcomes: on this machine orient2d on
/// uniform input measured ~3 ns per call when 16384 tuples were replayed a thousand times, against
/// ~10 ns on fresh tuples. 2^17 tuples (at most 21 MB) is far beyond what it can learn.
const POOL: usize = 1 << 17;

fn bench_predicates(c: &mut Criterion) {
    for pred in Pred::ALL {
        for &family in pred.families() {
            let tuples = Tuples::new(pred, &generate(pred, family, POOL));
            let mut out = vec![0i8; BATCH];
            let mut group = c.benchmark_group(format!("{}/{}", pred.name(), family.name(pred)));
            for imp in Impl::ALL.into_iter().filter(|i| i.has(pred)) {
                let mut start = 0;
                group.bench_function(BenchmarkId::from_parameter(imp.name()), |b| {
                    b.iter_custom(|iters| {
                        let t0 = Instant::now();
                        for _ in 0..iters {
                            eval(pred, imp, black_box(&tuples), start, &mut out);
                            black_box(&mut out);
                            start = (start + BATCH) % POOL;
                        }
                        // Per call, so the figures read directly as ns per predicate.
                        t0.elapsed() / BATCH as u32
                    })
                });
            }
            group.finish();
        }
    }
}

criterion_group! {
    name = benches;
    // 30 benchmarks: short windows keep the whole run near two minutes on a 2-core machine.
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench_predicates
}
criterion_main!(benches);
