//! Fuzz target: restricted Laguerre cells of sites translated up to 1e12 away from small lattice soups, with weights
//! of the squared offset's order, must still partition the soup (see `monge_geometry::restricted::fuzzing`); seed
//! corpus in `fuzz/corpus/restricted_far/`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| monge_geometry::restricted::fuzzing::check_far(data));
