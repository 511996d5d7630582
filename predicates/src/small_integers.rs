//! Exact floating-point evaluation for small integer inputs (lattices, voxel grids).
//!
//! On an integer lattice most tests are exact ties: the filter cannot decide a zero, and the exact stage evaluates
//! the determinant in big integers. But when every input is an integer and the translated entries are small, every
//! intermediate of the filter's own evaluation is an integer below `2^53`, so the `f64` value *is* the exact
//! determinant, zero included. The bounds, for the evaluation order of `poly.rs`:
//!
//! - inputs: integers of magnitude at most `2^52`, so a difference of two is exact (at most `2^53`);
//! - orientation, differences at most `2^16`: 2x2 minors at most `2^33`, the 3x3 expansion at most `3 * 2^49`;
//! - power test, coordinate differences at most `2^9` and weight differences at most `2^18`: lifts at most
//!   `3 * 2^18 + 2^18 = 2^20`, 2x2 minors at most `2^19`, 3x3 minors at most `3 * 2^28`, and the four products
//!   of the expansion along the lift column at most `3 * 2^48` each, their sum at most `3 * 2^50`.

use crate::poly::{det3, det4, power_lift3};
use crate::Sign;

/// Whether `x` is an integer of magnitude at most `2^52`.
#[inline]
fn integer(x: f64) -> bool {
    x.abs() <= 4_503_599_627_370_496.0 && x == x.trunc()
}

/// The exact sign of [`crate::orient3d`] when the inputs are integers whose differences are at most `2^16`.
pub(crate) fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<Sign> {
    const LIMIT: f64 = 65_536.0;
    if ![a, b, c, d].iter().flatten().all(|&x| integer(x)) {
        return None;
    }
    let t: [[f64; 3]; 3] = [a, b, c].map(|p| std::array::from_fn(|k| p[k] - d[k]));
    if t.iter().flatten().any(|x| x.abs() > LIMIT) {
        return None;
    }
    Some(Sign::of_f64(det3(t.each_ref().map(|r| [&r[0], &r[1], &r[2]]))))
}

/// The exact sign of [`crate::power_insphere`] when the inputs are integers whose coordinate differences are at most
/// `2^9` and weight differences at most `2^18`.
pub(crate) fn power_insphere(a: [f64; 4], b: [f64; 4], c: [f64; 4], d: [f64; 4], e: [f64; 4]) -> Option<Sign> {
    const LIMIT: f64 = 512.0;
    const WEIGHT_LIMIT: f64 = 262_144.0;
    if ![a, b, c, d, e].iter().flatten().all(|&x| integer(x)) {
        return None;
    }
    let t: [[f64; 4]; 4] = [a, b, c, d].map(|p| std::array::from_fn(|k| p[k] - e[k]));
    if t.iter().any(|r| r[..3].iter().any(|x| x.abs() > LIMIT) || r[3].abs() > WEIGHT_LIMIT) {
        return None;
    }
    let lift: [f64; 4] = t.map(|r| power_lift3(&r[0], &r[1], &r[2], &r[3]));
    Some(Sign::of_f64(det4(std::array::from_fn(|i| [&t[i][0], &t[i][1], &t[i][2], &lift[i]]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*, integers in [-m, m].
    struct Rng(u64);
    impl Rng {
        fn int(&mut self, m: i64) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) % (2 * m as u64 + 1)) as f64 - m as f64
        }
    }

    #[test]
    fn small_integer_evaluations_are_the_exact_signs() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let (mut zeros, mut power_zeros) = (0, 0);
        for case in 0..20_000 {
            // Small lattices (many exact ties), up to the limits, with an offset far from the origin.
            let m = [2, 5, 255, 256][case % 4];
            let offset = [0.0, 1e9, -3.0e15, 7.0][case % 4];
            let p: [[f64; 4]; 5] = std::array::from_fn(|_| {
                [offset + rng.int(m), rng.int(m), offset + rng.int(m), if case % 3 == 0 { 0.0 } else { rng.int(m * m) }]
            });
            let o = orient3d(
                [p[0][0], p[0][1], p[0][2]],
                [p[1][0], p[1][1], p[1][2]],
                [p[2][0], p[2][1], p[2][2]],
                [p[3][0], p[3][1], p[3][2]],
            );
            let want = crate::exact::orient3d(
                [p[0][0], p[0][1], p[0][2]],
                [p[1][0], p[1][1], p[1][2]],
                [p[2][0], p[2][1], p[2][2]],
                [p[3][0], p[3][1], p[3][2]],
            );
            assert_eq!(o, Some(want), "case {case}");
            zeros += usize::from(want == Sign::Zero);
            let s = power_insphere(p[0], p[1], p[2], p[3], p[4]);
            let want = crate::exact::power_insphere(p[0], p[1], p[2], p[3], p[4]);
            assert_eq!(s, Some(want), "case {case}: {p:?}");
            power_zeros += usize::from(want == Sign::Zero);
        }
        assert!(zeros > 500 && power_zeros > 100, "ties exercised: {zeros} {power_zeros}");
        // Outside the domain: not integers, or too far apart.
        assert_eq!(orient3d([0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]), None);
        let far = [[0.0, 0.0, 0.0, 0.0], [513.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0; 4]];
        assert_eq!(power_insphere(far[0], far[1], far[2], far[3], far[4]), None);
    }
}
