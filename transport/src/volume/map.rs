//! The map as a usable object: `f` and `f^-1` at arbitrary points, by point location (BVH, exact inside tests)
//! and barycentric interpolation on the piecewise-affine map of Section 2 of the paper.

use monge_geometry::bvh::TetBvh;
use monge_geometry::mesh::TetMesh;

/// A piecewise-affine map between a tet mesh and its image, evaluable both ways.
///
/// `f` locates a point in the source mesh and interpolates the image positions; `f^-1` locates it in the image
/// mesh and interpolates the source positions. Where image tets fold, `f^-1` is not single-valued and the
/// located tet with the smallest index is used. Points outside the (source or image) mesh give `None`.
pub struct BallMap {
    source: TetMesh,
    image: TetMesh,
    source_bvh: TetBvh,
    image_bvh: TetBvh,
}

impl BallMap {
    /// The map from `source` (the mapped mesh, e.g. [`super::BallResult::mesh`]) to the image positions.
    ///
    /// ```
    /// use monge_geometry::mesh::TetMesh;
    /// use monge_transport::volume::BallMap;
    /// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let src = TetMesh::new(v.clone(), vec![[0, 1, 2, 3]]).unwrap();
    /// let img: Vec<[f64; 3]> = v.iter().map(|p| [2.0 * p[0], p[1], p[2]]).collect();
    /// let m = BallMap::new(src, img).unwrap();
    /// let q = m.forward([0.25, 0.25, 0.25]).unwrap();
    /// assert!((q[0] - 0.5).abs() < 1e-15);
    /// let p = m.inverse(q).unwrap();
    /// assert!((p[0] - 0.25).abs() < 1e-15);
    /// ```
    pub fn new(source: TetMesh, image_positions: Vec<[f64; 3]>) -> Result<BallMap, monge_geometry::mesh::MeshError> {
        let image = TetMesh::new(image_positions, source.tets.clone())?;
        source.validate()?;
        let (source_bvh, image_bvh) = (TetBvh::new(&source), TetBvh::new(&image));
        Ok(BallMap { source, image, source_bvh, image_bvh })
    }

    fn interpolate(values: &TetMesh, tet: u32, b: [f64; 4]) -> [f64; 3] {
        let t = values.tets[tet as usize];
        let mut q = [0.0; 3];
        for k in 0..4 {
            let p = values.vertices[t[k] as usize];
            for d in 0..3 {
                q[d] += b[k] * p[d];
            }
        }
        q
    }

    /// `f(p)`, or `None` outside the source mesh.
    pub fn forward(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let loc = self.source_bvh.locate(p)?;
        Some(Self::interpolate(&self.image, loc.tet, loc.barycentric))
    }

    /// `f^-1(q)`, or `None` outside the image.
    pub fn inverse(&self, q: [f64; 3]) -> Option<[f64; 3]> {
        let loc = self.image_bvh.locate(q)?;
        Some(Self::interpolate(&self.source, loc.tet, loc.barycentric))
    }

    /// `f` at many points (in parallel; order kept).
    pub fn forward_many(&self, points: &[[f64; 3]]) -> Vec<Option<[f64; 3]>> {
        use rayon::prelude::*;
        points.par_iter().map(|&p| self.forward(p)).collect()
    }

    /// `f^-1` at many points (in parallel; order kept).
    pub fn inverse_many(&self, points: &[[f64; 3]]) -> Vec<Option<[f64; 3]>> {
        use rayon::prelude::*;
        points.par_iter().map(|&p| self.inverse(p)).collect()
    }
}
