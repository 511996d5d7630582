//! The restricted Laguerre diagram `Lag_i(psi) = Pow_i(psi) ∩ K` of sites on a simplex soup: the public API (the
//! diagram, new weights, its integrals and its pieces).
//!
//! The neighbours come from the regular triangulation of the sites ([`super::dual`]): in space, the 3D one; for a
//! planar soup, whose sites lie in its plane, the planar one (perturbed exactly as the clipping is). Far-away
//! auxiliary sites (zero weight) surround everything, so that no real site is on the hull: eight at the corners of a
//! cube, or four at the corners of a square in the plane of a planar soup. They are placed so far that their cells
//! cannot reach the soup; they take part in the exact clipping anyway, so their placement never affects
//! correctness. The pieces are found by [`super::walk`] and integrated by [`super::sums`].

use super::dual::{Cells, Dual};
use super::error::RestrictedError;
use super::integrals::CellIntegrals;
use super::neighbours::{ListScratch, Neighbour, NeighbourLists};
use super::pieces::Pieces;
use super::polygon::{Polygon, Sites};
use super::polyhedron::Polyhedron;
use super::soup::{norm, sub, SimplexSoup, SoupKind};
use crate::bvh::PointIndex;
use crate::mesh::Point3;
use crate::power::PowerDiagram;
use crate::triangulation::PointStatus;
use std::sync::Arc;

/// A diagram reduced to what a change of weights needs ([`LaguerreDiagram::into_reweightable`]): the sites and the
/// regular triangulation. The OT loop keeps one between its evaluations instead of a whole diagram, and turns it
/// into the next diagram in place ([`into_diagram`](Self::into_diagram)).
///
/// ```
/// use monge_geometry::restricted::{LaguerreDiagram, Reweighted, SimplexSoup};
/// let soup = SimplexSoup::unit_square();
/// let sites = [[0.25, 0.5, 0.0], [0.75, 0.5, 0.0]];
/// let kept = LaguerreDiagram::new(&soup, &sites, &[0.0; 2]).unwrap().into_reweightable();
/// // Raising the second weight moves the bisector towards it: the first cell grows.
/// let cells = kept.with_weights(&[0.0, 0.1]).unwrap().integrate();
/// assert!((cells.mass[0] - 0.6).abs() < 1e-12);
///
/// // In place: a weight that hides a site is refused, and what comes back is reweighted next.
/// let sites = [[0.2, 0.5, 0.0], [0.5, 0.5, 0.0], [0.8, 0.5, 0.0]];
/// let kept = LaguerreDiagram::new(&soup, &sites, &[0.0; 3]).unwrap().into_reweightable();
/// let Reweighted::Hidden(kept) = kept.into_diagram(&[0.0, 1.0, 0.0], true).unwrap() else { panic!("hidden") };
/// let Reweighted::Diagram(d) = kept.into_diagram(&[0.0, 0.05, 0.0], true).unwrap() else { panic!("not hidden") };
/// // The bisector of sites 0 and 1 is at x = 13/30.
/// assert!((d.integrate().mass[0] - 13.0 / 30.0).abs() < 1e-12);
/// ```
#[derive(Clone)]
pub struct Reweightable<'s> {
    soup: &'s SimplexSoup,
    points: Vec<Point3>,
    real: usize,
    triangulation: Dual,
    index: Arc<PointIndex>,
}

/// What [`Reweightable::into_diagram`] gives.
pub enum Reweighted<'s> {
    /// The diagram under the new weights.
    Diagram(LaguerreDiagram<'s>),
    /// Some site is hidden under the new weights (asked with `refuse_hidden`): what to reweight next instead.
    Hidden(Reweightable<'s>),
}

impl<'s> Reweighted<'s> {
    fn diagram(self) -> Option<LaguerreDiagram<'s>> {
        match self {
            Reweighted::Diagram(d) => Some(d),
            Reweighted::Hidden(_) => None,
        }
    }
}

impl<'s> Reweightable<'s> {
    /// The diagram of the same sites with weights `psi` ([`LaguerreDiagram::with_weights`]).
    pub fn with_weights(&self, psi: &[f64]) -> Result<LaguerreDiagram<'s>, RestrictedError> {
        Ok(self.clone().into_diagram(psi, false)?.diagram().expect("nothing refused"))
    }

    /// [`LaguerreDiagram::with_weights_unless_hidden`] from what is kept.
    pub fn with_weights_unless_hidden(&self, psi: &[f64]) -> Result<Option<LaguerreDiagram<'s>>, RestrictedError> {
        Ok(self.clone().into_diagram(psi, true)?.diagram())
    }

    /// The sites (without the auxiliary ones).
    pub fn sites(&self) -> &[Point3] {
        &self.points[..self.real]
    }

    /// The diagram of the same sites with weights `psi`, its triangulation repaired in place from this one, so that
    /// only one triangulation is ever in memory. With `refuse_hidden`, [`Reweighted::Hidden`] as soon as some site
    /// is known to be hidden (before the rest of the diagram is built), holding the triangulation to repair next.
    /// On an error, what was kept is lost.
    pub fn into_diagram(self, psi: &[f64], refuse_hidden: bool) -> Result<Reweighted<'s>, RestrictedError> {
        let Reweightable { soup, points: old_points, real, triangulation, index } = self;
        // The sites were checked by `new`; sorting them again for duplicates was a measurable share of an evaluation
        // (measured: BENCHMARKS.md, 'Figures moved from the code').
        validate_weights(&old_points[..real], psi)?;
        let (points, all_psi) = with_auxiliary_sites(soup, &old_points[..real], psi);
        let triangulation = if points[real..] != old_points[real..] {
            // The auxiliary sites moved (weights changed a lot): start afresh, the old triangulation freed first.
            drop((triangulation, old_points));
            Dual::build(soup, &points, &all_psi)?
        } else {
            let mut t = triangulation;
            drop(old_points);
            let keep = if refuse_hidden { real } else { 0 };
            if !t.reweight(&all_psi, keep)? {
                return Ok(Reweighted::Hidden(Reweightable { soup, points, real, triangulation: t, index }));
            }
            t
        };
        if refuse_hidden && (0..real as u32).any(|i| triangulation.status(i) != PointStatus::Vertex) {
            return Ok(Reweighted::Hidden(Reweightable { soup, points, real, triangulation, index }));
        }
        Ok(Reweighted::Diagram(LaguerreDiagram::assemble(soup, points, all_psi, real, triangulation, index)))
    }
}

/// Number of auxiliary far-away sites: the corners of a cube, or of a square in the plane of a planar soup.
fn auxiliary_count(kind: SoupKind) -> usize {
    if kind == SoupKind::Planar {
        4
    } else {
        8
    }
}

/// The restricted Laguerre diagram of weighted sites on a simplex soup.
///
/// ```
/// use monge_geometry::restricted::{LaguerreDiagram, SimplexSoup};
/// // Four sites at the centres of the quarters of the unit square, equal weights: four square cells.
/// let soup = SimplexSoup::unit_square();
/// let sites = [[0.25, 0.25, 0.0], [0.75, 0.25, 0.0], [0.25, 0.75, 0.0], [0.75, 0.75, 0.0]];
/// let diagram = LaguerreDiagram::new(&soup, &sites, &[0.0; 4]).unwrap();
/// let cells = diagram.integrate();
/// for i in 0..4 {
///     assert!((cells.mass[i] - 0.25).abs() < 1e-15);
/// }
/// // Neighbours across a side of length 1/2 at distance 1/2: coefficient (1/2) / (2 * 1/2).
/// assert!((cells.hessian[0].coefficient - 0.5).abs() < 1e-15);
/// ```
pub struct LaguerreDiagram<'s> {
    pub(super) soup: &'s SimplexSoup,
    /// The real sites, then the auxiliary ones.
    pub(super) points: Vec<Point3>,
    pub(super) psi: Vec<f64>,
    pub(super) real: usize,
    pub(super) triangulation: Dual,
    /// The power diagram dual to the triangulation: each site's neighbours, and for a volume or planar soup the power
    /// centres, to integrate the cells that lie inside one simplex of the soup without clipping ([`super::whole`]).
    pub(super) cells: Cells,
    /// Each site's neighbours by reach, or nothing when they are gathered per site on demand.
    lists: NeighbourLists,
    /// The real sites, to start walks from: built once, since the sites do not move when the weights change (building
    /// it anew was a measurable share of an evaluation; measured: BENCHMARKS.md, 'Figures moved from the code').
    pub(super) index: Arc<PointIndex>,
}

impl<'s> LaguerreDiagram<'s> {
    /// The diagram of `sites` with weights `psi` (cell `i`: `|x - y_i|^2 + psi_i <= |x - y_j|^2 + psi_j`) on `soup`.
    pub fn new(soup: &'s SimplexSoup, sites: &[Point3], psi: &[f64]) -> Result<LaguerreDiagram<'s>, RestrictedError> {
        validate(soup, sites, psi)?;
        let (points, all_psi) = with_auxiliary_sites(soup, sites, psi);
        let triangulation = Dual::build(soup, &points, &all_psi)?;
        let index = Arc::new(PointIndex::new(sites));
        Ok(Self::assemble(soup, points, all_psi, sites.len(), triangulation, index))
    }

    /// The same sites with new weights, reusing the triangulation's insertion order (the OT loop changes only
    /// weights).
    pub fn with_weights(&self, psi: &[f64]) -> Result<LaguerreDiagram<'s>, RestrictedError> {
        Ok(self.reweightable().into_diagram(psi, false)?.diagram().expect("nothing refused"))
    }

    /// [`with_weights`](Self::with_weights), or `None` when some site is hidden under the new weights, so that its
    /// cell is empty. That is known from the triangulation, before the rest of the diagram is built (the damped
    /// Newton steps of the OT solver are refused at once then).
    pub fn with_weights_unless_hidden(&self, psi: &[f64]) -> Result<Option<LaguerreDiagram<'s>>, RestrictedError> {
        Ok(self.reweightable().into_diagram(psi, true)?.diagram())
    }

    fn reweightable(&self) -> Reweightable<'s> {
        Reweightable {
            soup: self.soup,
            points: self.points.clone(),
            real: self.real,
            triangulation: self.triangulation.clone(),
            index: Arc::clone(&self.index),
        }
    }

    /// The part of the diagram that [`Reweightable::with_weights`] needs: the sites and the regular triangulation.
    /// The power diagram and the neighbour lists, about half of the diagram's memory, are freed.
    pub fn into_reweightable(self) -> Reweightable<'s> {
        let LaguerreDiagram { soup, points, real, triangulation, index, .. } = self;
        Reweightable { soup, points, real, triangulation, index }
    }

    fn assemble(
        soup: &'s SimplexSoup,
        points: Vec<Point3>,
        psi: Vec<f64>,
        real: usize,
        triangulation: Dual,
        index: Arc<PointIndex>,
    ) -> LaguerreDiagram<'s> {
        // In space, the tetrahedra around each site (kept for the cells taken whole) give its neighbours too; in the
        // plane, the triangles around it.
        let cells = triangulation.cells(soup, &points, &psi);
        // A volume or planar soup with fewer simplices than sites takes most cells whole or from the triangulation,
        // and asks the lists (for walks and clipping) of few sites: gathering them there on demand saves building
        // lists nobody reads (measured: BENCHMARKS.md, 'Figures moved from the code'). Otherwise every site's list
        // is asked, often many times.
        let on_demand = cells.has_centres() && soup.len() < real;
        let lists = NeighbourLists::new(&cells, &points, &psi, on_demand);
        LaguerreDiagram { soup, points, psi, real, triangulation, cells, lists, index }
    }

    /// The number of (real) sites.
    pub fn site_count(&self) -> usize {
        self.real
    }

    /// The sites hidden in the regular triangulation (their cells are empty).
    pub fn hidden_sites(&self) -> Vec<u32> {
        self.triangulation.hidden().into_iter().filter(|&i| (i as usize) < self.real).collect()
    }

    /// Whether some site has no cell at all: hidden in the regular triangulation, or a duplicate of a heavier site.
    /// Cheaper than [`hidden_sites`](Self::hidden_sites) and than integrating.
    pub fn has_hidden_sites(&self) -> bool {
        (0..self.real as u32).any(|i| self.triangulation.status(i) != PointStatus::Vertex)
    }

    /// Site `i`'s neighbours in the triangulation, by ascending reach ([`NeighbourLists::of`]).
    #[inline]
    pub(super) fn by_reach<'a>(&'a self, i: u32, scratch: &'a mut ListScratch) -> &'a [Neighbour] {
        self.lists.of(i, &self.cells, &self.points, &self.psi, scratch)
    }

    pub(super) fn sites(&self) -> Sites<'_> {
        Sites { points: &self.points, psi: &self.psi }
    }

    /// Per-site mass, first moment and transport cost, and the Hessian's off-diagonal coefficients (formula (3.4)).
    ///
    /// In a volume soup, the cells certified inside one tetrahedron are integrated from the triangulation's power
    /// centres, and the others' pieces are mostly their whole cells clipped by the tetrahedra's facets
    /// (module `restricted::whole_tet`); in a planar soup, the cells certified inside one triangle likewise (module
    /// `restricted::whole_triangle`); what cannot be certified is clipped bisector by bisector.
    pub fn integrate(&self) -> CellIntegrals {
        self.integrate_with(true).0
    }

    /// [`integrate`](Self::integrate) with every piece clipped bisector by bisector, no cell taken from the
    /// triangulation: the oracle of those shortcuts, for tests and fuzzing. The results agree to rounding.
    pub fn integrate_by_clipping(&self) -> CellIntegrals {
        self.integrate_with(false).0
    }

    /// The integrals, how many cells were taken whole from the triangulation and how many pieces were clipped from
    /// its cells.
    pub(crate) fn integrate_with(&self, interior: bool) -> (CellIntegrals, usize, usize) {
        let sites = self.sites();
        let (parts, whole, from_cells) = match (&self.cells, self.soup.kind()) {
            (Cells::Space(cells), SoupKind::Volume) => self.sum_pieces::<Polyhedron<'_>, _>(
                &sites,
                interior,
                interior.then_some(cells),
                Self::integrate_polyhedron,
            ),
            (Cells::Plane(cells), _) => {
                self.sum_pieces::<Polygon<'_>, _>(&sites, false, interior.then_some(cells), Self::integrate_polygon)
            }
            (Cells::Space(_), _) => {
                self.sum_pieces::<Polygon<'_>, PowerDiagram<3>>(&sites, false, None, Self::integrate_polygon)
            }
        };
        (self.collect(parts), whole, from_cells)
    }
}

/// Restricted-cell integrals of `sites` with weights `psi` on `soup` (see [`LaguerreDiagram::integrate`]).
pub fn integrate(soup: &SimplexSoup, sites: &[Point3], psi: &[f64]) -> Result<CellIntegrals, RestrictedError> {
    Ok(LaguerreDiagram::new(soup, sites, psi)?.integrate())
}

/// The pieces of the restricted diagram (see [`LaguerreDiagram::pieces`]).
pub fn pieces(soup: &SimplexSoup, sites: &[Point3], psi: &[f64]) -> Result<Pieces, RestrictedError> {
    Ok(LaguerreDiagram::new(soup, sites, psi)?.pieces())
}

fn validate(soup: &SimplexSoup, sites: &[Point3], psi: &[f64]) -> Result<(), RestrictedError> {
    if sites.is_empty() {
        return Err(RestrictedError::NoSites);
    }
    validate_weights(sites, psi)?;
    if let Some(k) = sites.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(RestrictedError::NonFiniteSite { site: k });
    }
    super::check_range(
        "site",
        sites.iter().map(|p| p.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
        super::MAX_COORDINATE,
    )?;
    if soup.kind() == SoupKind::Planar {
        if let Some(k) = sites.iter().position(|p| p[2] != 0.0) {
            return Err(RestrictedError::SiteOffPlane { site: k, z: sites[k][2] });
        }
    }
    let mut order: Vec<u32> = (0..sites.len() as u32).collect();
    order.sort_by(|&a, &b| sites[a as usize].partial_cmp(&sites[b as usize]).expect("finite").then(a.cmp(&b)));
    for w in order.windows(2) {
        if sites[w[0] as usize] == sites[w[1] as usize] {
            let (first, second) = (w[0].min(w[1]) as usize, w[0].max(w[1]) as usize);
            return Err(RestrictedError::DuplicateSite { first, second, position: sites[first] });
        }
    }
    Ok(())
}

/// One finite weight per site.
fn validate_weights(sites: &[Point3], psi: &[f64]) -> Result<(), RestrictedError> {
    if psi.len() != sites.len() {
        return Err(RestrictedError::WeightCount { sites: sites.len(), weights: psi.len() });
    }
    match psi.iter().position(|x| !x.is_finite()) {
        Some(k) => Err(RestrictedError::NonFiniteSite { site: k }),
        None => super::check_range("weight of site", psi.iter().map(|x| x.abs()), super::MAX_WEIGHT),
    }
}

/// The sites followed by eight auxiliary ones at the corners of a cube far enough that their cells miss the soup (for
/// a planar soup: four at the corners of a square in its plane, which also encloses every site).
///
/// For `x` within distance `r` of the centre `c`, some real site `k` has `pi_k(x) <= B = min_k (|y_k - c| + r)^2 +
/// psi_k`, and an auxiliary site at distance at least `h` from `c` has power at least `(h - r)^2`; `h = 2 (r +
/// sqrt(B+)) + r + 1` exceeds that with room to spare. The half-size is rounded up to a power of two so that the
/// corners are exact and stay put when the weights change a little.
fn with_auxiliary_sites(soup: &SimplexSoup, sites: &[Point3], psi: &[f64]) -> (Vec<Point3>, Vec<f64>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in soup.vertices().iter().chain(sites) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let centre: Point3 = std::array::from_fn(|a| ((lo[a] + hi[a]) / 2.0).round());
    let r = soup.vertices().iter().map(|p| norm(sub(*p, centre))).fold(0.0, f64::max);
    let bound =
        sites.iter().zip(psi).map(|(y, p)| (norm(sub(*y, centre)) + r).powi(2) + p).fold(f64::INFINITY, f64::min);
    let mut h = 2.0 * (r + bound.max(0.0).sqrt()) + r + 1.0;
    let planar = soup.kind() == SoupKind::Planar;
    if planar {
        // The planar triangulation has no vertex at infinity: its corners must enclose every site too.
        h = h.max(2.0 * (0..2).map(|a| hi[a] - lo[a]).fold(0.0, f64::max) + 2.0);
    }
    let h = 2f64.powi(h.log2().ceil() as i32);
    let mut points = sites.to_vec();
    let mut all_psi = psi.to_vec();
    for k in 0..auxiliary_count(soup.kind()) {
        let corner = |a: usize| centre[a] + if (k >> a) & 1 == 1 { h } else { -h };
        points.push(if planar { [corner(0), corner(1), 0.0] } else { std::array::from_fn(corner) });
        all_psi.push(0.0);
    }
    (points, all_psi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A weight raised past its neighbours' hides the middle site: the reweighting refuses exactly then.
    #[test]
    fn reweighting_refuses_hidden_sites_only() {
        for soup in [SimplexSoup::unit_square(), SimplexSoup::unit_cube()] {
            let sites = [[0.2, 0.5, 0.5], [0.5, 0.5, 0.5], [0.8, 0.5, 0.5]].map(|p| match soup.kind() {
                SoupKind::Planar => [p[0], p[1], 0.0],
                _ => p,
            });
            let diagram = LaguerreDiagram::new(&soup, &sites, &[0.0; 3]).unwrap();
            let kept = diagram.with_weights_unless_hidden(&[0.0, 0.05, 0.0]).unwrap().expect("nothing hidden");
            assert_eq!(kept.integrate(), diagram.with_weights(&[0.0, 0.05, 0.0]).unwrap().integrate());
            // Site 1 would need x >= 2.02 (its bisector with site 0) and x <= -1.02 (with site 2): no cell.
            let hidden = [0.0, 1.0, 0.0];
            assert!(diagram.with_weights_unless_hidden(&hidden).unwrap().is_none());
            let all = diagram.with_weights(&hidden).unwrap();
            assert_eq!(all.hidden_sites(), vec![1]);
            assert!(all.has_hidden_sites());
            assert_eq!(all.integrate().mass[1], 0.0);
        }
    }
}
