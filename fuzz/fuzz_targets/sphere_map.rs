#![no_main]
//! SEM/AOMT on small deformed or broken closed surfaces: a typed error or a map onto the sphere, never a panic.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::sphere::fuzzing::check(data);
});
