//! Symbolic perturbation (Simulation of Simplicity, Edelsbrunner and Mücke 1990) keyed by point indices.
//!
//! A predicate is the sign of a homogeneous determinant with one row per point: `(coordinates, [lift], 1)`, where
//! the lift is `|p|^2 - w` (the translated determinants of [`crate::predicate`] equal these). Every non-constant
//! entry of the row of the point with index `id` is perturbed by `ε_b = ε^(2^b)`, with `b` ordering the entries by
//! (index, column), so the smallest index is perturbed most. The perturbed determinant is a polynomial in ε whose
//! coefficient on `prod_{(r, c) in S} ε_{rc}` is `(-1)^(ΣR + ΣC) sgn(π_S) det(M without rows R and columns C)`
//! for every partial matching `S` of rows to perturbed columns (generalised Laplace expansion); distinct `S` give
//! distinct powers of ε, ordered like their bit masks. The sign is that of the first non-zero coefficient: the
//! unperturbed determinant first, and at worst the matching of all perturbed columns, whose complementary minor is
//! the constant 1. So distinct indices never give `Zero`, and since the perturbation depends only on the indices,
//! the answers of all predicates are consistent with one perturbed point set (the perturbation of the lifted column
//! is a perturbation of the weights, which keeps that set a valid weighted point set).
//!
//! The unperturbed sign is decided by the filtered predicates; the perturbation terms only run on exact zeros, with
//! big integers over the common scale of [`crate::dyadic`] (scaling a column by a positive power of two changes no
//! minor's sign).

use crate::dyadic::{common_scale, Dyadic};
use crate::exact::bigint_sign;
use crate::sign::Sign;
use num_bigint::BigInt;
use num_traits::{One, Zero};
use std::sync::OnceLock;

/// One term of the ε-expansion: the removed rows and perturbed columns (bit sets) and the term's sign.
#[derive(Clone, Copy, Debug)]
struct Term {
    mask: u64,
    rows: u8,
    columns: u8,
    sign: i8,
}

/// All partial matchings of `n` rows to `k` perturbed columns, most significant (smallest ε power) first.
fn build_terms(n: usize, k: usize) -> Vec<Term> {
    fn recurse(row: usize, n: usize, k: usize, pairs: &mut Vec<(usize, usize)>, out: &mut Vec<Term>) {
        if row == n {
            let mut term = Term { mask: 0, rows: 0, columns: 0, sign: 1 };
            let mut parity = 0usize;
            for (i, &(r, c)) in pairs.iter().enumerate() {
                term.mask |= 1u64 << (r * k + c);
                term.rows |= 1 << r;
                term.columns |= 1 << c;
                parity += r + c;
                // Inversions of the matching read as a permutation (pairs are listed by increasing row).
                parity += pairs[..i].iter().filter(|&&(_, c0)| c0 > c).count();
            }
            term.sign = if parity % 2 == 0 { 1 } else { -1 };
            out.push(term);
            return;
        }
        recurse(row + 1, n, k, pairs, out);
        for c in 0..k {
            if pairs.iter().all(|&(_, used)| used != c) {
                pairs.push((row, c));
                recurse(row + 1, n, k, pairs, out);
                pairs.pop();
            }
        }
    }
    let mut out = Vec::new();
    recurse(0, n, k, &mut Vec::new(), &mut out);
    out.sort_by_key(|t| t.mask);
    out
}

/// The expansion terms for the three matrix shapes the predicates use.
fn terms(n: usize, k: usize) -> &'static [Term] {
    static T32: OnceLock<Vec<Term>> = OnceLock::new();
    static T43: OnceLock<Vec<Term>> = OnceLock::new();
    static T54: OnceLock<Vec<Term>> = OnceLock::new();
    let cell = match (n, k) {
        (3, 2) => &T32,
        (4, 3) => &T43,
        (5, 4) => &T54,
        _ => unreachable!("no predicate has a {n}x{n} matrix with {k} perturbed columns"),
    };
    cell.get_or_init(|| build_terms(n, k))
}

/// Determinant of a small square matrix by Laplace expansion along the first row.
fn determinant(m: &[Vec<BigInt>]) -> BigInt {
    match m.len() {
        0 => BigInt::one(),
        1 => m[0][0].clone(),
        2 => &m[0][0] * &m[1][1] - &m[0][1] * &m[1][0],
        n => {
            let mut det = BigInt::zero();
            for j in 0..n {
                if m[0][j].is_zero() {
                    continue;
                }
                let minor: Vec<Vec<BigInt>> = m[1..]
                    .iter()
                    .map(|row| row.iter().enumerate().filter(|&(c, _)| c != j).map(|(_, x)| x.clone()).collect())
                    .collect();
                let term = &m[0][j] * determinant(&minor);
                if j % 2 == 0 {
                    det += term;
                } else {
                    det -= term;
                }
            }
            det
        }
    }
}

/// The sign of the perturbed determinant of the homogeneous matrix (`n` rows of `k` perturbed entries followed by
/// the constant 1), rows given in argument order with their point indices.
fn perturbed_sign(rows: Vec<Vec<BigInt>>, ids: &[u32]) -> Sign {
    let n = rows.len();
    let k = rows[0].len() - 1;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| ids[i]);
    if order.windows(2).any(|w| ids[w[0]] == ids[w[1]]) {
        // Two rows are the same point: the perturbed determinant is identically zero.
        return Sign::Zero;
    }
    let inversions = (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).filter(|&(i, j)| order[i] > order[j]).count();
    let sorted: Vec<&Vec<BigInt>> = order.iter().map(|&i| &rows[i]).collect();
    for term in terms(n, k) {
        let minor: Vec<Vec<BigInt>> = (0..n)
            .filter(|r| term.rows & (1 << r) == 0)
            .map(|r| (0..=k).filter(|c| term.columns & (1 << c) == 0).map(|c| sorted[r][c].clone()).collect())
            .collect();
        let s = bigint_sign(&determinant(&minor));
        if s != Sign::Zero {
            let term_sign = if term.sign > 0 { Sign::Positive } else { Sign::Negative };
            let parity = if inversions % 2 == 0 { Sign::Positive } else { Sign::Negative };
            return s * term_sign * parity;
        }
    }
    debug_assert!(false, "the full matching's minor is the constant 1");
    Sign::Zero
}

/// The homogeneous integer matrix of points (`dim` coordinates each) with an optional lifted column
/// `|p|^2 - w` (`lifted`; `weights` empty for the unweighted lift) and the constant column.
fn homogeneous(points: &[&[f64]], weights: &[f64], lifted: bool) -> Vec<Vec<BigInt>> {
    let coords: Vec<Dyadic> = points.iter().flat_map(|p| p.iter().map(|&x| Dyadic::of(x))).collect();
    let ws: Vec<Dyadic> = weights.iter().map(|&w| Dyadic::of(w)).collect();
    let scale = common_scale(&coords, &ws);
    let dim = points[0].len();
    points
        .iter()
        .enumerate()
        .map(|(i, _)| {
            let mut row: Vec<BigInt> = coords[i * dim..(i + 1) * dim].iter().map(|d| d.to_bigint_over(scale)).collect();
            if lifted {
                let mut lift: BigInt = row.iter().map(|x| x * x).sum();
                if let Some(w) = ws.get(i) {
                    lift -= w.to_bigint_over(2 * scale);
                }
                row.push(lift);
            }
            row.push(BigInt::one());
            row
        })
        .collect()
}

/// [`crate::orient2d`] under symbolic perturbation: never `Zero` for distinct `ids`, equal to the unperturbed sign
/// whenever that is not `Zero`, and consistent with every other `_sos` predicate on the same indices.
///
/// ```
/// use monge_predicates::{orient2d, orient2d_sos, Sign};
/// let (a, b, c) = ([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]); // collinear
/// assert_eq!(orient2d(a, b, c), Sign::Zero);
/// let s = orient2d_sos(a, b, c, [0, 1, 2]);
/// assert_ne!(s, Sign::Zero);
/// assert_eq!(orient2d_sos(b, a, c, [1, 0, 2]), -s); // a transposition flips it
/// ```
pub fn orient2d_sos(a: [f64; 2], b: [f64; 2], c: [f64; 2], ids: [u32; 3]) -> Sign {
    match crate::orient2d(a, b, c) {
        Sign::Zero => perturbed_sign(homogeneous(&[&a, &b, &c], &[], false), &ids),
        s => s,
    }
}

/// [`crate::orient3d`] under symbolic perturbation (see [`orient2d_sos`]).
pub fn orient3d_sos(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], ids: [u32; 4]) -> Sign {
    match crate::orient3d(a, b, c, d) {
        Sign::Zero => perturbed_sign(homogeneous(&[&a, &b, &c, &d], &[], false), &ids),
        s => s,
    }
}

/// [`crate::incircle`] under symbolic perturbation (see [`orient2d_sos`]).
pub fn incircle_sos(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2], ids: [u32; 4]) -> Sign {
    match crate::incircle(a, b, c, d) {
        Sign::Zero => perturbed_sign(homogeneous(&[&a, &b, &c, &d], &[], true), &ids),
        s => s,
    }
}

/// [`crate::insphere`] under symbolic perturbation (see [`orient2d_sos`]).
pub fn insphere_sos(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3], ids: [u32; 5]) -> Sign {
    match crate::insphere(a, b, c, d, e) {
        Sign::Zero => perturbed_sign(homogeneous(&[&a, &b, &c, &d, &e], &[], true), &ids),
        s => s,
    }
}

/// [`crate::power_incircle`] under symbolic perturbation (see [`orient2d_sos`]); points are `[x, y, w]`.
pub fn power_incircle_sos(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], ids: [u32; 4]) -> Sign {
    match crate::power_incircle(a, b, c, d) {
        Sign::Zero => {
            let (p, w) = split_weights::<2, 3, 4>([a, b, c, d]);
            let refs: Vec<&[f64]> = p.iter().map(|x| &x[..]).collect();
            perturbed_sign(homogeneous(&refs, &w, true), &ids)
        }
        s => s,
    }
}

/// [`crate::power_insphere`] under symbolic perturbation (see [`orient2d_sos`]); points are `[x, y, z, w]`.
pub fn power_insphere_sos(a: [f64; 4], b: [f64; 4], c: [f64; 4], d: [f64; 4], e: [f64; 4], ids: [u32; 5]) -> Sign {
    match crate::power_insphere(a, b, c, d, e) {
        Sign::Zero => {
            let (p, w) = split_weights::<3, 4, 5>([a, b, c, d, e]);
            let refs: Vec<&[f64]> = p.iter().map(|x| &x[..]).collect();
            perturbed_sign(homogeneous(&refs, &w, true), &ids)
        }
        s => s,
    }
}

fn split_weights<const D: usize, const DW: usize, const P: usize>(points: [[f64; DW]; P]) -> ([[f64; D]; P], [f64; P]) {
    (std::array::from_fn(|i| std::array::from_fn(|c| points[i][c])), std::array::from_fn(|i| points[i][D]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;

    #[test]
    fn term_tables_have_the_expected_sizes_and_end_on_a_full_matching() {
        for (n, k, count) in [(3, 2, 13), (4, 3, 73), (5, 4, 501)] {
            let t = terms(n, k);
            assert_eq!(t.len(), count);
            assert_eq!(t[0].mask, 0, "the unperturbed determinant comes first");
            assert!(t.windows(2).all(|w| w[0].mask < w[1].mask));
            assert!(t.iter().any(|t| t.columns.count_ones() as usize == k));
        }
    }

    /// The sign of det(M + E) with ε_{rc} = δ^(2^(r k + c)) for the concrete δ = 2^-delta_bits, rows ranked by
    /// index and kept in argument order. Computed in integers: every entry is multiplied by 2^P, P the largest
    /// exponent, which scales the determinant by a positive factor.
    fn explicit_perturbation_sign(rows: &[Vec<BigInt>], ids: &[u32], delta_bits: usize) -> Sign {
        let n = rows.len();
        let k = rows[0].len() - 1;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| ids[i]);
        let top = (1usize << (n * k - 1)) * delta_bits;
        let mut m = vec![vec![BigInt::zero(); k + 1]; n];
        for (rank, &i) in order.iter().enumerate() {
            for c in 0..=k {
                let mut x = &rows[i][c] << top;
                if c < k {
                    x += BigInt::one() << (top - (1usize << (rank * k + c)) * delta_bits);
                }
                m[i][c] = x;
            }
        }
        bigint_sign(&determinant(&m))
    }

    fn int_rows(rows: &[&[i64]]) -> Vec<Vec<BigInt>> {
        rows.iter().map(|r| r.iter().map(|&x| BigInt::from(x)).collect()).collect()
    }

    #[test]
    fn expansion_signs_match_an_explicit_perturbation() {
        // Degenerate 2D configurations (rows x, y, 1) and lifted ones (x, y, x^2 + y^2, 1), in several index orders.
        let collinear: Vec<Vec<i64>> = vec![vec![0, 0, 1], vec![1, 1, 1], vec![2, 2, 1]];
        let coincident: Vec<Vec<i64>> = vec![vec![3, -1, 1], vec![3, -1, 1], vec![3, -1, 1]];
        let cocircular: Vec<Vec<i64>> = vec![vec![1, 0, 1, 1], vec![0, 1, 1, 1], vec![-1, 0, 1, 1], vec![0, -1, 1, 1]];
        let collinear4: Vec<Vec<i64>> = vec![vec![0, 0, 0, 1], vec![1, 0, 1, 1], vec![2, 0, 4, 1], vec![3, 0, 9, 1]];
        let same4: Vec<Vec<i64>> = vec![vec![2, 5, 29, 1]; 4];
        let id_sets: [&[u32]; 4] = [&[0, 1, 2, 3], &[3, 2, 1, 0], &[7, 2, 9, 4], &[1, 30, 2, 0]];
        for rows in [&collinear, &coincident, &cocircular, &collinear4, &same4] {
            let refs: Vec<&[i64]> = rows.iter().map(|r| &r[..]).collect();
            let m = int_rows(&refs);
            for ids in id_sets {
                let ids = &ids[..m.len()];
                let symbolic = perturbed_sign(m.clone(), ids);
                assert_ne!(symbolic, Sign::Zero);
                assert_eq!(symbolic, explicit_perturbation_sign(&m, ids, 64), "rows {rows:?} ids {ids:?}");
            }
        }
    }
}
