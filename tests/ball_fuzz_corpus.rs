//! Replays the `ball_vsem` fuzz corpus (seeds and every crash found, added there) through the fuzz check.

use std::path::Path;

#[test]
fn ball_vsem_corpus() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/ball_vsem");
    let (mut count, mut ok) = (0, 0);
    for entry in std::fs::read_dir(&dir).expect("corpus directory") {
        let file = entry.expect("entry").path();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| monge_transport::volume::fuzzing::check(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        ok += outcome.unwrap() as usize;
        count += 1;
    }
    assert!(count >= 12, "only {count} corpus files");
    assert!(ok >= 2 && ok < count, "the corpus should hold both mappable and rejected meshes ({ok} of {count} mapped)");
}
