//! Fuzz target: the Off reader never panics, and what it accepts is a valid mesh that reads back identically
//! after being written (see `monge_geometry::io::fuzzing`); the seed corpus is `fuzz/corpus/read_off/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
use monge_geometry::io::{fuzzing::check, Format};

fuzz_target!(|data: &[u8]| check(Format::Off, data));
