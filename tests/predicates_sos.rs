//! Symbolic perturbation: never `Zero` for distinct indices, antisymmetric under every permutation of the
//! arguments (with their indices), equal to the unperturbed sign whenever that is non-zero, and keyed by index only.

use monge_predicates::families::{tuple, Family, SplitMix64};
use monge_predicates::fuzzing::{check, encode, Target};
use monge_predicates::*;

#[test]
fn perturbed_predicates_on_every_family_satisfy_the_sos_properties() {
    // `fuzzing::check` asserts all three properties (over all 120 permutations for five points) for every predicate.
    for family in Family::ALL {
        let mut rng = SplitMix64::new(31 + family as u64);
        for _ in 0..40 {
            for (n, dim, weighted) in [(4, 3, false), (5, 3, false), (5, 3, true)] {
                let t = tuple(&mut rng, family, n, dim, weighted);
                check(Target::Perturbed, &encode(0, &t));
            }
        }
    }
}

#[test]
fn coincident_points_with_distinct_indices_are_resolved() {
    let p = [0.25, -3.0, 7.5];
    let w = [0.25, -3.0, 7.5, 1.0];
    assert_eq!(orient3d(p, p, p, p), Sign::Zero);
    let s = orient3d_sos(p, p, p, p, [4, 1, 9, 2]);
    assert_ne!(s, Sign::Zero);
    assert_eq!(orient3d_sos(p, p, p, p, [1, 4, 9, 2]), -s);
    assert_ne!(insphere_sos(p, p, p, p, p, [0, 1, 2, 3, 4]), Sign::Zero);
    assert_ne!(power_insphere_sos(w, w, w, w, w, [5, 6, 7, 8, 9]), Sign::Zero);
    let q = [1.0, 1.0];
    assert_ne!(orient2d_sos(q, q, q, [0, 1, 2]), Sign::Zero);
    assert_ne!(incircle_sos(q, q, q, q, [0, 1, 2, 3]), Sign::Zero);
    assert_ne!(power_incircle_sos([1.0, 1.0, 0.5], [1.0, 1.0, 0.5], [1.0, 1.0, 0.5], [1.0, 1.0, 0.5], [3, 2, 1, 0]), Sign::Zero);
}

#[test]
fn a_repeated_index_is_the_same_point_and_gives_zero() {
    let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    assert_eq!(orient3d_sos(a, b, c, a, [0, 1, 2, 0]), Sign::Zero);
}

#[test]
fn the_answer_depends_on_the_indices_not_on_the_call() {
    // Five exactly cospherical points: the perturbed answer is a function of (points, indices) only, and shifting
    // every index by the same amount (same order) changes nothing.
    let (a, b, c, d, e) = ([3.0, 4.0, 12.0], [5.0, 12.0, 0.0], [-12.0, 0.0, 5.0], [0.0, -13.0, 0.0], [4.0, -3.0, -12.0]);
    assert_eq!(insphere(a, b, c, d, e), Sign::Zero);
    let s = insphere_sos(a, b, c, d, e, [0, 1, 2, 3, 4]);
    assert_eq!(insphere_sos(a, b, c, d, e, [10, 11, 12, 13, 14]), s);
    assert_eq!(insphere_sos(a, b, c, d, e, [0, 1, 2, 3, 4]), s);
    // The lowest index is perturbed most: changing which point has it may change the answer, but every answer is
    // non-zero and flips under a transposition of two arguments with their indices.
    for ids in [[4, 3, 2, 1, 0], [2, 0, 4, 1, 3]] {
        let t = insphere_sos(a, b, c, d, e, ids);
        assert_ne!(t, Sign::Zero);
        assert_eq!(insphere_sos(b, a, c, d, e, [ids[1], ids[0], ids[2], ids[3], ids[4]]), -t);
    }
}
