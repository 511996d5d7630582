//! Smoothed-aggregation algebraic multigrid (Vaněk, Mandel and Brezina, "Algebraic multigrid by smoothed
//! aggregation for second and fourth order elliptic problems", Computing 56, 1996) for weighted graph Laplacians:
//! the preconditioner of conjugate gradients on the Newton system of Algorithm 1 (`semi_discrete`).
//!
//! The Newton matrix `L = -DG(psi)` is the weighted graph Laplacian of the cells' adjacency: symmetric, zero row
//! sums, non-positive off the diagonal, with the constants as its kernel. That is the case smoothed aggregation was
//! made for:
//! - aggregates: each vertex with all its neighbours still free starts an aggregate of itself and its neighbours,
//!   the vertices left join the aggregate they are most strongly tied to, and any still left group with their free
//!   neighbours (the three passes of the paper's Algorithm 5.1, run in index order, so the hierarchy does not
//!   depend on the thread count);
//! - the tentative prolongator is the aggregates' indicator (it carries the kernel, the constants, exactly), smoothed
//!   by one damped Jacobi step `P = (I - ω D^-1 L) P0` with `ω = 2/3` (`4 / (3 ρ)` for `ρ(D^-1 L) <= 2`, which
//!   holds for every Laplacian by Gershgorin);
//! - coarse matrices are the Galerkin products `P^T L P`, again Laplacians of a (coarser) connected graph; the
//!   coarsest is solved by dense Cholesky ([`super::DenseCholesky`]) with one unknown fixed.
//!
//! The V-cycle ([`Hierarchy`], two damped Jacobi sweeps before and after the coarse correction) is symmetric and positive
//! definite on `{cst}⊥`, so it preconditions CG on the consistent singular system. Every product runs row by row
//! in parallel and every reduction sums fixed blocks in order: the result does not depend on the thread count.

use super::dense::DenseCholesky;
use super::hierarchy::{CoarseSolve, Hierarchy, Smoother};
use crate::linalg::Csr;
use std::sync::Arc;

/// Coarsening stops at this many unknowns; the coarsest matrix is factorised densely.
const COARSEST: usize = 400;

/// Damping of the prolongator smoothing (`4 / (3 ρ)` with `ρ(D^-1 L) <= 2`).
const OMEGA: f64 = 2.0 / 3.0;

/// Damping of the Jacobi smoother: `ω ρ(D^-1 L) <= 1.6 < 2`, so it converges; on the unit square and cube it took
/// fewer CG iterations than `2/3` (measured: BENCHMARKS.md, 'Figures moved from the code').
const SMOOTHING: f64 = 0.8;

/// Jacobi sweeps before and after each coarse correction.
const SWEEPS: usize = 2;

/// The aggregate of every vertex of `a`'s graph (Vaněk–Mandel–Brezina's three passes) and the aggregate count.
fn aggregate(a: &Csr) -> (Vec<u32>, usize) {
    const FREE: u32 = u32::MAX;
    let n = a.nrows;
    let mut agg = vec![FREE; n];
    let mut count = 0u32;
    // Every neighbour counts as strongly tied (no strength threshold): thresholds gave fewer CG iterations but
    // denser coarse matrices and a slower solve (measured: BENCHMARKS.md, 'Figures moved from the code').
    let neighbours = |i: usize| (a.ptr[i]..a.ptr[i + 1]).filter(move |&k| a.cols[k] as usize != i);
    // Pass 1: a vertex whose neighbours are all free roots an aggregate of itself and them.
    for i in 0..n {
        if agg[i] != FREE || neighbours(i).any(|k| agg[a.cols[k] as usize] != FREE) {
            continue;
        }
        agg[i] = count;
        for k in neighbours(i) {
            agg[a.cols[k] as usize] = count;
        }
        count += 1;
    }
    // Pass 2: the vertices left join the aggregate of their strongest aggregated neighbour (from pass 1 only, so
    // the order of this pass does not matter).
    let first = agg.clone();
    for i in 0..n {
        if agg[i] != FREE {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for k in neighbours(i) {
            let g = first[a.cols[k] as usize];
            // Off-diagonal entries are non-positive: the strongest tie is the most negative.
            if g != FREE && best.is_none_or(|(w, _)| -a.vals[k] > w) {
                best = Some((-a.vals[k], g));
            }
        }
        if let Some((_, g)) = best {
            agg[i] = g;
        }
    }
    // Pass 3: any vertex still left (isolated from every pass-1 aggregate) groups with its free neighbours.
    for i in 0..n {
        if agg[i] != FREE {
            continue;
        }
        agg[i] = count;
        for k in neighbours(i) {
            let j = a.cols[k] as usize;
            if agg[j] == FREE {
                agg[j] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// The largest coarsest matrix factorised densely. Coarsening normally ends below [`COARSEST`]; a graph that
/// stops coarsening early (few edges per vertex) ends larger, and is then smoothed instead of solved.
const DENSE_MAX: usize = 2000;

impl Hierarchy {
    /// The smoothed-aggregation hierarchy of the Laplacian `a` (symmetric, zero row sums, connected graph), with
    /// `SWEEPS` damped Jacobi sweeps; its coarsest level is solved with the last unknown pinned at 0 and shifted
    /// to zero mean (or, without a factor, smoothed from zero `2 SWEEPS` times). The finest level shares `a` with
    /// the caller (the Newton solver's Laplacian: a copy would be the largest matrix held twice).
    pub fn smoothed_aggregation(a: Arc<Csr>) -> Hierarchy {
        let mut inner = Vec::new();
        let mut a = a;
        while a.nrows > COARSEST {
            let (agg, nc) = aggregate(&a);
            if nc * 10 >= a.nrows * 9 {
                break; // hardly any coarsening left (a graph with few edges): factorise densely from here
            }
            let inv_diag: Vec<f64> = a.diagonal().iter().map(|&d| if d > 0.0 { 1.0 / d } else { 0.0 }).collect();
            // P = (I - ω D^-1 A) P0, row by row: row i of A P0 sums a_ij into column agg(j).
            let p = Csr::from_rows(a.nrows, nc, |i, acc| {
                acc.add(agg[i], 1.0);
                let scale = -OMEGA * inv_diag[i];
                for k in a.ptr[i]..a.ptr[i + 1] {
                    acc.add(agg[a.cols[k] as usize], scale * a.vals[k]);
                }
            });
            let r = p.transpose();
            let coarse = a.galerkin(&r, &p);
            inner.push((a, p, r));
            a = Arc::new(coarse);
        }
        let a = Arc::try_unwrap(a).unwrap_or_else(|shared| (*shared).clone());
        let solve = pinned_cholesky(&a).map_or(CoarseSolve::Smooth(2 * SWEEPS), CoarseSolve::Pinned);
        Hierarchy::from_levels(inner, a, solve, Smoother::Jacobi { omega: SMOOTHING, sweeps: SWEEPS }, true)
    }
}

/// The Cholesky factor of the Laplacian `a` without its last row and column (the last unknown pinned at 0), when
/// `a` has between 2 and [`DENSE_MAX`] rows and the factorisation succeeds.
fn pinned_cholesky(a: &Csr) -> Option<DenseCholesky> {
    let n = a.nrows;
    if n <= 1 || n > DENSE_MAX {
        return None;
    }
    let m = n - 1;
    let mut dense = vec![0.0; m * m];
    for i in 0..m {
        for k in a.ptr[i]..a.ptr[i + 1] {
            let j = a.cols[k] as usize;
            if j < m {
                dense[i * m + j] = a.vals[k];
            }
        }
    }
    DenseCholesky::new(dense, m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::cg::{pcg as cg, CgOptions};
    use crate::linalg::reduce::dot;
    use crate::linalg::LinalgError;

    fn pcg(a: &Csr, amg: &Hierarchy, b: &[f64], tol: f64, max: usize) -> Result<(Vec<f64>, usize), LinalgError> {
        let mut x = vec![0.0; b.len()];
        let opts = CgOptions::new(tol, max);
        let its = cg(a, &mut &*amg, b, &mut x, &opts).converged(&opts)?;
        Ok((x, its))
    }

    /// The Laplacian of a graph given by weighted edges.
    fn laplacian(n: usize, edges: &[(usize, usize, f64)]) -> Csr {
        let mut rows: Vec<Vec<(u32, f64)>> = (0..n).map(|i| vec![(i as u32, 0.0)]).collect();
        for &(i, j, w) in edges {
            rows[i][0].1 += w;
            rows[j][0].1 += w;
            rows[i].push((j as u32, -w));
            rows[j].push((i as u32, -w));
        }
        let mut csr = Csr { nrows: n, ncols: n, ptr: vec![0], cols: Vec::new(), vals: Vec::new() };
        for mut row in rows {
            row.sort_by_key(|e| e.0);
            for (c, v) in row {
                csr.cols.push(c);
                csr.vals.push(v);
            }
            csr.ptr.push(csr.cols.len());
        }
        csr
    }

    /// A `k x k` grid with weights varying by a factor of 10 (a deterministic pattern), diagonals included in every
    /// other cell (a triangulated grid, like a planar Laguerre adjacency).
    fn grid(k: usize) -> Csr {
        let id = |x: usize, y: usize| x + k * y;
        let mut edges = Vec::new();
        for y in 0..k {
            for x in 0..k {
                let w = 1.0 + 9.0 * (((x * 7 + y * 13) % 10) as f64 / 9.0);
                if x + 1 < k {
                    edges.push((id(x, y), id(x + 1, y), w));
                }
                if y + 1 < k {
                    edges.push((id(x, y), id(x, y + 1), 11.0 - w));
                }
                if x + 1 < k && y + 1 < k && (x + y) % 2 == 0 {
                    edges.push((id(x, y), id(x + 1, y + 1), 0.5 * w));
                }
            }
        }
        laplacian(k * k, &edges)
    }

    fn zero_mean_rhs(n: usize) -> Vec<f64> {
        let mut b: Vec<f64> = (0..n).map(|i| ((i * 2654435761) % 1000) as f64 / 1000.0 - 0.5).collect();
        let mean = b.iter().sum::<f64>() / n as f64;
        b.iter_mut().for_each(|x| *x -= mean);
        b
    }

    fn residual(a: &Csr, x: &[f64], b: &[f64]) -> f64 {
        let mut ax = vec![0.0; a.nrows];
        a.apply(x, &mut ax);
        ax.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt() / dot(b, b).sqrt()
    }

    #[test]
    fn multigrid_cg_solves_a_grid_laplacian_in_few_iterations() {
        // Jacobi CG needs several hundred iterations here; a working V-cycle keeps the count flat in the size.
        let mut counts = Vec::new();
        for k in [40, 160] {
            let a = grid(k);
            let b = zero_mean_rhs(a.nrows);
            let amg = Hierarchy::smoothed_aggregation(Arc::new(grid(k)));
            assert!(amg.depth() > (k / 80).max(1), "{k}: {} levels", amg.depth());
            let (x, its) = pcg(&a, &amg, &b, 1e-10, 200).unwrap();
            assert!(residual(&a, &x, &b) <= 1e-10);
            println!("{k} x {k} grid: {} levels, {its} iterations", amg.depth());
            counts.push(its);
        }
        assert!(counts.iter().all(|&c| c <= 30), "iterations {counts:?}");
        assert!(counts[1] <= counts[0] + 8, "iterations grow with the size: {counts:?}");
    }

    #[test]
    fn multigrid_cg_does_not_depend_on_the_thread_count() {
        let a = grid(120);
        let b = zero_mean_rhs(a.nrows);
        let solve = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let amg = Hierarchy::smoothed_aggregation(Arc::new(grid(120)));
                pcg(&a, &amg, &b, 1e-8, 200).unwrap()
            })
        };
        let (x1, i1) = solve(1);
        let (x3, i3) = solve(3);
        assert_eq!(i1, i3);
        assert!(x1.iter().zip(&x3).all(|(p, q)| p.to_bits() == q.to_bits()));
    }

    /// A hierarchy kept without its finest matrix: attached again, the same V-cycle to the bit; attached to a
    /// nearby matrix (weights 5% off), still a preconditioner CG converges with in few more iterations; refused for
    /// a matrix of another size.
    #[test]
    fn a_detached_finest_matrix_is_attached_again_or_replaced() {
        let a = Arc::new(grid(60));
        let b = zero_mean_rhs(a.nrows);
        let mut amg = Hierarchy::smoothed_aggregation(Arc::clone(&a));
        let (mut before, mut after) = (vec![0.0; a.nrows], vec![0.0; a.nrows]);
        amg.vcycle(&b, &mut before);
        let (_, its) = pcg(&a, &amg, &b, 1e-10, 200).unwrap();
        amg.detach_finest();
        assert_eq!(amg.operator().nrows, 0);
        assert!(!amg.attach_finest(Arc::new(grid(59))));
        assert!(amg.attach_finest(Arc::clone(&a)));
        amg.vcycle(&b, &mut after);
        assert!(before.iter().zip(&after).all(|(p, q)| p.to_bits() == q.to_bits()));
        let mut near = grid(60);
        near.vals.iter_mut().enumerate().for_each(|(k, v)| *v *= 1.0 + 0.05 * ((k % 7) as f64 / 6.0));
        let near = Arc::new(laplacian_of(&near));
        amg.detach_finest();
        assert!(amg.attach_finest(Arc::clone(&near)));
        let (x, its_near) = pcg(&near, &amg, &b, 1e-10, 200).unwrap();
        assert!(residual(&near, &x, &b) <= 1e-10);
        assert!(its_near <= its + 10, "{its_near} iterations against {its}");
    }

    /// The Laplacian with `a`'s off-diagonal entries, symmetrised (the mean of `a_ij` and `a_ji`).
    fn laplacian_of(a: &Csr) -> Csr {
        let mut edges = Vec::new();
        for i in 0..a.nrows {
            for k in a.ptr[i]..a.ptr[i + 1] {
                let j = a.cols[k] as usize;
                if j > i {
                    let back = (a.ptr[j]..a.ptr[j + 1]).find(|&q| a.cols[q] as usize == i).expect("symmetric pattern");
                    edges.push((i, j, -(a.vals[k] + a.vals[back]) / 2.0));
                }
            }
        }
        laplacian(a.nrows, &edges)
    }

    #[test]
    fn small_and_thin_graphs_are_solved() {
        // Two vertices (coarsest at once), a long path (aggregates of three, many levels), a star (one aggregate).
        let two = laplacian(2, &[(0, 1, 2.0)]);
        let path = laplacian(5000, &(0..4999).map(|i| (i, i + 1, 1.0 + (i % 3) as f64)).collect::<Vec<_>>());
        let star = laplacian(3000, &(1..3000).map(|i| (0, i, 1.0)).collect::<Vec<_>>());
        for (name, a) in [("two", two), ("path", path), ("star", star)] {
            let b = zero_mean_rhs(a.nrows);
            let amg = Hierarchy::smoothed_aggregation(Arc::new(a.clone()));
            let (x, _) = pcg(&a, &amg, &b, 1e-10, 5000).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(residual(&a, &x, &b) <= 1e-10, "{name}");
        }
    }

    #[test]
    fn aggregation_covers_every_vertex_once() {
        let a = grid(50);
        let (agg, count) = aggregate(&a);
        assert!(agg.iter().all(|&g| (g as usize) < count));
        let mut size = vec![0usize; count];
        agg.iter().for_each(|&g| size[g as usize] += 1);
        assert!(size.iter().all(|&s| s >= 1));
        // Pass 1 roots hold a vertex and its neighbours: far fewer aggregates than vertices.
        assert!(count * 4 < a.nrows, "{count} aggregates for {} vertices", a.nrows);
    }
}
