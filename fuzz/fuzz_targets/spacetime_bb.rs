//! Arbitrary bytes as two densities on a 1D or 2D box, through Solver A with and without its multilevel start.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = monge_transport::spacetime::fuzzing::check_bb(data);
});
