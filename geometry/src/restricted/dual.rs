//! The sites' regular triangulation, in space or in the plane of a planar soup, and the power diagram dual to it:
//! where a diagram's neighbours and whole cells come from.

use super::error::RestrictedError;
use super::soup::{SimplexSoup, SoupKind};
use crate::mesh::Point3;
use crate::power::PowerDiagram;
use crate::triangulation::{PlanarTriangulation, PointStatus, RegularTriangulation};

/// The regular triangulation the neighbours come from.
#[derive(Clone)]
pub(super) enum Dual {
    Space(RegularTriangulation),
    Plane(PlanarTriangulation),
}

impl Dual {
    /// The triangulation of `points` (the real sites, then the auxiliary ones) with Laguerre weights `psi`.
    pub fn build(soup: &SimplexSoup, points: &[Point3], psi: &[f64]) -> Result<Dual, RestrictedError> {
        let weights: Vec<f64> = psi.iter().map(|p| -p).collect();
        if soup.kind() == SoupKind::Planar {
            let real = (points.len() - 4) as u32;
            let plane: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
            let corners = [real, real + 1, real + 3, real + 2]; // counter-clockwise (see `with_auxiliary_sites`)
            return Ok(Dual::Plane(PlanarTriangulation::new(&plane, &weights, corners)?));
        }
        Ok(Dual::Space(RegularTriangulation::new(points, Some(&weights))?))
    }

    /// Repair the triangulation in place for new weights; with `keep > 0`, `false` as soon as one of the first `keep`
    /// points is known to be hidden (in space, the repair stops at the flip that hides it, leaving a triangulation
    /// that only another repair may read: see `RegularTriangulation::reweight_in_place`).
    pub fn reweight(&mut self, psi: &[f64], keep: usize) -> Result<bool, RestrictedError> {
        let weights: Vec<f64> = psi.iter().map(|p| -p).collect();
        match self {
            Dual::Space(t) => Ok(t.reweight_in_place(&weights, keep)?.0),
            Dual::Plane(t) => {
                *t = t.with_weights(&weights)?;
                Ok((0..keep as u32).all(|i| t.status(i) == PointStatus::Vertex))
            }
        }
    }

    pub fn status(&self, i: u32) -> PointStatus {
        match self {
            Dual::Space(t) => t.status(i),
            Dual::Plane(t) => t.status(i),
        }
    }

    pub fn hidden(&self) -> Vec<u32> {
        match self {
            Dual::Space(t) => t.hidden(),
            Dual::Plane(t) => t.hidden(),
        }
    }

    /// The power diagram dual to the triangulation, over `points` with weights `psi`. In space its power centres are
    /// computed for a volume soup only (a surface soup takes no cell whole, and the centres were a measurable share
    /// of its evaluation; measured: BENCHMARKS.md, 'Figures moved from the code').
    pub fn cells(&self, soup: &SimplexSoup, points: &[Point3], psi: &[f64]) -> Cells {
        match self {
            Dual::Space(t) => Cells::Space(PowerDiagram::from_cells(
                t.cells().collect(),
                points,
                psi,
                soup.kind() == SoupKind::Volume,
            )),
            Dual::Plane(t) => Cells::Plane(PowerDiagram::from_cells(t.triangles().collect(), points, psi, true)),
        }
    }
}

/// The power diagram of the sites: in space (tetrahedra around each site), or in the plane of a planar soup.
pub(super) enum Cells {
    Space(PowerDiagram<4>),
    Plane(PowerDiagram<3>),
}

impl Cells {
    /// Appends site `i`'s neighbours in the triangulation (with repeats) from the cells around it.
    pub fn other_vertices(&self, i: u32, list: &mut Vec<u32>) {
        match self {
            Cells::Space(cells) => cells.other_vertices(i, list),
            Cells::Plane(cells) => cells.other_vertices(i, list),
        }
    }

    /// Whether some cells can be taken whole (the power centres are known).
    pub fn has_centres(&self) -> bool {
        match self {
            Cells::Space(cells) => cells.has_centres(),
            Cells::Plane(cells) => cells.has_centres(),
        }
    }
}
