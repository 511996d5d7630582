//! Arbitrary bytes as two tiny compact densities and a forbidden mask, through both evolving-support solvers.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::spacetime::fuzzing::check_evolving(data);
});
