//! The candidate hierarchy: an `obvhs` BVH2 over outward-rounded `f32` boxes, traversed in `f64`.

use crate::mesh::Point3;
use obvhs::{aabb::Aabb, bvh2::builder::build_bvh2, BvhBuildParams};

/// Largest `f32` not above `x`.
fn down(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) <= x {
        f
    } else {
        prev(f)
    }
}

/// Smallest `f32` not below `x`.
fn up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) >= x {
        f
    } else {
        -prev(-f)
    }
}

fn prev(f: f32) -> f32 {
    if f.is_nan() || f == f32::NEG_INFINITY {
        return f;
    }
    if f == 0.0 {
        return -f32::from_bits(1);
    }
    let b = f.to_bits();
    f32::from_bits(if f > 0.0 { b - 1 } else { b + 1 })
}

/// A bounding-volume hierarchy over primitives given by their `f64` boxes.
pub(crate) struct Tree {
    bvh: Option<obvhs::bvh2::Bvh2>,
}

/// A node box read back in `f64`.
#[derive(Clone, Copy)]
pub(crate) struct Box3 {
    pub lo: Point3,
    pub hi: Point3,
}

impl Box3 {
    pub(crate) fn of(points: &[Point3]) -> Box3 {
        let mut b = Box3 { lo: points[0], hi: points[0] };
        for p in points {
            for (k, &x) in p.iter().enumerate() {
                b.lo[k] = b.lo[k].min(x);
                b.hi[k] = b.hi[k].max(x);
            }
        }
        b
    }

    /// Squared distance from `p` to the box (0 inside).
    pub(crate) fn dist2(&self, p: Point3) -> f64 {
        let mut d = 0.0;
        for (k, &x) in p.iter().enumerate() {
            let e = if x < self.lo[k] {
                self.lo[k] - x
            } else if x > self.hi[k] {
                x - self.hi[k]
            } else {
                0.0
            };
            d += e * e;
        }
        d
    }

    pub(crate) fn contains(&self, p: Point3) -> bool {
        (0..3).all(|k| self.lo[k] <= p[k] && p[k] <= self.hi[k])
    }
}

impl Tree {
    /// Builds the hierarchy; `boxes[i]` bounds primitive `i`.
    pub(crate) fn new(boxes: &[Box3]) -> Tree {
        if boxes.is_empty() {
            return Tree { bvh: None };
        }
        let aabbs: Vec<Aabb> = boxes
            .iter()
            .map(|b| {
                Aabb::new(
                    glam::Vec3A::new(down(b.lo[0]), down(b.lo[1]), down(b.lo[2])),
                    glam::Vec3A::new(up(b.hi[0]), up(b.hi[1]), up(b.hi[2])),
                )
            })
            .collect();
        let bvh = build_bvh2(&aabbs, BvhBuildParams::medium_build(), &mut std::time::Duration::default());
        Tree { bvh: Some(bvh) }
    }

    fn node_box(bvh: &obvhs::bvh2::Bvh2, i: usize) -> Box3 {
        let a = bvh.nodes[i].aabb();
        Box3 {
            lo: [a.min.x as f64, a.min.y as f64, a.min.z as f64],
            hi: [a.max.x as f64, a.max.y as f64, a.max.z as f64],
        }
    }

    /// Best-first traversal for nearest queries: nodes are opened in increasing order of `lower_bound(box)`,
    /// and the search stops once that bound exceeds `keep(bound)` is false for the smallest one left.
    /// `leaf(prim)` sees every primitive of every opened leaf.
    pub(crate) fn best_first(
        &self,
        lower_bound: impl Fn(&Box3) -> f64,
        keep: impl Fn(f64) -> bool,
        mut leaf: impl FnMut(u32),
    ) {
        let Some(bvh) = &self.bvh else { return };
        if bvh.nodes.is_empty() {
            return;
        }
        let mut heap = std::collections::BinaryHeap::new();
        heap.push(Open(lower_bound(&Self::node_box(bvh, 0)), 0));
        while let Some(Open(lb, i)) = heap.pop() {
            if !keep(lb) {
                break;
            }
            let node = &bvh.nodes[i];
            if node.is_leaf() {
                Self::visit_leaf(bvh, i, &mut leaf);
            } else {
                for c in [node.first_index as usize, node.first_index as usize + 1] {
                    let b = lower_bound(&Self::node_box(bvh, c));
                    if keep(b) {
                        heap.push(Open(b, c));
                    }
                }
            }
        }
    }

    /// Hand every primitive of leaf node `i` to `leaf`.
    fn visit_leaf(bvh: &obvhs::bvh2::Bvh2, i: usize, leaf: &mut impl FnMut(u32)) {
        let node = &bvh.nodes[i];
        let s = node.first_index as usize;
        for k in s..s + node.prim_count as usize {
            if let Some(&p) = bvh.primitive_indices.get(k) {
                leaf(p);
            }
        }
    }

    /// Depth-first traversal: `score(box)` returns `None` to prune a node, or a key (smaller first);
    /// `leaf(prim)` sees every primitive of an unpruned leaf. `score` is re-evaluated when a node is popped,
    /// so it may tighten as results come in.
    pub(crate) fn traverse(&self, mut score: impl FnMut(&Box3) -> Option<f64>, mut leaf: impl FnMut(u32)) {
        let Some(bvh) = &self.bvh else { return };
        if bvh.nodes.is_empty() {
            return;
        }
        let mut stack: Vec<usize> = vec![0];
        while let Some(i) = stack.pop() {
            let b = Self::node_box(bvh, i);
            if score(&b).is_none() {
                continue;
            }
            let node = &bvh.nodes[i];
            if node.is_leaf() {
                Self::visit_leaf(bvh, i, &mut leaf);
            } else {
                let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
                let sl = score(&Self::node_box(bvh, l));
                let sr = score(&Self::node_box(bvh, r));
                // Push the farther child first so the nearer one is visited first.
                match (sl, sr) {
                    (Some(a), Some(b)) if a <= b => {
                        stack.push(r);
                        stack.push(l);
                    }
                    (Some(_), Some(_)) => {
                        stack.push(l);
                        stack.push(r);
                    }
                    (Some(_), None) => stack.push(l),
                    (None, Some(_)) => stack.push(r),
                    (None, None) => {}
                }
            }
        }
    }
}

/// A heap entry: a node and its lower bound, smallest bound first (bounds are never NaN: the queries are
/// finite and the boxes are finite or infinite, never NaN).
struct Open(f64, usize);

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.0.total_cmp(&o.0).is_eq() && self.1 == o.1
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_outward() {
        for &x in &[0.1f64, -0.1, 1e-40, -1e-40, 0.0, 3.0, 1e30, -7.25, std::f64::consts::PI] {
            assert!((down(x) as f64) <= x, "{x}");
            assert!((up(x) as f64) >= x, "{x}");
        }
        assert!((down(0.1) as f64) < 0.1 && (up(0.1) as f64) > 0.1);
        assert_eq!(down(3.0), 3.0);
    }
}
