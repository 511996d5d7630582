//! Replays the triangulation fuzz corpora, 3D and planar (seeds and every crash found, added there), through the
//! fuzz checks.

mod common;

#[test]
fn triangulation_corpus() {
    common::replay("triangulation", 20, monge_geometry::triangulation::fuzzing::check);
}

#[test]
fn planar_triangulation_corpus() {
    common::replay("planar_triangulation", 20, monge_geometry::triangulation::fuzzing::check_planar);
}
