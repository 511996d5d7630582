//! Replays the restricted-cells fuzz corpus (seeds and every crash found, added there) through the fuzz check.

mod common;

#[test]
fn restricted_cells_corpus() {
    common::replay("restricted_cells", 20, monge_geometry::restricted::fuzzing::check);
}

#[test]
fn restricted_far_corpus() {
    common::replay("restricted_far", 20, monge_geometry::restricted::fuzzing::check_far);
}
