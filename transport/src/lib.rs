//! # monge-transport
//!
//! The solver layer of monge (see `ARCHITECTURE.md`): semi-discrete optimal transport by damped Newton and its
//! applications, spherical and ball maps of meshes, space-time and grid OT solvers. It builds on
//! [`monge_geometry`] for meshes, power diagrams and restricted Laguerre cells.
//!
//! - [`semi_discrete`]: Algorithm 1 of the simplex-soup paper (damped Newton for semi-discrete OT).
//! - [`applications`]: its Section 6.2 applications: quantization, remeshing, OT-ICP registration.
//! - [`sphere`] / [`volume`]: SEM/AOMT maps of genus-0 surfaces onto the sphere; VSEM/VOMT maps of ball-like tet
//!   meshes onto the ball.
//! - [`unfold`]: foldover-free untangling of ball and sphere maps (Garanzha et al.'s barrier).
//! - [`spacetime`]: dynamic OT on space-time grids (Benamou–Brenier; Yezzi's evolving-support formulation).
//! - [`sqp`]: L2 optimal mass transport on grids by inexact SQP (Haber–Rehman–Tannenbaum).
//! - [`linalg`]: the linear algebra they share: sparse matrices, CG, GMRES, sparse Cholesky, multigrid.

#![warn(missing_docs)]

pub use monge_geometry as geometry;

pub mod applications;
pub mod linalg;
mod history;
pub(crate) mod map_geometry;
pub mod semi_discrete;
pub mod spacetime;
pub mod sphere;
pub mod sqp;
pub mod unfold;
pub mod volume;
