//! Random connected weighted graphs through the multigrid-preconditioned CG of the Newton system: a solution that
//! meets its tolerance on any thread count, or an error on every thread count; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    monge_transport::semi_discrete::fuzzing::check_multigrid(data);
});
