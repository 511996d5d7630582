//! Dirichlet problems for weighted graph Laplacians: `L[I,I] x_I = -L[I,B] x_B`, the linear step shared by the
//! linear spherical map, CEM, SEM (on surfaces) and VSEM (on tet meshes).
//!
//! The Laplacian is given by one weight `c_e` per undirected edge (`L_ij = -c_ij`, `L_ii = sum_j c_ij`, the sign
//! convention of the paper's (2.5a) with `w_ij = -c_ij`). The sparsity pattern of `L[I,I]` is built once per
//! free set and kept, with its symbolic Cholesky factorization, across calls; each call only refills values.
//! faer's sparse Cholesky (LLT) is used when the matrix is numerically positive definite (always, in exact
//! arithmetic, for a connected graph whose stiffness-type weights come from non-degenerate simplices), faer's
//! sparse LU otherwise. Both run with `Par::Seq`, so the solution does not depend on the rayon thread count.
//! Large systems (see [`REUSE_THRESHOLD`]) reuse the last Cholesky factor as the preconditioner of a CG solve.

/// Systems up to this size fall back from Cholesky to a dense LU (see `factor_and_solve`).
const DENSE_LU_LIMIT: usize = 2000;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};

const NONE: usize = usize::MAX;

/// Systems with at least this many free vertices keep their last Cholesky factor and solve the next system
/// (same pattern, new weights: the next VSEM iteration) by conjugate gradients preconditioned with it, warm
/// started from the current iterate, refactoring only when that does not converge in [`PCG_MAX_ITERATIONS`].
/// Off by default (`usize::MAX`): measured on maxplanck_92k with reuse forced, the first step after the harmonic
/// start needs more than 60 iterations (the weights change too much) and later steps 24-35 per column, which
/// costs more than refactoring. Kept as an option ([`crate::volume::BallOptions::factor_reuse_threshold`]).
pub(crate) const REUSE_THRESHOLD: usize = usize::MAX;
/// Iteration cap of the preconditioned CG before refactoring.
pub(crate) const PCG_MAX_ITERATIONS: usize = 60;
/// Relative residual at which the preconditioned CG stops.
pub(crate) const PCG_TOLERANCE: f64 = 1e-12;

/// Which factorization solved a system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Factorization {
    /// Sparse Cholesky `L L^T` (the matrix was numerically SPD).
    Cholesky,
    /// Sparse LU with partial pivoting (Cholesky met a non-positive pivot).
    Lu,
    /// Conjugate gradients preconditioned with an earlier Cholesky factor of the same pattern (large systems).
    PreconditionedCg,
}

/// Why a Dirichlet solve failed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SolveFailure {
    /// Both Cholesky and LU failed (singular matrix).
    Singular,
    /// A weight or the solution is not finite.
    NonFinite,
}

/// The pattern of `L[I,I]` for a fixed graph and free set, with cached symbolic factorizations.
pub(crate) struct DirichletSystem {
    free_of: Vec<usize>,
    free: Vec<u32>,
    edges: Vec<[u32; 2]>,
    pattern: SymbolicSparseColMat<usize>,
    diag_slot: Vec<usize>,
    edge_slot: Vec<[usize; 2]>,
    llt: Option<SymbolicCholesky<usize>>,
    lu: Option<SymbolicLu<usize>>,
    cached_factor: Option<Vec<f64>>,
    reuse_threshold: usize,
}

impl DirichletSystem {
    /// Pattern for `edges` (undirected, each once) on `n` vertices with the vertices flagged in `fixed` held.
    pub(crate) fn new(n: usize, edges: &[[u32; 2]], fixed: &[bool]) -> DirichletSystem {
        let mut free_of = vec![NONE; n];
        let mut free = Vec::new();
        for v in 0..n {
            if !fixed[v] {
                free_of[v] = free.len();
                free.push(v as u32);
            }
        }
        let nf = free.len();
        // (col, row, slot tag): tag < nf is a diagonal, otherwise 2 * edge + direction.
        let mut entries: Vec<(usize, usize, usize)> = Vec::with_capacity(nf + 2 * edges.len());
        for i in 0..nf {
            entries.push((i, i, i));
        }
        for (e, &[a, b]) in edges.iter().enumerate() {
            let (fa, fb) = (free_of[a as usize], free_of[b as usize]);
            if fa != NONE && fb != NONE {
                entries.push((fa, fb, nf + 2 * e));
                entries.push((fb, fa, nf + 2 * e + 1));
            }
        }
        entries.sort_unstable();
        let mut col_ptr = vec![0usize; nf + 1];
        let mut row_idx = Vec::with_capacity(entries.len());
        let mut diag_slot = vec![NONE; nf];
        let mut edge_slot = vec![[NONE; 2]; edges.len()];
        for (k, &(c, r, tag)) in entries.iter().enumerate() {
            col_ptr[c + 1] += 1;
            row_idx.push(r);
            if tag < nf {
                diag_slot[tag] = k;
            } else {
                edge_slot[(tag - nf) / 2][(tag - nf) % 2] = k;
            }
        }
        for c in 0..nf {
            col_ptr[c + 1] += col_ptr[c];
        }
        let pattern = SymbolicSparseColMat::new_checked(nf, nf, col_ptr, None, row_idx);
        DirichletSystem {
            free_of,
            free,
            edges: edges.to_vec(),
            pattern,
            diag_slot,
            edge_slot,
            llt: None,
            lu: None,
            cached_factor: None,
            reuse_threshold: REUSE_THRESHOLD,
        }
    }

    /// Sets the free-vertex count from which factors are reused as CG preconditioners.
    pub(crate) fn with_reuse_threshold(mut self, t: usize) -> DirichletSystem {
        self.reuse_threshold = t;
        self
    }

    /// Number of free vertices.
    pub(crate) fn n_free(&self) -> usize {
        self.free.len()
    }

    /// Solves `L[I,I] x_I = -L[I,B] x_B` for the `D` coordinate columns of `x` with edge weights `c`, writing the
    /// free rows of `x`.
    pub(crate) fn solve<const D: usize>(
        &mut self,
        c: &[f64],
        x: &mut [[f64; D]],
    ) -> Result<Factorization, SolveFailure> {
        let nf = self.free.len();
        if nf == 0 {
            return Ok(Factorization::Cholesky);
        }
        if c.iter().any(|w| !w.is_finite()) {
            return Err(SolveFailure::NonFinite);
        }
        let mut values = vec![0.0; self.pattern.compute_nnz()];
        let mut rhs = Mat::<f64>::zeros(nf, D);
        for (e, &[a, b]) in self.edges.iter().enumerate() {
            let w = c[e];
            let (fa, fb) = (self.free_of[a as usize], self.free_of[b as usize]);
            if fa != NONE {
                values[self.diag_slot[fa]] += w;
            }
            if fb != NONE {
                values[self.diag_slot[fb]] += w;
            }
            match (fa != NONE, fb != NONE) {
                (true, true) => {
                    values[self.edge_slot[e][0]] = -w;
                    values[self.edge_slot[e][1]] = -w;
                }
                (true, false) => {
                    for d in 0..D {
                        rhs[(fa, d)] += w * x[b as usize][d];
                    }
                }
                (false, true) => {
                    for d in 0..D {
                        rhs[(fb, d)] += w * x[a as usize][d];
                    }
                }
                (false, false) => {}
            }
        }
        let kind = match self.pcg(&values, &rhs, x) {
            Some(sol) => {
                rhs = sol;
                Factorization::PreconditionedCg
            }
            None => self.factor_and_solve(&values, &mut rhs)?,
        };
        for (i, &v) in self.free.iter().enumerate() {
            for d in 0..D {
                let y = rhs[(i, d)];
                if !y.is_finite() {
                    return Err(SolveFailure::NonFinite);
                }
                x[v as usize][d] = y;
            }
        }
        Ok(kind)
    }

    /// `A y` for the free block.
    fn apply(&self, values: &[f64], y: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        let (cp, ri) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for j in 0..self.free.len() {
            let yj = y[j];
            for k in cp[j]..cp[j + 1] {
                out[ri[k]] += values[k] * yj;
            }
        }
    }

    /// Preconditioned CG with the cached factor, warm started from the free rows of `x`; `None` when there is
    /// no cached factor, the system is small, or it did not converge.
    fn pcg<const D: usize>(&self, values: &[f64], rhs: &Mat<f64>, x: &[[f64; D]]) -> Option<Mat<f64>> {
        let nf = self.free.len();
        let (sym, l) = (self.llt.as_ref()?, self.cached_factor.as_ref()?);
        if nf < self.reuse_threshold {
            return None;
        }
        let par = Par::Seq;
        let llt = LltRef::new(sym, l);
        let mut sbuf = MemBuffer::new(sym.solve_in_place_scratch::<f64>(1, par));
        let mut out = Mat::<f64>::zeros(nf, D);
        let (mut r, mut ap) = (vec![0.0; nf], vec![0.0; nf]);
        for d in 0..D {
            let mut y: Vec<f64> = self.free.iter().map(|&v| x[v as usize][d]).collect();
            let b: Vec<f64> = (0..nf).map(|i| rhs[(i, d)]).collect();
            let bn = b.iter().map(|v| v * v).sum::<f64>().sqrt();
            self.apply(values, &y, &mut ap);
            for i in 0..nf {
                r[i] = b[i] - ap[i];
            }
            let precond = |r: &[f64], stack: &mut MemBuffer| {
                let mut z = Mat::<f64>::from_fn(nf, 1, |i, _| r[i]);
                llt.solve_in_place_with_conj(Conj::No, z.as_mut(), par, MemStack::new(stack));
                (0..nf).map(|i| z[(i, 0)]).collect::<Vec<f64>>()
            };
            let mut z = precond(&r, &mut sbuf);
            let mut p = z.clone();
            let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            let mut converged = r.iter().map(|v| v * v).sum::<f64>().sqrt() <= PCG_TOLERANCE * bn;
            let mut it = 0;
            while !converged && it < PCG_MAX_ITERATIONS {
                it += 1;
                self.apply(values, &p, &mut ap);
                let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
                if !(pap > 0.0) {
                    return None;
                }
                let alpha = rz / pap;
                for i in 0..nf {
                    y[i] += alpha * p[i];
                    r[i] -= alpha * ap[i];
                }
                converged = r.iter().map(|v| v * v).sum::<f64>().sqrt() <= PCG_TOLERANCE * bn;
                z = precond(&r, &mut sbuf);
                let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
                let beta = rz_new / rz;
                rz = rz_new;
                for i in 0..nf {
                    p[i] = z[i] + beta * p[i];
                }
            }
            if !converged {
                return None;
            }
            for i in 0..nf {
                out[(i, d)] = y[i];
            }
        }
        Some(out)
    }

    fn factor_and_solve(&mut self, values: &[f64], rhs: &mut Mat<f64>) -> Result<Factorization, SolveFailure> {
        let par = Par::Seq;
        let a = SparseColMatRef::new(self.pattern.as_ref(), values);
        if self.llt.is_none() {
            self.llt =
                factorize_symbolic_cholesky(self.pattern.as_ref(), Side::Lower, Default::default(), Default::default())
                    .ok();
        }
        if let Some(sym) = &self.llt {
            let mut l_values = vec![0.0f64; sym.len_val()];
            let req = sym.factorize_numeric_llt_scratch::<f64>(par, Default::default());
            let mut buf = MemBuffer::new(req);
            let reg = LltRegularization { dynamic_regularization_delta: 0.0, dynamic_regularization_epsilon: 0.0 };
            if let Ok(llt) = sym.factorize_numeric_llt::<f64>(
                &mut l_values,
                a,
                Side::Lower,
                reg,
                par,
                MemStack::new(&mut buf),
                Default::default(),
            ) {
                let mut sbuf = MemBuffer::new(sym.solve_in_place_scratch::<f64>(rhs.ncols(), par));
                llt.solve_in_place_with_conj(Conj::No, rhs.as_mut(), par, MemStack::new(&mut sbuf));
                if self.free.len() >= self.reuse_threshold {
                    self.cached_factor = Some(l_values);
                }
                return Ok(Factorization::Cholesky);
            }
        }
        // faer 0.22's simplicial sparse LU panics on an exactly zero pivot instead of returning an error (found by
        // the ball_vsem fuzz target, where a panic aborts). Small systems take a dense full-pivoting LU, which
        // cannot panic and whose singularity shows as non-finite output; large ones are screened for empty columns
        // and then guarded.
        let n = a.nrows();
        if n <= DENSE_LU_LIMIT {
            use faer::linalg::solvers::Solve;
            let dense = a.to_dense();
            let lu = dense.full_piv_lu();
            let solved = lu.solve(rhs.as_ref());
            if !(0..solved.nrows()).all(|i| (0..solved.ncols()).all(|j| solved[(i, j)].is_finite())) {
                return Err(SolveFailure::Singular);
            }
            rhs.copy_from(&solved);
            return Ok(Factorization::Lu);
        }
        if (0..a.ncols()).any(|j| a.val_of_col(j).iter().all(|&x| x == 0.0)) {
            return Err(SolveFailure::Singular);
        }
        if self.lu.is_none() {
            self.lu = factorize_symbolic_lu(self.pattern.as_ref(), Default::default()).ok();
        }
        let sym = self.lu.as_ref().ok_or(SolveFailure::Singular)?;
        let mut numeric = NumericLu::<usize, f64>::new();
        let mut buf = MemBuffer::new(sym.factorize_numeric_lu_scratch::<f64>(par, Default::default()));
        let factor = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            sym.factorize_numeric_lu::<f64>(&mut numeric, a, par, MemStack::new(&mut buf), Default::default()).is_ok()
        }));
        if !matches!(factor, Ok(true)) {
            return Err(SolveFailure::Singular);
        }
        let lu = sym
            .factorize_numeric_lu::<f64>(&mut numeric, a, par, MemStack::new(&mut buf), Default::default())
            .map_err(|_| SolveFailure::Singular)?;
        let mut sbuf = MemBuffer::new(sym.solve_in_place_scratch::<f64>(rhs.ncols(), par));
        lu.solve_in_place_with_conj(Conj::No, rhs.as_mut(), par, MemStack::new(&mut sbuf));
        Ok(Factorization::Lu)
    }
}
