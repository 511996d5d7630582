//! Volume-/mass-preserving maps of ball-like tet meshes onto the unit ball: VSEM (Algorithm 4.1) and VOMT
//! (Algorithm 5.1 with the FISTA acceleration (5.17)) of T.-M. Huang, W.-H. Liao, W.-W. Lin, M.-H. Yueh and
//! S.-T. Yau, *Convergence analysis of volumetric stretch energy minimization and its associated optimal mass
//! transport*, arXiv:2210.09654 (2022), with the practical steps listed below (boundary-tet removal, the harmonic
//! start, the paper's practical iteration counts).
//!
//! - Preparation: the mesh is checked (one component, positively oriented non-degenerate tets, a closed
//!   genus-0 2-manifold boundary, at least one interior vertex: typed [`BallError`]s naming the elements),
//!   centred and scaled to volume `4 pi / 3`; tets with all four vertices on the boundary are removed where that
//!   keeps the boundary a closed manifold ([`monge_geometry::mesh::TetMesh::remove_boundary_tets`]).
//! - Boundary: `f_B` = SEM (or AOMT for VOMT) of the boundary surface ([`crate::sphere`]).
//! - VSEM: the harmonic start `L_V(id)[I,I] f_I = -L_V(id)[I,B] f_B` (step 4), then up to `K` iterations of
//!   step 8 with `L_V(f)` rebuilt (2.5), keeping the previous iterate when `E_V` (3.4) rises. The paper takes
//!   `K = 5` (Figure 6.6).
//! - Masses: `mu(tau) = |tau|` (volume-preserving) or a per-tet mass (mass-preserving), scaled to `4 pi / 3`.
//! - VOMT: projected gradient on `C(f) = sum_v nu(v) |v - f(v)|^2` (5.1), `nu(v) = (1/4) sum mu(tau)`, exact line
//!   search (5.2b), FISTA (5.17), VSEM as the projection onto volume-preserving maps (boundary reset to `f_B`,
//!   initial Laplacian `L_V(f_bar)`), optimal rotation (weighted Procrustes); stops when the cost rises. The
//!   paper's practical setting is 2 FISTA iterations of 5 VSEM iterations.
//! - Linear solves: every step is one sparse Cholesky solve of `L_V[I,I]` with the three coordinates as one
//!   three-column right-hand side. The pattern is the same for every step, so its symbolic factorization is
//!   computed once, with the fill-reducing ordering that gives the smaller factor of AMD and a nested dissection
//!   by the source vertex positions (on large meshes the latter, by a wide margin: `BENCHMARKS.md`); large factors
//!   are computed with their dense kernels split in two, in a way that does not depend on the thread count
//!   ([`crate::linalg::dirichlet`]).
//! - Figures (Tables 6.1, 6.2): the local volume ratios `|f(tau)| / mu(tau)` after normalising both totals
//!   (mean, std; the note's definition) and their inverses, the stretch factors `sigma` of (2.3), `E_V` (`2 pi` at the optimum, Remark 3.3), folded (non-positively oriented, decided
//!   exactly) image tets, transport cost.
//! - Unfolding ([`crate::unfold`], on by default, [`BallOptions::unfold`]): the maps of these papers fold a few tets
//!   (their Table 6.1: 0-8), and a folded map is not a bijection. After VSEM/VOMT the vertices within a ring of the
//!   folded tets move under the foldover-free barrier of Garanzha, Kaporin, Kudryavtseva, Protais, Ray and
//!   Sokolov (ACM TOG 40(4), 2021, arXiv:2102.03069), interior ones first and then, if folds remain, with the
//!   boundary vertices sliding on the sphere; the raw map's folds and stretch figures are kept beside the final
//!   ones ([`BallResult::folded_tets_raw`], [`BallResult::stretch_raw`]).
//!
//! ```
//! use monge_transport::volume::{map_to_ball, BallOptions};
//! use monge_geometry::mesh::TetMesh;
//! // An octahedron split into 8 tets around its centre, stretched along z.
//! let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 2.0], [0.0, 0.0, -2.0]];
//! let faces = [[1, 3, 5], [3, 2, 5], [2, 4, 5], [4, 1, 5], [3, 1, 6], [2, 3, 6], [4, 2, 6], [1, 4, 6]];
//! let tets = faces.iter().map(|f| [0, f[0], f[1], f[2]]).collect();
//! let mesh = TetMesh::new(v, tets).unwrap();
//! let r = map_to_ball(&mesh, &BallOptions::default()).unwrap();
//! assert_eq!(r.folded_tets, 0);
//! assert!((r.mesh.volume() - 4.0 * std::f64::consts::PI / 3.0).abs() < 1e-12);
//! ```

mod check;
mod error;
mod figures;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
pub mod laplacian;
mod map;
mod options;
mod pipeline;
mod prepare;
mod report;
mod vomt;
mod vsem;

pub use check::{check_ball_mesh, MAX_COORDINATE};
pub use error::BallError;
pub use laplacian::{
    laplacian_apply, laplacian_energy, stretch_energy, stretch_gradient, stretch_weights, TetEdges, TET_EDGES,
};
pub use map::BallMap;
pub use options::{BallMethod, BallOptions, BallRecord, BallResult};
pub use pipeline::{map_to_ball, map_to_ball_with_progress};
pub use report::{BallHistoryEntry, BallReport};
pub use crate::unfold::{UnfoldOptions, UnfoldReport};
