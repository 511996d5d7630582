//! Fuzz target: every stage of the sos predicates against the big-rational oracle
//! (see `monge_predicates::fuzzing`); the seed corpus is `fuzz/corpus/predicates_sos/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
use monge_predicates::fuzzing::{check, Target};

fuzz_target!(|data: &[u8]| check(Target::Perturbed, data));
