//! # monge-transport
//!
//! The solver layer of monge (see `ARCHITECTURE.md`): semi-discrete optimal transport by damped Newton and its
//! applications, spherical and ball maps of meshes, space-time and grid OT solvers. It builds on
//! [`monge_geometry`] for meshes, power diagrams and restricted Laguerre cells.
//!
//! - [`sqp`]: L2 optimal mass transport on grids by inexact SQP (Haber–Rehman–Tannenbaum).

pub use monge_geometry as geometry;

pub mod sqp;
