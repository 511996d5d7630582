//! Replays the committed fuzz corpora (seed inputs and every crash ever found, which are added there) through the
//! same checks the fuzz targets run, so CI catches regressions without a fuzzer.

use monge_predicates::fuzzing::{check, Target};
use std::path::Path;

fn replay(dir: &str, target: Target) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(dir);
    let mut count = 0;
    for entry in std::fs::read_dir(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
        let file = entry.expect("corpus entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| check(target, &data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "{}: only {count} corpus files", path.display());
}

#[test]
fn orient_corpus() {
    replay("predicates_orient", Target::Orient);
}

#[test]
fn sphere_corpus() {
    replay("predicates_sphere", Target::Sphere);
}

#[test]
fn power_corpus() {
    replay("predicates_power", Target::Power);
}

#[test]
fn perturbed_corpus() {
    replay("predicates_sos", Target::Perturbed);
}
