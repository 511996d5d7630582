//! Criterion bench of the exact predicates: monge vs `robust` vs `geometry-predicates`
//! (monge alone for the power tests), on uniform and near-degenerate input.
//!
//! `cargo bench --bench predicates [-- FILTER]`, e.g. `-- insphere/near-cospherical`.
//! The reported time is per predicate call: each sample evaluates a batch of precomputed tuples
//! and the total is divided by the batch size. For the comparison against CGAL see
//! benches/compare_predicates.sh.

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use common::{eval, generate, Impl, Pred, Tuples};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// Large enough to amortise the loop overhead and to mix many configurations (branch predictors
/// would otherwise learn one tuple's path), small enough to stay in L1/L2.
const BATCH: usize = 1024;

fn bench_predicates(c: &mut Criterion) {
    for pred in Pred::ALL {
        for &family in pred.families() {
            let tuples = Tuples::new(pred, &generate(pred, family, BATCH));
            let mut out = vec![0i8; BATCH];
            let mut group = c.benchmark_group(format!("{}/{}", pred.name(), family.name(pred)));
            for imp in Impl::ALL.into_iter().filter(|i| i.has(pred)) {
                group.bench_function(BenchmarkId::from_parameter(imp.name()), |b| {
                    b.iter_custom(|iters| {
                        let start = Instant::now();
                        for _ in 0..iters {
                            eval(pred, imp, black_box(&tuples), &mut out);
                            black_box(&mut out);
                        }
                        // Per call, so the figures read directly as ns per predicate.
                        start.elapsed() / BATCH as u32
                    })
                });
            }
            group.finish();
        }
    }
}

criterion_group! {
    name = benches;
    // ~40 benchmarks: short windows keep the whole run near two minutes on a 2-core machine.
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench_predicates
}
criterion_main!(benches);
