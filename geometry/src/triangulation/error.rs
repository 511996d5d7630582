//! Typed errors of the regular triangulation: bad input, and the findings of the exact validity checker.

use thiserror::Error;

/// Why a regular triangulation (3D, or planar: [`crate::triangulation::PlanarTriangulation`]) could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TriangulationError {
    /// A coordinate or weight is NaN or infinite.
    #[error("point {index} has a non-finite coordinate or weight")]
    NonFinite {
        /// The input index of the point.
        index: usize,
    },
    /// The weight slice does not have one weight per point.
    #[error("{weights} weights given for {points} points")]
    WeightCount {
        /// Number of points.
        points: usize,
        /// Number of weights.
        weights: usize,
    },
    /// More points than `u32` handles can address (one value is reserved for the infinite vertex).
    #[error("{0} points: at most 4294967294 are supported")]
    TooManyPoints(usize),
    /// The distinct points span fewer than three dimensions, so there is no tetrahedron.
    #[error("the {distinct} distinct input points are {}", describe_dimension(*dimension))]
    Degenerate {
        /// The dimension of the affine hull of the points (0: at most one distinct point, 1: collinear, 2: coplanar).
        dimension: usize,
        /// Number of distinct points.
        distinct: usize,
    },
    /// A corner index of a planar triangulation is out of range or repeated.
    #[error("corner index {corner} is out of range or repeated ({points} points)")]
    BadCorner {
        /// The offending index.
        corner: u32,
        /// Number of points.
        points: usize,
    },
    /// The corners of a planar triangulation are not a strictly convex quadrilateral in counter-clockwise order.
    #[error("the corners {corners:?} are not a strictly convex counter-clockwise quadrilateral")]
    CornersNotConvex {
        /// The corner indices.
        corners: [u32; 4],
    },
    /// A point of a planar triangulation is not strictly inside the quadrilateral of its corners.
    #[error("point {index} at {position:?} is not strictly inside the corners' quadrilateral")]
    NotEnclosed {
        /// The input index of the point.
        index: usize,
        /// Its coordinates.
        position: [f64; 2],
    },
}

fn describe_dimension(d: usize) -> &'static str {
    match d {
        0 => "all equal (or there are none)",
        1 => "collinear",
        _ => "coplanar",
    }
}

/// A violated invariant found by [`crate::triangulation::RegularTriangulation::check`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidityError {
    /// Two cells disagree about being neighbours, or about the face they share.
    #[error("cells {cell} and {neighbour} are not mutual neighbours across a common face")]
    Adjacency {
        /// A cell.
        cell: u32,
        /// Its recorded neighbour.
        neighbour: u32,
    },
    /// A finite tetrahedron is flat or negatively oriented.
    #[error("tetrahedron {tet:?} is not positively oriented")]
    Orientation {
        /// The tetrahedron as input indices.
        tet: [u32; 4],
    },
    /// The vertex opposite a facet is in conflict with the power sphere on the other side.
    #[error("facet between {tet:?} and vertex {opposite} is not locally regular")]
    NotLocallyRegular {
        /// The tetrahedron as input indices.
        tet: [u32; 4],
        /// The vertex of the neighbour across the facet.
        opposite: u32,
    },
    /// The hull is not convex at a hull edge.
    #[error("hull facet {facet:?} sees vertex {vertex} on its outer side")]
    NotConvex {
        /// The hull facet as input indices.
        facet: [u32; 3],
        /// A vertex strictly outside it.
        vertex: u32,
    },
    /// A point reported hidden is not hidden by the triangulation.
    #[error("point {point} is reported hidden but is in conflict with {tet:?}")]
    NotHidden {
        /// The point.
        point: u32,
        /// The tetrahedron containing it, as input indices (`u32::MAX` for the infinite vertex).
        tet: [u32; 4],
    },
    /// A point is neither a vertex nor reported hidden, or a vertex's records are inconsistent.
    #[error("point {point} is neither a vertex of the triangulation nor hidden")]
    Missing {
        /// The point.
        point: u32,
    },
}
