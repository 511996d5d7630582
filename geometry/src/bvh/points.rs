//! Nearest neighbours among points (an R*-tree from `rstar`).

use crate::mesh::Point3;
use rstar::{primitives::GeomWithData, RTree};

/// A static index of points for nearest-neighbour queries.
///
/// ```
/// use monge_geometry::bvh::PointIndex;
/// let idx = PointIndex::new(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [5.0, 5.0, 5.0]]);
/// assert_eq!(idx.nearest([0.75, 0.5, 0.0]), Some((1, 0.3125)));
/// assert_eq!(idx.k_nearest([0.0, 0.0, 0.0], 2).iter().map(|x| x.0).collect::<Vec<_>>(), vec![0, 1]);
/// ```
pub struct PointIndex {
    tree: RTree<GeomWithData<Point3, u32>>,
}

impl PointIndex {
    /// Bulk-loads the points (their positions in the slice are their ids).
    pub fn new(points: &[Point3]) -> PointIndex {
        let items = points.iter().enumerate().map(|(i, p)| GeomWithData::new(*p, i as u32)).collect();
        PointIndex { tree: RTree::bulk_load(items) }
    }

    /// The nearest point `(id, squared distance)`.
    pub fn nearest(&self, p: Point3) -> Option<(u32, f64)> {
        self.tree.nearest_neighbor(&p).map(|g| (g.data, d2(p, *g.geom())))
    }

    /// The `k` nearest points, nearest first.
    pub fn k_nearest(&self, p: Point3, k: usize) -> Vec<(u32, f64)> {
        self.tree.nearest_neighbor_iter(&p).take(k).map(|g| (g.data, d2(p, *g.geom()))).collect()
    }

    /// All points within distance `r` (squared distance `<= r * r`), in no particular order.
    pub fn within(&self, p: Point3, r: f64) -> Vec<(u32, f64)> {
        self.tree.locate_within_distance(p, r * r).map(|g| (g.data, d2(p, *g.geom()))).collect()
    }
}

fn d2(a: Point3, b: Point3) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}
