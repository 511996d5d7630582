//! Arbitrary bytes as two tiny grid densities, then a few SQP iterations: a result or a typed error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::sqp::fuzzing::check(data);
});
