//! Restricted Laguerre cells on simplex soups (simplex-soup paper, Section 6.1).
//!
//! `Lag_i(psi) ∩ K` for a soup `K` of triangles in R^3, tetrahedra, or triangles in the plane, with exact
//! combinatorics: every simplex is clipped by the bisectors of the owning site's power-diagram neighbours, and
//! every decision is an exact predicate with symbolic perturbation. [`CellIntegrals`] is what the OT solver reads.

mod integrals;

pub use integrals::{CellIntegrals, Interface};
