//! Clipping one tetrahedron of the soup by the bisectors of one site: the convex polyhedron `Pow_i ∩ tau` with
//! symbolic vertices (the volume case of the simplex-soup paper's Section 6.1 loop).
//!
//! A vertex is the meeting point of three planes, each a facet of the tetrahedron (facet `f` is opposite corner
//! `f`) or the bisector of the owner and another site; its symbolic form for
//! [`monge_predicates::laguerre_side`] is the face of the tetrahedron spanned by the corners no listed facet is
//! opposite to (a corner, an edge, a triangle or the whole tetrahedron) and the listed bisectors. Under the symbolic
//! perturbation no four planes meet at a point, so the polyhedron is simple: two vertices share an edge exactly when
//! they share two planes, and clipping needs no other topology.

use super::polygon::{Clip, Sites};
use super::soup::{cross, dot, norm, sub};
use crate::mesh::Point3;
use monge_predicates::{laguerre_corner_side, LaguerreFrame, LaguerreSite, PreparedVertex, Sign};

/// A plane: facet `f` of the tetrahedron (`f < 4`) or the bisector with site `m` (stored as `m + 4`).
pub(crate) type Plane = u32;

/// The bisector plane with site `m`.
fn bisector(m: u32) -> Plane {
    m + 4
}

/// The site of a bisector plane, `None` for a facet.
pub(crate) fn site_of(p: Plane) -> Option<u32> {
    p.checked_sub(4)
}

/// A polyhedron vertex: its three planes (sorted) and constructed position.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vertex {
    pub planes: [Plane; 3],
    pub pos: Point3,
    /// Index of its prepared symbolic form in the piece's arena.
    prepared: u32,
}

/// `Pow_owner ∩ tetrahedron`, clipped so far by some of the owner's bisectors.
pub(crate) struct Polyhedron<'a> {
    corners: [Point3; 4],
    sites: &'a Sites<'a>,
    owner: u32,
    pub vertices: Vec<Vertex>,
    scratch: Vec<Vertex>,
    signs: Vec<Sign>,
    frame: LaguerreFrame,
    /// Prepared symbolic forms of the vertices, kept out of the vertices (which are copied while clipping).
    prepared: Vec<PreparedVertex>,
}

impl<'a> Polyhedron<'a> {
    /// The whole tetrahedron, owned by `owner`.
    pub fn new(corners: [Point3; 4], sites: &'a Sites<'a>, owner: u32) -> Polyhedron<'a> {
        let frame = LaguerreFrame::new(&corners, sites.site(owner));
        let mut p = Polyhedron {
            corners,
            sites,
            owner,
            vertices: Vec::new(),
            scratch: Vec::new(),
            signs: Vec::new(),
            frame,
            prepared: Vec::new(),
        };
        p.reset(owner);
        p
    }

    /// Another tetrahedron and owner, keeping the buffers.
    pub fn set_simplex(&mut self, corners: [Point3; 4], owner: u32) {
        self.corners = corners;
        self.frame.set_simplex(&corners, self.sites.site(owner));
        self.reset(owner);
    }

    /// Resets to the whole tetrahedron with a new owner.
    pub fn reset(&mut self, owner: u32) {
        self.owner = owner;
        self.frame.reset(self.sites.site(owner));
        self.vertices.clear();
        self.prepared.clear();
        for c in 0..4u32 {
            // Corner c lies on the three facets other than its opposite one.
            let mut planes = [0; 3];
            let mut k = 0;
            for f in 0..4u32 {
                if f != c {
                    planes[k] = f;
                    k += 1;
                }
            }
            let v = self.vertex(planes, self.corners[c as usize]);
            self.vertices.push(v);
        }
    }

    /// The owner site.
    pub fn owner(&self) -> u32 {
        self.owner
    }

    fn vertex(&mut self, planes: [Plane; 3], pos: Point3) -> Vertex {
        Self::make_vertex(&mut self.frame, &mut self.prepared, self.sites, planes, pos)
    }

    fn make_vertex(
        frame: &mut LaguerreFrame,
        arena: &mut Vec<PreparedVertex>,
        sites: &Sites<'_>,
        planes: [Plane; 3],
        pos: Point3,
    ) -> Vertex {
        let (face, nf, j, nj) = symbolic(sites, planes);
        arena.push(frame.prepare(&face[..nf], &j[..nj]));
        Vertex { planes, pos, prepared: arena.len() as u32 - 1 }
    }

    fn side(&mut self, k: usize, m: u32) -> Sign {
        let test = self.sites.site(m);
        self.frame.side_prepared(&self.prepared[self.vertices[k].prepared as usize], test)
    }

    /// Whether the whole tetrahedron lies on the owner's side of the bisector (owner, m).
    pub fn simplex_inside(&self, m: u32) -> bool {
        let (owner, test) = (self.sites.site(self.owner), self.sites.site(m));
        self.corners.iter().all(|&c| laguerre_corner_side(c, owner, test) != Sign::Positive)
    }

    /// Clips by the half-space of points closer (in perturbed power distance) to the owner than to `m`.
    pub fn clip(&mut self, m: u32) -> Clip {
        self.signs.clear();
        let mut outside = 0;
        for k in 0..self.vertices.len() {
            let s = self.side(k, m);
            outside += (s == Sign::Positive) as usize;
            self.signs.push(s);
        }
        if outside == 0 {
            return Clip::Untouched;
        }
        if outside == self.vertices.len() {
            self.vertices.clear();
            return Clip::Empty;
        }
        self.scratch.clear();
        for (k, v) in self.vertices.iter().enumerate() {
            if self.signs[k] != Sign::Positive {
                self.scratch.push(*v);
            }
        }
        // Every edge from an inside vertex to an outside one (they share two planes) yields a vertex on the bisector.
        let mut created: [([Plane; 3], Point3); 16] = [([0; 3], [0.0; 3]); 16];
        let mut count = 0;
        for (a, u) in self.vertices.iter().enumerate() {
            if self.signs[a] == Sign::Positive {
                continue;
            }
            for (b, v) in self.vertices.iter().enumerate() {
                if self.signs[b] != Sign::Positive {
                    continue;
                }
                let mut shared = [0; 2];
                let mut n = 0;
                for p in u.planes {
                    if v.planes.contains(&p) && n < 2 {
                        shared[n] = p;
                        n += 1;
                    }
                }
                if n == 2 && u.planes.iter().filter(|p| v.planes.contains(p)).count() == 2 {
                    let mut planes = [shared[0], shared[1], bisector(m)];
                    planes.sort_unstable();
                    let (su, sv) = (
                        self.sites.power_difference(self.owner, m, u.pos),
                        self.sites.power_difference(self.owner, m, v.pos),
                    );
                    let t = if su != sv { (su / (su - sv)).clamp(0.0, 1.0) } else { 0.5 };
                    let pos = std::array::from_fn(|c| u.pos[c] + t * (v.pos[c] - u.pos[c]));
                    if count == created.len() {
                        // More new vertices than the buffer holds: flush (rare: a long cut through a big piece).
                        for &(planes, pos) in &created {
                            let w = Self::make_vertex(&mut self.frame, &mut self.prepared, self.sites, planes, pos);
                            self.scratch.push(w);
                        }
                        count = 0;
                    }
                    created[count] = (planes, pos);
                    count += 1;
                }
            }
        }
        for &(planes, pos) in &created[..count] {
            let w = Self::make_vertex(&mut self.frame, &mut self.prepared, self.sites, planes, pos);
            self.scratch.push(w);
        }
        std::mem::swap(&mut self.vertices, &mut self.scratch);
        Clip::Cut
    }

    /// The sites whose bisectors bound the polyhedron.
    pub fn bisector_sites(&self) -> impl Iterator<Item = u32> + '_ {
        self.vertices.iter().flat_map(|v| v.planes.iter().filter_map(|&p| site_of(p)))
    }

    /// The faces as cycles of vertex indices, with their planes. The cycle of a plane follows the edges (pairs of
    /// vertices sharing that plane and one more), so it is combinatorial, not an angular sort.
    pub fn faces(&self) -> Vec<(Plane, Vec<usize>)> {
        let (mut faces, mut order) = (Vec::new(), Vec::new());
        self.faces_into(&mut faces, &mut order);
        faces.iter().map(|&(p, a, b)| (p, order[a..b].to_vec())).collect()
    }

    /// [`faces`](Self::faces) into reused buffers: face `f` is `(plane, start, end)` of its cycle in `order`.
    pub fn faces_into(&self, faces: &mut Vec<(Plane, usize, usize)>, order: &mut Vec<usize>) {
        faces.clear();
        order.clear();
        let mut planes: Vec<Plane> = Vec::with_capacity(32);
        for v in &self.vertices {
            for p in v.planes {
                if !planes.contains(&p) {
                    planes.push(p);
                }
            }
        }
        planes.sort_unstable();
        let shares_edge = |a: usize, b: usize| {
            self.vertices[a].planes.iter().filter(|p| self.vertices[b].planes.contains(p)).count() == 2
        };
        let mut on = [0usize; 64];
        for plane in planes {
            let mut n = 0;
            for (k, v) in self.vertices.iter().enumerate() {
                if v.planes.contains(&plane) && n < on.len() {
                    on[n] = k;
                    n += 1;
                }
            }
            if n < 3 {
                continue;
            }
            let start = order.len();
            order.push(on[0]);
            let mut previous = usize::MAX;
            while order.len() - start < n {
                let current = *order.last().expect("non-empty");
                let cycle = &order[start + 1..];
                let next = on[..n]
                    .iter()
                    .copied()
                    .find(|&k| k != current && k != previous && !cycle.contains(&k) && shares_edge(k, current));
                match next {
                    Some(k) if k != on[0] => {
                        previous = current;
                        order.push(k);
                    }
                    _ => break,
                }
            }
            faces.push((plane, start, order.len()));
        }
    }
}

/// `integral of rho`, `integral of rho x` and `integral of rho |x - y|^2` over the tetrahedron `t` for the affine
/// density with values `r` at its corners, exactly, from the moments of barycentric coordinates:
/// `integral of l_a l_b l_c = V / 20, V / 60, V / 120` for one, two or three distinct indices.
pub(crate) fn tet_integrals(t: [Point3; 4], r: [f64; 4], y: Point3) -> (f64, Point3, f64) {
    let volume = dot(cross(sub(t[1], t[0]), sub(t[2], t[0])), sub(t[3], t[0])).abs() / 6.0;
    if volume == 0.0 {
        return (0.0, [0.0; 3], 0.0);
    }
    let rsum: f64 = r.iter().sum();
    let mass = volume * rsum / 4.0;
    let mut moment = [0.0; 3];
    for a in 0..3 {
        let weighted: f64 = (0..4).map(|v| r[v] * t[v][a]).sum();
        let total: f64 = (0..4).map(|v| t[v][a]).sum();
        moment[a] = volume / 20.0 * (weighted + rsum * total);
    }
    let d: [Point3; 4] = std::array::from_fn(|v| sub(t[v], y));
    let mut cost = 0.0;
    for a in 0..4 {
        for b in 0..4 {
            let g = dot(d[a], d[b]);
            for (c, &rc) in r.iter().enumerate() {
                let w = if a == b && b == c {
                    1.0 / 20.0
                } else if a == b || b == c || a == c {
                    1.0 / 60.0
                } else {
                    1.0 / 120.0
                };
                cost += w * g * rc;
            }
        }
    }
    (mass, moment, cost * volume)
}

/// The affine density on a tetrahedron from its corner values, evaluated by barycentric coordinates.
pub(crate) fn tet_density(t: &[Point3; 4], r: [f64; 4], x: Point3) -> f64 {
    if r[1] == r[0] && r[2] == r[0] && r[3] == r[0] {
        return r[0];
    }
    let v = |a: Point3, b: Point3, c: Point3, d: Point3| dot(cross(sub(b, a), sub(c, a)), sub(d, a));
    let total = v(t[0], t[1], t[2], t[3]);
    let l = [v(x, t[1], t[2], t[3]), v(t[0], x, t[2], t[3]), v(t[0], t[1], x, t[3]), v(t[0], t[1], t[2], x)];
    ((0..4).map(|k| l[k] * r[k]).sum::<f64>() / total).max(0.0)
}

/// The area of a planar polygon given as points in order.
pub(crate) fn polygon_area(p: &[Point3]) -> f64 {
    let mut n = [0.0; 3];
    for k in 1..p.len().saturating_sub(1) {
        let c = cross(sub(p[k], p[0]), sub(p[k + 1], p[0]));
        for a in 0..3 {
            n[a] += c[a];
        }
    }
    norm(n) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tet_quadrature_is_exact() {
        // The unit corner tetrahedron, rho = 1 + x: mass 1/6 + 1/24; cost about 0 of (1 + x)|x|^2:
        // integral |x|^2 = 3/60 = 1/20, integral x^3 = 1/120, integral x y^2 = 1/360 (twice).
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let (m, c, q) = tet_integrals(t, [1.0, 2.0, 1.0, 1.0], [0.0; 3]);
        assert!((m - (1.0 / 6.0 + 1.0 / 24.0)).abs() < 1e-15);
        // integral x (1 + x) = 1/24 + 1/60.
        assert!((c[0] - (1.0 / 24.0 + 1.0 / 60.0)).abs() < 1e-15);
        assert!((q - (1.0 / 20.0 + 1.0 / 120.0 + 2.0 / 360.0)).abs() < 1e-15, "{q}");
    }
}

/// The symbolic form of the vertex on `planes`: the corners of its face of the tetrahedron (those no listed
/// facet is opposite to) and its bisector sites.
fn symbolic(sites: &Sites<'_>, planes: [Plane; 3]) -> ([u8; 4], usize, [LaguerreSite; 3], usize) {
    let mut face = [0u8; 4];
    let mut nf = 0;
    for c in 0..4u8 {
        if !planes.contains(&(c as u32)) {
            face[nf] = c;
            nf += 1;
        }
    }
    let mut j = [LaguerreSite { point: [0.0; 3], psi: 0.0, index: 0 }; 3];
    let mut nj = 0;
    for p in planes {
        if let Some(s) = site_of(p) {
            j[nj] = sites.site(s);
            nj += 1;
        }
    }
    (face, nf, j, nj)
}
