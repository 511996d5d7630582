#![no_main]
//! VSEM on small perturbed / broken tet meshes: a typed error or a finite map, never a panic.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::volume::fuzzing::check(data);
});
