//! Replays the restricted-cells fuzz corpus (seeds and every crash found, added there) through the fuzz check.

use std::path::Path;

#[test]
fn restricted_cells_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/restricted_cells");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let file = entry.expect("entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| monge_geometry::restricted::fuzzing::check(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "only {count} corpus files");
}
