//! The planar regular triangulation against a brute-force oracle (`fuzzing::planar_brute_force`: a triangle is
//! regular exactly when no other point is in conflict with its power circle, under the same perturbation), on
//! random and degenerate weighted sets: cocircular grids, collinear rows, duplicates, mostly hidden sets. Large sets
//! are checked by the exact checker, and a reweighting against a fresh build.

use monge_geometry::triangulation::fuzzing::{planar_brute_force, sorted_triangles};
use monge_geometry::triangulation::{PlanarTriangulation, PointStatus, TriangulationError};
use rand::{Rng, SeedableRng};

const CORNERS: [[f64; 2]; 4] = [[-64.0, -64.0], [64.0, -64.0], [64.0, 64.0], [-64.0, 64.0]];

/// The corners first (indices 0..4), then `inner`.
fn with_corners(inner: &[[f64; 2]], inner_weights: &[f64]) -> (Vec<[f64; 2]>, Vec<f64>) {
    let points = CORNERS.iter().chain(inner).copied().collect();
    let weights = [0.0; 4].iter().chain(inner_weights).copied().collect();
    (points, weights)
}

fn compare(label: &str, inner: &[[f64; 2]], inner_weights: &[f64]) -> PlanarTriangulation {
    let (points, weights) = with_corners(inner, inner_weights);
    let t = PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).expect("enclosed points");
    t.check().unwrap_or_else(|e| panic!("{label}: {e}"));
    let got = sorted_triangles(&t);
    assert_eq!(got, planar_brute_force(&points, &weights), "{label}");
    for i in 0..points.len() as u32 {
        let used = got.iter().any(|tri| tri.contains(&i));
        assert_eq!(t.status(i) == PointStatus::Vertex, used, "{label}: point {i}");
    }
    t
}

#[test]
fn random_weighted_sets_match_the_brute_force_oracle() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut hidden = 0;
    for case in 0..60 {
        let n = rng.gen_range(1..24);
        let inner: Vec<[f64; 2]> = (0..n).map(|_| [rng.gen_range(-10.0..10.0), rng.gen_range(-10.0..10.0)]).collect();
        let spread = [0.0, 1.0, 30.0][case % 3];
        let weights: Vec<f64> = (0..n).map(|_| rng.gen_range(-spread..=spread)).collect();
        hidden += compare(&format!("case {case}"), &inner, &weights).hidden().len();
    }
    assert!(hidden > 30, "the weighted cases hide points ({hidden})");
}

#[test]
fn degenerate_sets_match_the_brute_force_oracle() {
    // An integer grid with equal weights: every unit square's four corners are cocircular.
    let grid: Vec<[f64; 2]> = (0..25).map(|k| [(k % 5) as f64, (k / 5) as f64]).collect();
    let t = compare("grid", &grid, &[0.0; 25]);
    assert_eq!(t.hidden(), Vec::<u32>::new());
    // Weights that keep the grid's cocircularity: w = |p|^2 + affine lifts every point onto one plane.
    let planar: Vec<f64> = grid.iter().map(|p| p[0] * p[0] + p[1] * p[1] - 3.0 * p[0] + 1.0).collect();
    compare("grid on one plane", &grid, &planar);
    // Collinear rows, and points on the diagonals of the corners' square.
    let rows: Vec<[f64; 2]> = (0..20).map(|k| [(k % 10) as f64 - 4.5, if k < 10 { 0.0 } else { 3.0 }]).collect();
    compare("rows", &rows, &[0.0; 20]);
    let diagonal: Vec<[f64; 2]> =
        (-6..7).map(|k| [k as f64, k as f64]).chain((1..5).map(|k| [k as f64, -k as f64])).collect();
    compare("diagonals", &diagonal, &vec![0.0; diagonal.len()]);
    // Duplicates: the heavier copy wins; with equal weights the larger index does (the
    // perturbation lowers the smaller index's weight most).
    let dup = [[1.0, 1.0], [1.0, 1.0], [2.0, -3.0], [2.0, -3.0], [-1.0, 0.5]];
    let t = compare("duplicates", &dup, &[0.0, 0.5, 0.0, 0.0, 0.0]);
    assert_eq!(t.status(4), PointStatus::Hidden);
    assert_eq!(t.status(5), PointStatus::Vertex);
    assert_eq!(t.status(6), PointStatus::Hidden);
    assert_eq!(t.status(7), PointStatus::Vertex);
    // Everything but one point hidden by a heavy one (its power undercuts theirs all over the corners' square).
    let crowd: Vec<[f64; 2]> = (0..15).map(|k| [(k as f64 * 0.7).sin(), (k as f64 * 1.3).cos()]).collect();
    let mut heavy = vec![0.0; 15];
    heavy[3] = 1e4;
    let t = compare("crowd", &crowd, &heavy);
    assert_eq!(t.hidden().len(), 14);
}

#[test]
fn large_sets_are_valid_and_reweighting_equals_a_fresh_build() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let n = 20_000;
    let inner: Vec<[f64; 2]> = (0..n).map(|_| [rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0)]).collect();
    let (points, weights) = with_corners(&inner, &vec![0.0; n]);
    let t = PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).unwrap();
    t.check().unwrap();
    assert_eq!(t.hidden(), Vec::<u32>::new());
    // Weights of the order of the squared spacing, then large ones: a fresh build and a reweighting agree.
    for scale in [1e-5, 1e-3] {
        let w: Vec<f64> = [0.0; 4].into_iter().chain((0..n).map(|_| rng.gen_range(-scale..scale))).collect();
        let again = t.with_weights(&w).unwrap();
        again.check().unwrap();
        let fresh = PlanarTriangulation::new(&points, &w, [0, 1, 2, 3]).unwrap();
        assert_eq!(sorted_triangles(&again), sorted_triangles(&fresh));
        assert_eq!(again.hidden(), fresh.hidden());
        assert!(!fresh.hidden().is_empty() || scale < 1e-4, "large weights hide points");
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let (points, weights) = with_corners(&[[0.0, 0.0], [70.0, 0.0]], &[0.0, 0.0]);
    assert_eq!(
        PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).unwrap_err(),
        TriangulationError::NotEnclosed { index: 5, position: [70.0, 0.0] }
    );
    let (points, weights) = with_corners(&[[0.0, 0.0], [64.0, 0.0]], &[0.0, 0.0]);
    assert!(matches!(
        PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]),
        Err(TriangulationError::NotEnclosed { index: 5, .. })
    ));
    let (points, weights) = with_corners(&[[0.0, 0.0]], &[0.0]);
    assert_eq!(
        PlanarTriangulation::new(&points, &weights, [0, 3, 2, 1]).unwrap_err(),
        TriangulationError::CornersNotConvex { corners: [0, 3, 2, 1] }
    );
    assert!(matches!(
        PlanarTriangulation::new(&points, &weights, [0, 1, 2, 2]),
        Err(TriangulationError::BadCorner { corner: 2, .. })
    ));
    assert!(matches!(
        PlanarTriangulation::new(&points, &weights, [0, 1, 2, 9]),
        Err(TriangulationError::BadCorner { corner: 9, .. })
    ));
    assert_eq!(
        PlanarTriangulation::new(&points, &weights[..4], [0, 1, 2, 3]).unwrap_err(),
        TriangulationError::WeightCount { points: 5, weights: 4 }
    );
    let mut bad = weights.clone();
    bad[4] = f64::NAN;
    assert_eq!(
        PlanarTriangulation::new(&points, &bad, [0, 1, 2, 3]).unwrap_err(),
        TriangulationError::NonFinite { index: 4 }
    );
    let t = PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).unwrap();
    assert_eq!(t.with_weights(&bad).unwrap_err(), TriangulationError::NonFinite { index: 4 });
}
