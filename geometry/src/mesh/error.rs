//! Errors of mesh construction and mesh operations.

use thiserror::Error;

/// An invalid mesh or an operation that cannot be carried out on it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshError {
    /// An element refers to a vertex that does not exist.
    #[error("{element} {index} refers to vertex {vertex}, but the mesh has {n_vertices} vertices")]
    IndexOutOfRange {
        /// Element kind ("triangle", "tet").
        element: &'static str,
        /// Element index.
        index: usize,
        /// The offending vertex index.
        vertex: u64,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// Vertex index.
        vertex: usize,
    },
    /// More vertices than `u32` indices can address.
    #[error("{0} vertices exceed the u32 index range")]
    TooManyVertices(usize),
    /// An attribute field does not have one value per vertex/element.
    #[error("attribute `{0}` does not have one value per vertex/element")]
    AttributeLength(String),
    /// The surface cannot be oriented consistently (Möbius-like or non-manifold).
    #[error("the surface is not orientable")]
    NonOrientable,
}
