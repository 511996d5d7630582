//! Replays the semi-discrete fuzz corpus (seeds and any crash found, added there) through the fuzz check.

mod common;

#[test]
fn semi_discrete_corpus() {
    common::replay("semi_discrete", 20, monge_transport::semi_discrete::fuzzing::check);
}

#[test]
fn semi_discrete_multigrid_corpus() {
    common::replay("semi_discrete_multigrid", 7, monge_transport::semi_discrete::fuzzing::check_multigrid);
}

/// Random inputs through the fuzz check (a poor man's fuzzer for machines without cargo-fuzz): run with
/// `cargo test --test semi_discrete_fuzz_corpus -- --ignored`.
#[test]
#[ignore]
fn semi_discrete_random_inputs() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    for case in 0..3000 {
        let n = rng.gen_range(3..160);
        let data: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
        let outcome = std::panic::catch_unwind(|| monge_transport::semi_discrete::fuzzing::check(&data));
        assert!(outcome.is_ok(), "case {case}: {data:?}");
    }
}

