//! Replays the triangulation fuzz corpora, 3D and planar (seeds and every crash found, added there), through the
//! fuzz checks.

use std::path::Path;

/// Runs `check` on every file of `fuzz/corpus/<target>`; at least 20 of them.
fn replay(target: &str, check: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let file = entry.expect("entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| check(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "only {count} corpus files in {}", dir.display());
}

#[test]
fn triangulation_corpus() {
    replay("triangulation", monge_geometry::triangulation::fuzzing::check);
}

#[test]
fn planar_triangulation_corpus() {
    replay("planar_triangulation", monge_geometry::triangulation::fuzzing::check_planar);
}
