//! The checks the fuzz targets run, shared with the corpus-replay regression tests (feature `oracle`).
//!
//! Input bytes decode into a mode byte and little-endian `f64`s. The mode turns random floats into the
//! configurations that break predicates: exact copies of points, dyadic midpoints (exactly collinear/coplanar),
//! scaling by `2^k` towards overflow and into the subnormals, and points made orthogonal to a dyadic sphere. Every
//! answer (filter, double-double stage, exact stage, full predicate, perturbed predicate under permutation) is
//! checked against the rational oracle; a mismatch panics, which is what the fuzzer reports.

use crate::{exact, filter, oracle, refined, Sign};

/// The predicate family a fuzz input is decoded for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// orient2d and orient3d.
    Orient,
    /// incircle and insphere.
    Sphere,
    /// power_incircle and power_insphere.
    Power,
    /// The `_sos` variants of all six.
    Perturbed,
}

/// Decode up to `n` finite `f64` values from `data` after the mode byte, then shape them by the mode.
fn decode(data: &[u8], n: usize, dim: usize, weighted: bool) -> Option<(u8, Vec<f64>)> {
    let (&mode, rest) = data.split_first()?;
    let mut values: Vec<f64> = rest
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .filter(|x| x.is_finite())
        .take(n * (dim + usize::from(weighted)))
        .collect();
    if values.is_empty() {
        return None;
    }
    let width = dim + usize::from(weighted);
    let total = n * width;
    // Recycle the given values to fill the tuple, so short inputs still exercise every predicate.
    let mut i = 0;
    while values.len() < total {
        values.push(values[i]);
        i += 1;
    }
    let point = |v: &Vec<f64>, p: usize| v[p * width..(p + 1) * width].to_vec();
    match mode % 6 {
        0 => {}
        1 => {
            // Scale by 2^k, k in [-1100, 1100]: towards overflow or into the subnormals (rounding there is fine).
            let k = (i32::from(rest.first().copied().unwrap_or(0)) - 128) * 9;
            for (j, v) in values.iter_mut().enumerate() {
                let k = if weighted && j % width == dim { 2 * k } else { k };
                let s = 2f64.powi(k.clamp(-1000, 1000)) * 2f64.powi(k - k.clamp(-1000, 1000));
                *v *= s;
                if !v.is_finite() {
                    *v = 0.0;
                }
            }
        }
        2 => {
            // The last point is an exact copy of the first.
            let first = point(&values, 0);
            values[total - width..].copy_from_slice(&first);
        }
        3 => {
            // The last point is the midpoint of the first two (exact unless it underflows): collinear/coplanar.
            let (a, b) = (point(&values, 0), point(&values, 1));
            for c in 0..width {
                values[total - width + c] = a[c] * 0.5 + b[c] * 0.5;
            }
        }
        4 => {
            // Round every value to a small dyadic grid: lattice input with many exact degeneracies.
            for v in values.iter_mut() {
                *v = (*v * 8.0).round().clamp(-64.0, 64.0) / 8.0;
            }
        }
        _ => {
            // Weighted points orthogonal to the sphere (origin, 1) on a dyadic grid: w = |p|^2 - 1, exactly.
            for v in values.iter_mut() {
                *v = (*v * 16.0).round().clamp(-256.0, 256.0) / 16.0;
            }
            if weighted {
                for p in 0..n {
                    let d2: f64 = (0..dim).map(|c| values[p * width + c].powi(2)).sum();
                    values[p * width + dim] = d2 - 1.0;
                }
            }
        }
    }
    Some((mode, values))
}

fn at<const D: usize>(v: &[f64], i: usize) -> [f64; D] {
    std::array::from_fn(|c| v[i * D + c])
}

/// All stages of one predicate agree with the oracle: panics with the input otherwise.
macro_rules! check_stages {
    ($name:ident, $truth:expr, $($arg:expr),+) => {{
        let truth: Sign = $truth;
        let full = crate::$name($($arg),+);
        assert_eq!(full, truth, concat!(stringify!($name), " disagrees with the oracle on {:?}"), ($($arg),+));
        assert_eq!(exact::$name($($arg),+), truth, concat!("exact::", stringify!($name), " on {:?}"), ($($arg),+));
        if let Some(s) = filter::$name($($arg),+) {
            assert_eq!(s, truth, concat!("filter::", stringify!($name), " on {:?}"), ($($arg),+));
        }
        if let Some(s) = refined::$name($($arg),+) {
            assert_eq!(s, truth, concat!("refined::", stringify!($name), " on {:?}"), ($($arg),+));
        }
    }};
}

/// Permutations of 5 elements with their parities, for the antisymmetry checks.
fn permutations(n: usize) -> Vec<(Vec<usize>, bool)> {
    fn go(prefix: &mut Vec<usize>, n: usize, out: &mut Vec<(Vec<usize>, bool)>) {
        if prefix.len() == n {
            let inv =
                (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).filter(|&(i, j)| prefix[i] > prefix[j]).count();
            out.push((prefix.clone(), inv % 2 == 1));
            return;
        }
        for x in 0..n {
            if !prefix.contains(&x) {
                prefix.push(x);
                go(prefix, n, out);
                prefix.pop();
            }
        }
    }
    let mut out = Vec::new();
    go(&mut Vec::new(), n, &mut out);
    out
}

/// Check the perturbed predicate `f` on points `pts` (each `D` values) with ids: never zero for distinct ids,
/// equal to the unperturbed sign when that is non-zero, and flipping with the parity of every permutation.
fn check_perturbed<const D: usize, const P: usize>(
    pts: [[f64; D]; P],
    unperturbed: Sign,
    f: impl Fn([[f64; D]; P], [u32; P]) -> Sign,
) {
    let ids: [u32; P] = std::array::from_fn(|i| (i as u32) * 7 + 3);
    let base = f(pts, ids);
    assert_ne!(base, Sign::Zero, "perturbed sign is zero for distinct ids on {pts:?}");
    if unperturbed != Sign::Zero {
        assert_eq!(base, unperturbed, "perturbation changed a non-zero sign on {pts:?}");
    }
    // Every transposition, and every permutation for up to four points (5! = 120 would slow the fuzzer down
    // without testing more: transpositions generate the group and the predicate is a function of its arguments).
    let perms: Vec<(Vec<usize>, bool)> =
        permutations(P).into_iter().filter(|(p, _)| P <= 4 || (0..P).filter(|&i| p[i] != i).count() == 2).collect();
    for (perm, odd) in perms {
        let q: [[f64; D]; P] = std::array::from_fn(|i| pts[perm[i]]);
        let qi: [u32; P] = std::array::from_fn(|i| ids[perm[i]]);
        let expected = if odd { -base } else { base };
        assert_eq!(f(q, qi), expected, "perturbed sign not antisymmetric under {perm:?} on {pts:?}");
    }
}

/// Run the checks of `target` on one fuzz input. Inputs too short to decode are ignored.
pub fn check(target: Target, data: &[u8]) {
    match target {
        Target::Orient => {
            if let Some((_, v)) = decode(data, 3, 2, false) {
                let (a, b, c) = (at::<2>(&v, 0), at(&v, 1), at(&v, 2));
                check_stages!(orient2d, oracle::orient2d(a, b, c), a, b, c);
            }
            if let Some((_, v)) = decode(data, 4, 3, false) {
                let (a, b, c, d) = (at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3));
                check_stages!(orient3d, oracle::orient3d(a, b, c, d), a, b, c, d);
            }
        }
        Target::Sphere => {
            if let Some((_, v)) = decode(data, 4, 2, false) {
                let (a, b, c, d) = (at::<2>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3));
                check_stages!(incircle, oracle::incircle(a, b, c, d), a, b, c, d);
                let w = |p: [f64; 2]| [p[0], p[1], 0.0];
                assert_eq!(crate::power_incircle(w(a), w(b), w(c), w(d)), crate::incircle(a, b, c, d));
            }
            if let Some((_, v)) = decode(data, 5, 3, false) {
                let (a, b, c, d, e) = (at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3), at(&v, 4));
                check_stages!(insphere, oracle::insphere(a, b, c, d, e), a, b, c, d, e);
                let w = |p: [f64; 3]| [p[0], p[1], p[2], 0.0];
                assert_eq!(crate::power_insphere(w(a), w(b), w(c), w(d), w(e)), crate::insphere(a, b, c, d, e));
            }
        }
        Target::Power => {
            if let Some((_, v)) = decode(data, 4, 2, true) {
                let (a, b, c, d) = (at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3));
                check_stages!(power_incircle, oracle::power_incircle(a, b, c, d), a, b, c, d);
            }
            if let Some((_, v)) = decode(data, 5, 3, true) {
                let (a, b, c, d, e) = (at::<4>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3), at(&v, 4));
                check_stages!(power_insphere, oracle::power_insphere(a, b, c, d, e), a, b, c, d, e);
            }
        }
        Target::Perturbed => {
            if let Some((_, v)) = decode(data, 3, 2, false) {
                let p = [at::<2>(&v, 0), at(&v, 1), at(&v, 2)];
                check_perturbed(p, crate::orient2d(p[0], p[1], p[2]), |p, i| crate::orient2d_sos(p[0], p[1], p[2], i));
            }
            if let Some((_, v)) = decode(data, 4, 3, false) {
                let p = [at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3)];
                let s = crate::orient3d(p[0], p[1], p[2], p[3]);
                check_perturbed(p, s, |p, i| crate::orient3d_sos(p[0], p[1], p[2], p[3], i));
            }
            if let Some((_, v)) = decode(data, 4, 2, false) {
                let p = [at::<2>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3)];
                let s = crate::incircle(p[0], p[1], p[2], p[3]);
                check_perturbed(p, s, |p, i| crate::incircle_sos(p[0], p[1], p[2], p[3], i));
            }
            if let Some((_, v)) = decode(data, 5, 3, false) {
                let p = [at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3), at(&v, 4)];
                let s = crate::insphere(p[0], p[1], p[2], p[3], p[4]);
                check_perturbed(p, s, |p, i| crate::insphere_sos(p[0], p[1], p[2], p[3], p[4], i));
            }
            if let Some((_, v)) = decode(data, 4, 2, true) {
                let p = [at::<3>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3)];
                let s = crate::power_incircle(p[0], p[1], p[2], p[3]);
                check_perturbed(p, s, |p, i| crate::power_incircle_sos(p[0], p[1], p[2], p[3], i));
            }
            if let Some((_, v)) = decode(data, 5, 3, true) {
                let p = [at::<4>(&v, 0), at(&v, 1), at(&v, 2), at(&v, 3), at(&v, 4)];
                let s = crate::power_insphere(p[0], p[1], p[2], p[3], p[4]);
                check_perturbed(p, s, |p, i| crate::power_insphere_sos(p[0], p[1], p[2], p[3], p[4], i));
            }
        }
    }
}

/// Encode a tuple of values as a fuzz input with the given mode byte (for writing seed corpora).
pub fn encode(mode: u8, values: &[f64]) -> Vec<u8> {
    let mut out = vec![mode];
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}
