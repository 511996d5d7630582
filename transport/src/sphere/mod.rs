//! Spherical maps of genus-0 closed surfaces: the linear initial map, conformal refinement (CEM), the
//! area-preserving stretch energy minimization (SEM) and the area-preserving optimal mass transport map (AOMT).
//!
//! The algorithms are those the VSEM/VOMT paper (T.-M. Huang, W.-H. Liao, W.-W. Lin, M.-H. Yueh and S.-T. Yau,
//! *Convergence analysis of volumetric stretch energy minimization and its associated optimal mass transport*,
//! arXiv:2210.09654, 2022) cites for the boundary: SEM is its ref. \[31\] (Algorithm 4.1, step 3: M.-H. Yueh, T. Li,
//! W.-W. Lin and S.-T. Yau, *A novel algorithm for volume-preserving parameterizations of 3-manifolds*, SIAM J.
//! Imaging Sci. 12(2) (2019), DOI 10.1137/18M1201184), AOMT its ref. \[30\] (M.-H. Yueh, T.-M. Huang, T. Li, W.-W. Lin
//! and S.-T. Yau, *Projected gradient method combined with homotopy techniques for volume-measure-preserving optimal
//! mass transportation problems*, J. Sci. Comput. 88(3) (2021)). The list below states them as implemented here,
//! following the authors' published descriptions.
//!
//! - Cotangent Laplacian `L_D` (`w_ij = sum (1/2) cot` of the angles opposite `ij`) and stretch Laplacian
//!   `L_S(f)`: the same on the image (chordal) triangles, each triangle's term divided by its stretch factor
//!   `sigma(tau) = (|tau| / |M|) / (|f(tau)| / |f(M)|)`, the 2D analogue of the paper's (2.5).
//! - Energy excess `E_S(f) - A(f) = sum |f(tau)|^2 / mu(tau) - A(f)` with `mu` the source areas scaled to total
//!   `A(f)` (the 2D analogue of Theorem 3.1: `(1/2) trace(f^T L_S f) = sum |f(tau)|^2 / mu(tau)`); it is `>= 0`
//!   by Cauchy–Schwarz and `0` exactly when `f` is area-preserving.
//! - CEM and SEM alternate hemispheres in stereographic coordinates: invert, free the inner set `|z| < r`,
//!   solve `L[I,I] z_I = -L[I,O] z_O`, rescale by the median radius (CEM only), lift back, and keep the previous iterate if
//!   the energy rose.
//! - AOMT: projected gradient on `C(S) = sum_v m_v |S_v - V_v|^2` (exact line search, optimal rotation,
//!   normalisation onto the sphere, SEM as the projection) with the FISTA acceleration of the paper's (5.17).
//! - Unfolding ([`SphereOptions::unfold`], on by default): AOMT flips a few triangles on some surfaces (seen from
//!   the centre, decided by the exact `orient3d`); the vertices near them then slide on the sphere under the
//!   foldover-free barrier of Garanzha et al. ([`crate::unfold`]) applied to the cones over the triangles from the
//!   held centre, until none is flipped. [`SphereResult::folded_triangles_raw`] and
//!   [`SphereResult::stretch_raw`] keep the raw map's figures.
//!
//! ```
//! use monge_transport::sphere::{map_to_sphere, SphereOptions};
//! use monge_geometry::mesh::TriMesh;
//! // An octahedron stretched along z.
//! let v = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 2.0], [0.0, 0.0, -2.0]];
//! let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
//! let mesh = TriMesh::new(v, t).unwrap();
//! let r = map_to_sphere(&mesh, &SphereOptions::default()).unwrap();
//! assert!(r.positions.iter().all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-12));
//! assert_eq!(r.folded_triangles, 0);
//! ```

mod aomt;
mod error;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
mod linear_map;
mod options;
mod pipeline;
mod refine;
mod report;
mod stats;
mod stereographic;
mod surface;
pub mod svg;
mod topology;

pub use crate::linalg::Factorization;
pub use crate::map_geometry::optimal_rotation;
pub use error::SphereError;
pub use options::{SphereMethod, SphereOptions, SphereRecord, SphereResult};
pub use pipeline::{map_to_sphere, map_to_sphere_with_progress};
pub use report::{SphereHistoryEntry, SphereReport};
pub(crate) use pipeline::map_to_sphere_with;
pub use stereographic::{inverse_stereographic, stereographic};
pub(crate) use topology::check_topology;
pub use topology::check_sphere_topology;
