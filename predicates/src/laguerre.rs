//! Side tests of restricted Laguerre cells: where a symbolic vertex lies with respect to another bisector.
//!
//! Restricted Laguerre cells (simplex-soup paper, Section 6.1) clip a simplex by the bisectors of one site's
//! neighbours. Every vertex met on the way is *symbolic*: it is the point of a face `F = [c_0 .. c_r]` of the
//! simplex (a corner, an edge, a triangle or a tetrahedron) where the owning site `i` is at equal power distance
//! from `r` other sites `J = {j_1 .. j_r}`, with `pi_k(x) = |x - y_k|^2 + psi_k`. The predicate asks the sign of
//! `pi_i(v) - pi_m(v)` for a further site `m`.
//!
//! ## The formula
//! `s_k(x) = pi_i(x) - pi_k(x)` is affine in `x`; write `S_k` for its values at the corners of `F`. In barycentric
//! coordinates `v = sum lambda_t c_t` with `sum lambda_t = 1` and `s_j(v) = 0` for `j in J`, so by Cramer's rule
//! `s_m(v) = det[S_J; S_m] / det[S_J; 1]`, where `1` is the all-ones row. The entries are exact polynomials of
//! degree 2 in the input (coordinates, and `psi` counted as a squared length), the determinants at most 4x4.
//!
//! ## Symbolic perturbation
//! Every weight is perturbed as `psi_k + eps^(k + 1)` (site index `k`, `eps` infinitesimal), one perturbation for
//! every call, so all answers are consistent with a single generic power diagram. Then `S_k` becomes
//! `S_k - (eps_k - eps_i) 1`, which leaves the denominator unchanged (a multiple of the ones row) and makes the
//! numerator *linear* in the perturbations: `N(eps) = N - sum_k eps_k D_k + eps_i sum_k D_k` over `k in J ∪ {m}`,
//! with `D_k` the numerator with row `k` replaced by ones. `D_m` is the denominator, non-zero for any vertex that
//! exists, so the perturbed sign is never zero: it is the sign of the first non-zero coefficient taken in
//! increasing site index.
//!
//! ## Stages
//! A dynamic floating-point filter (every operation carries a rigorous absolute error bound, underflow included),
//! then exact integers over a common power of two ([`crate::dyadic`]) with big integers; the perturbation terms are
//! evaluated exactly, and only when the exact numerator is zero.

use crate::dyadic::{common_scale, Dyadic};
use crate::poly::{det2, det3, det4};
use crate::ring::Ring;
use crate::sign::Sign;
use num_bigint::BigInt;
use num_traits::Signed;

/// A weighted site of a Laguerre diagram: power distance `|x - point|^2 + psi`, and its index, which orders the
/// symbolic perturbation (`psi + eps^(index + 1)`). Indices of the sites in one call must be distinct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaguerreSite {
    /// The site's position.
    pub point: [f64; 3],
    /// Its weight `psi` (the Laguerre convention: a larger `psi` gives a smaller cell).
    pub psi: f64,
    /// Its index, for the symbolic perturbation.
    pub index: u32,
}

/// Where the symbolic vertex lies with respect to the bisector of `owner` and `test`, under the symbolic
/// perturbation: `Negative` when the vertex is strictly closer (in power distance) to `owner`, `Positive` when it
/// is closer to `test`. Never `Zero` for a vertex that exists and distinct indices.
///
/// The vertex is the point of the face spanned by `corners` (1 to 4 points) at equal power distance from `owner`
/// and each of `bisectors` (`corners.len() - 1` sites). If it does not exist (the face is parallel to a bisector,
/// or its corners are affinely dependent: the denominator of the formula is exactly zero), the answer is `Zero`.
///
/// ```
/// use monge_predicates::{laguerre_side, LaguerreSite, Sign};
/// let site = |x: f64, index| LaguerreSite { point: [x, 0.0, 0.0], psi: 0.0, index };
/// let (a, b) = (site(0.0, 0), site(1.0, 1));
/// // A corner: the origin is closer to a.
/// assert_eq!(laguerre_side(&[[0.0, 0.0, 0.0]], a, &[], b), Sign::Negative);
/// // The point of the segment [(0,0,0), (2,0,0)] equidistant from a and b is (0.5, 0, 0): closer to a than to c.
/// let c = site(1.5, 2);
/// assert_eq!(laguerre_side(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]], a, &[b], c), Sign::Negative);
/// // Exactly on the bisector of a and d = (1, 0, 0) with index 3 > 0: the perturbation of a's weight wins, so the
/// // vertex is closer to d.
/// let d = LaguerreSite { point: [1.0, 0.0, 0.0], psi: 0.0, index: 3 };
/// assert_eq!(laguerre_side(&[[0.5, 0.0, 0.0]], a, &[], d), Sign::Positive);
/// ```
pub fn laguerre_side(
    corners: &[[f64; 3]],
    owner: LaguerreSite,
    bisectors: &[LaguerreSite],
    test: LaguerreSite,
) -> Sign {
    let r = bisectors.len();
    assert!(corners.len() == r + 1 && r <= 3, "laguerre_side: corners.len() must be bisectors.len() + 1 <= 4");
    debug_assert!(
        corners
            .iter()
            .flatten()
            .chain(bisectors.iter().chain([&owner, &test]).flat_map(|s| s.point.iter().chain([&s.psi])))
            .all(|x| x.is_finite()),
        "predicate input must be finite"
    );
    if r == 0 {
        if let Some(sign) = corner_filter(corners[0], &owner, &test) {
            return sign;
        }
    }
    if let Some(sign) = filtered(corners, owner, bisectors, test) {
        return sign;
    }
    exact(corners, owner, bisectors, test)
}

/// [`laguerre_side`] for many vertices of one simplex and one owner: the filter's rows `S_k` over the simplex's
/// corners are computed once per site and reused, which is most of the filter's work. Answers are identical to
/// [`laguerre_side`]'s (it is the fallback).
///
/// ```
/// use monge_predicates::{laguerre_side, LaguerreFrame, LaguerreSite};
/// let site = |x: f64, index| LaguerreSite { point: [x, 0.3, 0.1], psi: 0.0, index };
/// let corners = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let mut frame = LaguerreFrame::new(&corners, site(0.0, 0));
/// let (b, c) = (site(1.0, 1), site(1.5, 2));
/// assert_eq!(frame.side(&[0, 1], &[b], c), laguerre_side(&corners[..2], site(0.0, 0), &[b], c));
/// ```
#[derive(Clone, Debug)]
pub struct LaguerreFrame {
    corners: [[f64; 3]; 4],
    count: usize,
    owner: LaguerreSite,
    /// The sites whose rows are cached (searched linearly: a piece meets a few dozen sites at most).
    keys: Vec<u32>,
    rows: Vec<[Bounded; 4]>,
    /// The owner's power distances to the corners, once a row needs them (`None` until then).
    owner_power: Option<[Bounded; 4]>,
    /// Power distances of sites to the corners, kept for the whole simplex (a site is met by several owners): a
    /// direct-mapped cache by site index, `(generation, index, powers)`; entries of older generations are empty.
    powers: Vec<(u32, u32, [Bounded; 4])>,
    generation: u32,
}

/// Slots of the per-simplex power cache (a power of two).
const POWER_SLOTS: usize = 64;

impl LaguerreFrame {
    /// A frame for the simplex with these corners (1 to 4) and this owner.
    pub fn new(corners: &[[f64; 3]], owner: LaguerreSite) -> LaguerreFrame {
        assert!((1..=4).contains(&corners.len()), "LaguerreFrame: 1 to 4 corners");
        let mut c = [[0.0; 3]; 4];
        c[..corners.len()].copy_from_slice(corners);
        LaguerreFrame {
            corners: c,
            count: corners.len(),
            owner,
            keys: Vec::with_capacity(32),
            rows: Vec::with_capacity(32),
            owner_power: None,
            powers: vec![(0, 0, [Bounded::ZERO; 4]); POWER_SLOTS],
            generation: 1,
        }
    }

    /// Another simplex (1 to 4 corners) and owner, keeping the buffers.
    pub fn set_simplex(&mut self, corners: &[[f64; 3]], owner: LaguerreSite) {
        assert!((1..=4).contains(&corners.len()), "LaguerreFrame: 1 to 4 corners");
        self.corners[..corners.len()].copy_from_slice(corners);
        self.count = corners.len();
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.powers.iter_mut().for_each(|slot| slot.0 = 0);
            self.generation = 1;
        }
        self.reset(owner);
    }

    /// The same simplex with a new owner (an index must stand for the same site until the next `set_simplex`:
    /// site powers at the corners are kept).
    pub fn reset(&mut self, owner: LaguerreSite) {
        self.owner = owner;
        self.keys.clear();
        self.rows.clear();
        self.owner_power = None;
    }

    #[inline]
    fn row(&mut self, k: &LaguerreSite) -> [Bounded; 4] {
        // Searched from the end: the site being tested, and the bisectors of the vertices it makes, are recent.
        if let Some(at) = self.keys.iter().rposition(|&index| index == k.index) {
            return self.rows[at];
        }
        self.new_row(k)
    }

    fn new_row(&mut self, k: &LaguerreSite) -> [Bounded; 4] {
        let own = match self.owner_power {
            Some(p) => p,
            None => {
                let owner = self.owner;
                let p = self.powers_of(&owner);
                self.owner_power = Some(p);
                p
            }
        };
        // The same operations as `difference`, with each site's half computed once per simplex.
        let theirs = self.powers_of(k);
        let mut r = [Bounded::ZERO; 4];
        for t in 0..self.count {
            r[t] = own[t].sub(&theirs[t]);
        }
        self.keys.push(k.index);
        self.rows.push(r);
        r
    }

    /// The power distances of site `k` to the corners (cached for the simplex).
    fn powers_of(&mut self, k: &LaguerreSite) -> [Bounded; 4] {
        let slot = &mut self.powers[k.index as usize % POWER_SLOTS];
        if slot.0 == self.generation && slot.1 == k.index {
            return slot.2;
        }
        let mut p = [Bounded::ZERO; 4];
        for t in 0..self.count {
            p[t] = power(self.corners[t], k);
        }
        *slot = (self.generation, k.index, p);
        p
    }

    /// Prepares the vertex on the face numbered `face` at equal power from the owner and `bisectors`, for
    /// repeated tests with [`side_prepared`](Self::side_prepared): the numerator `det[S_J; S_m]` is linear in the
    /// test row `S_m`, so its cofactors along that row (which depend on the vertex only) are computed once, and
    /// so is the denominator, their sum.
    pub fn prepare(&mut self, face: &[u8], bisectors: &[LaguerreSite]) -> PreparedVertex {
        let r = bisectors.len();
        assert!(face.len() == r + 1 && r <= 3, "LaguerreFrame::prepare: face.len() must be bisectors.len() + 1 <= 4");
        let mut f = [0u8; 4];
        f[..=r].copy_from_slice(face);
        let mut rows = [[Bounded::ZERO; 4]; 3];
        for (t, k) in bisectors.iter().enumerate() {
            let full = self.row(k);
            for col in 0..=r {
                rows[t][col] = full[f[col] as usize];
            }
        }
        // Cofactor of entry (r, t) of the (r + 1) x (r + 1) matrix [S_J; S_m]: (-1)^(r + t) times the minor of S_J
        // without column t.
        // Written out per size (the same operations as `determinant` of each minor, without building the minors).
        let neg = |m: Bounded| Bounded::ZERO.sub(&m);
        let e = |a: usize, col: usize| &rows[a][col];
        let mut cofactors = [Bounded::ZERO; 4];
        match r {
            0 => cofactors[0] = Bounded::ONE,
            1 => {
                cofactors[0] = neg(rows[0][1]);
                cofactors[1] = rows[0][0];
            }
            2 => {
                let m = |x: usize, y: usize| det2([[e(0, x), e(0, y)], [e(1, x), e(1, y)]]);
                cofactors[0] = m(1, 2);
                cofactors[1] = neg(m(0, 2));
                cofactors[2] = m(0, 1);
            }
            _ => {
                let m = |x: usize, y: usize, z: usize| {
                    det3([[e(0, x), e(0, y), e(0, z)], [e(1, x), e(1, y), e(1, z)], [e(2, x), e(2, y), e(2, z)]])
                };
                cofactors[0] = neg(m(1, 2, 3));
                cofactors[1] = m(0, 2, 3);
                cofactors[2] = neg(m(0, 1, 3));
                cofactors[3] = m(0, 1, 2);
            }
        }
        let mut sum = Bounded::ZERO;
        for c in &cofactors[..=r] {
            sum = sum.add(c);
        }
        let denominator = sum.sign().filter(|s| *s != Sign::Zero);
        let mut j = [self.owner; 3];
        j[..r].copy_from_slice(bisectors);
        PreparedVertex { face: f, count: r + 1, cofactors, denominator, bisectors: j }
    }

    /// An upper bound on the distance from `y` to the exact position of a prepared vertex (`f64::INFINITY` when
    /// the filter's bounds cannot give one). A clipped piece is the convex hull of its vertices, so the largest
    /// bound over them is the radius of a ball about `y` holding the piece: bisectors beyond it cannot cut it.
    ///
    /// With cofactors `C_t = C~_t +- e_t` and denominator `D = sum C_t = D~ +- e_D`, the barycentric coordinates
    /// `l_t = C_t / D` are within `(e_t + |l~_t| e_D) / (|D~| - e_D)` of `l~_t = C~_t / D~`, and
    /// `v - y = sum l_t (c_t - y)` exactly (the `l_t` sum to one).
    pub fn distance_bound(&self, vertex: &PreparedVertex, y: [f64; 3]) -> f64 {
        let n = vertex.count;
        let corner = |t: usize| self.corners[vertex.face[t] as usize];
        let offset = |t: usize| {
            let c = corner(t);
            [c[0] - y[0], c[1] - y[1], c[2] - y[2]]
        };
        let norm = |d: [f64; 3]| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if n == 1 {
            return norm(offset(0)) * (1.0 + 1e-12);
        }
        let mut d_value = 0.0;
        let mut d_error = 0.0;
        for c in &vertex.cofactors[..n] {
            d_value += c.value;
            d_error += c.error;
        }
        // Summing in f64 adds rounding; the relative slack below covers it.
        d_error =
            d_error * (1.0 + 1e-10) + ROUNDOFF * 4.0 * vertex.cofactors[..n].iter().map(|c| c.value.abs()).sum::<f64>();
        if !(d_value.abs() > d_error) || !d_error.is_finite() {
            return f64::INFINITY;
        }
        let gap = d_value.abs() - d_error;
        let mut centre = [0.0; 3];
        let mut slack = 0.0;
        for t in 0..n {
            let l = vertex.cofactors[t].value / d_value;
            let delta = (vertex.cofactors[t].error + l.abs() * d_error) / gap;
            let o = offset(t);
            for a in 0..3 {
                centre[a] += l * o[a];
            }
            slack += delta * norm(o);
        }
        let bound = (norm(centre) + slack) * (1.0 + 1e-10);
        if bound.is_finite() {
            bound
        } else {
            f64::INFINITY
        }
    }

    /// [`side`](Self::side) for a prepared vertex.
    #[inline]
    pub fn side_prepared(&mut self, vertex: &PreparedVertex, test: LaguerreSite) -> Sign {
        if let Some(denominator) = vertex.denominator {
            let n = vertex.count;
            if n == 1 {
                if let Some(sign) = corner_filter(self.corners[vertex.face[0] as usize], &self.owner, &test) {
                    return sign;
                }
            } else {
                let full = self.row(&test);
                let mut value = Bounded::ZERO;
                for t in 0..n {
                    value = value.add(&vertex.cofactors[t].mul(&full[vertex.face[t] as usize]));
                }
                if let Some(numerator) = value.sign().filter(|s| *s != Sign::Zero) {
                    return numerator * denominator;
                }
            }
        }
        self.side(&vertex.face[..vertex.count], &vertex.bisectors[..vertex.count - 1], test)
    }

    /// [`laguerre_side`] for the vertex on the face spanned by the corners numbered `face` (indices into the
    /// frame's corners, `bisectors.len() + 1` of them).
    pub fn side(&mut self, face: &[u8], bisectors: &[LaguerreSite], test: LaguerreSite) -> Sign {
        let r = bisectors.len();
        assert!(face.len() == r + 1 && r <= 3, "LaguerreFrame::side: face.len() must be bisectors.len() + 1 <= 4");
        let corners = self.corners;
        let corner = |t: usize| corners[face[t] as usize];
        if r == 0 {
            if let Some(sign) = corner_filter(corner(0), &self.owner, &test) {
                return sign;
            }
        } else {
            let mut rows = [[Bounded::ZERO; 4]; 4];
            for (t, k) in bisectors.iter().enumerate() {
                let full = self.row(k);
                for (col, &f) in face.iter().enumerate() {
                    rows[t][col] = full[f as usize];
                }
            }
            let full = self.row(&test);
            for (col, &f) in face.iter().enumerate() {
                rows[r][col] = full[f as usize];
            }
            if let Some(numerator) = determinant(&rows, r + 1).sign().filter(|s| *s != Sign::Zero) {
                rows[r] = [Bounded::ONE; 4];
                if let Some(denominator) = determinant(&rows, r + 1).sign().filter(|s| *s != Sign::Zero) {
                    return numerator * denominator;
                }
            }
        }
        let mut c = [[0.0; 3]; 4];
        for t in 0..=r {
            c[t] = corner(t);
        }
        laguerre_side(&c[..=r], self.owner, bisectors, test)
    }
}

/// A vertex prepared by [`LaguerreFrame::prepare`]: its face, the filter's cofactors of the test row and the sign
/// of the denominator (`None` when the filter cannot decide it; tests then take the unprepared path).
#[derive(Clone, Copy, Debug)]
pub struct PreparedVertex {
    face: [u8; 4],
    count: usize,
    cofactors: [Bounded; 4],
    denominator: Option<Sign>,
    bisectors: [LaguerreSite; 3],
}

/// [`laguerre_side`] for a corner (no bisectors): `Negative` when `corner` is strictly closer to `owner`.
#[inline]
pub fn laguerre_corner_side(corner: [f64; 3], owner: LaguerreSite, test: LaguerreSite) -> Sign {
    match corner_filter(corner, &owner, &test) {
        Some(sign) => sign,
        None => laguerre_side(&[corner], owner, &[], test),
    }
}

/// The sign of `s_m(v)` as numerator sign times denominator sign, or `None` if either is within its error bound.
fn filtered(corners: &[[f64; 3]], owner: LaguerreSite, bisectors: &[LaguerreSite], test: LaguerreSite) -> Option<Sign> {
    let row = |k: &LaguerreSite| -> [Bounded; 4] {
        std::array::from_fn(|t| if t < corners.len() { difference(corners[t], &owner, k) } else { Bounded::ZERO })
    };
    let mut rows = [[Bounded::ZERO; 4]; 4];
    for (t, k) in bisectors.iter().enumerate() {
        rows[t] = row(k);
    }
    let r = bisectors.len();
    rows[r] = row(&test);
    let numerator = determinant(&rows, r + 1).sign()?;
    if numerator == Sign::Zero {
        return None;
    }
    if r == 0 {
        return Some(numerator);
    }
    rows[r] = [Bounded::ONE; 4];
    let denominator = determinant(&rows, r + 1).sign()?;
    if denominator == Sign::Zero {
        return None;
    }
    Some(numerator * denominator)
}

/// The corner case `s_m(c)` with a static error bound: each squared distance carries a relative error of at most
/// `5u + O(u^2)` (three rounded differences squared, two rounded sums), adding the weight and the final
/// subtraction one `u` each, so `8u` times the sum of the magnitudes bounds the error; `16u` covers the
/// second-order terms and the rounding of the bound itself, and the absolute term covers underflow.
#[inline(always)]
fn corner_filter(c: [f64; 3], owner: &LaguerreSite, test: &LaguerreSite) -> Option<Sign> {
    let square = |y: [f64; 3]| {
        let d = [c[0] - y[0], c[1] - y[1], c[2] - y[2]];
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    };
    let (a, b) = (square(owner.point), square(test.point));
    let value = (a + owner.psi) - (b + test.psi);
    let bound = 16.0 * ROUNDOFF * (a + b + owner.psi.abs() + test.psi.abs()) + 64.0 * UNDERFLOW;
    // An infinite magnitude makes the bound infinite (or NaN): undecided.
    crate::filter::beyond(value, bound)
}

/// `s_k(c) = (|c - y_i|^2 + psi_i) - (|c - y_k|^2 + psi_k)` with its error bound.
#[inline(always)]
fn difference(c: [f64; 3], i: &LaguerreSite, k: &LaguerreSite) -> Bounded {
    power(c, i).sub(&power(c, k))
}

/// `|c - y_s|^2 + psi_s` with its error bound.
#[inline(always)]
fn power(c: [f64; 3], s: &LaguerreSite) -> Bounded {
    let d: [Bounded; 3] = std::array::from_fn(|a| Bounded::exact(c[a]).sub(&Bounded::exact(s.point[a])));
    d[0].mul(&d[0]).add(&d[1].mul(&d[1])).add(&d[2].mul(&d[2])).add(&Bounded::exact(s.psi))
}

/// The determinant of the leading `n x n` block of `rows` (`n <= 4`), in any ring.
fn determinant<R: Ring + Clone>(rows: &[[R; 4]; 4], n: usize) -> R {
    let e = |a: usize, b: usize| &rows[a][b];
    match n {
        1 => rows[0][0].clone(),
        2 => det2([[e(0, 0), e(0, 1)], [e(1, 0), e(1, 1)]]),
        3 => det3([[e(0, 0), e(0, 1), e(0, 2)], [e(1, 0), e(1, 1), e(1, 2)], [e(2, 0), e(2, 1), e(2, 2)]]),
        _ => det4(std::array::from_fn(|a| [e(a, 0), e(a, 1), e(a, 2), e(a, 3)])),
    }
}

/// The exact sign, with the symbolic perturbation when the numerator is exactly zero.
fn exact(corners: &[[f64; 3]], owner: LaguerreSite, bisectors: &[LaguerreSite], test: LaguerreSite) -> Sign {
    let r = bisectors.len();
    let n = r + 1;
    let mut sites = [owner; 5];
    sites[1..=r].copy_from_slice(bisectors);
    sites[r + 1] = test;
    let sites = &sites[..r + 2];

    let coordinates: Vec<Dyadic> =
        corners.iter().flatten().chain(sites.iter().flat_map(|s| s.point.iter())).map(|&x| Dyadic::of(x)).collect();
    let weights: Vec<Dyadic> = sites.iter().map(|s| Dyadic::of(s.psi)).collect();
    let scale = common_scale(&coordinates, &weights);
    let int = |x: f64| Dyadic::of(x).to_bigint_over(scale);
    let weight = |x: f64| Dyadic::of(x).to_bigint_over(2 * scale);
    let power = |c: &[f64; 3], s: &LaguerreSite| -> BigInt {
        let mut p = weight(s.psi);
        for a in 0..3 {
            let d = int(c[a]) - int(s.point[a]);
            p += &d * &d;
        }
        p
    };
    let zero = || BigInt::from(0);
    let one = || BigInt::from(1);
    // rows[t] = S_k over the corners for k = sites[t + 1]: bisectors first, then the test site.
    let mut s = vec![[zero(), zero(), zero(), zero()]; n];
    for (t, k) in sites[1..].iter().enumerate() {
        for (col, c) in corners.iter().enumerate() {
            s[t][col] = power(c, &owner) - power(c, k);
        }
    }
    let block = |replace: Option<usize>| -> BigInt {
        let mut rows: [[BigInt; 4]; 4] = std::array::from_fn(|_| [zero(), zero(), zero(), zero()]);
        for t in 0..n {
            rows[t] = if replace == Some(t) { [one(), one(), one(), one()] } else { s[t].clone() };
        }
        determinant(&rows, n)
    };
    let denominator = block(Some(r));
    if denominator == zero() {
        return Sign::Zero;
    }
    let denominator_sign = sign_of(&denominator);
    let numerator = block(None);
    if numerator != zero() {
        return sign_of(&numerator) * denominator_sign;
    }
    // N(eps) = N - sum_k eps_k D_k + eps_i sum_k D_k: the coefficient of the lowest-index site that is non-zero.
    let d: Vec<BigInt> = (0..n).map(|t| if t == r { denominator.clone() } else { block(Some(t)) }).collect();
    let mut order: Vec<usize> = (0..sites.len()).collect();
    order.sort_by_key(|&t| sites[t].index);
    for t in order {
        let coefficient = if t == 0 { d.iter().sum::<BigInt>() } else { -d[t - 1].clone() };
        if coefficient != zero() {
            return sign_of(&coefficient) * denominator_sign;
        }
    }
    unreachable!("the test site's coefficient is minus the non-zero denominator")
}

fn sign_of(x: &BigInt) -> Sign {
    if x.is_positive() {
        Sign::Positive
    } else if x.is_negative() {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

/// A floating-point value with a rigorous bound on its absolute distance to the exact value it stands for.
///
/// Each operation adds `2^-52 |result|` (twice the unit roundoff, which also covers the error of computing the
/// bound itself to first order) and `2^-1074` (an underflowed product); an overflow gives an infinite or NaN bound,
/// which never decides.
#[derive(Clone, Copy, Debug)]
struct Bounded {
    value: f64,
    error: f64,
}

const ROUNDOFF: f64 = 2.220_446_049_250_313e-16; // 2^-52
const UNDERFLOW: f64 = 4.940_656_458_412_465e-324; // 2^-1074

impl Bounded {
    const ZERO: Bounded = Bounded { value: 0.0, error: 0.0 };
    const ONE: Bounded = Bounded { value: 1.0, error: 0.0 };

    #[inline(always)]
    fn exact(value: f64) -> Bounded {
        Bounded { value, error: 0.0 }
    }

    /// The sign of the exact value if the bound decides it (an exactly known zero counts as decided).
    #[inline(always)]
    fn sign(&self) -> Option<Sign> {
        // The bound is computed in floating point: a relative slack far above its own rounding error.
        let bound = self.error * (1.0 + 1e-10);
        if self.value > bound {
            Some(Sign::Positive)
        } else if self.value < -bound {
            Some(Sign::Negative)
        } else if self.value == 0.0 && self.error == 0.0 {
            Some(Sign::Zero)
        } else {
            None
        }
    }
}

impl Ring for Bounded {
    #[inline(always)]
    fn add(&self, rhs: &Self) -> Self {
        let value = self.value + rhs.value;
        Bounded { value, error: self.error + rhs.error + ROUNDOFF * value.abs() }
    }
    #[inline(always)]
    fn sub(&self, rhs: &Self) -> Self {
        let value = self.value - rhs.value;
        Bounded { value, error: self.error + rhs.error + ROUNDOFF * value.abs() }
    }
    #[inline(always)]
    fn mul(&self, rhs: &Self) -> Self {
        let value = self.value * rhs.value;
        let error = self.value.abs() * rhs.error
            + rhs.value.abs() * self.error
            + self.error * rhs.error
            + (ROUNDOFF * value.abs() + UNDERFLOW);
        Bounded { value, error }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PointFilter;
    use num_rational::BigRational;
    use rand::{Rng, SeedableRng};

    fn site(point: [f64; 3], psi: f64, index: u32) -> LaguerreSite {
        LaguerreSite { point, psi, index }
    }

    /// Independent oracle: construct the vertex in exact rationals by solving the barycentric system, evaluate
    /// `pi_i(v) - pi_m(v)` (no perturbation; only for non-degenerate cases).
    fn oracle(corners: &[[f64; 3]], owner: LaguerreSite, bisectors: &[LaguerreSite], test: LaguerreSite) -> Sign {
        oracle_nudged(corners, owner, bisectors, test, &|_| BigRational::from_integer(0.into()))
    }

    /// [`oracle`] with each site's weight increased by the rational `nudge(index)`.
    fn oracle_nudged(
        corners: &[[f64; 3]],
        owner: LaguerreSite,
        bisectors: &[LaguerreSite],
        test: LaguerreSite,
        nudge: &dyn Fn(u32) -> BigRational,
    ) -> Sign {
        let v = exact_vertex(corners, owner, bisectors, nudge);
        let value = nudged_power(&v, &owner, nudge) - nudged_power(&v, &test, nudge);
        if value > BigRational::from_integer(0.into()) {
            Sign::Positive
        } else if value < BigRational::from_integer(0.into()) {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// `|x - y_s|^2 + psi_s + nudge(s)` in rationals.
    fn nudged_power(x: &[BigRational; 3], s: &LaguerreSite, nudge: &dyn Fn(u32) -> BigRational) -> BigRational {
        let mut p = BigRational::from_float(s.psi).unwrap() + nudge(s.index);
        for a in 0..3 {
            let d = &x[a] - BigRational::from_float(s.point[a]).unwrap();
            p += &d * &d;
        }
        p
    }

    /// The vertex in exact rationals: the barycentric system `s_j(v) = 0` (j in J), `sum lambda = 1`, solved by
    /// Gaussian elimination.
    fn exact_vertex(
        corners: &[[f64; 3]],
        owner: LaguerreSite,
        bisectors: &[LaguerreSite],
        nudge: &dyn Fn(u32) -> BigRational,
    ) -> [BigRational; 3] {
        let q = |x: f64| BigRational::from_float(x).unwrap();
        let n = corners.len();
        let cs: Vec<[BigRational; 3]> = corners.iter().map(|c| [q(c[0]), q(c[1]), q(c[2])]).collect();
        let mut m: Vec<Vec<BigRational>> = Vec::new();
        for j in bisectors {
            let mut row: Vec<BigRational> =
                cs.iter().map(|c| nudged_power(c, &owner, nudge) - nudged_power(c, j, nudge)).collect();
            row.push(q(0.0));
            m.push(row);
        }
        let mut ones = vec![q(1.0); n];
        ones.push(q(1.0));
        m.push(ones);
        for col in 0..n {
            let p = (col..n).find(|&r| m[r][col] != q(0.0)).expect("singular");
            m.swap(col, p);
            for r in 0..n {
                if r != col && m[r][col] != q(0.0) {
                    let f = &m[r][col] / &m[col][col];
                    for c in col..=n {
                        let v = &m[col][c] * &f;
                        m[r][c] -= v;
                    }
                }
            }
        }
        let mut v = [q(0.0), q(0.0), q(0.0)];
        for t in 0..n {
            let l = &m[t][n] / &m[t][t];
            for a in 0..3 {
                v[a] += &l * &cs[t][a];
            }
        }
        v
    }

    /// The vertex position in rationals, rounded to f64 at the end.
    fn oracle_vertex(corners: &[[f64; 3]], owner: LaguerreSite, bisectors: &[LaguerreSite]) -> [f64; 3] {
        use num_traits::ToPrimitive;
        let v = exact_vertex(corners, owner, bisectors, &|_| BigRational::from_integer(0.into()));
        [v[0].to_f64().unwrap(), v[1].to_f64().unwrap(), v[2].to_f64().unwrap()]
    }

    fn random_case(rng: &mut impl Rng, r: usize, lattice: bool) -> (Vec<[f64; 3]>, Vec<LaguerreSite>) {
        let x = |rng: &mut dyn rand::RngCore| {
            if lattice {
                (rng.gen_range(0..5) as f64) * 0.25
            } else {
                rng.gen::<f64>()
            }
        };
        let corners = (0..=r).map(|_| [x(rng), x(rng), x(rng)]).collect();
        let mut idx: Vec<u32> = (0..r as u32 + 2).collect();
        for t in (1..idx.len()).rev() {
            idx.swap(t, rng.gen_range(0..=t));
        }
        let sites = idx.iter().map(|&k| site([x(rng), x(rng), x(rng)], x(rng) * 0.0625, k)).collect();
        (corners, sites)
    }

    #[test]
    fn agrees_with_the_rational_oracle_on_random_input() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for r in 0..=3 {
            for _ in 0..300 {
                let (corners, s) = random_case(&mut rng, r, false);
                let got = laguerre_side(&corners, s[0], &s[1..=r], s[r + 1]);
                assert_eq!(got, oracle(&corners, s[0], &s[1..=r], s[r + 1]), "r = {r}");
                assert_eq!(exact(&corners, s[0], &s[1..=r], s[r + 1]), got);
            }
        }
    }

    #[test]
    fn frame_agrees_with_the_direct_test() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for lattice in [false, true] {
            for r in 0..=3 {
                for _ in 0..500 {
                    let (corners, s) = random_case(&mut rng, 3, lattice);
                    let mut frame = LaguerreFrame::new(&corners, s[0]);
                    let face: Vec<u8> = (0..=r as u8).collect();
                    let (j, test) = (&s[1..=r], s[4]);
                    let direct = laguerre_side(&corners[..=r], s[0], j, test);
                    assert_eq!(frame.side(&face, j, test), direct);
                    let prepared = frame.prepare(&face, j);
                    assert_eq!(frame.side_prepared(&prepared, test), direct);
                    if !lattice {
                        let v = oracle_vertex(&corners[..=r], s[0], j);
                        let y = test.point;
                        let exact: f64 = (0..3).map(|a| (v[a] - y[a]).powi(2)).sum::<f64>().sqrt();
                        let bound = frame.distance_bound(&prepared, y);
                        assert!(bound >= exact * (1.0 - 1e-15), "bound {bound} < distance {exact}");
                        assert!(bound <= exact * (1.0 + 1e-6) + 1e-9, "bound {bound} far above {exact}");
                    }
                }
            }
        }
    }

    #[test]
    fn never_zero_and_consistent_on_lattice_input() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut degenerate = 0;
        for r in 0..=3 {
            for _ in 0..2000 {
                let (corners, s) = random_case(&mut rng, r, true);
                let got = laguerre_side(&corners, s[0], &s[1..=r], s[r + 1]);
                let denominator_zero = got == Sign::Zero;
                if denominator_zero {
                    continue; // the vertex does not exist
                }
                let truth = oracle(&corners, s[0], &s[1..=r], s[r + 1]);
                if truth == Sign::Zero {
                    degenerate += 1;
                } else {
                    assert_eq!(got, truth);
                }
                // Swapping owner and test flips the answer when there are no bisectors (corners are symmetric).
                if r == 0 {
                    assert_eq!(laguerre_side(&corners, s[1], &[], s[0]), -got);
                }
            }
        }
        assert!(degenerate > 30, "the lattice must produce exact ties ({degenerate})");
    }

    /// The Cartesian filter, given the exact vertex rounded to `f64` and a rigorous bound on the rounding (and
    /// sometimes a much larger one), never disagrees with the exact predicate, and never decides an exact tie.
    #[test]
    fn point_filter_agrees_with_the_exact_predicate() {
        use num_traits::ToPrimitive;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let (mut decided, mut ties) = (0, 0);
        for lattice in [false, true] {
            for r in 0..=3 {
                for _ in 0..1000 {
                    let (corners, s) = random_case(&mut rng, r, lattice);
                    let (owner, j, test) = (s[0], &s[1..=r], s[r + 1]);
                    let exact = laguerre_side(&corners, owner, j, test);
                    if exact == Sign::Zero {
                        continue; // no such vertex
                    }
                    let zero = BigRational::from_integer(0.into());
                    let v = exact_vertex(&corners, owner, j, &|_| zero.clone());
                    let p: [f64; 3] = std::array::from_fn(|a| v[a].to_f64().unwrap());
                    // |p - v| <= |p - v|_1, computed in rationals, rounded up.
                    let l1: BigRational = (0..3).map(|a| (BigRational::from_float(p[a]).unwrap() - &v[a]).abs()).sum();
                    let tight = l1.to_f64().unwrap() * (1.0 + 1e-12) + f64::MIN_POSITIVE;
                    let error = match rng.gen_range(0..3) {
                        0 => tight,
                        1 => tight * 1e6 + 1e-12,
                        _ => tight + rng.gen::<f64>() * 0.1,
                    };
                    let filter = PointFilter::new(owner, test, corners[0], 1.0);
                    let got = filter.sign(p, error);
                    let truth = oracle(&corners, owner, j, test);
                    if let Some(sign) = got {
                        assert_eq!(sign, exact, "r = {r}, lattice = {lattice}");
                        assert_eq!(sign, truth, "the filter decides only non-ties");
                        decided += 1;
                    }
                    if truth == Sign::Zero {
                        assert_eq!(got, None, "an exact tie falls through");
                        ties += 1;
                    }
                }
            }
        }
        assert!(decided > 4000, "{decided}");
        assert!(ties > 30, "{ties}");
    }

    /// Corners on the bisector, coplanar and lattice sites: the filter must fall through on every exact tie, also
    /// with a zero error bound.
    #[test]
    fn point_filter_falls_through_on_ties() {
        let a = site([0.0, 0.0, 0.0], 0.0, 0);
        let b = site([1.0, 0.0, 0.0], 0.0, 1);
        let filter = PointFilter::new(a, b, [0.0; 3], 1.0);
        for y in [0.0, 0.25, 1e300, -3.0] {
            for z in [0.0, 0.5, 1e-300] {
                assert_eq!(filter.sign([0.5, y, z], 0.0), None);
            }
        }
        // Weights move the bisector: x = 0.5 + (psi_b - psi_a) / 2 here.
        let c = site([1.0, 0.0, 0.0], 0.5, 2);
        assert_eq!(PointFilter::new(a, c, [0.0; 3], 1.0).sign([0.75, 0.3, 0.0], 0.0), None);
        assert_eq!(PointFilter::new(a, c, [0.0; 3], 1.0).sign([0.75 - 1e-9, 0.3, 0.0], 0.0), Some(Sign::Negative));
        assert_eq!(PointFilter::new(a, c, [0.0; 3], 1.0).sign([0.75 - 1e-9, 0.3, 0.0], 1e-8), None);
        // Non-finite bounds decide nothing.
        assert_eq!(filter.sign([0.0; 3], f64::INFINITY), None);
        assert_eq!(filter.sign([0.0; 3], f64::NAN), None);
        // Nearly coincident sites: the gradient bound still holds.
        let d = site([1e-200, 0.0, 0.0], 0.0, 3);
        let tiny = PointFilter::new(a, d, [0.0; 3], 1.0);
        for x in [0.5, 1e-200, -1e-200, 5e-201, 1e-100] {
            if let Some(sign) = tiny.sign([x, 0.0, 0.0], 0.0) {
                assert_eq!(sign, laguerre_side(&[[x, 0.0, 0.0]], a, &[], d), "{x}");
            }
        }
        assert_eq!(tiny.sign([0.0, 0.0, 0.0], 1e-300), None);
    }

    /// On an exact tie, the perturbed answer is the limit of the answers for weights psi_k + t^(k+1), t -> 0+.
    #[test]
    fn perturbation_is_the_limit_of_small_weight_changes() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut checked = 0;
        for r in 0..=3 {
            for _ in 0..4000 {
                let (corners, s) = random_case(&mut rng, r, true);
                let got = laguerre_side(&corners, s[0], &s[1..=r], s[r + 1]);
                if got == Sign::Zero || oracle(&corners, s[0], &s[1..=r], s[r + 1]) != Sign::Zero {
                    continue;
                }
                // The perturbed value is exactly linear in the nudges; its coefficients are multiples of 2^-24 below
                // 2^10 here, so nudges t^(k+1) with t = 2^-64 are separated enough for the lowest index to decide.
                let nudge = |k: u32| BigRational::new(1.into(), num_bigint::BigInt::from(1) << (64 * (k as usize + 1)));
                let limit = oracle_nudged(&corners, s[0], &s[1..=r], s[r + 1], &nudge);
                assert_eq!(got, limit, "r = {r}, {corners:?} {s:?}");
                checked += 1;
            }
        }
        assert!(checked > 50, "{checked}");
    }
}
