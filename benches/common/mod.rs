//! Inputs and evaluation loops shared by the criterion bench (benches/predicates.rs) and the
//! CGAL comparison (benches/predicates_compare.rs), so that both measure the same thing.
//!
//! Lives in a subdirectory so that cargo's bench auto-discovery does not take it for a target.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::path::Path;

use monge_predicates as mp;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pred {
    Orient2d,
    Orient3d,
    Incircle,
    Insphere,
    PowerIncircle,
    PowerInsphere,
}

impl Pred {
    pub const ALL: [Pred; 6] = [
        Pred::Orient2d,
        Pred::Orient3d,
        Pred::Incircle,
        Pred::Insphere,
        Pred::PowerIncircle,
        Pred::PowerInsphere,
    ];

    /// Also the predicate argument of benches/cgal/predicates_bench.
    pub fn name(self) -> &'static str {
        match self {
            Pred::Orient2d => "orient2d",
            Pred::Orient3d => "orient3d",
            Pred::Incircle => "incircle",
            Pred::Insphere => "insphere",
            Pred::PowerIncircle => "power_incircle",
            Pred::PowerInsphere => "power_insphere",
        }
    }

    pub fn points(self) -> usize {
        match self {
            Pred::Orient2d => 3,
            Pred::Orient3d | Pred::Incircle | Pred::PowerIncircle => 4,
            Pred::Insphere | Pred::PowerInsphere => 5,
        }
    }

    /// Numbers per point, the weight included.
    pub fn dim(self) -> usize {
        match self {
            Pred::Orient2d | Pred::Incircle => 2,
            Pred::Orient3d | Pred::Insphere | Pred::PowerIncircle => 3,
            Pred::PowerInsphere => 4,
        }
    }

    pub fn tuple_len(self) -> usize {
        self.points() * self.dim()
    }

    fn space_dim(self) -> usize {
        match self {
            Pred::Orient2d | Pred::Incircle | Pred::PowerIncircle => 2,
            _ => 3,
        }
    }

    fn weighted(self) -> bool {
        matches!(self, Pred::PowerIncircle | Pred::PowerInsphere)
    }

    pub fn families(self) -> &'static [Family] {
        if self.weighted() {
            &[Family::Uniform, Family::Degenerate, Family::CosphericalW0]
        } else {
            &[Family::Uniform, Family::Degenerate]
        }
    }

    /// Factor that turns CGAL's sign into Shewchuk's (= monge's) for the same argument order.
    /// CGAL's 3D orientation is sign det(q-p, r-p, s-p), Shewchuk's orient3d is det(a-d, b-d, c-d),
    /// which is the opposite for the same points; the 3D sphere tests inherit that flip because
    /// both define "positive = inside" relative to their own positive orientation.
    /// In 2D both use the counterclockwise-positive convention. The comparison counts
    /// disagreements after this mapping, so a wrong factor shows up as ~100% disagreements.
    pub fn cgal_to_monge(self) -> i8 {
        match self {
            Pred::Orient2d | Pred::Incircle | Pred::PowerIncircle => 1,
            Pred::Orient3d | Pred::Insphere | Pred::PowerInsphere => -1,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Coordinates uniform in [0, 1); weights (power tests) uniform in [0, 0.01).
    Uniform,
    /// Exactly degenerate before rounding of the constructed coordinates/weights, so the
    /// determinant is at rounding level and the floating-point filters cannot decide:
    /// near-collinear, near-coplanar, near-cocircular, near-cospherical, and for the power tests
    /// uniform points whose weights make them orthogonal to one circle/sphere.
    Degenerate,
    /// Power tests only: the near-cocircular/cospherical points with all weights zero, to compare
    /// with incircle/insphere on the same kind of input.
    CosphericalW0,
}

impl Family {
    pub fn name(self, pred: Pred) -> &'static str {
        match (self, pred) {
            (Family::Uniform, _) => "uniform",
            (Family::Degenerate, Pred::Orient2d) => "near-collinear",
            (Family::Degenerate, Pred::Orient3d) => "near-coplanar",
            (Family::Degenerate, Pred::Incircle) => "near-cocircular",
            (Family::Degenerate, Pred::Insphere) => "near-cospherical",
            (Family::Degenerate, _) => "near-orthogonal",
            (Family::CosphericalW0, Pred::PowerIncircle) => "near-cocircular,w=0",
            (Family::CosphericalW0, _) => "near-cospherical,w=0",
        }
    }

    fn index(self) -> u64 {
        match self {
            Family::Uniform => 0,
            Family::Degenerate => 1,
            Family::CosphericalW0 => 2,
        }
    }
}

fn rng_for(pred: Pred, family: Family) -> ChaCha8Rng {
    let p = Pred::ALL.iter().position(|&q| q == pred).unwrap() as u64;
    ChaCha8Rng::seed_from_u64(0x6d6f_6e67_6500_0000 ^ (p << 8) ^ family.index())
}

/// Uniform direction on the unit circle/sphere.
fn direction(rng: &mut ChaCha8Rng, d: usize) -> [f64; 3] {
    let phi = std::f64::consts::TAU * rng.gen::<f64>();
    if d == 2 {
        [phi.cos(), phi.sin(), 0.0]
    } else {
        let z = 2.0 * rng.gen::<f64>() - 1.0;
        let s = (1.0 - z * z).max(0.0).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }
}

/// `n` tuples of `pred`, flattened point after point, coordinates then weight.
/// Deterministic: the seed depends only on (pred, family).
pub fn generate(pred: Pred, family: Family, n: usize) -> Vec<f64> {
    let mut rng = rng_for(pred, family);
    let sd = pred.space_dim();
    let np = pred.points();
    let mut out = Vec::with_capacity(n * pred.tuple_len());
    let mut pts = vec![[0.0f64; 4]; np];
    for _ in 0..n {
        match family {
            Family::Uniform => {
                for p in pts.iter_mut() {
                    for c in p.iter_mut().take(sd) {
                        *c = rng.gen::<f64>();
                    }
                    p[sd] = if pred.weighted() {
                        0.01 * rng.gen::<f64>()
                    } else {
                        0.0
                    };
                }
            }
            Family::Degenerate if matches!(pred, Pred::Orient2d | Pred::Orient3d) => {
                // The last point is an affine combination of the others, rounded.
                for p in pts.iter_mut().take(np - 1) {
                    for c in p.iter_mut().take(sd) {
                        *c = rng.gen::<f64>();
                    }
                }
                let s: Vec<f64> = (1..np - 1).map(|_| rng.gen::<f64>()).collect();
                let mut last = pts[0];
                for (c, v) in last.iter_mut().enumerate().take(sd) {
                    for (k, sk) in s.iter().enumerate() {
                        *v += sk * (pts[k + 1][c] - pts[0][c]);
                    }
                }
                pts[np - 1] = last;
            }
            Family::Degenerate if pred.weighted() => {
                // Weights w = |p - c|^2 - R^2 make every point orthogonal to the sphere (c, R),
                // which is then the power sphere of any sub-simplex: the last point is on it.
                let center: Vec<f64> = (0..sd).map(|_| 0.25 + 0.5 * rng.gen::<f64>()).collect();
                let r = 0.1 + 0.15 * rng.gen::<f64>();
                for p in pts.iter_mut() {
                    let mut d2 = 0.0;
                    for (c, cc) in center.iter().enumerate() {
                        p[c] = rng.gen::<f64>();
                        d2 += (p[c] - cc) * (p[c] - cc);
                    }
                    p[sd] = d2 - r * r;
                }
            }
            Family::Degenerate | Family::CosphericalW0 => {
                // Points on one circle/sphere, up to the rounding of their coordinates.
                let center: Vec<f64> = (0..sd).map(|_| 0.25 + 0.5 * rng.gen::<f64>()).collect();
                let r = 0.1 + 0.15 * rng.gen::<f64>();
                for p in pts.iter_mut() {
                    let u = direction(&mut rng, sd);
                    for c in 0..sd {
                        p[c] = center[c] + r * u[c];
                    }
                    p[sd] = 0.0;
                }
            }
        }
        for p in &pts {
            out.extend_from_slice(&p[..pred.dim()]);
        }
    }
    out
}

pub fn write_f64s(path: &Path, v: &[f64]) -> std::io::Result<()> {
    let mut bytes = Vec::with_capacity(v.len() * 8);
    for x in v {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::File::create(path)?.write_all(&bytes)
}

pub fn read_f64s(path: &Path) -> std::io::Result<Vec<f64>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.read_to_end(&mut bytes)?;
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect())
}

/// Typed tuples, built before timing so that the timed loops only load arrays and call.
pub enum Tuples {
    P2x3(Vec<[[f64; 2]; 3]>),
    P2x4(Vec<[[f64; 2]; 4]>),
    P3x4(Vec<[[f64; 3]; 4]>),
    P3x5(Vec<[[f64; 3]; 5]>),
    P4x5(Vec<[[f64; 4]; 5]>),
}

fn typed<const P: usize, const D: usize>(flat: &[f64]) -> Vec<[[f64; D]; P]> {
    flat.chunks_exact(P * D)
        .map(|t| std::array::from_fn(|i| std::array::from_fn(|j| t[i * D + j])))
        .collect()
}

impl Tuples {
    pub fn new(pred: Pred, flat: &[f64]) -> Tuples {
        match pred {
            Pred::Orient2d => Tuples::P2x3(typed(flat)),
            Pred::Incircle => Tuples::P2x4(typed(flat)),
            Pred::Orient3d | Pred::PowerIncircle => Tuples::P3x4(typed(flat)),
            Pred::Insphere => Tuples::P3x5(typed(flat)),
            Pred::PowerInsphere => Tuples::P4x5(typed(flat)),
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Tuples::P2x3(v) => v.len(),
            Tuples::P2x4(v) => v.len(),
            Tuples::P3x4(v) => v.len(),
            Tuples::P3x5(v) => v.len(),
            Tuples::P4x5(v) => v.len(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Impl {
    Monge,
    Robust,
    GeometryPredicates,
}

impl Impl {
    pub const ALL: [Impl; 3] = [Impl::Monge, Impl::Robust, Impl::GeometryPredicates];

    pub fn name(self) -> &'static str {
        match self {
            Impl::Monge => "monge",
            Impl::Robust => "robust",
            Impl::GeometryPredicates => "geometry-predicates",
        }
    }

    /// `robust` and `geometry-predicates` have no power tests.
    pub fn has(self, pred: Pred) -> bool {
        self == Impl::Monge || !pred.weighted()
    }
}

#[inline(always)]
fn sgn(s: mp::Sign) -> i8 {
    match s {
        mp::Sign::Negative => -1,
        mp::Sign::Zero => 0,
        mp::Sign::Positive => 1,
    }
}

#[inline(always)]
fn fsgn(x: f64) -> i8 {
    (x > 0.0) as i8 - (x < 0.0) as i8
}

#[inline(always)]
fn c2(p: [f64; 2]) -> robust::Coord<f64> {
    robust::Coord { x: p[0], y: p[1] }
}

#[inline(always)]
fn c3(p: [f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

// One loop per (predicate, implementation), the dispatch outside it, so that each timed loop
// is a plain sequence of calls and stores.
#[inline(always)]
fn fill<T>(out: &mut [i8], inputs: &[T], f: impl Fn(&T) -> i8) {
    // By reference: copying a whole tuple (up to 160 bytes) per call compiles to a memcpy call.
    for (o, t) in out.iter_mut().zip(inputs) {
        *o = f(t);
    }
}

/// Evaluates `pred` with `imp` on the tuples `start..start + out.len()`, writing their signs
/// (-1, 0, 1) into `out`.
/// Panics if `imp` has no such predicate, the tuples are of another predicate, or out of range.
pub fn eval(pred: Pred, imp: Impl, t: &Tuples, start: usize, out: &mut [i8]) {
    use geometry_predicates as gp;
    let range = start..start + out.len();
    assert!(range.end <= t.len());
    match (pred, imp, t) {
        (Pred::Orient2d, Impl::Monge, Tuples::P2x3(v)) => {
            fill(out, &v[range], |&[a, b, c]| sgn(mp::orient2d(a, b, c)))
        }
        (Pred::Orient2d, Impl::Robust, Tuples::P2x3(v)) => fill(out, &v[range], |&[a, b, c]| {
            fsgn(robust::orient2d(c2(a), c2(b), c2(c)))
        }),
        (Pred::Orient2d, Impl::GeometryPredicates, Tuples::P2x3(v)) => {
            fill(out, &v[range], |&[a, b, c]| fsgn(gp::orient2d(a, b, c)))
        }
        (Pred::Orient3d, Impl::Monge, Tuples::P3x4(v)) => fill(out, &v[range], |&[a, b, c, d]| {
            sgn(mp::orient3d(a, b, c, d))
        }),
        (Pred::Orient3d, Impl::Robust, Tuples::P3x4(v)) => fill(out, &v[range], |&[a, b, c, d]| {
            fsgn(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
        }),
        (Pred::Orient3d, Impl::GeometryPredicates, Tuples::P3x4(v)) => {
            fill(out, &v[range], |&[a, b, c, d]| {
                fsgn(gp::orient3d(a, b, c, d))
            })
        }
        (Pred::Incircle, Impl::Monge, Tuples::P2x4(v)) => fill(out, &v[range], |&[a, b, c, d]| {
            sgn(mp::incircle(a, b, c, d))
        }),
        (Pred::Incircle, Impl::Robust, Tuples::P2x4(v)) => fill(out, &v[range], |&[a, b, c, d]| {
            fsgn(robust::incircle(c2(a), c2(b), c2(c), c2(d)))
        }),
        (Pred::Incircle, Impl::GeometryPredicates, Tuples::P2x4(v)) => {
            fill(out, &v[range], |&[a, b, c, d]| {
                fsgn(gp::incircle(a, b, c, d))
            })
        }
        (Pred::Insphere, Impl::Monge, Tuples::P3x5(v)) => {
            fill(out, &v[range], |&[a, b, c, d, e]| {
                sgn(mp::insphere(a, b, c, d, e))
            })
        }
        (Pred::Insphere, Impl::Robust, Tuples::P3x5(v)) => {
            fill(out, &v[range], |&[a, b, c, d, e]| {
                fsgn(robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e)))
            })
        }
        (Pred::Insphere, Impl::GeometryPredicates, Tuples::P3x5(v)) => {
            fill(out, &v[range], |&[a, b, c, d, e]| {
                fsgn(gp::insphere(a, b, c, d, e))
            })
        }
        (Pred::PowerIncircle, Impl::Monge, Tuples::P3x4(v)) => {
            fill(out, &v[range], |&[a, b, c, d]| {
                sgn(mp::power_incircle(a, b, c, d))
            })
        }
        (Pred::PowerInsphere, Impl::Monge, Tuples::P4x5(v)) => {
            fill(out, &v[range], |&[a, b, c, d, e]| {
                sgn(mp::power_insphere(a, b, c, d, e))
            })
        }
        _ => panic!("{} has no {} for these tuples", imp.name(), pred.name()),
    }
}

/// How many tuples monge's floating-point filter leaves to the exact stage: shows whether an
/// input family really exercises the exact path.
pub fn filter_undecided(pred: Pred, t: &Tuples) -> usize {
    use monge_predicates::filter as f;
    match (pred, t) {
        (Pred::Orient2d, Tuples::P2x3(v)) => v
            .iter()
            .filter(|[a, b, c]| f::orient2d(*a, *b, *c).is_none())
            .count(),
        (Pred::Orient3d, Tuples::P3x4(v)) => v
            .iter()
            .filter(|[a, b, c, d]| f::orient3d(*a, *b, *c, *d).is_none())
            .count(),
        (Pred::Incircle, Tuples::P2x4(v)) => v
            .iter()
            .filter(|[a, b, c, d]| f::incircle(*a, *b, *c, *d).is_none())
            .count(),
        (Pred::Insphere, Tuples::P3x5(v)) => v
            .iter()
            .filter(|[a, b, c, d, e]| f::insphere(*a, *b, *c, *d, *e).is_none())
            .count(),
        (Pred::PowerIncircle, Tuples::P3x4(v)) => v
            .iter()
            .filter(|[a, b, c, d]| f::power_incircle(*a, *b, *c, *d).is_none())
            .count(),
        (Pred::PowerInsphere, Tuples::P4x5(v)) => v
            .iter()
            .filter(|[a, b, c, d, e]| f::power_insphere(*a, *b, *c, *d, *e).is_none())
            .count(),
        _ => panic!("tuples are not of {}", pred.name()),
    }
}
