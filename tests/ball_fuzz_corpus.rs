//! Replays the `ball_vsem` fuzz corpus (seeds and every crash found, added there) through the fuzz check.

mod common;

#[test]
fn ball_vsem_corpus() {
    let mapped = common::replay("ball_vsem", 12, monge_transport::volume::fuzzing::check);
    let (ok, count) = (mapped.iter().filter(|&&m| m).count(), mapped.len());
    assert!(ok >= 2 && ok < count, "the corpus should hold both mappable and rejected meshes ({ok} of {count} mapped)");
}
