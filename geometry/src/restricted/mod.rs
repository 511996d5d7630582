//! Restricted Laguerre cells on simplex soups (simplex-soup paper, Section 6.1).
//!
//! `Lag_i(psi) = Pow_i(psi) ∩ K` for a soup `K` of triangles in R^3, tetrahedra, or triangles in the plane, with
//! exact combinatorics: every simplex is clipped by the bisectors of the owning site's power-diagram neighbours,
//! and every decision is an exact predicate with symbolic perturbation ([`monge_predicates::laguerre_side`]).
//! [`CellIntegrals`] is what the OT solver reads: masses, moments, costs and the Hessian of formula (3.4).
//!
//! ## What is exact and what is rounded
//! - **Exact**: every combinatorial decision, for every finite input: which site owns a corner, which side of a
//!   bisector a piece's vertex lies on ([`monge_predicates::laguerre_side`], first filtered by
//!   [`monge_predicates::PointFilter`]), which bisectors can be skipped because they miss a piece's ball
//!   ([`monge_predicates::bisector_reach`] and the filter's bound over a ball), and whether a whole cell lies inside a
//!   simplex. So the pieces of each simplex are the exact restricted cells' combinatorics under the symbolic
//!   perturbation: no gap, no overlap.
//! - **Rounded**: the positions of the pieces' vertices (`f64`, each with a rigorous bound on its distance to the
//!   exact vertex) and the integrals over them. The bisectors are evaluated in a frame at a corner of each simplex,
//!   their offset there computed without cancellation (refined to double-double or exact arithmetic where the sites
//!   are far), so the vertices are placed to about `2^-44` of the simplex's size however far the sites are (1 to
//!   1e12 away, weights up to 1e24 tested) and the masses of the pieces of each simplex sum to its mass to about
//!   `1e-15` relative. Power centres of the triangulation, used to take cells whole, are integrated only when they are
//!   that accurate (`constructed::centre_accuracy`); otherwise the simplex is clipped.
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

//! ## Where each part lives
//! - [`LaguerreDiagram`] (`diagram.rs`): the public API: the diagram of weighted sites on a [`SimplexSoup`]
//!   (`soup.rs`), new weights (also from a [`Reweightable`], the triangulation kept between evaluations),
//!   [`integrate`] and [`pieces`] (`pieces.rs`). Its triangulation and the power diagram
//!   dual to it (`dual.rs`, [`crate::power::PowerDiagram`]) give each site's neighbours by reach (`neighbours.rs`).
//! - The walk (`walk.rs`): every simplex's pieces, from the owner of its first corner across the pieces' bisector
//!   facets. Each piece is made the first of three ways that applies:
//!   - the whole cell, certified inside the simplex (`whole.rs`: the `WholeCells` trait, implemented by the power
//!     diagram in space, `whole_tet.rs`, and in the plane, `whole_triangle.rs`);
//!   - in a volume soup, the whole cell from the triangulation clipped by the tetrahedron's facets
//!     (`Polyhedron::load_cell`, from `whole_tet.rs`'s cell vertices);
//!   - the clip (`clip.rs`): the simplex clipped by the owner's candidate bisectors, deepest first, over the
//!     `Clippable` trait, implemented by `Polygon` (`polygon.rs`) and `Polyhedron` (`polyhedron.rs`), whose
//!     vertices are constructed with error bounds (`constructed.rs`).
//! - The integrals (`sums.rs`): per piece, summed per chunk and merged in chunk order into [`CellIntegrals`]
//!   (`integrals.rs`).

mod clip;
mod constructed;
mod diagram;
mod dual;
mod error;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
mod integrals;
mod neighbours;
mod pieces;
mod polygon;
mod polyhedron;
mod range;
mod soup;
mod sums;
mod walk;
mod whole;
mod whole_tet;
mod whole_triangle;

pub use diagram::{integrate, pieces, LaguerreDiagram, Reweightable, Reweighted};
pub use error::RestrictedError;
pub use integrals::{CellIntegrals, Interface};
pub use pieces::{Piece, Pieces};
pub use range::{MAX_COORDINATE, MAX_WEIGHT};
pub(crate) use range::check_range;
pub use soup::{SimplexSoup, SoupKind};
