//! Geometric multigrid with Galerkin coarse operators (`A_c = P^T A P` for the prolongations of a grid
//! hierarchy), symmetric Gauss–Seidel smoothing and a dense LU solve on the coarsest grid: the "standard multigrid"
//! of Haber, Rehman and Tannenbaum ("An efficient numerical method for the solution of the L2 optimal mass
//! transfer problem", SIAM J. Sci. Comput. 32, 2010, Section 4), which `sqp` uses to approximate `H_ag^{-1}`
//! (nodal, vector valued) and the Schur-complement solve (cell centred). The grid supplies the prolongations; this
//! module knows nothing of grids.
//!
//! One V-cycle is a fixed linear map of its right-hand side (symmetric when the operator is), so it can serve as a
//! preconditioner inside plain GMRES. Gauss–Seidel is sequential, so the result is independent of the thread count.

use super::dense::DenseLu;
use super::hierarchy::{CoarseSolve, Hierarchy, Smoother};
use crate::linalg::Csr;

/// Largest coarsest-level size factored densely.
const DENSE_MAX: usize = 1200;

/// Gauss–Seidel sweeps (alternating forward and backward) on a coarsest level too large to factor.
const COARSE_SWEEPS: usize = 80;

impl Hierarchy {
    /// The geometric hierarchy of the fine operator `a`, with `sweeps` Gauss–Seidel sweeps before and after each
    /// coarse correction: `coarsen()` gives the prolongation from the next coarser grid to the current one and
    /// moves to that grid, or `None` when the grid cannot be coarsened. It is not called once the operator is
    /// small enough to factor densely. Rows with a zero diagonal (fixed dofs, after coarsening) get a unit
    /// diagonal.
    pub fn geometric(a: Csr, mut coarsen: impl FnMut() -> Option<Csr>, sweeps: usize) -> Hierarchy {
        let mut inner = Vec::new();
        let mut a = fix_diagonal(a);
        loop {
            let small = a.nrows <= DENSE_MAX / 4;
            let Some(p) = (!small).then(&mut coarsen).flatten() else {
                break;
            };
            let pt = p.transpose();
            let ac = fix_diagonal(a.galerkin(&pt, &p));
            inner.push((std::sync::Arc::new(a), p, pt));
            a = ac;
        }
        let lu = if a.nrows <= DENSE_MAX { DenseLu::new(a.to_dense(), a.nrows) } else { None };
        let solve = lu.map_or(CoarseSolve::Smooth(COARSE_SWEEPS), CoarseSolve::Lu);
        Hierarchy::from_levels(inner, a, solve, Smoother::GaussSeidel { sweeps }, false)
    }
}

/// `a` with a unit diagonal entry on every row whose diagonal is zero.
fn fix_diagonal(mut a: Csr) -> Csr {
    let diag = a.diagonal();
    if diag.iter().all(|&d| d != 0.0) {
        return a;
    }
    let mut t = Vec::with_capacity(a.vals.len() + 16);
    for i in 0..a.nrows {
        for k in a.ptr[i]..a.ptr[i + 1] {
            t.push((i, a.cols[k] as usize, a.vals[k]));
        }
        if diag[i] == 0.0 {
            t.push((i, i, 1.0));
        }
    }
    a = Csr::from_triplets(a.nrows, a.ncols, t);
    a
}
