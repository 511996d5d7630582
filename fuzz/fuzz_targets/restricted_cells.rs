//! Fuzz target: restricted Laguerre cells of lattice-snapped sites on small lattice soups must partition every
//! simplex (see `monge_geometry::restricted::fuzzing`); seed corpus in `fuzz/corpus/restricted_cells/`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| monge_geometry::restricted::fuzzing::check(data));
