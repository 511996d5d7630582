//! Solver A's pointwise proximal map on arbitrary finite inputs: it returns, and returns the root of its cubic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::spacetime::fuzzing::check_prox(data);
});
