//! Small random soups and point sets through Algorithm 1: a converged solution or a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::semi_discrete::fuzzing::check(data);
});
