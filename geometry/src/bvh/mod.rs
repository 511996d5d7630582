//! Spatial queries: closest point on a triangle soup, point location in a tet mesh, ray casts, and
//! nearest neighbours among points.
//!
//! What: [`TriangleBvh`] (closest point, ray cast), [`TetBvh`] (point location) and [`PointIndex`]
//! (nearest neighbours, an implicit k-d tree).
//!
//! Why this way: `obvhs` builds good hierarchies fast but works in `f32`. Here it only proposes
//! candidates: every primitive's box is rounded *outward* to `f32`, so it contains the exact `f64`
//! primitive; traversal reads the boxes back as `f64` (exactly) and prunes conservatively; the answer is
//! then computed in `f64` per candidate (closest point, ray hit) or decided exactly with
//! `monge_predicates::orient3d` (inside a tet). Ties go to the smallest element id, so every query returns
//! exactly what the brute-force scan (also exposed, for tests and benches) returns.

mod closest;
mod locate;
mod points;
mod ray;
mod tree;

pub use closest::{closest_point_on_triangle, ClosestPoint, TriangleBvh};
pub use locate::{TetBvh, TetLocation};
pub use points::PointIndex;
pub use ray::RayHit;
