//! Geometric multigrid with Galerkin coarse operators (`A_c = P^T A P`), symmetric Gauss–Seidel smoothing and a
//! dense LU solve on the coarsest grid: the "standard multigrid" the paper (Section 4) uses to approximate
//! `H_ag^{-1}` (nodal, vector valued) and the Schur-complement solve (cell centred).
//!
//! One V-cycle is a fixed linear map of its right-hand side (symmetric when the operator is), so it can serve as a
//! preconditioner inside plain GMRES. Gauss–Seidel is sequential, so the result is independent of the thread count.

use super::grid::Grid;
use super::sparse::Csr;

/// Which grid function a hierarchy acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Centring {
    /// `d` displacement components at the nodes (slip-boundary dofs fixed).
    Nodal,
    /// One value per cell centre.
    Cell,
}

struct Level {
    a: Csr,
    diag: Vec<f64>,
    /// Prolongation from the next coarser level to this one.
    p: Option<Csr>,
    pt: Option<Csr>,
}

/// A multigrid hierarchy for one operator.
pub struct Multigrid {
    levels: Vec<Level>,
    /// LU factors of the coarsest operator, row-major, with the row permutation.
    lu: Option<(Vec<f64>, Vec<usize>, usize)>,
    /// Smoothing sweeps before and after the coarse correction.
    pub sweeps: usize,
}

/// Largest coarsest-level size factored densely.
const DENSE_MAX: usize = 1200;

impl Multigrid {
    /// Build the hierarchy for the fine operator `a` on `grid`. Rows with a zero diagonal (fixed dofs, after
    /// coarsening) get a unit diagonal.
    pub fn new(grid: &Grid, a: Csr, centring: Centring, sweeps: usize) -> Multigrid {
        let mut levels = Vec::new();
        let mut g = grid.clone();
        let mut a = fix_diagonal(a);
        loop {
            let small = a.nrows <= DENSE_MAX / 4;
            if !g.can_coarsen() || small {
                let diag = a.diagonal();
                levels.push(Level { a, diag, p: None, pt: None });
                break;
            }
            let p = match centring {
                Centring::Nodal => g.node_prolongation(),
                Centring::Cell => g.cell_prolongation(),
            };
            let ac = fix_diagonal(a.galerkin(&p));
            let diag = a.diagonal();
            let pt = p.transpose();
            levels.push(Level { a, diag, p: Some(p), pt: Some(pt) });
            a = ac;
            g = g.coarsen();
        }
        let last = levels.last().expect("at least one level");
        let lu = if last.a.nrows <= DENSE_MAX { lu_factor(last.a.to_dense(), last.a.nrows) } else { None };
        // `p` of level l maps level l+1 to level l; shift so that level l stores its own prolongation from l+1.
        Multigrid { levels, lu, sweeps }
    }

    /// The finest operator (the one given, with a unit diagonal on rows that had none).
    pub fn operator(&self) -> &Csr {
        &self.levels[0].a
    }

    /// Number of levels.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Apply one V-cycle to `b` (initial guess zero), writing the approximation of `A^{-1} b` to `x`.
    pub fn vcycle(&self, b: &[f64], x: &mut [f64]) {
        self.cycle(0, b, x);
    }

    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64]) {
        let lev = &self.levels[l];
        x.iter_mut().for_each(|v| *v = 0.0);
        if l + 1 == self.levels.len() {
            if let Some((lu, perm, n)) = &self.lu {
                lu_solve(lu, perm, *n, b, x);
            } else {
                for _ in 0..40 {
                    gs_sweep(&lev.a, &lev.diag, b, x, true);
                    gs_sweep(&lev.a, &lev.diag, b, x, false);
                }
            }
            return;
        }
        for _ in 0..self.sweeps {
            gs_sweep(&lev.a, &lev.diag, b, x, true);
        }
        let mut r = vec![0.0; b.len()];
        lev.a.matvec(x, &mut r);
        for (ri, bi) in r.iter_mut().zip(b) {
            *ri = bi - *ri;
        }
        let (p, pt) = (lev.p.as_ref().expect("inner level"), lev.pt.as_ref().expect("inner level"));
        let mut rc = vec![0.0; p.ncols];
        pt.matvec(&r, &mut rc);
        let mut ec = vec![0.0; p.ncols];
        self.cycle(l + 1, &rc, &mut ec);
        let mut e = vec![0.0; b.len()];
        p.matvec(&ec, &mut e);
        for (xi, ei) in x.iter_mut().zip(&e) {
            *xi += ei;
        }
        for _ in 0..self.sweeps {
            gs_sweep(&lev.a, &lev.diag, b, x, false);
        }
    }
}

fn fix_diagonal(mut a: Csr) -> Csr {
    let diag = a.diagonal();
    if diag.iter().all(|&d| d != 0.0) {
        return a;
    }
    let mut t = Vec::with_capacity(a.vals.len() + 16);
    for i in 0..a.nrows {
        for k in a.ptr[i]..a.ptr[i + 1] {
            t.push((i, a.cols[k], a.vals[k]));
        }
        if diag[i] == 0.0 {
            t.push((i, i, 1.0));
        }
    }
    a = Csr::from_triplets(a.nrows, a.ncols, t);
    a
}

fn gs_sweep(a: &Csr, diag: &[f64], b: &[f64], x: &mut [f64], forward: bool) {
    let n = a.nrows;
    let mut step = |i: usize| {
        let mut s = b[i];
        for k in a.ptr[i]..a.ptr[i + 1] {
            let j = a.cols[k];
            if j != i {
                s -= a.vals[k] * x[j];
            }
        }
        x[i] = s / diag[i];
    };
    if forward {
        (0..n).for_each(&mut step);
    } else {
        (0..n).rev().for_each(&mut step);
    }
}

/// Dense LU with partial pivoting; `None` if singular.
pub(crate) fn lu_factor(mut a: Vec<f64>, n: usize) -> Option<(Vec<f64>, Vec<usize>, usize)> {
    let mut perm: Vec<usize> = (0..n).collect();
    for k in 0..n {
        let (mut piv, mut best) = (k, a[perm[k] * n + k].abs());
        for i in k + 1..n {
            let v = a[perm[i] * n + k].abs();
            if v > best {
                best = v;
                piv = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return None;
        }
        perm.swap(k, piv);
        let pk = perm[k];
        let akk = a[pk * n + k];
        for &pi in perm.iter().skip(k + 1) {
            let f = a[pi * n + k] / akk;
            if f != 0.0 {
                a[pi * n + k] = f;
                for j in k + 1..n {
                    a[pi * n + j] -= f * a[pk * n + j];
                }
            } else {
                a[pi * n + k] = 0.0;
            }
        }
    }
    Some((a, perm, n))
}

/// Solve with factors from [`lu_factor`].
pub(crate) fn lu_solve(lu: &[f64], perm: &[usize], n: usize, b: &[f64], x: &mut [f64]) {
    let mut y = vec![0.0; n];
    for i in 0..n {
        let pi = perm[i];
        let mut s = b[pi];
        for j in 0..i {
            s -= lu[pi * n + j] * y[j];
        }
        y[i] = s;
    }
    for i in (0..n).rev() {
        let pi = perm[i];
        let mut s = y[i];
        for j in i + 1..n {
            s -= lu[pi * n + j] * x[j];
        }
        x[i] = s / lu[pi * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vcycle_contracts_the_cell_laplacian_error_uniformly() {
        // Fixed-point iteration x <- x + V(b - A x) on the Dirichlet cell Laplacian: the contraction factor must
        // stay well below 1 and not degrade under refinement (the multigrid property).
        let mut factors = Vec::new();
        for n in [32usize, 64, 128] {
            let grid = Grid::new(&[n, n]);
            let a = grid.cell_laplacian();
            let mg = Multigrid::new(&grid, a.clone(), Centring::Cell, 2);
            let b: Vec<f64> = (0..grid.cells()).map(|c| ((c * 7919) % 13) as f64 - 6.0).collect();
            let mut x = vec![0.0; b.len()];
            let mut r = b.clone();
            let mut norms = Vec::new();
            for _ in 0..8 {
                let mut e = vec![0.0; b.len()];
                mg.vcycle(&r, &mut e);
                x.iter_mut().zip(&e).for_each(|(xi, ei)| *xi += ei);
                a.matvec(&x, &mut r);
                r.iter_mut().zip(&b).for_each(|(ri, bi)| *ri = bi - *ri);
                norms.push(r.iter().map(|v| v * v).sum::<f64>().sqrt());
            }
            factors.push((norms[7] / norms[3]).powf(0.25));
        }
        for f in &factors {
            assert!(*f < 0.35, "V-cycle contraction {factors:?}");
        }
    }

    #[test]
    fn lu_solves_a_small_system() {
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let (lu, p, n) = lu_factor(a.clone(), 3).unwrap();
        let b = [3.0, 2.0, 4.0];
        let mut x = [0.0; 3];
        lu_solve(&lu, &p, n, &b, &mut x);
        for i in 0..3 {
            let s: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!((s - b[i]).abs() < 1e-12);
        }
    }
}
