//! The synthetic test of Section 5.1: the Shepp–Logan phantom as the target density and the known gradient map
//! `u = grad phi`, `phi = |x|^2/2 + c exp(-|x - x0|^2 / (2 sigma^2))`, whose Jacobian determinant has the closed
//! form `(1 - c g/sigma^2)^(d-1) (1 + (c g/sigma^2)(|x - x0|^2/sigma^2 - 1))`, `g = exp(-|x - x0|^2/(2 sigma^2))`.
//! The source is `mu_0 = det(grad u) mu_1(u)` (5.1) with `mu_1` linearly interpolated, as in the paper.

use super::grid::{interpolate_with, Grid, Interpolation};

/// The modified Shepp–Logan phantom (Toft's higher-contrast intensities, the MATLAB `phantom` default): rows of
/// (intensity, semi-axis a, semi-axis b, centre x, centre y, rotation in degrees) on `[-1, 1]^2`.
pub const SHEPP_LOGAN_2D: [[f64; 6]; 10] = [
    [1.0, 0.69, 0.92, 0.0, 0.0, 0.0],
    [-0.8, 0.6624, 0.874, 0.0, -0.0184, 0.0],
    [-0.2, 0.11, 0.31, 0.22, 0.0, -18.0],
    [-0.2, 0.16, 0.41, -0.22, 0.0, 18.0],
    [0.1, 0.21, 0.25, 0.0, 0.35, 0.0],
    [0.1, 0.046, 0.046, 0.0, 0.1, 0.0],
    [0.1, 0.046, 0.046, 0.0, -0.1, 0.0],
    [0.1, 0.046, 0.023, -0.08, -0.605, 0.0],
    [0.1, 0.023, 0.023, 0.0, -0.606, 0.0],
    [0.1, 0.023, 0.046, 0.06, -0.605, 0.0],
];

/// The 3D modified Shepp–Logan phantom (Kak–Slaney ellipsoids): (intensity, a, b, c, x0, y0, z0, rotation about z
/// in degrees). The small tilts of two ellipsoids about other axes in some tables are left out.
pub const SHEPP_LOGAN_3D: [[f64; 8]; 10] = [
    [1.0, 0.69, 0.92, 0.81, 0.0, 0.0, 0.0, 0.0],
    [-0.8, 0.6624, 0.874, 0.78, 0.0, -0.0184, 0.0, 0.0],
    [-0.2, 0.11, 0.31, 0.22, 0.22, 0.0, 0.0, -18.0],
    [-0.2, 0.16, 0.41, 0.28, -0.22, 0.0, 0.0, 18.0],
    [0.1, 0.21, 0.25, 0.41, 0.0, 0.35, -0.15, 0.0],
    [0.1, 0.046, 0.046, 0.05, 0.0, 0.1, 0.25, 0.0],
    [0.1, 0.046, 0.046, 0.05, 0.0, -0.1, 0.25, 0.0],
    [0.1, 0.046, 0.023, 0.05, -0.08, -0.605, 0.0, 0.0],
    [0.1, 0.023, 0.023, 0.02, 0.0, -0.606, 0.0, 0.0],
    [0.1, 0.023, 0.046, 0.02, 0.06, -0.605, 0.0, 0.0],
];

/// The phantom intensity at `x` in the unit square (`d = 2`) or cube (`d = 3`), mapped to `[-1, 1]^d`.
pub fn shepp_logan(d: usize, x: &[f64; 3]) -> f64 {
    shepp_logan_smoothed(d, x, 0.0)
}

fn edge(r2: f64, width: f64, scale: f64) -> f64 {
    if width <= 0.0 {
        return if r2 <= 1.0 { 1.0 } else { 0.0 };
    }
    // signed distance to the boundary, approximately, along the ellipse's own radial coordinate
    let t = (1.0 - r2.sqrt()) * scale / width;
    0.5 * (1.0 + (t).tanh())
}

/// The phantom with every ellipse indicator replaced by `(1 + tanh(dist / width)) / 2`, `dist` the approximate
/// signed distance to its boundary in unit-box lengths (`width = 0`: the sharp phantom). A smooth phantom lets the
/// synthetic check resolve the edges on the grids it tests; the sharp one makes the linearly interpolated
/// constraint only piecewise smooth.
pub fn shepp_logan_smoothed(d: usize, x: &[f64; 3], width: f64) -> f64 {
    let p: Vec<f64> = (0..d).map(|k| 2.0 * x[k] - 1.0).collect();
    let mut val = 0.0;
    if d == 2 {
        for e in SHEPP_LOGAN_2D {
            let (s, c) = e[5].to_radians().sin_cos();
            let (dx, dy) = (p[0] - e[3], p[1] - e[4]);
            let (xr, yr) = (c * dx + s * dy, -s * dx + c * dy);
            let r2 = (xr / e[1]).powi(2) + (yr / e[2]).powi(2);
            val += e[0] * edge(r2, width, 0.5 * e[1].min(e[2]));
        }
    } else {
        for e in SHEPP_LOGAN_3D {
            let (s, c) = e[7].to_radians().sin_cos();
            let (dx, dy, dz) = (p[0] - e[4], p[1] - e[5], p[2] - e[6]);
            let (xr, yr) = (c * dx + s * dy, -s * dx + c * dy);
            let r2 = (xr / e[1]).powi(2) + (yr / e[2]).powi(2) + (dz / e[3]).powi(2);
            val += e[0] * edge(r2, width, 0.5 * e[1].min(e[2]).min(e[3]));
        }
    }
    val
}

/// The synthetic map of Section 5.1 with centre `(0.5, ..)`, width `sigma` and amplitude `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BumpMap {
    /// Dimension (2 or 3).
    pub d: usize,
    /// `sigma`.
    pub sigma: f64,
    /// `c` (the checks use `0.5 sigma^2` and `0.9 sigma^2`).
    pub c: f64,
}

impl BumpMap {
    fn parts(&self, x: &[f64; 3]) -> ([f64; 3], f64, f64) {
        let mut r = [0.0; 3];
        let mut r2 = 0.0;
        for k in 0..self.d {
            r[k] = x[k] - 0.5;
            r2 += r[k] * r[k];
        }
        let g = (-r2 / (2.0 * self.sigma * self.sigma)).exp();
        (r, r2, g)
    }

    /// `u(x) - x = -(c g / sigma^2)(x - x0)`.
    pub fn displacement(&self, x: &[f64; 3]) -> [f64; 3] {
        let (r, _, g) = self.parts(x);
        let s = -self.c * g / (self.sigma * self.sigma);
        [s * r[0], s * r[1], s * r[2]]
    }

    /// `u(x)`.
    pub fn map(&self, x: &[f64; 3]) -> [f64; 3] {
        let v = self.displacement(x);
        [x[0] + v[0], x[1] + v[1], x[2] + v[2]]
    }

    /// The closed-form `det grad u(x)`.
    pub fn jacobian(&self, x: &[f64; 3]) -> f64 {
        let (_, r2, g) = self.parts(x);
        let s2 = self.sigma * self.sigma;
        let a = self.c * g / s2;
        (1.0 - a).powi(self.d as i32 - 1) * (1.0 + a * (r2 / s2 - 1.0))
    }
}

/// The synthetic problem on `grid`: `(source, target, exact nodal displacement)`, the target the phantom plus
/// `floor` (the method needs a density bounded away from zero), edges smoothed over `edge_width`
/// ([`shepp_logan_smoothed`]), the source `det(grad u) mu_1(u)` with `mu_1` interpolated from its cell samples by
/// `scheme` (the paper: linear; use the solver's scheme), the displacement component-major as in
/// [`super::SqpResult::displacement`].
pub fn synthetic_problem(
    grid: &Grid,
    map: &BumpMap,
    floor: f64,
    edge_width: f64,
    scheme: Interpolation,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let target: Vec<f64> =
        (0..grid.cells()).map(|c| floor + shepp_logan_smoothed(grid.d, &grid.cell_x(c), edge_width)).collect();
    let source: Vec<f64> = (0..grid.cells())
        .map(|c| {
            let x = grid.cell_x(c);
            map.jacobian(&x) * interpolate_with(grid, &target, &map.map(&x), scheme).0
        })
        .collect();
    let nn = grid.nodes();
    let mut v = vec![0.0; grid.dofs()];
    for a in 0..nn {
        let dv = map.displacement(&grid.node_x(a));
        for k in 0..grid.d {
            v[k * nn + a] = dv[k];
        }
    }
    (source, target, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_jacobian_matches_finite_differences() {
        for d in [2, 3] {
            let m = BumpMap { d, sigma: 0.1, c: 0.9 * 0.01 };
            let x = [0.53, 0.46, 0.57];
            let eps = 1e-6;
            let mut jac = [[0.0; 3]; 3];
            for j in 0..d {
                let (mut xp, mut xm) = (x, x);
                xp[j] += eps;
                xm[j] -= eps;
                let (up, um) = (m.map(&xp), m.map(&xm));
                for i in 0..d {
                    jac[i][j] = (up[i] - um[i]) / (2.0 * eps);
                }
            }
            let det = if d == 2 {
                jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0]
            } else {
                jac[0][0] * (jac[1][1] * jac[2][2] - jac[1][2] * jac[2][1])
                    - jac[0][1] * (jac[1][0] * jac[2][2] - jac[1][2] * jac[2][0])
                    + jac[0][2] * (jac[1][0] * jac[2][1] - jac[1][1] * jac[2][0])
            };
            assert!((det - m.jacobian(&x)).abs() < 1e-7, "d={d}: {det} vs {}", m.jacobian(&x));
        }
    }

    #[test]
    fn phantom_values() {
        // centre of the head: 1 - 0.8 = 0.2 (plus the two small 0.1 ellipses do not cover the centre)
        assert!((shepp_logan(2, &[0.5, 0.5, 0.0]) - 0.2).abs() < 1e-12);
        assert_eq!(shepp_logan(2, &[0.01, 0.01, 0.0]), 0.0);
        assert!((shepp_logan(3, &[0.5, 0.5, 0.5]) - 0.2).abs() < 1e-12);
    }
}
