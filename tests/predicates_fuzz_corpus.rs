//! Replays the committed fuzz corpora (seed inputs and every crash ever found, which are added there) through the
//! same checks the fuzz targets run, so CI catches regressions without a fuzzer.

use monge_predicates::fuzzing::{check, Target};

mod common;

fn replay(dir: &str, target: Target) {
    common::replay(dir, 20, |data| check(target, data));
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
