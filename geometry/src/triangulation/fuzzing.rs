//! The check the triangulation fuzz target runs, shared with its corpus-replay test.
//!
//! Bytes decode into a mode and small coordinates: modes snap points to a coarse lattice (many coplanar and
//! cospherical subsets, coplanar hull faces), repeat points, put them on a sphere or a plane, or give them weights
//! that hide some. The triangulation must either be built and pass the exact validity checker, or fail with the
//! typed error for lower-dimensional input; it must never panic. It is then re-triangulated with weights changed
//! by the same bytes, which must give what a fresh build with those weights gives. Last, it is built again on 3
//! threads with every round of 8 points or more cut into slabs (`parallel.rs`), which must give the same result.

use super::{BuildOptions, RegularTriangulation, TriangulationError};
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
            let moved: Vec<f64> = t
                .weights()
                .iter()
                .zip(data[1..].chunks_exact(4))
                .map(|(w, chunk)| match chunk[1] % 5 {
                    0 => -4.0,
                    k => w + f64::from(chunk[2] as i8) / 64.0 * f64::from(k),
                })
                .collect();
            let warm = t.with_weights(&moved).expect("same input");
            if let Err(e) = warm.check() {
                panic!("invalid re-triangulation of {points:?} (weights {moved:?}): {e}");
            }
            let fresh = RegularTriangulation::new(&points, Some(&moved)).expect("same points");
            assert_eq!(warm.finite_tets(), fresh.finite_tets(), "re-triangulation of {points:?} with {moved:?}");
            assert_eq!(warm.hidden(), fresh.hidden(), "re-triangulation of {points:?} with {moved:?}");
        }
        Err(TriangulationError::Degenerate { .. }) => {}
        Err(e) => panic!("unexpected error {e} on {points:?}"),
    }
}
