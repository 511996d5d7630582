//! The Newton system of Algorithm 1: `L v = G(psi) - nu` on `{cst}⊥`, with `L = -DG(psi)` the weighted graph
//! Laplacian of the cells' adjacency (`L_ij = -coefficient(i, j)`, `L_ii = sum_j coefficient(i, j)`).
//!
//! Three solvers: faer's sparse Cholesky on the system with one weight fixed (the reduced matrix is SPD when the
//! adjacency graph is connected), and conjugate gradients on the consistent singular system, preconditioned by
//! Jacobi or by smoothed-aggregation multigrid ([`crate::linalg::multigrid::aggregation`], in the solver's Hilbert
//! order of the sites); all from [`crate::linalg`]. All
//! are sequential in their reductions or sum fixed blocks in order, so the direction does not depend on the thread
//! count.
//!
//! Which is faster depends on the graph's dimension and size (measured with `monge sdot`, Newton solves summed; the
//! figures: BENCHMARKS.md, 'Figures moved from the code'):
//! - planar and surface cells form 2D graphs, whose Cholesky factors stay small, while Jacobi CG needs many
//!   iterations: Cholesky is the faster there;
//! - volume cells form 3D graphs, whose factors fill in: Jacobi CG is the faster there, and the gap grows with the
//!   size;
//! - multigrid needs few CG iterations per Newton step on either (Jacobi needs many on the cube), and its hierarchy
//!   is kept across steps near convergence. Its setup grows linearly, so from about 1e4 points it is the fastest of
//!   the three; below, the three are within the noise of each other.
//!
//! [`LinearSolver::Auto`], the default, picks multigrid from 10,000 sites on, below that Cholesky for planar and
//! surface sources and Jacobi CG for volumes ([`super::CellOracle::volumetric`]).

use crate::linalg::multigrid::Hierarchy;
use crate::linalg::{pcg, CgOptions, Csr, Jacobi, LinalgError, Ordering, SparseCholesky};
use monge_geometry::restricted::Interface;
use rayon::prelude::*;
use std::sync::Arc;

/// Which linear solver computes the Newton direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum LinearSolver {
    /// [`LinearSolver::Amg`] from 10,000 sites on; below, [`LinearSolver::Cg`] for volume sources and
    /// [`LinearSolver::Cholesky`] for the others (see the module documentation for the measurements behind it).
    #[default]
    Auto,
    /// faer sparse Cholesky (AMD ordering) of the Laplacian with one row and column removed; the symbolic
    /// factorisation is reused while the cells' adjacency stays the same.
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients on the full (singular, consistent) Laplacian system.
    Cg,
    /// Conjugate gradients on the full system, preconditioned by one V-cycle of smoothed-aggregation algebraic
    /// multigrid (see [`crate::linalg::multigrid::aggregation`]), whose hierarchy is built for each Newton matrix, or kept from the last one
    /// when the matrix hardly moved (near convergence).
    Amg,
}

/// What the solves of one Newton loop share: the last symbolic factorisation (AMD order, elimination tree,
/// supernodes) with the pattern it was made for, reused when the cells' adjacency did not change, as in most steps
/// near convergence; and the last multigrid hierarchy (see [`Laplacian::amg_cg`]).
#[derive(Default)]
pub(crate) struct DirectCache {
    symbolic: Option<CachedSymbolic>,
    hierarchy: Option<CachedHierarchy>,
}

/// A multigrid hierarchy, the diagonal of the matrix it was built for, and the CG iterations its first solve took.
struct CachedHierarchy {
    diag: Vec<f64>,
    amg: Hierarchy,
    iterations: usize,
}

/// A hierarchy is kept for the next Newton matrix while its diagonal (the cells' total facet coefficients) moved by
/// at most this fraction in the 2-norm. The preconditioner is then the coarse levels of a nearby matrix, smoothing
/// with the new one ([`Hierarchy::attach_finest`]), still symmetric positive
/// definite on `{cst}⊥`, and CG runs on the new matrix, so the direction solves the same system to the same
/// tolerance. Near convergence the Newton matrices move by far less than this (the early ones by far more), and CG
/// with the kept hierarchy takes only a few iterations more than with a new one, whose setup costs more than those
/// (measured: BENCHMARKS.md, 'Figures moved from the code').
const REUSE_CHANGE: f64 = 0.05;

/// The factorisation of the reduced Laplacian with the weight of site `fix` fixed.
struct CachedSymbolic {
    fix: usize,
    cholesky: SparseCholesky,
}

/// The Laplacian `L = -DG` in compressed rows, scaled by `1 / scale`: `matrix` holds `L` itself (diagonal included,
/// columns sorted, one entry per pair), `diag` its diagonal.
pub(crate) struct Laplacian {
    pub n: usize,
    pub diag: Vec<f64>,
    pub matrix: Arc<Csr>,
}

impl Laplacian {
    /// The Laplacian of the interfaces `hessian`. The restricted cells give them with `i < j`, one per pair, sorted
    /// by `(i, j)`, in the solver's spatial (Hilbert) order of the sites; others are put in that form first.
    ///
    /// In that order the rows are assembled directly, with no renumbering: a breadth-first renumbering for the
    /// multigrid products' locality, and the renumbered copy, cost time in every Newton step, and the Hilbert order
    /// reads the vectors from cache as well (about as many CG iterations per step as in the breadth-first order;
    /// measured: BENCHMARKS.md, 'Figures moved from the code').
    pub fn new(n: usize, hessian: &[Interface], scale: f64) -> Laplacian {
        let canonical =
            hessian.iter().all(|e| e.i < e.j) && hessian.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j));
        let owned;
        let edges: &[Interface] = if canonical {
            hessian
        } else {
            owned = canonical_interfaces(hessian);
            &owned
        };
        // Row i: its lower entries (k, i) with k < i, ascending k (the interfaces' order), the diagonal, then its
        // upper entries (i, j), ascending j, which are contiguous in the interfaces.
        let mut lower = vec![0u32; n];
        let mut upper_start = vec![0usize; n + 1];
        for e in edges {
            lower[e.j as usize] += 1;
            upper_start[e.i as usize + 1] += 1;
        }
        for i in 0..n {
            upper_start[i + 1] += upper_start[i];
        }
        let mut row_ptr = Vec::with_capacity(n + 1);
        row_ptr.push(0usize);
        for i in 0..n {
            let upper = upper_start[i + 1] - upper_start[i];
            row_ptr.push(row_ptr[i] + lower[i] as usize + 1 + upper);
        }
        let total = row_ptr[n];
        let mut col = vec![0u32; total];
        let mut val = vec![0.0f64; total];
        // The lower parts: a scatter in the interfaces' order (sequential; the rest runs over rows in parallel).
        let mut fill: Vec<usize> = row_ptr[..n].to_vec();
        for e in edges {
            let at = &mut fill[e.j as usize];
            col[*at] = e.i;
            val[*at] = -(e.coefficient / scale);
            *at += 1;
        }
        // The diagonal and upper parts, rows in fixed blocks; the diagonal sums the row's coefficients in column
        // order (the interfaces' order for each site, as a sequential sum over them gives).
        const BLOCK: usize = 4096;
        let mut diag = vec![0.0f64; n];
        let mut rows: Vec<(usize, &mut [u32], &mut [f64], &mut [f64])> = Vec::with_capacity(n.div_ceil(BLOCK));
        let (mut col_rest, mut val_rest, mut diag_rest) = (&mut col[..], &mut val[..], &mut diag[..]);
        for b in 0..n.div_ceil(BLOCK) {
            let (first, last) = (b * BLOCK, ((b + 1) * BLOCK).min(n));
            let len = row_ptr[last] - row_ptr[first];
            let (c, c_rest) = std::mem::take(&mut col_rest).split_at_mut(len);
            let (v, v_rest) = std::mem::take(&mut val_rest).split_at_mut(len);
            let (d, d_rest) = std::mem::take(&mut diag_rest).split_at_mut(last - first);
            rows.push((first, c, v, d));
            (col_rest, val_rest, diag_rest) = (c_rest, v_rest, d_rest);
        }
        rows.into_par_iter().for_each(|(first, col, val, diag)| {
            let base = row_ptr[first];
            for (k, d) in diag.iter_mut().enumerate() {
                let i = first + k;
                let at = row_ptr[i] - base + lower[i] as usize;
                let mut sum = -val[row_ptr[i] - base..at].iter().sum::<f64>();
                let upper = &edges[upper_start[i]..upper_start[i + 1]];
                for (q, e) in upper.iter().enumerate() {
                    let c = e.coefficient / scale;
                    col[at + 1 + q] = e.j;
                    val[at + 1 + q] = -c;
                    sum += c;
                }
                col[at] = i as u32;
                val[at] = sum;
                *d = sum;
            }
        });
        Laplacian { n, diag, matrix: Arc::new(Csr { nrows: n, ncols: n, ptr: row_ptr, cols: col, vals: val }) }
    }

    /// Connected components of the adjacency graph: (number of components, a vertex not reachable from 0).
    pub fn components(&self) -> (usize, Option<usize>) {
        let a = &self.matrix;
        let mut label = vec![u32::MAX; self.n];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for s in 0..self.n {
            if label[s] != u32::MAX {
                continue;
            }
            label[s] = count;
            stack.push(s);
            while let Some(u) = stack.pop() {
                for k in a.ptr[u]..a.ptr[u + 1] {
                    let v = a.cols[k] as usize;
                    // A positive coefficient (a negative entry) ties the cells; the diagonal is labelled already.
                    if label[v] == u32::MAX && a.vals[k] < 0.0 {
                        label[v] = count;
                        stack.push(v);
                    }
                }
            }
            count += 1;
        }
        (count as usize, label.iter().position(|&l| l != 0))
    }

    /// AMG-preconditioned CG. The last hierarchy is reused while the matrix stays near the one it was built for (see
    /// [`REUSE_CHANGE`]); a reused one that needs more than twice its first iteration count (plus five) is dropped
    /// for the next matrix, and one that does not converge is rebuilt at once.
    fn amg_cg(
        &self,
        b: &[f64],
        tol: f64,
        max_iterations: usize,
        cache: &mut Option<CachedHierarchy>,
    ) -> Result<(Vec<f64>, usize), LinalgError> {
        let near = |h: &CachedHierarchy| {
            let (change, size) =
                h.diag.iter().zip(&self.diag).fold((0.0, 0.0), |(c, s), (&a, &b)| (c + (a - b) * (a - b), s + a * a));
            h.diag.len() == self.n && change <= REUSE_CHANGE * REUSE_CHANGE * size
        };
        // A kept hierarchy smooths with this matrix, and is kept without it, so that no Newton matrix outlives its
        // step (nor is held twice).
        if let Some(mut h) = cache.take().filter(near) {
            if h.amg.attach_finest(Arc::clone(&self.matrix)) {
                if let Ok((v, its)) = self.amg_cg_with(&h.amg, b, tol, max_iterations) {
                    if its <= 2 * h.iterations + 5 {
                        h.amg.detach_finest();
                        *cache = Some(h);
                    }
                    return Ok((v, its));
                }
            }
        }
        let mut amg = Hierarchy::smoothed_aggregation(Arc::clone(&self.matrix));
        let (v, its) = self.amg_cg_with(&amg, b, tol, max_iterations)?;
        amg.detach_finest();
        *cache = Some(CachedHierarchy { diag: self.diag.clone(), amg, iterations: its });
        Ok((v, its))
    }

    /// CG on this Laplacian preconditioned by `hierarchy` (built for it or for a nearby matrix).
    fn amg_cg_with(
        &self,
        hierarchy: &Hierarchy,
        b: &[f64],
        tol: f64,
        max_iterations: usize,
    ) -> Result<(Vec<f64>, usize), LinalgError> {
        let mut x = vec![0.0; self.n];
        let options = CgOptions::new(tol, max_iterations);
        let its = pcg(&*self.matrix, &mut &*hierarchy, b, &mut x, &options).converged(&options)?;
        Ok((x, its))
    }

    /// `y = L x` (for the fuzzing property).
    #[cfg(any(test, feature = "fuzzing"))]
    pub(crate) fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.matrix.apply(x, y);
    }

    /// Solve `L v = b` (b is projected on `{cst}⊥` first); returns `v` with zero mean and the CG iteration count.
    pub fn solve(
        &self,
        b: &[f64],
        solver: LinearSolver,
        cg_tol: f64,
        cg_max_iterations: usize,
        cache: &mut DirectCache,
    ) -> Result<(Vec<f64>, Option<usize>), LinalgError> {
        let n = self.n;
        let mean = b.iter().sum::<f64>() / n as f64;
        let b: Vec<f64> = b.iter().map(|x| x - mean).collect();
        if n == 1 {
            return Ok((vec![0.0], None));
        }
        let (mut v, its) = match solver {
            // The solver resolves `Auto` from its oracle before it gets here; alone, the direct solve is the safe one.
            LinearSolver::Cholesky | LinearSolver::Auto => (self.cholesky(&b, cache)?, None),
            LinearSolver::Cg => {
                let (v, its) = self.cg(&b, cg_tol, cg_max_iterations)?;
                (v, Some(its))
            }
            LinearSolver::Amg => {
                let (v, its) = self.amg_cg(&b, cg_tol, cg_max_iterations, &mut cache.hierarchy)?;
                (v, Some(its))
            }
        };
        let mean = v.iter().sum::<f64>() / n as f64;
        for x in &mut v {
            *x -= mean;
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(LinalgError::NonFinite("Newton direction"));
        }
        Ok((v, its))
    }

    fn cholesky(&self, b: &[f64], cache: &mut DirectCache) -> Result<Vec<f64>, LinalgError> {
        let n = self.n;
        // Fix the weight of the site with the largest diagonal: remove its row and column.
        let fix = (0..n).max_by(|&a, &c| self.diag[a].total_cmp(&self.diag[c])).unwrap_or(0);
        let map = |k: usize| if k < fix { k } else { k - 1 };
        let m = n - 1;
        // The lower triangle by columns (L is symmetric: column j's lower part is row j's right part): column map(j)
        // holds the diagonal, then the rows map(i) for neighbours i > j, sorted.
        let a = &self.matrix;
        let mut col_ptr = Vec::with_capacity(m + 1);
        let mut row_idx = Vec::with_capacity(m + a.cols.len() / 2);
        let mut values = Vec::with_capacity(m + a.cols.len() / 2);
        col_ptr.push(0);
        for j in (0..n).filter(|&j| j != fix) {
            // The row's entries right of the diagonal (rows are sorted, one entry per pair, and `map` is monotone).
            row_idx.push(map(j));
            values.push(self.diag[j]);
            for k in a.ptr[j]..a.ptr[j + 1] {
                let i = a.cols[k] as usize;
                if i > j && i != fix {
                    row_idx.push(map(i));
                    values.push(a.vals[k]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        if cache.symbolic.as_ref().is_none_or(|c| c.fix != fix || !c.cholesky.has_pattern(&col_ptr, &row_idx)) {
            // A new pattern: a new AMD order. (Reusing the first step's order measured badly: the next step's factor
            // had several times the entries, as a few new adjacencies join distant subtrees of the elimination tree;
            // measured: BENCHMARKS.md, 'Figures moved from the code'.)
            let cholesky = SparseCholesky::new(m, col_ptr, row_idx, Ordering::Amd)?;
            cache.symbolic = Some(CachedSymbolic { fix, cholesky });
        }
        let cholesky = &mut cache.symbolic.as_mut().expect("just made").cholesky;
        cholesky.factor_llt(&values)?;
        let mut rhs: Vec<f64> = (0..m).map(|r| b[if r < fix { r } else { r + 1 }]).collect();
        cholesky.solve_vec_in_place(&mut rhs)?;
        let mut v = vec![0.0; n];
        for i in 0..n {
            if i != fix {
                v[i] = rhs[map(i)];
            }
        }
        Ok(v)
    }

    fn cg(&self, b: &[f64], tol: f64, max_iterations: usize) -> Result<(Vec<f64>, usize), LinalgError> {
        if let Some(row) = self.diag.iter().position(|&d| !(d > 0.0 && (1.0 / d) != 0.0)) {
            return Err(LinalgError::ZeroDiagonal { row });
        }
        let mut jacobi = Jacobi { inv_diag: self.diag.iter().map(|&d| 1.0 / d).collect() };
        let mut x = vec![0.0; self.n];
        let options = CgOptions::new(tol, max_iterations);
        let its = pcg(&*self.matrix, &mut jacobi, b, &mut x, &options).converged(&options)?;
        Ok((x, its))
    }
}

/// `hessian` with each pair as `i < j`, sorted by `(i, j)`, repeated pairs summed (in their given order) and
/// `i == j` entries dropped (they add nothing to `L`).
fn canonical_interfaces(hessian: &[Interface]) -> Vec<Interface> {
    let mut entries: Vec<Interface> = hessian
        .iter()
        .filter(|e| e.i != e.j)
        .map(|e| Interface { i: e.i.min(e.j), j: e.i.max(e.j), coefficient: e.coefficient })
        .collect();
    entries.sort_by_key(|e| (e.i, e.j)); // stable: repeats are summed in their given order
    let mut out: Vec<Interface> = Vec::with_capacity(entries.len());
    for e in entries {
        match out.last_mut() {
            Some(last) if (last.i, last.j) == (e.i, e.j) => last.coefficient += e.coefficient,
            _ => out.push(e),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Newton matrix of a `k x k` grid of cells whose facet coefficients are `1 + 9 h(e)` times `1 + stretch
    /// g(e)`, for two fixed pseudo-random patterns `h` and `g` in `[0, 1)`.
    fn grid(k: usize, stretch: f64) -> Laplacian {
        let pattern = |e: usize, salt: usize| ((e * 2654435761 + salt) % 1000) as f64 / 1000.0;
        let mut edges = Vec::new();
        for y in 0..k {
            for x in 0..k {
                let i = (x + k * y) as u32;
                for j in [(x + 1 < k).then(|| i + 1), (y + 1 < k).then(|| i + k as u32)].into_iter().flatten() {
                    let e = edges.len();
                    let c = (1.0 + 9.0 * pattern(e, 0)) * (1.0 + stretch * pattern(e, 17));
                    edges.push(Interface { i, j, coefficient: c });
                }
            }
        }
        Laplacian::new(k * k, &edges, 1.0)
    }

    fn solve(lap: &Laplacian, b: &[f64], cache: &mut DirectCache) -> (Vec<f64>, usize) {
        let (v, its) = lap.solve(b, LinearSolver::Amg, 1e-10, 500, cache).unwrap();
        (v, its.unwrap())
    }

    /// Largest `|L v - b|` for `b` projected on `{cst}⊥`.
    fn residual(lap: &Laplacian, v: &[f64], b: &[f64]) -> f64 {
        let mean = b.iter().sum::<f64>() / b.len() as f64;
        let mut lv = vec![0.0; lap.n];
        lap.apply(v, &mut lv);
        lv.iter().zip(b).map(|(x, y)| (x - (y - mean)).abs()).fold(0.0, f64::max)
    }

    /// The rows assembled from interfaces in any form (pairs either way round, repeated, self-pairs, unsorted) are
    /// the Laplacian a dense assembly gives: sorted columns, one entry per pair, the diagonal in place; and from the
    /// solver's canonical form (sorted, `i < j`, one per pair) the same.
    #[test]
    fn laplacian_rows_match_a_dense_assembly() {
        let n = 37;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |m: u64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % m
        };
        let raw: Vec<Interface> = (0..300)
            .map(|_| Interface {
                i: next(n as u64) as u32,
                j: next(n as u64) as u32,
                coefficient: 0.5 + next(100) as f64,
            })
            .collect();
        let mut dense = vec![vec![0.0f64; n]; n];
        for e in &raw {
            let (i, j, c) = (e.i as usize, e.j as usize, e.coefficient / 4.0);
            if i != j {
                dense[i][j] -= c;
                dense[j][i] -= c;
                dense[i][i] += c;
                dense[j][j] += c;
            }
        }
        let canonical = canonical_interfaces(&raw);
        assert!(
            canonical.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)) && canonical.iter().all(|e| e.i < e.j)
        );
        for lap in [Laplacian::new(n, &raw, 4.0), Laplacian::new(n, &canonical, 4.0)] {
            let a = &lap.matrix;
            let mut seen = vec![vec![false; n]; n];
            for i in 0..n {
                let cols = &a.cols[a.ptr[i]..a.ptr[i + 1]];
                assert!(cols.windows(2).all(|w| w[0] < w[1]), "row {i} not sorted with one entry per column");
                assert!(cols.contains(&(i as u32)), "row {i} has no diagonal");
                for k in a.ptr[i]..a.ptr[i + 1] {
                    let j = a.cols[k] as usize;
                    seen[i][j] = true;
                    assert!((a.vals[k] - dense[i][j]).abs() <= 1e-13 * dense[i][i].abs(), "entry ({i}, {j})");
                }
                assert_eq!(lap.diag[i], a.vals[a.ptr[i]..a.ptr[i + 1]][cols.binary_search(&(i as u32)).unwrap()]);
            }
            for i in 0..n {
                for j in 0..n {
                    assert!(seen[i][j] || dense[i][j] == 0.0, "entry ({i}, {j}) missing");
                }
            }
        }
    }

    /// A matrix within a percent of the last one is solved with the kept hierarchy, to the same tolerance as with a
    /// new one; a matrix far from it gets a new hierarchy.
    #[test]
    fn a_kept_hierarchy_solves_nearby_matrices_only() {
        let k = 60;
        let b: Vec<f64> = (0..k * k).map(|i| ((i * 7919) % 101) as f64 / 101.0).collect();
        let mut cache = DirectCache::default();
        let first = grid(k, 0.0);
        let (v, fresh_its) = solve(&first, &b, &mut cache);
        assert!(residual(&first, &v, &b) < 1e-8);
        let built = cache.hierarchy.as_ref().map(|h| h.diag.clone()).expect("a hierarchy kept");

        let near = grid(k, 0.01);
        let (v, its) = solve(&near, &b, &mut cache);
        assert!(residual(&near, &v, &b) < 1e-8, "{}", residual(&near, &v, &b));
        assert_eq!(cache.hierarchy.as_ref().map(|h| &h.diag), Some(&built), "the hierarchy was rebuilt");
        let (exact, _) = solve(&near, &b, &mut DirectCache::default());
        let gap = v.iter().zip(&exact).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-6, "kept and new hierarchies' solutions differ by {gap:e}");
        assert!(its <= fresh_its + 3, "{its} iterations with the kept hierarchy, {fresh_its} with a new one");

        let far = grid(k, 1.0);
        let (v, _) = solve(&far, &b, &mut cache);
        assert!(residual(&far, &v, &b) < 1e-8);
        assert_eq!(cache.hierarchy.as_ref().map(|h| &h.diag), Some(&far.diag), "a far matrix kept the old hierarchy");
    }
}
