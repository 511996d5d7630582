//! Restricted Laguerre cells on simplex soups (simplex-soup paper, Section 6.1).
//!
//! `Lag_i(psi) = Pow_i(psi) ∩ K` for a soup `K` of triangles in R^3, tetrahedra, or triangles in the plane, with
//! exact combinatorics: every simplex is clipped by the bisectors of the owning site's power-diagram neighbours,
//! and every decision is an exact predicate with symbolic perturbation ([`monge_predicates::laguerre_side`]).
//! [`CellIntegrals`] is what the OT solver reads: masses, moments, costs and the Hessian of formula (3.4).
//!
//! ```
//! use monge_geometry::mesh::TriMesh;
//! use monge_geometry::restricted::{integrate, SimplexSoup};
//! let torus = TriMesh::torus(60, 30);
//! let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
//! let sites: Vec<[f64; 3]> = torus.vertices.iter().step_by(7).copied().collect();
//! let cells = integrate(&soup, &sites, &vec![0.0; sites.len()]).unwrap();
//! let total: f64 = cells.mass.iter().sum();
//! assert!((total - soup.total_mass()).abs() <= 1e-12 * total);
//! ```

mod constructed;
mod diagram;
mod direct;
mod error;
pub mod fuzzing;
mod integrals;
mod planar_cells;
mod polygon;
mod polyhedron;
mod soup;

pub use diagram::{integrate, pieces, LaguerreDiagram, Piece, Pieces};
pub use error::RestrictedError;
pub use integrals::{CellIntegrals, Interface};
pub use soup::{SimplexSoup, SoupKind};
