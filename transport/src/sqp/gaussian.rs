//! A smooth test pair with an exact answer: densities that are products of 1D Gaussians (plus an optional floor)
//! on the unit square or cube. Because both densities are products, the optimal map is separable,
//! `u(x)_k = F_{1,k}^{-1}(F_{0,k}(x_k))` with `F` the 1D cumulative distributions, and `W2^2` is the sum of the 1D
//! quantile integrals `int_0^1 (F_{0,k}^{-1}(t) - F_{1,k}^{-1}(t))^2 dt`. The benchmark against the back-and-forth
//! method (`benches/sqp.rs`) and the accuracy tests use it.

use super::grid::Grid;

/// One 1D factor `exp(-(x - mean)^2 / (2 sigma^2)) + floor` on `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Factor {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sigma: f64,
}

/// A product density `prod_k (g_k(x_k) + floor)` on the unit box, `g_k` Gaussian.
#[derive(Clone, Debug, PartialEq)]
pub struct ProductGaussian {
    /// One factor per axis.
    pub factors: Vec<Factor>,
    /// The floor added to each factor (0: a pure Gaussian, down to `exp(-(distance to a face)^2 / (2 sigma^2))`).
    pub floor: f64,
}

/// Cells of the table of 1D cumulative distributions (Simpson's rule per cell: errors far below 1e-12).
const TABLE_CELLS: usize = 400_000;

/// The normalised cumulative distribution of one factor on a uniform table of [`TABLE_CELLS`] cells.
struct Cdf(Vec<f64>);

impl Cdf {
    fn new(f: Factor, floor: f64) -> Cdf {
        let k = TABLE_CELLS;
        let h = 1.0 / k as f64;
        let g = |x: f64| (-(x - f.mean) * (x - f.mean) / (2.0 * f.sigma * f.sigma)).exp() + floor;
        let mut c = vec![0.0; k + 1];
        for i in 0..k {
            let a = i as f64 * h;
            c[i + 1] = c[i] + h / 6.0 * (g(a) + 4.0 * g(a + 0.5 * h) + g(a + h));
        }
        let total = c[k];
        c.iter_mut().for_each(|v| *v /= total);
        Cdf(c)
    }

    fn eval(&self, x: f64) -> f64 {
        let k = TABLE_CELLS as f64;
        let t = (x.clamp(0.0, 1.0) * k).min(k - 1e-9);
        let i = t as usize;
        self.0[i] + (t - i as f64) * (self.0[i + 1] - self.0[i])
    }

    fn inverse(&self, q: f64) -> f64 {
        let c = &self.0;
        let j = c.partition_point(|&v| v < q).clamp(1, TABLE_CELLS);
        let (c0, c1) = (c[j - 1], c[j]);
        ((j - 1) as f64 + if c1 > c0 { (q - c0) / (c1 - c0) } else { 0.5 }) / TABLE_CELLS as f64
    }
}

impl ProductGaussian {
    /// The density at `x` (not normalised).
    pub fn density(&self, x: &[f64; 3]) -> f64 {
        self.factors
            .iter()
            .enumerate()
            .map(|(k, f)| (-(x[k] - f.mean) * (x[k] - f.mean) / (2.0 * f.sigma * f.sigma)).exp() + self.floor)
            .product()
    }

    /// The density sampled at the cell centres of `grid` (not normalised: the solver normalises).
    pub fn sample(&self, grid: &Grid) -> Vec<f64> {
        (0..grid.cells()).map(|c| self.density(&grid.cell_x(c))).collect()
    }
}

/// The exact solution of the transport from one product density to another with the same number of axes.
pub struct ExactSeparable {
    source: Vec<Cdf>,
    target: Vec<Cdf>,
}

impl ExactSeparable {
    /// The exact map and cost from `source` to `target` (normalised to unit mass).
    ///
    /// # Panics
    /// If the two have different numbers of axes.
    pub fn new(source: &ProductGaussian, target: &ProductGaussian) -> ExactSeparable {
        assert_eq!(source.factors.len(), target.factors.len(), "source and target axes");
        let cdfs = |p: &ProductGaussian| p.factors.iter().map(|&f| Cdf::new(f, p.floor)).collect();
        ExactSeparable { source: cdfs(source), target: cdfs(target) }
    }

    /// `W2^2`, the sum of the 1D quantile integrals (midpoint rule on 2e6 quantiles; relative error ~1e-8, from
    /// the piecewise-linear inverse of the tables in the tails).
    pub fn w2_squared(&self) -> f64 {
        let m = 2_000_000usize;
        self.source
            .iter()
            .zip(&self.target)
            .map(|(f, g)| {
                (0..m)
                    .map(|i| {
                        let t = (i as f64 + 0.5) / m as f64;
                        let d = f.inverse(t) - g.inverse(t);
                        d * d
                    })
                    .sum::<f64>()
                    / m as f64
            })
            .sum()
    }

    /// The optimal map at `x`: `F_{1,k}^{-1}(F_{0,k}(x_k))` along each axis.
    pub fn map(&self, x: &[f64; 3]) -> [f64; 3] {
        let mut u = *x;
        for (k, (f, g)) in self.source.iter().zip(&self.target).enumerate() {
            u[k] = g.inverse(f.eval(x[k]));
        }
        u
    }

    /// The exact nodal displacement `u - x` on `grid`, component-major like [`super::SqpResult::displacement`].
    pub fn displacement(&self, grid: &Grid) -> Vec<f64> {
        let nn = grid.nodes();
        let mut v = vec![0.0; grid.dofs()];
        for a in 0..nn {
            let x = grid.node_x(a);
            let u = self.map(&x);
            for k in 0..grid.d {
                v[k * nn + a] = u[k] - x[k];
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same Gaussian on both sides: the identity at zero cost. Two Gaussians far from the faces: the closed
    /// forms of the untruncated case, cost `(m1 - m0)^2 + (s1 - s0)^2` per axis and the affine map
    /// `m1 + (s1 / s0)(x - m0)`.
    #[test]
    fn matches_the_closed_forms() {
        let p = |m: f64, s: f64| ProductGaussian { factors: vec![Factor { mean: m, sigma: s }; 2], floor: 0.0 };
        let same = ExactSeparable::new(&p(0.4, 0.1), &p(0.4, 0.1));
        assert!(same.w2_squared() < 1e-20);
        let x = [0.3, 0.55, 0.0];
        let u = same.map(&x);
        assert!((u[0] - x[0]).abs() < 1e-9 && (u[1] - x[1]).abs() < 1e-9);
        // sigma 0.05 at 0.45 and 0.06 at 0.55: the faces are 9 sigma away, truncation below 1e-15
        let e = ExactSeparable::new(&p(0.45, 0.05), &p(0.55, 0.06));
        let closed = 2.0 * (0.1f64.powi(2) + 0.01f64.powi(2));
        assert!((e.w2_squared() - closed).abs() < 2e-8 * closed, "{} vs {closed}", e.w2_squared());
        // the map of two Gaussians is affine: m1 + (s1 / s0) (x - m0)
        let u = e.map(&[0.47, 0.4, 0.0]);
        assert!((u[0] - (0.55 + 1.2 * 0.02)).abs() < 1e-7 && (u[1] - (0.55 - 1.2 * 0.05)).abs() < 1e-7);
    }

    /// Why the benchmark pair needs its floor: truncated to the box, the pure pair's map has a boundary layer
    /// thinner than a cell. The source's tail at the face `x = 0` is 3.2 sigma out, the target's 5.3 sigma, so the
    /// first 1/1024 of the source covers the first 12% of the target, and the first node of a 256^2 grid has to
    /// move by 40 cells (the slope over the first 1e-6 is about 4500). With the floor the map stays near the identity
    /// there.
    #[test]
    fn the_pure_benchmark_pair_has_a_sub_cell_boundary_layer() {
        let pair = |floor: f64| {
            let f = |(m, s): (f64, f64)| ProductGaussian { factors: vec![Factor { mean: m, sigma: s }; 2], floor };
            ExactSeparable::new(&f((0.42, 0.13)), &f((0.58, 0.11)))
        };
        let h = 1.0 / 256.0;
        let pure = pair(0.0);
        assert!(pure.map(&[h, h, 0.0])[0] > 0.15 && pure.map(&[1.0 / 1024.0; 3])[0] > 0.12);
        let slope = (pure.map(&[1e-6; 3])[0] - pure.map(&[0.0; 3])[0]) / 1e-6;
        eprintln!("slope at the face {slope:.1}");
        assert!(slope > 3000.0, "slope at the face {slope}");
        let floored = pair(0.05);
        assert!((floored.map(&[h, h, 0.0])[0] - h).abs() < 0.1 * h);
    }
}
