//! The exact solve of the Poisson problem of [`super::poisson`] when it is separable: every cell of the box is
//! active and every boundary face carries the Neumann condition (Solver A and the fixed-support projections on
//! the whole box, the Gaussian cases).
//!
//! The cell-centred Neumann Laplacian along one axis of `n` cells of width `h` has the DCT-II vectors
//! `cos(pi k (i + 1/2) / n)` as eigenvectors, with eigenvalues `(2 - 2 cos(pi k / n)) / h^2`; on the box the
//! operator is the sum over the axes, so a DCT-II along every axis diagonalises it. A solve is one forward and
//! one inverse transform (rustdct, `O(N log N)`) and a division; the constant mode (eigenvalue 0) is set to zero,
//! which is the zero-mean solution the multigrid-preconditioned CG returns for this singular operator.
//!
//! Every line along an axis is transformed on its own, so the result is the same for any thread count.

use super::grid::{par_fill, PAR_MIN};
use rayon::prelude::*;
use rustdct::{DctPlanner, TransformType2And3};
use std::sync::Arc;

/// Lines (and rows) moved together by the transposes of [`SpectralNeumann::along`].
const TILE: usize = 16;

/// The separable Neumann Poisson operator of a full box, ready for many right-hand sides.
#[derive(Clone)]
pub(crate) struct SpectralNeumann {
    shape: Vec<usize>,
    strides: Vec<usize>,
    plans: Vec<Arc<dyn TransformType2And3<f64>>>,
    /// `1 / lambda` per cell index in the transformed layout (0 for the constant mode), times the inverse
    /// transform's normalisation `prod_a 2 / n_a`.
    inverse_eigenvalues: Vec<f64>,
}

impl std::fmt::Debug for SpectralNeumann {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectralNeumann").field("shape", &self.shape).finish()
    }
}

impl SpectralNeumann {
    /// The operator `sum_a` (cell-centred second difference along `a`) / `spacing[a]^2` with Neumann faces all
    /// round, on the box of the given shape and strides.
    pub(crate) fn new(shape: &[usize], strides: &[usize], spacing: &[f64]) -> SpectralNeumann {
        let mut planner = DctPlanner::new();
        let plans = shape.iter().map(|&n| planner.plan_dct2(n)).collect();
        let d = shape.len();
        let n: usize = shape.iter().product();
        let axis_eigen: Vec<Vec<f64>> = (0..d)
            .map(|a| {
                (0..shape[a])
                    .map(|k| {
                        let s = (std::f64::consts::PI * k as f64 / (2.0 * shape[a] as f64)).sin();
                        4.0 * s * s / (spacing[a] * spacing[a])
                    })
                    .collect()
            })
            .collect();
        let scale: f64 = shape.iter().map(|&m| 2.0 / m as f64).product();
        let inverse_eigenvalues = (0..n)
            .map(|c| {
                let lambda: f64 = (0..d).map(|a| axis_eigen[a][(c / strides[a]) % shape[a]]).sum();
                if lambda > 0.0 {
                    scale / lambda
                } else {
                    0.0
                }
            })
            .collect();
        SpectralNeumann { shape: shape.to_vec(), strides: strides.to_vec(), plans, inverse_eigenvalues }
    }

    /// `x = A^+ b`: the zero-mean solution of `A x = b - mean(b)`.
    pub(crate) fn solve(&self, b: &[f64], x: &mut [f64]) {
        x.copy_from_slice(b);
        let mut lines = vec![0.0; x.len()];
        for a in 0..self.shape.len() {
            self.along(a, x, &mut lines, |plan, line, scratch| plan.process_dct2_with_scratch(line, scratch));
        }
        par_fill(x, |c, v| *v *= self.inverse_eigenvalues[c]);
        for a in 0..self.shape.len() {
            self.along(a, x, &mut lines, |plan, line, scratch| plan.process_dct3_with_scratch(line, scratch));
        }
    }

    /// Applies `op` to every line of `x` along axis `a`, through `lines` (the lines laid end to end).
    fn along<F>(&self, a: usize, x: &mut [f64], lines: &mut [f64], op: F)
    where
        F: Fn(&dyn TransformType2And3<f64>, &mut [f64], &mut [f64]) + Sync,
    {
        let (n, s) = (self.shape[a], self.strides[a]);
        let plan = &*self.plans[a];
        let par = x.len() >= PAR_MIN;
        // The scratch is the transform's working memory only: its contents never reach the result.
        let scratch = || vec![0.0; plan.get_scratch_len()];
        let each = |data: &mut [f64]| {
            if par {
                data.par_chunks_mut(n).for_each_init(scratch, |sc, line| op(plan, line, sc));
            } else {
                let mut sc = scratch();
                data.chunks_mut(n).for_each(|line| op(plan, line, &mut sc));
            }
        };
        if s == 1 {
            each(x); // the lines are contiguous already
            return;
        }
        // A block of `n s` cells (`i s + r`, i < n, r < s) holds `s` lines: transposed to `r n + i` and back, in
        // tiles, so that both sides are read and written in runs of whole cache lines and the time axis (one
        // block of the whole grid) is moved in parallel too. Only data moves: the result is the same bits.
        let block = n * s;
        let tile_lines = TILE.min(s);
        let gather = |q: usize, t: usize, tile: &mut [f64]| {
            let xb = &x[q * block..(q + 1) * block];
            let r0 = t * tile_lines;
            let w = tile.len() / n;
            for i in 0..n {
                let row = &xb[i * s + r0..i * s + r0 + w];
                for (rr, &v) in row.iter().enumerate() {
                    tile[rr * n + i] = v;
                }
            }
        };
        let scatter = |lb: &[f64], i0: usize, rows: &mut [f64]| {
            let m = rows.len() / s;
            for r in 0..s {
                let from = &lb[r * n + i0..r * n + i0 + m];
                for (ii, &v) in from.iter().enumerate() {
                    rows[ii * s + r] = v;
                }
            }
        };
        if par {
            lines.par_chunks_mut(block).enumerate().for_each(|(q, lb)| {
                lb.par_chunks_mut(tile_lines * n).enumerate().for_each(|(t, tile)| gather(q, t, tile))
            });
        } else {
            lines
                .chunks_mut(block)
                .enumerate()
                .for_each(|(q, lb)| lb.chunks_mut(tile_lines * n).enumerate().for_each(|(t, tile)| gather(q, t, tile)));
        }
        each(lines);
        let lines = &*lines;
        if par {
            x.par_chunks_mut(block).enumerate().for_each(|(q, xb)| {
                let lb = &lines[q * block..(q + 1) * block];
                xb.par_chunks_mut(TILE * s).enumerate().for_each(|(k, rows)| scatter(lb, k * TILE, rows))
            });
        } else {
            x.chunks_mut(block).enumerate().for_each(|(q, xb)| {
                let lb = &lines[q * block..(q + 1) * block];
                xb.chunks_mut(TILE * s).enumerate().for_each(|(k, rows)| scatter(lb, k * TILE, rows))
            });
        }
    }
}
