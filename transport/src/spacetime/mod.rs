//! Space-time (dynamic) optimal transport on regular grids.
//!
//! Implements, on an `(n + 1)`-dimensional staggered grid over `[0, 1] x [0, 1]^n` (see [`grid`]), the
//! space-time formulation of A. Yezzi, *A Variational Surface-Evolution Perspective for Optimal Transport between
//! Densities with Differing Compact Support*, arXiv:2105.12300 (2021):
//!
//! - the solenoidal field `W = (rho, p)` of equation (13) with `div W = 0` (14) and the flux conditions (15),
//!   the action `int W . V` with the extended velocity `V = (-|v|^2 / 2, v)` of (16)–(17);
//! - the Helmholtz projections (22)–(24), (27) and (31) as Poisson problems on the masked grid, solved by
//!   multigrid-preconditioned conjugate gradients ([`poisson`]), or exactly by discrete cosine transforms when
//!   the support is the whole box with Neumann conditions;
//! - Solver B ([`descent`]): the initial field by the Neumann Laplace problem (32)–(33), then descent on `W`
//!   with the fixed-support Neumann projection (Section 3.4.3) and the Newton line search of Section 3.4.5 /
//!   Appendix 5.3 (steepest descent as in the paper, or Polak–Ribière conjugate directions in the same
//!   divergence-free subspace). Support constraints (Section 4.2) are masks: forbidden space-time cells are left
//!   out of the support, and the "unknown final density with known support" problem is posed by the `t = 1/2`
//!   reflection ([`descent::reflected_problem`]).
//!   The default metric is density-weighted ([`descent::Metric::Density`], a variable-coefficient Neumann
//!   projection); the paper's plain `L2` gradient is [`descent::Metric::Euclidean`].
//! - Solver B with an evolving support ([`evolving`]): the joint descent on `W` and on the support, kept as the
//!   level set `Psi` ([`levelset`]: signed distance by fast sweeping, Godunov advection, reinitialisation), from
//!   the interpolated end supports; the zero-flux condition on `Gamma` is released one cell further out and the
//!   support grows where the descent moves mass there (the flux the paper's Dirichlet update creates), shrinks
//!   where it empties `Gamma`. Forbidden and required space-time cells are respected throughout.
//! - Solver A ([`bb`]): Benamou–Brenier on the same staggered grid by the Douglas–Rachford proximal splitting of
//!   Papadakis, Peyré and Oudet (SIAM J. Imaging Sci. 7(1), 2014, Section 4, staggered grid), the reference.
//! - The evolving support as an active set ([`active`]): Solver A on a domain grown from the paper's initial
//!   support until the solution keeps a margin of empty cells to its edge, the stopping test an optimality
//!   condition of the minimiser (the CLI's `--method evolving`; the descent above is `evolving-descent`).
//!
//! Both solvers minimise the same discrete action (the density and momentum averaged from faces to cell centres,
//! `sum_cells |p|^2 / (2 rho)` times the cell volume), so they must agree on fixed supports.
//!
//! Densities ([`density`]) come from any grid file of [`monge_geometry::io::grid`] (PNG, `.npy`, PNG stacks,
//! NIfTI-1), read as cell-centred
//! samples on the unit square (cube) and normalised to unit mass, so `w2_squared = 2 * action` is for unit mass.
//! Outputs ([`output`]): PNG frames, an animated GIF, and the swept surface as a VTK polygon file.
//!
//! ```
//! use monge_transport::spacetime::{Density, SpaceTimeGrid, Support};
//! use monge_transport::spacetime::descent::{solve_fixed_support, DescentOptions, Problem};
//! // An interval of half-width 0.1 moved by 0.25 (one cell per time step) inside its swept support, the
//! // oblique cylinder: W2^2 = 0.25^2.
//! let (n, nt) = (64, 16);
//! let centre = |j: usize| 0.3 + 0.25 * j as f64 / nt as f64;
//! let from = Density::ball(&[n], &[centre(0)], 0.1).unwrap();
//! let to = Density::ball(&[n], &[centre(nt)], 0.1).unwrap();
//! let grid = SpaceTimeGrid::new(nt, &[n]).unwrap();
//! let cylinder = Support::swept(&grid, |j, x| (x[0] - centre(j)).abs() < 0.1);
//! let problem = Problem::new(&from, &to, nt, Some(cylinder)).unwrap();
//! let sol = solve_fixed_support(&problem, &DescentOptions::default()).unwrap();
//! assert!((sol.w2_squared - 0.0625).abs() < 1e-9);
//! assert!(sol.continuity_residual < 1e-6);
//! ```

pub mod active;
pub mod bb;
pub mod density;
pub mod descent;
mod error;
pub mod evolving;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
pub mod grid;
pub mod levelset;
pub mod mask;
pub mod output;
pub mod poisson;
pub mod report;
mod spectral;

pub use density::Density;
pub use descent::{solve_fixed_support, DescentOptions, Problem, Solution};
pub use error::SpacetimeError;
pub use grid::{FaceField, SpaceTimeGrid, Support};
pub use report::{SpacetimeProgress, SpacetimeReport};
