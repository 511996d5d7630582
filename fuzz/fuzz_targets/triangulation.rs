//! Fuzz target: regular triangulations of degenerate point sets must pass the exact validity checker
//! (see `monge_geometry::triangulation::fuzzing`); seed corpus in `fuzz/corpus/triangulation/`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| monge_geometry::triangulation::fuzzing::check(data));
