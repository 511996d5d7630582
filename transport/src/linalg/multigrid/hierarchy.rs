//! The one multigrid hierarchy of assembled matrices and its V-cycle: levels `A_0, A_1, ...` with prolongations
//! `P_l` from level `l + 1` to level `l` and restrictions `R_l = P_l^T`, a [`Smoother`] and a dense solve of the
//! coarsest level. The builders say how the levels are made: [`Hierarchy::smoothed_aggregation`] (algebraic,
//! [`super::aggregation`]) and [`Hierarchy::geometric`] (Galerkin products along a grid's prolongations,
//! [`super::geometric`]).
//!
//! One V-cycle from a zero initial guess is a fixed linear map of its right-hand side, symmetric when the operator
//! is and the smoother is symmetric over the cycle (Jacobi before and after, or forward Gauss–Seidel before and
//! backward after), so it preconditions CG and GMRES. Jacobi runs rows in parallel and Gauss–Seidel in order, and
//! every product is row by row: the result does not depend on the thread count.

use super::dense::{DenseCholesky, DenseLu};
use super::smoother::{gauss_seidel_sweep, jacobi_from_zero, jacobi_sweep, residual};
use crate::linalg::{Csr, Preconditioner};
use std::sync::Arc;

/// How each level is smoothed before and after its coarse correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Smoother {
    /// `sweeps` damped Jacobi sweeps `x += omega D^-1 (b - A x)` before and as many after (rows in parallel).
    Jacobi {
        /// The damping `omega`.
        omega: f64,
        /// Sweeps before and after the coarse correction.
        sweeps: usize,
    },
    /// `sweeps` forward Gauss–Seidel sweeps before and as many backward sweeps after (sequential).
    GaussSeidel {
        /// Sweeps before and after the coarse correction.
        sweeps: usize,
    },
}

impl Smoother {
    /// The per-row data the sweeps read: the inverse diagonal for Jacobi (0 where the diagonal is not positive),
    /// the diagonal for Gauss–Seidel.
    fn row_data(&self, a: &Csr) -> Vec<f64> {
        let diag = a.diagonal();
        match self {
            Smoother::Jacobi { .. } => diag.iter().map(|&d| if d > 0.0 { 1.0 / d } else { 0.0 }).collect(),
            Smoother::GaussSeidel { .. } => diag,
        }
    }

    /// `sweeps` sweeps from `x = 0`, forward for Gauss–Seidel; `scratch` has `x`'s length.
    fn from_zero(&self, a: &Csr, d: &[f64], sweeps: usize, b: &[f64], x: &mut [f64], scratch: &mut [f64]) {
        match *self {
            Smoother::Jacobi { omega, .. } => {
                if sweeps == 0 {
                    x.fill(0.0);
                    return;
                }
                jacobi_from_zero(d, omega, b, x);
                for _ in 1..sweeps {
                    jacobi_sweep(a, d, omega, b, x, scratch);
                }
            }
            Smoother::GaussSeidel { .. } => {
                x.fill(0.0);
                for _ in 0..sweeps {
                    gauss_seidel_sweep(a, d, b, x, true);
                }
            }
        }
    }

    /// `sweeps` sweeps from the current `x`, backward for Gauss–Seidel.
    fn after(&self, a: &Csr, d: &[f64], sweeps: usize, b: &[f64], x: &mut [f64], scratch: &mut [f64]) {
        for _ in 0..sweeps {
            match *self {
                Smoother::Jacobi { omega, .. } => jacobi_sweep(a, d, omega, b, x, scratch),
                Smoother::GaussSeidel { .. } => gauss_seidel_sweep(a, d, b, x, false),
            }
        }
    }

    fn sweeps(&self) -> usize {
        match *self {
            Smoother::Jacobi { sweeps, .. } | Smoother::GaussSeidel { sweeps } => sweeps,
        }
    }
}

/// The solve of the coarsest level.
pub(crate) enum CoarseSolve {
    /// Dense LU of the whole matrix.
    Lu(DenseLu),
    /// Dense Cholesky of the matrix without its last row and column, the last unknown pinned at 0: a connected
    /// graph Laplacian, whose kernel is the constants.
    Pinned(DenseCholesky),
    /// No factor (too large to factor, or the factorisation failed): this many sweeps from zero, alternating
    /// forward and backward for Gauss–Seidel.
    Smooth(usize),
}

/// An inner level: its matrix (shared: the finest is the caller's own), the smoother's row data, the prolongation
/// from the next level and its transpose.
struct Level {
    a: Arc<Csr>,
    d: Vec<f64>,
    p: Csr,
    r: Csr,
}

/// A multigrid hierarchy of assembled matrices, applied as a V-cycle (see the module docs).
pub struct Hierarchy {
    levels: Vec<Level>,
    coarsest: Csr,
    coarsest_d: Vec<f64>,
    solve: CoarseSolve,
    smoother: Smoother,
    /// Shift the coarsest level's solution to zero mean (a Laplacian's kernel is the constants).
    zero_mean: bool,
}

impl Hierarchy {
    /// The hierarchy of the inner levels `(A_l, P_l, P_l^T)`, finest first, and the coarsest matrix with its
    /// solve.
    pub(crate) fn from_levels(
        inner: Vec<(Arc<Csr>, Csr, Csr)>,
        coarsest: Csr,
        solve: CoarseSolve,
        smoother: Smoother,
        zero_mean: bool,
    ) -> Hierarchy {
        let levels = inner
            .into_iter()
            .map(|(a, p, r)| {
                let d = smoother.row_data(&a);
                Level { a, d, p, r }
            })
            .collect();
        let coarsest_d = smoother.row_data(&coarsest);
        Hierarchy { levels, coarsest, coarsest_d, solve, smoother, zero_mean }
    }

    /// The finest operator.
    pub fn operator(&self) -> &Csr {
        self.levels.first().map_or(&self.coarsest, |l| &*l.a)
    }

    /// Number of levels, the coarsest included.
    pub fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// The smoother of every level.
    pub fn smoother(&self) -> Smoother {
        self.smoother
    }

    /// Free the finest matrix, so that a hierarchy kept for a later matrix does not hold this one (the Newton
    /// solver of `semi_discrete` keeps its hierarchy across steps, and the finest matrix is its largest array). The
    /// V-cycle needs a finest matrix attached again first ([`attach_finest`](Self::attach_finest)). A hierarchy of
    /// one level keeps its matrix: it is the coarsest, factorised one.
    pub fn detach_finest(&mut self) {
        if let Some(level) = self.levels.first_mut() {
            level.a = Arc::new(Csr { nrows: 0, ncols: 0, ptr: vec![0], cols: Vec::new(), vals: Vec::new() });
        }
    }

    /// Smooth the finest level with `a` from now on, its row data recomputed, keeping the coarse levels and the
    /// prolongations: the preconditioner of a nearby matrix (still symmetric over the cycle), or the matrix itself
    /// again after [`detach_finest`](Self::detach_finest). `false`, with nothing changed, when `a` has another size
    /// than the finest level.
    pub fn attach_finest(&mut self, a: Arc<Csr>) -> bool {
        let Some(level) = self.levels.first_mut() else { return a.nrows == self.coarsest.nrows };
        if a.nrows != level.p.nrows || a.ncols != level.p.nrows {
            return false;
        }
        level.d = self.smoother.row_data(&a);
        level.a = a;
        true
    }

    /// One V-cycle from zero: `x ~ A^-1 b`.
    pub fn vcycle(&self, b: &[f64], x: &mut [f64]) {
        assert_eq!(self.operator().nrows, b.len(), "a V-cycle of a hierarchy whose finest matrix is detached");
        self.cycle(0, b, x);
    }

    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64]) {
        let Some(level) = self.levels.get(l) else {
            self.solve_coarsest(b, x);
            return;
        };
        let sweeps = self.smoother.sweeps();
        let mut scratch = vec![0.0; level.a.nrows];
        self.smoother.from_zero(&level.a, &level.d, sweeps, b, x, &mut scratch);
        residual(&level.a, b, x, &mut scratch);
        let mut bc = vec![0.0; level.r.nrows];
        level.r.apply(&scratch, &mut bc);
        let mut xc = vec![0.0; level.r.nrows];
        self.cycle(l + 1, &bc, &mut xc);
        level.p.apply_add(&xc, x);
        self.smoother.after(&level.a, &level.d, sweeps, b, x, &mut scratch);
    }

    fn solve_coarsest(&self, b: &[f64], x: &mut [f64]) {
        let (a, d) = (&self.coarsest, &self.coarsest_d);
        let n = a.nrows;
        match &self.solve {
            CoarseSolve::Lu(lu) => lu.solve(b, x),
            CoarseSolve::Pinned(factor) => {
                x[..n - 1].copy_from_slice(&b[..n - 1]);
                factor.solve_in_place(&mut x[..n - 1]);
                x[n - 1] = 0.0;
            }
            CoarseSolve::Smooth(sweeps) => {
                let mut scratch = vec![0.0; n];
                match self.smoother {
                    Smoother::Jacobi { .. } => self.smoother.from_zero(a, d, *sweeps, b, x, &mut scratch),
                    Smoother::GaussSeidel { .. } => {
                        x.fill(0.0);
                        for k in 0..*sweeps {
                            gauss_seidel_sweep(a, d, b, x, k % 2 == 0);
                        }
                    }
                }
            }
        }
        if self.zero_mean && n > 0 {
            let mean = x.iter().sum::<f64>() / n as f64;
            x.iter_mut().for_each(|v| *v -= mean);
        }
    }
}

impl Preconditioner for Hierarchy {
    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        self.vcycle(r, z)
    }
}

impl Preconditioner for &Hierarchy {
    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        self.vcycle(r, z)
    }
}
