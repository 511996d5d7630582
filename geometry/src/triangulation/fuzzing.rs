//! The checks the triangulation fuzz targets run (3D: [`check`]; planar: [`check_planar`]), shared with their
//! corpus-replay tests.
//!
//! Bytes decode into a mode and small coordinates: modes snap points to a coarse lattice (many coplanar and
//! cospherical subsets, coplanar hull faces), repeat points, put them on a sphere or a plane, or give them weights
//! that hide some. The triangulation must either be built and pass the exact validity checker, or fail with the
//! typed error for lower-dimensional input; it must never panic. It is then re-triangulated with weights changed
//! by the same bytes, which must give what a fresh build with those weights gives. Last, it is built again on 3
//! threads with every round of 8 points or more cut into slabs (`parallel.rs`), which must give the same result.

use super::{BuildOptions, PlanarTriangulation, PointStatus, RegularTriangulation, TriangulationError};
use monge_predicates::{orient2d, power_incircle_laguerre_sos, Sign};
use std::sync::OnceLock;

/// The pool of the parallel rebuild, made once (a pool per input would spend the fuzzer's time starting threads).
fn three_threads() -> &'static rayon::ThreadPool {
    static POOL: OnceLock<rayon::ThreadPool> = OnceLock::new();
    POOL.get_or_init(|| rayon::ThreadPoolBuilder::new().num_threads(3).build().expect("three threads"))
}

/// Decode `data` into points and weights (at most 200 points).
pub fn decode(data: &[u8]) -> (Vec<[f64; 3]>, Option<Vec<f64>>) {
    let Some((&mode, rest)) = data.split_first() else { return (Vec::new(), None) };
    let mut points = Vec::new();
    let mut weights = Vec::new();
    for chunk in rest.chunks_exact(4).take(200) {
        let c = |k: usize| f64::from(chunk[k] as i8);
        match mode % 5 {
            // Coarse lattice: many exact degeneracies.
            0 => points.push([c(0) % 4.0, c(1) % 4.0, c(2) % 4.0]),
            // Fine values, with repeats of earlier points.
            1 => {
                if chunk[3] % 4 == 0 && !points.is_empty() {
                    let p = points[chunk[3] as usize % points.len()];
                    points.push(p);
                } else {
                    points.push([c(0) / 7.0, c(1) / 3.0, c(2) / 5.0]);
                }
            }
            // Integer points of the sphere x^2 + y^2 + z^2 = 2 (exactly cospherical) and random ones.
            2 => {
                let s = [[1.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]][chunk[0] as usize % 3];
                let signs = [
                    if chunk[1] & 1 == 0 { 1.0 } else { -1.0 },
                    if chunk[1] & 2 == 0 { 1.0 } else { -1.0 },
                    if chunk[1] & 4 == 0 { 1.0 } else { -1.0 },
                ];
                points.push([s[0] * signs[0], s[1] * signs[1], s[2] * signs[2]]);
            }
            // Mostly coplanar: z = 0 for most points.
            3 => points.push([c(0), c(1), if chunk[2] % 8 == 0 { c(3) } else { 0.0 }]),
            // Lattice with weights.
            _ => points.push([c(0) % 5.0, c(1) % 5.0, c(2) % 5.0]),
        }
        weights.push(f64::from(chunk[3] % 8) / 4.0);
    }
    let weighted = mode % 5 == 4 || mode & 0x80 != 0;
    (points, weighted.then_some(weights))
}

/// Build and check; panics (which the fuzzer reports) on an invalid triangulation or an unexpected error.
pub fn check(data: &[u8]) {
    let (points, weights) = decode(data);
    let built = RegularTriangulation::new(&points, weights.as_deref());
    let options = BuildOptions { parallel_round: 8 };
    let parallel = three_threads().install(|| RegularTriangulation::new_with(&points, weights.as_deref(), &options));
    match (&built, &parallel) {
        (Ok(t), Ok(p)) => {
            if let Err(e) = p.check() {
                panic!("invalid parallel triangulation of {points:?} (weights {weights:?}): {e}");
            }
            assert_eq!(p.finite_tets(), t.finite_tets(), "parallel build of {points:?} (weights {weights:?})");
            assert_eq!(p.hidden(), t.hidden(), "parallel build of {points:?} (weights {weights:?})");
        }
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "the same error on 1 and 3 threads"),
        _ => panic!("1 and 3 threads disagree on {points:?}: {:?} vs {:?}", built.is_ok(), parallel.is_ok()),
    }
    match built {
        Ok(t) => {
            if let Err(e) = t.check() {
                panic!("invalid triangulation of {points:?} (weights {weights:?}): {e}");
            }
            // Rebuilding with the same weights through the reuse path gives the same result.
            let again = t.with_weights(t.weights()).expect("same input");
            assert_eq!(again.finite_tets(), t.finite_tets());
            // New weights from the same bytes (each point's weight moved by its second byte; a fifth of them
            // hidden hard), repaired from this triangulation: identical to a fresh build with them.
            let moved = moved_weights(t.weights(), data);
            let warm = t.with_weights(&moved).expect("same input");
            if let Err(e) = warm.check() {
                panic!("invalid re-triangulation of {points:?} (weights {moved:?}): {e}");
            }
            let fresh = RegularTriangulation::new(&points, Some(&moved)).expect("same points");
            assert_eq!(warm.finite_tets(), fresh.finite_tets(), "re-triangulation of {points:?} with {moved:?}");
            assert_eq!(warm.hidden(), fresh.hidden(), "re-triangulation of {points:?} with {moved:?}");
            // Refusing hidden points (the repair stops at the first 4-1 flip hiding one of the first `keep`):
            // refused exactly when the fresh build hides one, else the same triangulation.
            let hidden = fresh.hidden();
            for keep in [points.len(), points.len() / 2] {
                let kept = t.with_weights_unless_hiding(&moved, keep).expect("same input");
                let refused = hidden.iter().any(|&i| (i as usize) < keep);
                assert_eq!(kept.is_none(), refused, "refusing points below {keep} hidden of {points:?} with {moved:?}");
                if let Some(k) = kept {
                    assert_eq!(
                        k.finite_tets(),
                        fresh.finite_tets(),
                        "kept re-triangulation of {points:?} with {moved:?}"
                    );
                }
            }
        }
        Err(TriangulationError::Degenerate { .. }) => {}
        Err(e) => panic!("unexpected error {e} on {points:?}"),
    }
}

/// New weights from the bytes that made the points (both layouts spend 4 bytes a point after the mode byte): each
/// weight moved by the point's third byte times its second modulo 5, or lowered hard to -4 when that is 0.
fn moved_weights(weights: &[f64], data: &[u8]) -> Vec<f64> {
    weights
        .iter()
        .zip(data.get(1..).unwrap_or_default().chunks_exact(4))
        .map(|(w, chunk)| match chunk[1] % 5 {
            0 => -4.0,
            k => w + f64::from(chunk[2] as i8) / 64.0 * f64::from(k),
        })
        .collect()
}

/// A triangle rotated so that its smallest index comes first (the orientation is kept).
pub fn canonical_triangle(v: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| v[k]).expect("three corners");
    [v[k], v[(k + 1) % 3], v[(k + 2) % 3]]
}

/// The triangles of `t` in canonical form, sorted.
pub fn sorted_triangles(t: &PlanarTriangulation) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = t.triangles().map(canonical_triangle).collect();
    v.sort_unstable();
    v
}

/// The planar regular triangulation by brute force, as [`sorted_triangles`] lists it: every counter-clockwise
/// triple with no other point in conflict with its power circle (under the perturbation of
/// [`power_incircle_laguerre_sos`]; generic, so these triangles are exactly those of the regular triangulation).
/// `O(n^4)`: for a few dozen points.
pub fn planar_brute_force(points: &[[f64; 2]], weights: &[f64]) -> Vec<[u32; 3]> {
    let n = points.len() as u32;
    let w = |i: u32| [points[i as usize][0], points[i as usize][1], weights[i as usize]];
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let v = match orient2d(points[i as usize], points[j as usize], points[k as usize]) {
                    Sign::Positive => [i, j, k],
                    Sign::Negative => [i, k, j],
                    Sign::Zero => continue,
                };
                let ids = |l: u32| [v[0], v[1], v[2], l];
                if (0..n)
                    .filter(|l| !v.contains(l))
                    .all(|l| power_incircle_laguerre_sos(w(v[0]), w(v[1]), w(v[2]), w(l), ids(l)) == Sign::Negative)
                {
                    out.push(canonical_triangle(v));
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Decode `data` into planar points and weights for [`check_planar`] (at most 200 points, coordinates in
/// `[-128, 127]`, so the corners at `±256` enclose them): a coarse lattice (cocircular and collinear subsets), fine
/// values with repeats of earlier points, points on two lines, or the lattice with weights that hide some.
pub fn decode_planar(data: &[u8]) -> (Vec<[f64; 2]>, Vec<f64>) {
    let Some((&mode, rest)) = data.split_first() else { return (Vec::new(), Vec::new()) };
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut weights = Vec::new();
    for chunk in rest.chunks_exact(4).take(200) {
        let c = |k: usize| f64::from(chunk[k] as i8);
        let p = match mode % 4 {
            0 => [c(0) % 4.0, c(1) % 4.0],
            1 if chunk[3] % 4 == 0 && !points.is_empty() => points[chunk[3] as usize % points.len()],
            1 => [c(0) / 7.0, c(1) / 3.0],
            2 => {
                let t = c(0) / 8.0;
                if chunk[1] & 1 == 0 {
                    [t, t / 2.0]
                } else {
                    [t, 3.0 - t]
                }
            }
            _ => [c(0) % 5.0, c(1) % 5.0],
        };
        points.push(p);
        weights.push(if mode % 4 == 3 || mode & 0x80 != 0 { f64::from(chunk[2] % 8) / 4.0 } else { 0.0 });
    }
    (points, weights)
}

/// Build the planar triangulation of [`decode_planar`]'s points inside corners at `±256` and check it: the exact
/// checker, a brute-force comparison for up to 12 points (a triangle is regular exactly when no other point is in
/// conflict with its power circle), and a reweighting by the same bytes against a fresh build. Panics (which the
/// fuzzer reports) on any disagreement.
pub fn check_planar(data: &[u8]) {
    let (inner, inner_weights) = decode_planar(data);
    let corners = [[-256.0, -256.0], [256.0, -256.0], [256.0, 256.0], [-256.0, 256.0]];
    let points: Vec<[f64; 2]> = corners.iter().chain(&inner).copied().collect();
    let weights: Vec<f64> = [0.0; 4].iter().chain(&inner_weights).copied().collect();
    let t = PlanarTriangulation::new(&points, &weights, [0, 1, 2, 3]).expect("enclosed finite points");
    if let Err(e) = t.check() {
        panic!("invalid planar triangulation of {inner:?} (weights {inner_weights:?}): {e}");
    }
    if inner.len() <= 12 {
        let expected = planar_brute_force(&points, &weights);
        assert_eq!(sorted_triangles(&t), expected, "planar triangulation of {inner:?} (weights {inner_weights:?})");
        for i in 0..points.len() as u32 {
            let used = expected.iter().any(|v| v.contains(&i));
            assert_eq!(t.status(i) == PointStatus::Vertex, used, "status of point {i} of {inner:?}");
        }
    }
    // New weights from the same bytes: each point's weight moved by its second byte, a fifth of them lowered hard.
    let moved: Vec<f64> = [0.0; 4].into_iter().chain(moved_weights(&inner_weights, data)).collect();
    let again = t.with_weights(&moved).expect("finite weights");
    if let Err(e) = again.check() {
        panic!("invalid planar re-triangulation of {inner:?} (weights {moved:?}): {e}");
    }
    let fresh = PlanarTriangulation::new(&points, &moved, [0, 1, 2, 3]).expect("same points");
    assert_eq!(
        sorted_triangles(&again),
        sorted_triangles(&fresh),
        "planar re-triangulation of {inner:?} with {moved:?}"
    );
    assert_eq!(again.hidden(), fresh.hidden());
}
