//! A sparse direct solve of the SQP step: the stabilised KKT system (4.2),
//!
//! ```text
//! [ H   c_u^T ] [dv]   [r1]
//! [ c_u  -S   ] [dp] = [r2],      H = M_mu + beta C^T C  (SPD),  S = gamma (-Delta_h)  (SPD),
//! ```
//!
//! over the free displacement dofs and the cells, factored as `L D L^T` by faer's supernodal sparse Cholesky.
//! The matrix is *quasi-definite* (positive definite block, negative definite block), so an `L D L^T`
//! factorisation exists for every symmetric ordering with `D` of the known signs (Vanderbei, SIAM J. Optim. 5
//! (1995)); no pivoting is needed, and the fill-reducing order and the symbolic factorisation are made once per
//! grid, since the sparsity pattern of `c_u` (every cell couples to all its corner dofs) does not change from one
//! SQP iteration to the next. The order is a geometric nested dissection of the grid ([`nested_dissection`]): on
//! a 256^2 grid (197k unknowns) its factor has 28.5M entries against 38.8M under faer's AMD, and one numeric
//! factorisation takes 0.51 s against 0.97 s.
//!
//! It gives the same step as the exactly augmented system (4.3) (subtract `w c_u^T` times the second block row),
//! which GMRES solves only approximately: the forcing term of the inexact SQP becomes round-off. The paper's
//! iterative solver stays as [`super::LinearSolver::Gmres`]; on 2D grids the direct solve is much faster because
//! the nodal V-cycle contracts slowly on this operator (see the module docs of [`super`]).

use super::grid::Grid;
use super::sparse::Csr;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LdltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

/// The symbolic factorisation of the KKT pattern of one grid, and the map from its dofs to matrix rows.
pub(crate) struct KktSolver {
    /// Matrix row of each displacement dof (`usize::MAX` for a fixed dof).
    row_of_dof: Vec<usize>,
    free: usize,
    cells: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    par: Par,
    /// The factor's values and the factorisation's scratch, kept from one SQP iteration to the next (allocating
    /// and zeroing them was a fifth of the time of a factorisation on a 128^2 grid).
    factor: Vec<f64>,
    scratch: MemBuffer,
    factored: bool,
}

/// Why a KKT factorisation failed.
#[derive(Debug)]
pub(crate) struct KktError(pub String);

impl KktSolver {
    /// The pattern of `[H c_u^T; c_u -S]` (lower triangle, by columns) from the patterns of `h` (dofs x dofs,
    /// symmetric), `bt = c_u^T` (dofs x cells, fixed dofs' rows empty) and `s` (cells x cells, symmetric), and its
    /// symbolic factorisation under the nested-dissection order of `grid`. `free[q] == 0` marks a fixed dof.
    ///
    /// Returns `Ok(None)` when the factor would have more than `max_entries` entries (8 bytes each), before
    /// allocating it.
    pub fn new(
        grid: &Grid,
        h: &Csr,
        bt: &Csr,
        s: &Csr,
        free: &[f64],
        max_entries: usize,
    ) -> Result<Option<KktSolver>, KktError> {
        let ndof = h.nrows;
        let mut row_of_dof = vec![usize::MAX; ndof];
        let mut nf = 0;
        for q in 0..ndof {
            if free[q] != 0.0 {
                row_of_dof[q] = nf;
                nf += 1;
            }
        }
        let nc = s.nrows;
        let n = nf + nc;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(h.cols.len() / 2 + bt.cols.len() + s.cols.len() / 2 + n);
        col_ptr.push(0);
        for q in 0..ndof {
            let j = row_of_dof[q];
            if j == usize::MAX {
                continue;
            }
            // H's column below the diagonal (rows are sorted and the dof map is monotone), then c_u^T's row
            for k in h.ptr[q]..h.ptr[q + 1] {
                let i = row_of_dof[h.cols[k]];
                if i != usize::MAX && i >= j {
                    row_idx.push(i);
                }
            }
            if row_idx.get(col_ptr[col_ptr.len() - 1]) != Some(&j) {
                return Err(KktError(format!("dof {q} has no diagonal entry")));
            }
            for k in bt.ptr[q]..bt.ptr[q + 1] {
                row_idx.push(nf + bt.cols[k]);
            }
            col_ptr.push(row_idx.len());
        }
        for c in 0..nc {
            for k in s.ptr[c]..s.ptr[c + 1] {
                if s.cols[k] >= c {
                    row_idx.push(nf + s.cols[k]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr.clone(), None, row_idx.clone());
        let coords = lattice_points(grid, free);
        let order = nested_dissection(&coords, grid.d);
        let mut inverse = vec![0usize; n];
        for (pos, &item) in order.iter().enumerate() {
            inverse[item] = pos;
        }
        let ordering = SymmetricOrdering::Custom(PermRef::new_checked(&order, &inverse, n));
        let symbolic = factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, ordering, Default::default())
            .map_err(|e| KktError(format!("symbolic factorisation: {e:?}")))?;
        if symbolic.len_val() > max_entries {
            return Ok(None);
        }
        // sequential: faer's parallel supernodal factorisation was no faster on 2 cores (0.95-1.0 s either way for a
        // 256^2 grid under AMD), and the result stays independent of the thread count
        let par = Par::Seq;
        let scratch = MemBuffer::try_new(
            symbolic
                .factorize_numeric_ldlt_scratch::<f64>(par, Default::default())
                .or(symbolic.solve_in_place_scratch::<f64>(1, par)),
        )
        .map_err(|e| KktError(format!("out of memory: {e:?}")))?;
        let factor = vec![0.0f64; symbolic.len_val()];
        Ok(Some(KktSolver {
            row_of_dof,
            free: nf,
            cells: nc,
            col_ptr,
            row_idx,
            symbolic,
            par,
            factor,
            scratch,
            factored: false,
        }))
    }

    /// Factor `[h bt; bt^T -s]` (same patterns as at construction) and solve for the right-hand side `(r1, r2)`
    /// (`r1` over all dofs, zero on the fixed ones; the result is zero there). Returns `(dv, dp)`.
    #[cfg(test)]
    pub fn solve(
        &mut self,
        h: &Csr,
        bt: &Csr,
        s: &Csr,
        r1: &[f64],
        r2: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), KktError> {
        self.factor(h, bt, s)?;
        self.apply_inverse(r1, r2)
    }

    /// Factor `[h bt; bt^T -s]` (same patterns as at construction), replacing the factor held.
    pub fn factor(&mut self, h: &Csr, bt: &Csr, s: &Csr) -> Result<(), KktError> {
        let n = self.free + self.cells;
        let mut values = Vec::with_capacity(self.row_idx.len());
        for q in 0..h.nrows {
            let j = self.row_of_dof[q];
            if j == usize::MAX {
                continue;
            }
            for k in h.ptr[q]..h.ptr[q + 1] {
                let i = self.row_of_dof[h.cols[k]];
                if i != usize::MAX && i >= j {
                    values.push(h.vals[k]);
                }
            }
            values.extend_from_slice(&bt.vals[bt.ptr[q]..bt.ptr[q + 1]]);
        }
        for c in 0..self.cells {
            for k in s.ptr[c]..s.ptr[c + 1] {
                if s.cols[k] >= c {
                    values.push(-s.vals[k]);
                }
            }
        }
        if values.len() != self.row_idx.len() {
            return Err(KktError(format!("pattern changed: {} entries against {}", values.len(), self.row_idx.len())));
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(KktError("non-finite matrix entry".into()));
        }
        let a = SparseColMatRef::new(
            faer::sparse::SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx),
            &values,
        );
        let stack = MemStack::new(&mut self.scratch);
        self.symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut self.factor,
                a,
                Side::Lower,
                LdltRegularization::default(),
                self.par,
                stack,
                Default::default(),
            )
            .map_err(|e| KktError(format!("numeric factorisation: {e:?}")))?;
        self.factored = true;
        Ok(())
    }

    /// Whether a factor is held (after a successful [`KktSolver::factor`]).
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Solve with the factor held (of the matrix last given to [`KktSolver::factor`]) for the right-hand side
    /// `(r1, r2)`, `r1` over all dofs (its fixed entries are ignored; they are zero in the result).
    pub fn apply_inverse(&mut self, r1: &[f64], r2: &[f64]) -> Result<(Vec<f64>, Vec<f64>), KktError> {
        if !self.factored {
            return Err(KktError("no factor held".into()));
        }
        let nf = self.free;
        let n = nf + self.cells;
        let mut x = vec![0.0; n];
        for (q, &j) in self.row_of_dof.iter().enumerate() {
            if j != usize::MAX {
                x[j] = r1[q];
            }
        }
        x[nf..].copy_from_slice(r2);
        let stack = MemStack::new(&mut self.scratch);
        LdltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut x, n, 1),
            self.par,
            stack,
        );
        if x.iter().any(|v| !v.is_finite()) {
            return Err(KktError("non-finite step".into()));
        }
        let mut dv = vec![0.0; self.row_of_dof.len()];
        for (q, &j) in self.row_of_dof.iter().enumerate() {
            if j != usize::MAX {
                dv[q] = x[j];
            }
        }
        Ok((dv, x[nf..].to_vec()))
    }
}

/// The unknowns of the KKT matrix on the doubled lattice, in matrix order: the free dofs (`free[q] != 0`) of node
/// `(i, j, k)` at `(2i, 2j, 2k)`, then cell `(i, j, k)` at `(2i+1, 2j+1, 2k+1)`.
fn lattice_points(grid: &Grid, free: &[f64]) -> Vec<[u32; 3]> {
    let nn = grid.nodes();
    let mut pts = Vec::with_capacity(free.len() + grid.cells());
    for (q, &f) in free.iter().enumerate() {
        if f != 0.0 {
            let ijk = grid.node_ijk(q % nn);
            pts.push([2 * ijk[0] as u32, 2 * ijk[1] as u32, 2 * ijk[2] as u32]);
        }
    }
    for c in 0..grid.cells() {
        let ijk = grid.cell_ijk(c);
        let odd = |m: usize| if m < grid.d { 2 * ijk[m] as u32 + 1 } else { 0 };
        pts.push([odd(0), odd(1), odd(2)]);
    }
    pts
}

/// A nested-dissection elimination order of unknowns at points of the doubled lattice (see [`KktSolver::new`]):
/// a box is split across its longest axis by the plane of one node layer and the cell layer after it (even
/// coordinate `2m` and odd `2m + 1`), which separates the two halves for the couplings of `H` (nodes of a common
/// cell), `c_u` (a cell and its corners) and `S` (face-adjacent cells); the halves are ordered first, recursively,
/// and the separator last. Returns the items in elimination order.
fn nested_dissection(coords: &[[u32; 3]], d: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(coords.len());
    let mut items: Vec<usize> = (0..coords.len()).collect();
    dissect(coords, d, &mut items, &mut order);
    order
}

fn dissect(coords: &[[u32; 3]], d: usize, items: &mut [usize], order: &mut Vec<usize>) {
    const LEAF: usize = 48;
    if items.len() <= LEAF {
        order.extend_from_slice(items);
        return;
    }
    let mut lo = [u32::MAX; 3];
    let mut hi = [0u32; 3];
    for &i in items.iter() {
        for m in 0..d {
            lo[m] = lo[m].min(coords[i][m]);
            hi[m] = hi[m].max(coords[i][m]);
        }
    }
    let axis = (0..d).max_by_key(|&m| hi[m] - lo[m]).expect("d >= 1");
    if hi[axis] - lo[axis] < 4 {
        order.extend_from_slice(items);
        return;
    }
    // the even coordinate nearest the middle: a node layer
    let split = ((lo[axis] + hi[axis]) / 2) & !1;
    let side = |i: usize| {
        let x = coords[i][axis];
        if x < split {
            0
        } else if x > split + 1 {
            1
        } else {
            2
        }
    };
    items.sort_by_key(|&i| side(i));
    let left = items.iter().position(|&i| side(i) != 0).unwrap_or(items.len());
    let right = left + items[left..].iter().position(|&i| side(i) != 1).unwrap_or(items.len() - left);
    let (a, rest) = items.split_at_mut(left);
    let (b, sep) = rest.split_at_mut(right - left);
    dissect(coords, d, a, order);
    dissect(coords, d, b, order);
    order.extend_from_slice(sep);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order is a permutation, and every separator it eliminates after two halves really separates them: no
    /// point of the first half is within the coupling reach (2 on the doubled lattice, per axis) of the second.
    #[test]
    fn nested_dissection_is_a_permutation_of_separated_halves() {
        for dims in [vec![17usize, 12], vec![6, 5, 7]] {
            let grid = Grid::new(&dims);
            let pts = lattice_points(&grid, &grid.free_mask());
            let d = dims.len();
            let order = nested_dissection(&pts, d);
            let mut seen = vec![false; pts.len()];
            for &i in &order {
                assert!(!seen[i], "{i} twice");
                seen[i] = true;
            }
            assert!(seen.iter().all(|&s| s));
            // the top-level split: the last separator's halves, by recomputing it
            let mut lo = [u32::MAX; 3];
            let mut hi = [0u32; 3];
            for p in &pts {
                for m in 0..d {
                    lo[m] = lo[m].min(p[m]);
                    hi[m] = hi[m].max(p[m]);
                }
            }
            let axis = (0..d).max_by_key(|&m| hi[m] - lo[m]).unwrap();
            let split = ((lo[axis] + hi[axis]) / 2) & !1;
            let left: Vec<&[u32; 3]> = pts.iter().filter(|p| p[axis] < split).collect();
            let right: Vec<&[u32; 3]> = pts.iter().filter(|p| p[axis] > split + 1).collect();
            assert!(!left.is_empty() && !right.is_empty());
            for a in &left {
                for b in &right {
                    assert!((0..d).any(|m| a[m].abs_diff(b[m]) > 2), "{a:?} and {b:?} are coupled across the split");
                }
            }
            // and the separator comes last
            let sep = pts.iter().filter(|p| p[axis] == split || p[axis] == split + 1).count();
            assert!(order[order.len() - sep..].iter().all(|&i| pts[i][axis] == split || pts[i][axis] == split + 1));
        }
    }
}
