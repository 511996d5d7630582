//! Replays the committed `sqp_grid` fuzz corpus through the fuzz target's check, and checks that the corpus reaches
//! the cases it was written for (a solve, and each typed refusal).

use monge_transport::sqp::{solve, SqpError, SqpOptions};

mod common;

#[test]
fn sqp_grid_corpus() {
    common::replay("sqp_grid", 12, monge_transport::sqp::fuzzing::check);
}

#[test]
fn the_typed_refusals_the_corpus_aims_at() {
    let o = SqpOptions::default();
    assert!(matches!(solve(&[1.0; 4], &[1.0; 4], &[1, 4], &o), Err(SqpError::BadGrid { .. })));
    assert!(matches!(solve(&[1.0, 0.0, 1.0, 1.0], &[1.0; 4], &[2, 2], &o), Err(SqpError::Zero { .. })));
    assert!(matches!(solve(&[1.0, -1.0, 1.0, 1.0], &[1.0; 4], &[2, 2], &o), Err(SqpError::Negative { .. })));
    assert!(matches!(solve(&[1.0, f64::NAN, 1.0, 1.0], &[1.0; 4], &[2, 2], &o), Err(SqpError::NonFinite { .. })));
    assert!(matches!(solve(&[1.0; 3], &[1.0; 4], &[2, 2], &o), Err(SqpError::SizeMismatch { .. })));
    // Equal densities: the identity map, W2^2 = 0.
    let r = solve(&[1.0; 9], &[1.0; 9], &[3, 3], &o).unwrap();
    assert!(r.w2_squared.abs() < 1e-12 && (r.min_jacobian - 1.0).abs() < 1e-9, "{} {}", r.w2_squared, r.min_jacobian);
}
