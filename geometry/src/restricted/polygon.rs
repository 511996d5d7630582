//! Clipping one triangle of the soup by the bisectors of one site: the convex polygon `Pow_i ∩ sigma` with
//! symbolic vertices (simplex-soup paper, Section 6.1; Geogram's restricted-Voronoi clipping loop is the model).
//!
//! Every polygon edge carries the support it lies on: a side of the triangle or the bisector of the owner and
//! another site. A vertex is the meeting point of its two edges' supports, so its symbolic form follows from the
//! two labels: a triangle corner, a side ∩ one bisector, or the triangle ∩ two bisectors. Which side of a further
//! bisector it lies on is decided by [`monge_predicates::laguerre_side`], exactly and with symbolic perturbation;
//! the `f64` positions carried along are constructions for integration only.

use super::soup::{cross, dot, norm, sub};
use crate::mesh::Point3;
use monge_predicates::{laguerre_corner_side, LaguerreFrame, LaguerreSite, PreparedVertex, Sign};

/// The support of a polygon edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Label {
    /// Side `e` of the triangle, from corner `e` to corner `e + 1 (mod 3)`.
    Side(u8),
    /// The bisector of the owner and this site.
    Bisector(u32),
}

/// A polygon vertex: its constructed position, the label of the edge that leaves it, and its symbolic form
/// prepared for side tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vertex {
    pub pos: Point3,
    pub out: Label,
    /// Index of its prepared symbolic form in the piece's arena.
    prepared: u32,
}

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

    /// `pi_i(x) - pi_m(x)` in floating point (for positions only).
    #[inline]
    pub fn power_difference(&self, i: u32, m: u32, x: Point3) -> f64 {
        let p = |k: u32| {
            let d = sub(x, self.points[k as usize]);
            dot(d, d) + self.psi[k as usize]
        };
        p(i) - p(m)
    }
}

/// `Lag_owner ∩ triangle`, clipped so far by some of the owner's bisectors.
pub(crate) struct Polygon<'a> {
    corners: [Point3; 3],
    sites: &'a Sites<'a>,
    owner: u32,
    pub vertices: Vec<Vertex>,
    scratch: Vec<Vertex>,
    signs: Vec<Sign>,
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
            sites,
            owner,
            vertices: Vec::with_capacity(8),
            scratch: Vec::with_capacity(8),
            signs: Vec::with_capacity(8),
            frame,
            prepared: Vec::with_capacity(32),
        };
        p.reset(owner);
        p
    }

    /// Another triangle and owner, keeping the buffers.
    pub fn set_simplex(&mut self, corners: [Point3; 3], owner: u32) {
        self.corners = corners;
        self.frame.set_simplex(&corners, self.sites.site(owner));
        self.reset(owner);
    }

    /// Resets to the whole triangle with a new owner, keeping the buffers.
    pub fn reset(&mut self, owner: u32) {
        self.owner = owner;
        self.frame.reset(self.sites.site(owner));
        self.vertices.clear();
        self.prepared.clear();
        for e in 0..3u8 {
            self.prepared.push(self.frame.prepare(&[e], &[]));
            let prepared = self.prepared.len() as u32 - 1;
            self.vertices.push(Vertex { pos: self.corners[e as usize], out: Label::Side(e), prepared });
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

    fn vertex(&mut self, pos: Point3, incoming: Label, out: Label) -> Vertex {
        let (face, nf, j, nj) = Self::symbolic(incoming, out);
        let bisectors = [self.sites.site(j[0]), self.sites.site(j[1])];
        self.prepared.push(self.frame.prepare(&face[..nf], &bisectors[..nj]));
        Vertex { pos, out, prepared: self.prepared.len() as u32 - 1 }
    }

    /// The owner site.
    pub fn owner(&self) -> u32 {
        self.owner
    }

    /// Which side of the bisector (owner, m) vertex `k` lies on.
    fn side(&mut self, k: usize, m: u32) -> Sign {
        let test = self.sites.site(m);
        self.frame.side_prepared(&self.prepared[self.vertices[k].prepared as usize], test)
    }

    /// Whether the whole triangle lies on the owner's side of the bisector (owner, m): then so does the polygon.
    pub fn triangle_inside(&self, m: u32) -> bool {
        let (owner, test) = (self.sites.site(self.owner), self.sites.site(m));
        self.corners.iter().all(|&c| laguerre_corner_side(c, owner, test) != Sign::Positive)
    }

    /// Clips by the half-space of points closer (in perturbed power distance) to the owner than to `m`.
    pub fn clip(&mut self, m: u32) -> Clip {
        let n = self.vertices.len();
        self.signs.clear();
        let mut outside = 0;
        for k in 0..n {
            let s = self.side(k, m);
            // Zero only for a vertex that cannot exist; keeping it is the harmless choice.
            debug_assert_ne!(s, Sign::Zero, "symbolic vertex on a bisector");
            outside += (s == Sign::Positive) as usize;
            self.signs.push(s);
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
            let (u, v) = (self.vertices[k], self.vertices[(k + 1) % n]);
            let (u_in, v_in) = (self.signs[k] != Sign::Positive, self.signs[(k + 1) % n] != Sign::Positive);
            if u_in {
                self.scratch.push(u);
            }
            if u_in != v_in {
                let pos = self.crossing(u.pos, v.pos, m);
                // Leaving the half-space, the new edge runs along the bisector; re-entering, along u's edge.
                let w = if u_in {
                    self.vertex(pos, u.out, Label::Bisector(m))
                } else {
                    self.vertex(pos, Label::Bisector(m), u.out)
                };
                self.scratch.push(w);
            }
        }
        std::mem::swap(&mut self.vertices, &mut self.scratch);
        Clip::Cut
    }

    /// Where the segment `[u, v]` meets the bisector (owner, m), constructed in floating point.
    fn crossing(&self, u: Point3, v: Point3, m: u32) -> Point3 {
        let (su, sv) = (self.sites.power_difference(self.owner, m, u), self.sites.power_difference(self.owner, m, v));
        let t = if su != sv { (su / (su - sv)).clamp(0.0, 1.0) } else { 0.5 };
        [u[0] + t * (v[0] - u[0]), u[1] + t * (v[1] - u[1]), u[2] + t * (v[2] - u[2])]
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

#[cfg(test)]
mod tests {
    use super::*;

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
