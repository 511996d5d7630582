//! Fuzz target: planar regular triangulations of degenerate weighted point sets must pass the exact validity
//! checker and a brute-force comparison (see `monge_geometry::triangulation::fuzzing::check_planar`); seed corpus
//! in `fuzz/corpus/planar_triangulation/`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| monge_geometry::triangulation::fuzzing::check_planar(data));
