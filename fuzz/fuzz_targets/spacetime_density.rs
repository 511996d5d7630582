//! Arbitrary bytes as a PNG or `.npy` density, then a tiny space-time transport: never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::spacetime::fuzzing::check(data);
});
