//! Replays the `sphere_map` fuzz corpus (seeds and every crash found, added there) through the fuzz check.

mod common;

#[test]
fn sphere_map_corpus() {
    let mapped = common::replay("sphere_map", 6, monge_transport::sphere::fuzzing::check);
    let (ok, count) = (mapped.iter().filter(|&&m| m).count(), mapped.len());
    assert!(
        ok >= 2 && ok < count,
        "the corpus should hold both mappable and rejected surfaces ({ok} of {count} mapped)"
    );
}
