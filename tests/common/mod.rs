//! Helpers shared by the integration tests (each test binary uses some of them).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The committed fuzz corpus `fuzz/corpus/NAME`.
pub fn corpus_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(name)
}

/// Runs `check` on every file of the corpus `name` (seeds and every crash found, which are added there), so that CI
/// catches regressions without a fuzzer; returns the outputs. A panic fails with the file's name, and fewer than
/// `min` files means the corpus went missing.
pub fn replay<T>(name: &str, min: usize, check: impl Fn(&[u8]) -> T + std::panic::RefUnwindSafe) -> Vec<T> {
    let dir = corpus_dir(name);
    let mut outputs = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let file = entry.expect("corpus entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        match std::panic::catch_unwind(|| check(&data)) {
            Ok(out) => outputs.push(out),
            Err(_) => panic!("fuzz regression on {}", file.display()),
        }
    }
    assert!(outputs.len() >= min, "only {} corpus files in {}", outputs.len(), dir.display());
    outputs
}
