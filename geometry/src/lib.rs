//! # monge-geometry
//!
//! The geometry layer of monge (see `ARCHITECTURE.md`): meshes and their I/O, tet-mesh adjacency, BVH queries,
//! 3D regular triangulations and power diagrams, and restricted Laguerre cells on simplex soups. Every
//! combinatorial decision taken here is delegated to [`monge_predicates`]; nothing in this crate compares a
//! floating-point value against an epsilon to decide topology.
//!
//! - [`mesh`]: triangle and tet meshes, adjacency, topology, orientation repair.
//! - [`io`]: readers and writers (OBJ, OFF, PLY, MEDIT, TetGen, Gmsh, VTK) with typed errors.
//! - [`limits`]: the memory budget that every user-given size is checked against before allocating.
//! - [`par`]: floating-point reductions that give the same bits for every thread count.
//! - [`bvh`]: closest point, point location and ray casts (obvhs for candidates, f64/exact to finish);
//!   nearest neighbours among points (a k-d tree).
//! - [`power`]: power diagrams as duals of regular triangulations: power centres with error bounds, cells around
//!   each site (one weight convention, stated there).
//! - [`restricted`]: restricted Laguerre cells on simplex soups: per-site mass, moments, cost and Hessian.
//! - [`scale`]: exact rescaling by powers of two before sums that could overflow or underflow.
//! - [`triangulation`]: 3D regular (weighted Delaunay) triangulations with exact, perturbed predicates.

#![warn(missing_docs)]

pub use monge_predicates as predicates;

pub mod bvh;
pub mod io;
pub mod limits;
pub mod mesh;
pub mod par;
pub mod power;
pub mod restricted;
pub mod scale;
pub mod sources;
pub mod triangulation;
pub mod vec3;
