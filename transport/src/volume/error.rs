//! The typed errors of the ball maps.

use super::MAX_COORDINATE;
use crate::linalg::dirichlet::failure_reason;
use crate::linalg::LinalgError;
use crate::sphere::SphereError;
use thiserror::Error;

/// Why a tet mesh cannot be mapped to the ball.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BallError {
    /// The mesh is invalid (indices, coordinates).
    #[error("invalid tet mesh: {0}")]
    Mesh(#[from] monge_geometry::mesh::MeshError),
    /// No tets.
    #[error("the mesh has no tets")]
    Empty,
    /// Several connected components.
    #[error("the mesh has {count} connected components (one is required); tet {second_first} starts the second")]
    Components {
        /// Number of components.
        count: usize,
        /// First tet of the second component.
        second_first: u32,
    },
    /// Tets with negative orientation.
    #[error("{count} tets are inverted (negatively oriented), e.g. tet {first}")]
    Inverted {
        /// Number of inverted tets.
        count: usize,
        /// The first one.
        first: u32,
    },
    /// Tets with four coplanar vertices.
    #[error("{count} tets are degenerate (zero volume), e.g. tet {first}")]
    Degenerate {
        /// Number of degenerate tets.
        count: usize,
        /// The first one.
        first: u32,
    },
    /// Triangles shared by more than two tets.
    #[error("{count} faces are shared by more than two tets, e.g. face ({}, {}, {})", .first[0], .first[1], .first[2])]
    NonManifoldFaces {
        /// Number of such faces.
        count: usize,
        /// One of them (tet-mesh vertex indices).
        first: [u32; 3],
    },
    /// The boundary surface is not a closed genus-0 2-manifold (indices are tet-mesh vertices).
    #[error("the boundary surface is not a sphere: {0}")]
    Boundary(SphereError),
    /// A vertex belongs to no tet.
    #[error("vertex {vertex} belongs to no tet ({count} such vertices; remove them first)")]
    UnusedVertex {
        /// The first one.
        vertex: usize,
        /// How many.
        count: usize,
    },
    /// A coordinate is so large that tet volumes overflow (see [`MAX_COORDINATE`]).
    #[error(
        "vertex {vertex}: coordinate {value:e} is beyond the supported magnitude {:e} (tet volumes must stay finite)",
        MAX_COORDINATE
    )]
    OutOfRange {
        /// The vertex.
        vertex: usize,
        /// Its largest coordinate magnitude.
        value: f64,
    },
    /// Every vertex is on the boundary.
    #[error("the mesh has no interior vertex")]
    NoInterior,
    /// A mass per tet was given with the wrong length or a non-positive / non-finite entry.
    #[error("tet masses: {0}")]
    Masses(String),
    /// [`BallOptions::step_cap`](super::BallOptions::step_cap) is not a positive finite number.
    #[error("the VOMT step cap must be positive and finite, got {0}")]
    StepCap(f64),
    /// The map's image has no positive volume (the boundary's sphere map or the interior solve collapsed).
    #[error(
        "the map's image has total signed volume {volume:e}: the map collapsed (the input mesh may be degenerate)"
    )]
    Collapsed {
        /// The image's total signed volume.
        volume: f64,
    },
    /// A linear solve failed.
    #[error("the {stage} linear solve failed: {reason}")]
    Solve {
        /// Which step.
        stage: &'static str,
        /// What went wrong.
        reason: &'static str,
    },
}

pub(super) fn solve_err(stage: &'static str, e: LinalgError) -> BallError {
    BallError::Solve { stage, reason: failure_reason(&e) }
}
