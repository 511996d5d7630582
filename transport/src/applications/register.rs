//! Rigid registration of a point cloud to a surface (simplex-soup paper, Section 6.2, "Point set registration"):
//! OT-ICP matches each point to the centroid of its Laguerre cell for the OT between the uniform measure on the
//! surface and the uniform measure on the cloud, plain ICP to its closest point on the surface; both then take
//! the Kabsch rigid motion of the matching (SVD of the 3x3 cross-covariance) and stop by the same rule.

use crate::semi_discrete::{solve, SolveError, SolveOptions, SoupSource};
use nalgebra::{Matrix3, Vector3};
use std::time::Instant;

/// A rigid motion `x -> R x + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMotion {
    /// The rotation, row-major.
    pub rotation: [[f64; 3]; 3],
    /// The translation.
    pub translation: [f64; 3],
}

impl RigidMotion {
    /// The identity.
    pub fn identity() -> RigidMotion {
        RigidMotion { rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], translation: [0.0; 3] }
    }
    /// A rotation by `angle` radians about the unit `axis` through the origin, then a translation.
    pub fn from_axis_angle(axis: [f64; 3], angle: f64, translation: [f64; 3]) -> RigidMotion {
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::from(axis)), angle);
        let m = r.matrix();
        RigidMotion { rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)])), translation }
    }
    /// Apply to a point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.translation[i])
    }
    /// `self` after `first`: `x -> self(first(x))`.
    pub fn compose(&self, first: &RigidMotion) -> RigidMotion {
        let a = &self.rotation;
        let b = &first.rotation;
        let rotation = [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()));
        RigidMotion { rotation, translation: self.apply(first.translation) }
    }
    /// The rotation angle in radians.
    pub fn angle(&self) -> f64 {
        let tr = self.rotation[0][0] + self.rotation[1][1] + self.rotation[2][2];
        ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
    }
}

/// The rigid motion minimising `sum_i |R p_i + t - q_i|^2` (Kabsch; a reflection is turned into a rotation).
/// `None` when fewer than one pair is given or the SVD fails.
pub fn kabsch(p: &[[f64; 3]], q: &[[f64; 3]]) -> Option<RigidMotion> {
    let n = p.len().min(q.len());
    if n == 0 {
        return None;
    }
    let mean = |v: &[[f64; 3]]| {
        let mut m = Vector3::zeros();
        for x in &v[..n] {
            m += Vector3::from(*x);
        }
        m / n as f64
    };
    let (cp, cq) = (mean(p), mean(q));
    let mut h = Matrix3::zeros();
    for i in 0..n {
        h += (Vector3::from(p[i]) - cp) * (Vector3::from(q[i]) - cq).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    let t = cq - r * cp;
    Some(RigidMotion { rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)])), translation: [t[0], t[1], t[2]] })
}

/// How points are matched to the surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Matching {
    /// OT-ICP: the centroid of the point's Laguerre cell.
    OptimalTransport,
    /// ICP: the closest point on the surface.
    ClosestPoint,
}

/// Options of [`register`].
#[derive(Clone, Debug)]
pub struct RegisterOptions {
    /// Stop when the step's motion moves no point by more than `tol` times the surface's diameter. Default 1e-4.
    pub tol: f64,
    /// Iteration cap. Default 100.
    pub max_iterations: usize,
    /// OT options (OT-ICP).
    pub solve: SolveOptions,
}

impl Default for RegisterOptions {
    fn default() -> Self {
        RegisterOptions { tol: 1e-4, max_iterations: 100, solve: SolveOptions::default() }
    }
}

/// One registration step.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RegisterStep {
    /// Step number, from 1.
    pub iteration: usize,
    /// Root-mean-square distance from the moved points to the surface (closest points) after the step.
    pub rms_distance: f64,
    /// The largest point motion of the step.
    pub max_move: f64,
    /// Newton iterations (OT-ICP only).
    pub newton_iterations: Option<usize>,
    /// Seconds.
    pub seconds: f64,
}

/// The result of [`register`].
#[derive(Clone, Debug)]
pub struct Registration {
    /// The matching used.
    pub matching: Matching,
    /// The total motion found (apply it to the input cloud).
    pub motion: RigidMotion,
    /// The steps.
    pub steps: Vec<RegisterStep>,
    /// Whether the stopping rule was met within the iteration cap.
    pub converged: bool,
}

fn rms_to_surface(source: &SoupSource<'_>, pts: &[[f64; 3]]) -> f64 {
    let s: f64 = pts
        .iter()
        .map(|&p| match source.closest_point(p) {
            Some(q) => (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2),
            None => 0.0,
        })
        .sum();
    (s / pts.len().max(1) as f64).sqrt()
}

/// Register `points` to the surface of `source` by OT-ICP or ICP.
pub fn register(
    source: &SoupSource<'_>,
    points: &[[f64; 3]],
    matching: Matching,
    options: &RegisterOptions,
    progress: &mut dyn FnMut(&RegisterStep),
) -> Result<Registration, SolveError> {
    use crate::semi_discrete::CellOracle;
    let diameter = source.diameter();
    let mut motion = RigidMotion::identity();
    let mut current = points.to_vec();
    let mut steps = Vec::new();
    let mut converged = false;
    for iteration in 1..=options.max_iterations {
        let t = Instant::now();
        let (targets, newton) = match matching {
            Matching::OptimalTransport => {
                let sol = solve(source, &current, None, &options.solve)?;
                (sol.centroids.clone(), Some(sol.newton_iterations()))
            }
            Matching::ClosestPoint => {
                (current.iter().map(|&p| source.closest_point(p).unwrap_or(p)).collect(), None)
            }
        };
        let step = kabsch(&current, &targets).unwrap_or_else(RigidMotion::identity);
        let moved: Vec<[f64; 3]> = current.iter().map(|&p| step.apply(p)).collect();
        let max_move = current
            .iter()
            .zip(&moved)
            .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt())
            .fold(0.0f64, f64::max);
        current = moved;
        motion = step.compose(&motion);
        let s = RegisterStep {
            iteration,
            rms_distance: rms_to_surface(source, &current),
            max_move,
            newton_iterations: newton,
            seconds: t.elapsed().as_secs_f64(),
        };
        progress(&s);
        steps.push(s);
        if max_move <= options.tol * diameter {
            converged = true;
            break;
        }
    }
    Ok(Registration { matching, motion, steps, converged })
}
