//! Power diagrams: the duals of regular triangulations, and convex cells clipped by bisectors.
//!
//! - [`PowerDiagram`]: per site its neighbours, the power vertices, and its cell clipped to a box.
//! - [`ConvexPolyhedron`]: floating-point convex polyhedra clipped by half-spaces, with volume and centroid.

mod diagram;
mod polyhedron;

pub use diagram::{power_centre, PowerDiagram};
pub use polyhedron::ConvexPolyhedron;
