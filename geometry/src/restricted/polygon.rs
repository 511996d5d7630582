//! Clipping one triangle of the soup by the bisectors of one site: the convex polygon `Pow_i ∩ sigma` with
//! symbolic vertices (simplex-soup paper, Section 6.1; Geogram's restricted-Voronoi clipping loop is the model).
//!
//! Every polygon edge carries the support it lies on: a side of the triangle or the bisector of the owner and
//! another site. A vertex is the meeting point of its two edges' supports, so its symbolic form follows from the
//! two labels: a triangle corner, a side ∩ one bisector, or the triangle ∩ two bisectors. Which side of a further
//! bisector it lies on is decided by [`monge_predicates::laguerre_side`], exactly and with symbolic perturbation.
//! The `f64` positions carried along, with rigorous bounds on their distances to the exact vertices
//! ([`super::constructed`]), let [`PointFilter`] decide most tests first; only the ones it cannot settle prepare the
//! symbolic vertex.

use super::constructed::{crossing, frame_scale, nearer_than, Constructed};
use super::soup::{cross, dot, norm, sub};
use crate::mesh::Point3;
use monge_predicates::{FrameOrigin, LaguerreFrame, LaguerreSite, PreparedVertex, Sign};

/// The support of a polygon edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Label {
    /// Side `e` of the triangle, from corner `e` to corner `e + 1 (mod 3)`.
    Side(u8),
    /// The bisector of the owner and this site.
    Bisector(u32),
}

/// A polygon vertex: its constructed position, the label of the edge that leaves it (the edge that enters it is
/// the previous vertex's), and its symbolic form once a side test needed it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vertex {
    pub pos: Point3,
    pub out: Label,
    /// A rigorous upper bound on the distance from `pos` to the exact (unperturbed) vertex: zero at the corners,
    /// carried through the clips by [`crossing`].
    error: f64,
    /// Index of its prepared symbolic form in the piece's arena, [`UNPREPARED`] until an exact side test needs it.
    prepared: u32,
}

impl Vertex {
    #[inline]
    fn constructed(&self) -> Constructed {
        Constructed { pos: self.pos, error: self.error }
    }
}

/// The `prepared` index of a vertex not prepared yet.
const UNPREPARED: u32 = u32::MAX;

/// What one clip did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Clip {
    /// The half-space contains the whole polygon.
    Untouched,
    /// The polygon was cut.
    Cut,
    /// Nothing is left.
    Empty,
}

/// The sites and weights one evaluation works with.
pub(crate) struct Sites<'a> {
    pub points: &'a [Point3],
    pub psi: &'a [f64],
}

impl Sites<'_> {
    #[inline]
    pub fn site(&self, k: u32) -> LaguerreSite {
        LaguerreSite { point: self.points[k as usize], psi: self.psi[k as usize], index: k }
    }
}

/// `Lag_owner ∩ triangle`, clipped so far by some of the owner's bisectors.
pub(crate) struct Polygon<'a> {
    corners: [Point3; 3],
    /// The bisectors are evaluated in the frame at the first corner, accurate to this size ([`frame_scale`]).
    scale: f64,
    /// The owner's power at the first corner, for those frames.
    origin: FrameOrigin,
    sites: &'a Sites<'a>,
    owner: u32,
    pub vertices: Vec<Vertex>,
    scratch: Vec<Vertex>,
    /// Per vertex, the filter's `(value, bound)` for the bisector of the clip in progress, and whether it is kept.
    values: Vec<((f64, f64), bool)>,
    frame: LaguerreFrame,
    /// Prepared symbolic forms of the vertices, kept out of the vertices (which are copied while clipping).
    prepared: Vec<PreparedVertex>,
}

impl<'a> Polygon<'a> {
    /// The whole triangle, owned by `owner`.
    pub fn new(corners: [Point3; 3], sites: &'a Sites<'a>, owner: u32) -> Polygon<'a> {
        let frame = LaguerreFrame::new(&corners, sites.site(owner));
        let mut p = Polygon {
            corners,
            scale: frame_scale(&corners),
            origin: FrameOrigin::new(corners[0], sites.site(owner)),
            sites,
            owner,
            vertices: Vec::with_capacity(8),
            scratch: Vec::with_capacity(8),
            values: Vec::with_capacity(8),
            frame,
            prepared: Vec::with_capacity(32),
        };
        p.reset(owner);
        p
    }

    /// Another triangle and owner, keeping the buffers.
    pub fn set_simplex(&mut self, corners: [Point3; 3], owner: u32) {
        self.corners = corners;
        self.scale = frame_scale(&corners);
        self.frame.set_simplex(&corners, self.sites.site(owner));
        self.reset(owner);
    }

    /// Resets to the whole triangle with a new owner, keeping the buffers.
    pub fn reset(&mut self, owner: u32) {
        self.owner = owner;
        self.origin = FrameOrigin::new(self.corners[0], self.sites.site(owner));
        self.frame.reset(self.sites.site(owner));
        self.vertices.clear();
        self.prepared.clear();
        for e in 0..3u8 {
            let pos = self.corners[e as usize];
            self.vertices.push(Vertex { pos, out: Label::Side(e), error: 0.0, prepared: UNPREPARED });
        }
    }

    /// The symbolic form of the vertex between edges `incoming` and `outgoing`: the corners of its face of the
    /// triangle and the bisector sites.
    fn symbolic(incoming: Label, outgoing: Label) -> ([u8; 3], usize, [u32; 2], usize) {
        match (incoming, outgoing) {
            (Label::Side(a), Label::Side(b)) => {
                // Sides a and b share corner b when b follows a, corner a when a follows b.
                ([if b == (a + 1) % 3 { b } else { a }, 0, 0], 1, [0; 2], 0)
            }
            (Label::Side(e), Label::Bisector(j)) | (Label::Bisector(j), Label::Side(e)) => {
                ([e, (e + 1) % 3, 0], 2, [j, 0], 1)
            }
            (Label::Bisector(j), Label::Bisector(k)) => ([0, 1, 2], 3, [j, k], 2),
        }
    }

    /// Whether every exact vertex, hence the piece (their convex hull), is nearer than `r` to `y`: the exact
    /// vertices lie in the balls of radius `error` about the constructed ones ([`nearer_than`]; `false` when unsure).
    pub fn within(&self, y: Point3, r: f64) -> bool {
        self.vertices.iter().all(|v| nearer_than(v.constructed(), y, r))
    }

    /// The owner site.
    pub fn owner(&self) -> u32 {
        self.owner
    }

    /// The exact side test of vertex `k` against the bisector (owner, m), preparing its symbolic form on first
    /// use (the filter's fallback: rare, kept out of the clip's loop).
    #[cold]
    #[inline(never)]
    fn side(&mut self, k: usize, m: u32) -> Sign {
        let n = self.vertices.len();
        if self.vertices[k].prepared == UNPREPARED {
            let incoming = self.vertices[(k + n - 1) % n].out;
            let (face, nf, j, nj) = Self::symbolic(incoming, self.vertices[k].out);
            let bisectors = [self.sites.site(j[0]), self.sites.site(j[1])];
            self.prepared.push(self.frame.prepare(&face[..nf], &bisectors[..nj]));
            self.vertices[k].prepared = self.prepared.len() as u32 - 1;
        }
        let test = self.sites.site(m);
        self.frame.side_prepared(&self.prepared[self.vertices[k].prepared as usize], test)
    }

    /// Clips by the half-space of points closer (in perturbed power distance) to the owner than to `m`.
    pub fn clip(&mut self, m: u32) -> Clip {
        // In the frame at the first corner: the sites may be far from the triangle (module `constructed`).
        let filter = self.origin.filter(self.sites.site(m), self.scale);
        let n = self.vertices.len();
        self.values.clear();
        let mut outside = 0;
        for k in 0..n {
            // The Cartesian filter first (a dot product); the symbolic vertex only when it cannot tell.
            let (value, bound) = filter.evaluate(self.vertices[k].pos, self.vertices[k].error);
            let out = if value > bound {
                true
            } else if value < -bound {
                false
            } else {
                let s = self.side(k, m);
                // Zero only for a vertex that cannot exist; keeping it is the harmless choice.
                debug_assert_ne!(s, Sign::Zero, "symbolic vertex on a bisector");
                s == Sign::Positive
            };
            outside += out as usize;
            self.values.push(((value, bound), !out));
        }
        if outside == 0 {
            return Clip::Untouched;
        }
        if outside == n {
            self.vertices.clear();
            return Clip::Empty;
        }
        self.scratch.clear();
        for k in 0..n {
            let next = (k + 1) % n;
            let (u, v) = (self.vertices[k], self.vertices[next]);
            let ((u_value, u_in), (v_value, v_in)) = (self.values[k], self.values[next]);
            if u_in {
                self.scratch.push(u);
            }
            if u_in != v_in {
                // Leaving the half-space, the new edge runs along the bisector; re-entering, along u's edge. The
                // crossing is constructed from the kept end.
                let (c, out) = if u_in {
                    (crossing(u.constructed(), u_value, v.constructed(), v_value), Label::Bisector(m))
                } else {
                    (crossing(v.constructed(), v_value, u.constructed(), u_value), u.out)
                };
                self.scratch.push(Vertex { pos: c.pos, out, error: c.error, prepared: UNPREPARED });
            }
        }
        std::mem::swap(&mut self.vertices, &mut self.scratch);
        Clip::Cut
    }
}

/// An affine density on a triangle: `rho(x) = rho_0 + g . (x - c_0)`, with `g` in the triangle's plane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AffineDensity {
    origin: Point3,
    value: f64,
    gradient: Point3,
}

impl AffineDensity {
    /// The affine interpolant of `values` at the corners of a non-degenerate triangle (uniform when all equal).
    pub fn on_triangle(corners: &[Point3; 3], values: [f64; 3]) -> AffineDensity {
        let (e1, e2) = (sub(corners[1], corners[0]), sub(corners[2], corners[0]));
        let (d1, d2) = (values[1] - values[0], values[2] - values[0]);
        let gradient = if d1 == 0.0 && d2 == 0.0 {
            [0.0; 3]
        } else {
            let (g11, g12, g22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
            let det = g11 * g22 - g12 * g12;
            let (a, b) = ((d1 * g22 - d2 * g12) / det, (d2 * g11 - d1 * g12) / det);
            [a * e1[0] + b * e2[0], a * e1[1] + b * e2[1], a * e1[2] + b * e2[2]]
        };
        AffineDensity { origin: corners[0], value: values[0], gradient }
    }

    /// The density at `x` (clamped at zero: constructed points may stray by a rounding error).
    #[inline]
    pub fn at(&self, x: Point3) -> f64 {
        (self.value + dot(self.gradient, sub(x, self.origin))).max(0.0)
    }
}

/// `integral of rho`, `integral of rho x` and `integral of rho |x - y|^2` over the triangle `[a, b, c]`, exactly for
/// affine `rho` (the last is cubic: the degree-3 rule with weights 3, 8, 27 on corners, edge midpoints, centroid).
pub(crate) fn triangle_integrals(t: [Point3; 3], rho: &AffineDensity, y: Point3) -> (f64, Point3, f64) {
    let area = norm(cross(sub(t[1], t[0]), sub(t[2], t[0]))) / 2.0;
    if area == 0.0 {
        return (0.0, [0.0; 3], 0.0);
    }
    let r = [rho.at(t[0]), rho.at(t[1]), rho.at(t[2])];
    let rsum = r[0] + r[1] + r[2];
    let mass = area * rsum / 3.0;
    let mut moment = [0.0; 3];
    for a in 0..3 {
        let weighted = r[0] * t[0][a] + r[1] * t[1][a] + r[2] * t[2][a];
        moment[a] = area / 12.0 * (weighted + rsum * (t[0][a] + t[1][a] + t[2][a]));
    }
    let f = |x: Point3| {
        let d = sub(x, y);
        rho.at(x) * dot(d, d)
    };
    let mid = |p: Point3, q: Point3| [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0];
    let centroid =
        [(t[0][0] + t[1][0] + t[2][0]) / 3.0, (t[0][1] + t[1][1] + t[2][1]) / 3.0, (t[0][2] + t[1][2] + t[2][2]) / 3.0];
    let corners = f(t[0]) + f(t[1]) + f(t[2]);
    let mids = f(mid(t[0], t[1])) + f(mid(t[1], t[2])) + f(mid(t[2], t[0]));
    let cost = area * (3.0 * corners + 8.0 * mids + 27.0 * f(centroid)) / 60.0;
    (mass, moment, cost)
}

/// `integral of rho`, `integral of rho x` and `integral of rho |x - y|^2` over the convex polygon `vertices` of a
/// triangle with normal `normal` (of length `length`), counter-clockwise about it, for a uniform `rho`: the sums over
/// the fan from the first vertex of the closed forms on a triangle `[a, b, c]` of area `A`, `A (a + b + c) / 3` and
/// `A / 6 (a.a + b.b + c.c + a.b + b.c + c.a)` (corners relative to `y`), each area from the fan triangle's cross
/// product along the normal (no square root per triangle, unlike [`triangle_integrals`]).
pub(crate) fn uniform_polygon_integrals(
    vertices: &[Vertex],
    normal: Point3,
    length: f64,
    rho: f64,
    y: Point3,
) -> (f64, Point3, f64) {
    let (mut mass, mut moment, mut cost) = (0.0, [0.0; 3], 0.0);
    if vertices.len() < 3 || !(length > 0.0) {
        return (mass, moment, cost);
    }
    let first = vertices[0].pos;
    let a = sub(first, y);
    let aa = dot(a, a);
    for k in 1..vertices.len() - 1 {
        let (p, q) = (vertices[k].pos, vertices[k + 1].pos);
        let (b, c) = (sub(p, y), sub(q, y));
        // From the polygon's own vertices, not their offsets from the site, which may be far away (the offsets'
        // rounding would swamp the area). Non-negative for a convex polygon but for rounding; clamped like the
        // unsigned area it replaces.
        let area = (dot(cross(sub(p, first), sub(q, first)), normal) / (2.0 * length)).max(0.0);
        mass += area;
        for d in 0..3 {
            moment[d] += area * (first[d] + p[d] + q[d]) / 3.0;
        }
        cost += area * (aa + dot(b, b) + dot(c, c) + dot(a, b) + dot(b, c) + dot(c, a)) / 6.0;
    }
    (rho * mass, moment.map(|m| rho * m), rho * cost)
}

#[cfg(test)]
mod tests {
    use super::super::constructed::oracle::{exact_vertex, holds, random_case};
    use super::*;
    use monge_predicates::PointFilter;
    use rand::SeedableRng;

    /// After every clip, each vertex's constructed position is within its `error` of the exact vertex, and wherever
    /// the Cartesian filter decides a side test it agrees with the exact predicate of the symbolic vertex; on random
    /// triangles and sites, and on lattices (bisectors through corners and vertices, several through one point).
    #[test]
    fn vertex_errors_bound_the_distance_to_the_exact_vertices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut checked, mut tight, mut decided) = (0usize, 0usize, 0usize);
        for lattice in [false, true] {
            for _ in 0..80 {
                let (corners, points, psi) = random_case::<3>(&mut rng, lattice, 14);
                if norm(cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]))) == 0.0 {
                    continue;
                }
                let sites = Sites { points: &points, psi: &psi };
                let mut piece = Polygon::new(corners, &sites, 0);
                for m in 1..points.len() as u32 {
                    let filter = PointFilter::new(sites.site(0), sites.site(m), corners[0], frame_scale(&corners));
                    for k in 0..piece.vertices.len() {
                        let v = piece.vertices[k];
                        if let Some(sign) = filter.sign(v.pos, v.error) {
                            assert_eq!(sign, piece.side(k, m), "vertex {k} against {m}");
                            decided += 1;
                        }
                    }
                    if piece.clip(m) == Clip::Empty {
                        break;
                    }
                    let n = piece.vertices.len();
                    for k in 0..n {
                        let v = piece.vertices[k];
                        if !v.error.is_finite() {
                            continue;
                        }
                        let (face, nf, j, nj) = Polygon::symbolic(piece.vertices[(k + n - 1) % n].out, v.out);
                        let face: Vec<Point3> = face[..nf].iter().map(|&c| corners[c as usize]).collect();
                        let exact = exact_vertex(&face, &sites, 0, &j[..nj]);
                        assert!(holds(v.constructed(), &exact), "{face:?} {j:?}: error {} too small", v.error);
                        checked += 1;
                        tight += (v.error < 1e-12) as usize;
                    }
                }
            }
        }
        assert!(checked > 2000 && tight * 10 > checked * 9 && decided > 2000, "{checked} {tight} {decided}");
    }

    /// The closed forms for a uniform density agree with the cubic rule of `triangle_integrals` over the same fan, on
    /// triangles clipped by random bisectors (convex polygons of 3 to 9 vertices, counter-clockwise about the normal).
    #[test]
    fn uniform_polygon_integrals_match_the_fan_quadrature() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut compared = 0;
        for _ in 0..500 {
            let (corners, points, psi) = random_case::<3>(&mut rng, false, 8);
            let normal = cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]));
            if dot(normal, normal) < 1e-6 {
                continue;
            }
            let sites = Sites { points: &points, psi: &psi };
            let mut piece = Polygon::new(corners, &sites, 0);
            for m in 1..points.len() as u32 {
                if piece.clip(m) == Clip::Empty {
                    break;
                }
            }
            let v = &piece.vertices;
            if v.len() < 3 {
                continue;
            }
            let rho = 2.5;
            let flat = AffineDensity::on_triangle(&corners, [rho; 3]);
            let y = points[0];
            let (mut mass, mut moment, mut cost) = (0.0, [0.0; 3], 0.0);
            for k in 1..v.len() - 1 {
                let (m, c, q) = triangle_integrals([v[0].pos, v[k].pos, v[k + 1].pos], &flat, y);
                mass += m;
                cost += q;
                for a in 0..3 {
                    moment[a] += c[a];
                }
            }
            let (m, c, q) = uniform_polygon_integrals(v, normal, dot(normal, normal).sqrt(), rho, y);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            assert!(close(m, mass) && close(q, cost), "{m} {mass} {q} {cost}");
            assert!((0..3).all(|a| close(c[a], moment[a])), "{c:?} {moment:?}");
            compared += (mass > 1e-6) as usize;
        }
        assert!(compared > 200, "{compared}");
    }

    #[test]
    fn quadrature_is_exact_for_affine_densities() {
        // Unit right triangle, rho = 1 + x: mass = 1/2 + 1/6, moment_x = 1/6 + 1/12, cost about y = 0:
        // integral (1 + x)(x^2 + y^2) = 1/12 + 1/12 + 1/20 + 1/60 (x^3: 1/20, x y^2: 1/60).
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let rho = AffineDensity::on_triangle(&t, [1.0, 2.0, 1.0]);
        let (m, c, cost) = triangle_integrals(t, &rho, [0.0; 3]);
        assert!((m - (0.5 + 1.0 / 6.0)).abs() < 1e-15);
        assert!((c[0] - (1.0 / 6.0 + 1.0 / 12.0)).abs() < 1e-15);
        assert!((cost - (1.0 / 12.0 + 1.0 / 12.0 + 1.0 / 20.0 + 1.0 / 60.0)).abs() < 1e-15, "{cost}");
    }
}
