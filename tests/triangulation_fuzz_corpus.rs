//! Replays the triangulation fuzz corpora, 3D and planar (seeds and every crash found, added there), through the
//! fuzz checks.

use std::path::Path;

#[test]
fn triangulation_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/triangulation");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let file = entry.expect("entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| monge_geometry::triangulation::fuzzing::check(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "only {count} corpus files");
}

#[test]
fn planar_triangulation_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/planar_triangulation");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let file = entry.expect("entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| monge_geometry::triangulation::fuzzing::check_planar(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "only {count} corpus files");
}
