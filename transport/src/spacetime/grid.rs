//! The staggered (MAC) space-time grid on `[0, 1] x [0, 1]^n`.
//!
//! Axis 0 is time, axes `1..=n` are space. Cells are numbered row-major with time slowest. A space-time
//! vector field `W = (rho, p)` (paper, equation (13)) lives on cell faces: component `a` on the faces normal to
//! axis `a`, so `rho` is sampled on the `nt + 1` time faces (time slices `t_j = j / nt`) and the momentum on
//! the spatial faces. The divergence (14) is then exact per cell, and the boundary fluxes (15) are face values.

use super::SpacetimeError;
pub(crate) use crate::linalg::reduce::{dot, sum_by};
use rayon::prelude::*;

/// Above this many entries the grid operators run in parallel (rayon); results do not depend on it.
pub(crate) const PAR_MIN: usize = 1 << 14;

/// A regular space-time grid of `shape[0]` time cells and `shape[1..]` space cells on the unit cube.
#[derive(Clone, Debug, PartialEq)]
pub struct SpaceTimeGrid {
    shape: Vec<usize>,
    h: Vec<f64>,
    strides: Vec<usize>,
    n_cells: usize,
}

impl SpaceTimeGrid {
    /// A grid of `nt` time cells and `space` cells along each space axis (1 to 3 space axes).
    pub fn new(nt: usize, space: &[usize]) -> Result<Self, SpacetimeError> {
        if space.is_empty() || space.len() > 3 {
            return Err(SpacetimeError::BadGrid(format!("{} space axes (1 to 3 supported)", space.len())));
        }
        let mut shape = vec![nt];
        shape.extend_from_slice(space);
        if shape.iter().any(|&n| n == 0) {
            return Err(SpacetimeError::BadGrid(format!("empty axis in shape {shape:?}")));
        }
        let n_cells = shape.iter().try_fold(1usize, |acc, &n| acc.checked_mul(n));
        let n_cells = match n_cells {
            Some(n) if n <= 1 << 31 => n,
            _ => return Err(SpacetimeError::BadGrid(format!("shape {shape:?} has too many cells"))),
        };
        let h = shape.iter().map(|&n| 1.0 / n as f64).collect();
        let strides = strides_of(&shape);
        Ok(SpaceTimeGrid { shape, h, strides, n_cells })
    }

    /// Cells per axis, time first.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }
    /// Cell widths per axis, `1 / shape[a]`.
    pub fn spacing(&self) -> &[f64] {
        &self.h
    }
    /// Number of axes (1 + space dimension).
    pub fn dims(&self) -> usize {
        self.shape.len()
    }
    /// Space dimension n.
    pub fn space_dims(&self) -> usize {
        self.shape.len() - 1
    }
    /// Number of time cells.
    pub fn nt(&self) -> usize {
        self.shape[0]
    }
    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }
    /// Number of cells of one time slice.
    pub fn n_space(&self) -> usize {
        self.strides[0]
    }
    /// Row-major cell strides.
    pub fn strides(&self) -> &[usize] {
        &self.strides
    }
    /// Space-time cell volume.
    pub fn cell_volume(&self) -> f64 {
        self.h.iter().product()
    }
    /// Space cell volume (area for n = 2).
    pub fn space_cell_volume(&self) -> f64 {
        self.h[1..].iter().product()
    }
    /// Number of faces normal to axis `a`.
    pub fn n_faces(&self, a: usize) -> usize {
        self.n_cells / self.shape[a] * (self.shape[a] + 1)
    }
    /// Coordinate of cell `c` along axis `a`.
    #[inline]
    pub fn coord(&self, c: usize, a: usize) -> usize {
        (c / self.strides[a]) % self.shape[a]
    }
    /// The face normal to axis `a` below cell `c` (the one above is this plus `strides()[a]`).
    #[inline]
    pub fn lower_face(&self, c: usize, a: usize) -> usize {
        c + c / (self.strides[a] * self.shape[a]) * self.strides[a]
    }
    /// The cells on either side of face `f` normal to axis `a` (`None` beyond the box), and the face's
    /// coordinate along `a` (0 ..= `shape[a]`).
    #[inline]
    pub fn face_cells(&self, f: usize, a: usize) -> (Option<usize>, Option<usize>, usize) {
        let s = self.strides[a];
        let n = self.shape[a];
        let block = (n + 1) * s;
        let q = f / block;
        let rem = f % block;
        let j = rem / s;
        let r = rem % s;
        let base = q * n * s + r;
        let below = if j > 0 { Some(base + (j - 1) * s) } else { None };
        let above = if j < n { Some(base + j * s) } else { None };
        (below, above, j)
    }
    /// Cell-centre coordinates of cell `c` (time first).
    pub fn centre(&self, c: usize) -> Vec<f64> {
        (0..self.dims()).map(|a| (self.coord(c, a) as f64 + 0.5) * self.h[a]).collect()
    }
}

pub(crate) fn strides_of(shape: &[usize]) -> Vec<usize> {
    let mut strides = vec![1; shape.len()];
    for a in (0..shape.len().saturating_sub(1)).rev() {
        strides[a] = strides[a + 1] * shape[a + 1];
    }
    strides
}

/// A space-time vector field on the faces of a [`SpaceTimeGrid`]: `comps[0]` is the density `rho` on the time
/// faces, `comps[a]` the momentum component `p_a` on the faces normal to space axis `a`.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceField {
    /// One array per axis, indexed like [`SpaceTimeGrid::n_faces`].
    pub comps: Vec<Vec<f64>>,
}

impl FaceField {
    /// The zero field.
    pub fn zeros(grid: &SpaceTimeGrid) -> Self {
        FaceField { comps: (0..grid.dims()).map(|a| vec![0.0; grid.n_faces(a)]).collect() }
    }
    /// Overwrite with `other`'s values (same grid), keeping this field's memory (the derived `clone_from`
    /// allocates anew).
    pub fn copy_from(&mut self, other: &FaceField) {
        for (x, y) in self.comps.iter_mut().zip(&other.comps) {
            x.copy_from_slice(y);
        }
    }
    /// `self += s * other`.
    pub fn axpy(&mut self, s: f64, other: &FaceField) {
        for (x, y) in self.comps.iter_mut().zip(&other.comps) {
            par_zip_mut(x, y, |xi, yi| *xi += s * yi);
        }
    }
    /// The plain sum of products over every face.
    pub fn dot(&self, other: &FaceField) -> f64 {
        self.comps.iter().zip(&other.comps).map(|(x, y)| dot(x, y)).sum()
    }
}

/// `f(i, &mut out[i])` for every index, in parallel for large arrays.
pub(crate) fn par_fill<F: Fn(usize, &mut f64) + Sync>(out: &mut [f64], f: F) {
    if out.len() < PAR_MIN {
        out.iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    } else {
        out.par_iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    }
}

fn par_zip_mut<F: Fn(&mut f64, f64) + Sync>(x: &mut [f64], y: &[f64], f: F) {
    if x.len() < PAR_MIN {
        x.iter_mut().zip(y).for_each(|(a, &b)| f(a, b));
    } else {
        x.par_iter_mut().zip(y.par_iter()).for_each(|(a, &b)| f(a, b));
    }
}

/// The coarse grids of the multilevel starts (Solver A's and the evolving solver's) keep at least this many cells
/// per space axis.
pub(crate) const MULTILEVEL_MIN_SPACE: usize = 16;

/// The field `w` of `coarse` carried to `fine`, whose cells are half as wide along every axis: the lowest-order
/// Raviart–Thomas interpolation, each component linear along its own axis and constant across the others. Every
/// fine cell then has its coarse parent's divergence (the differences along an axis are halved with the width),
/// so a divergence-free field stays divergence free, and the fluxes through `Gamma` stay zero.
pub(crate) fn prolong(coarse: &SpaceTimeGrid, fine: &SpaceTimeGrid, w: &FaceField) -> FaceField {
    debug_assert!(fine.shape().iter().zip(coarse.shape()).all(|(&f, &c)| f == 2 * c));
    let d = fine.dims();
    let face_strides = |g: &SpaceTimeGrid, a: usize| {
        let mut shape = g.shape().to_vec();
        shape[a] += 1;
        (strides_of(&shape), shape)
    };
    FaceField {
        comps: (0..d)
            .map(|a| {
                let (fs, fshape) = face_strides(fine, a);
                let (cs, _) = face_strides(coarse, a);
                let wa = &w.comps[a];
                let mut out = vec![0.0; fine.n_faces(a)];
                par_fill(&mut out, |f, o| {
                    let mut across = 0;
                    let mut along = 0;
                    for b in 0..d {
                        let i = (f / fs[b]) % fshape[b];
                        if b == a {
                            along = i;
                        } else {
                            across += i / 2 * cs[b];
                        }
                    }
                    let at = |j: usize| wa[across + j * cs[a]];
                    *o = if along % 2 == 0 { at(along / 2) } else { 0.5 * (at(along / 2) + at(along / 2 + 1)) };
                });
                out
            })
            .collect(),
    }
}

/// The space-time support as a set of active cells (the discrete `Omega = {Psi < 0}`).
#[derive(Clone, Debug, PartialEq)]
pub struct Support {
    /// `true` for the cells of the support.
    pub active: Vec<bool>,
}

impl Support {
    /// Every cell of the grid (the fixed box support of Benamou–Brenier).
    pub fn full(grid: &SpaceTimeGrid) -> Self {
        Support { active: vec![true; grid.n_cells()] }
    }
    /// The cells whose centre `(t, x)` satisfies `inside`.
    pub fn from_predicate<F: Fn(&[f64]) -> bool>(grid: &SpaceTimeGrid, inside: F) -> Self {
        Support { active: (0..grid.n_cells()).map(|c| inside(&grid.centre(c))).collect() }
    }
    /// The cells of time row `k` lying in the space set of time face `k` or `k + 1` (`faces(j, x)`, `x` a space
    /// cell centre): the support swept by a family of sampled space supports, one per time face.
    pub fn swept<F: Fn(usize, &[f64]) -> bool>(grid: &SpaceTimeGrid, faces: F) -> Self {
        Support {
            active: (0..grid.n_cells())
                .map(|c| {
                    let k = grid.coord(c, 0);
                    let x = &grid.centre(c)[1..];
                    faces(k, x) || faces(k + 1, x)
                })
                .collect(),
        }
    }
    /// The support on `coarse`, the grid coarsened by 2 along every axis of `grid`: a coarse cell is in when any
    /// of its children is. It contains every path of the fine support, so a problem feasible on the fine support
    /// stays feasible on the coarse one; a wall or hole thinner than two cells disappears from it. (Keeping only
    /// the coarse cells whose children are all in keeps such constraints but can cut a corridor; as the start of
    /// Solver A's multilevel iteration it also gave worse iterates on the evacuation example: BENCHMARKS.md.)
    ///
    /// ```
    /// use monge_transport::spacetime::grid::{SpaceTimeGrid, Support};
    /// let fine = SpaceTimeGrid::new(4, &[4]).unwrap();
    /// let coarse = SpaceTimeGrid::new(2, &[2]).unwrap();
    /// // Only the fine cell (t 0, x 1) is in: its parent (0, 0) is the one coarse cell kept.
    /// let s = Support { active: (0..16).map(|c| c == 1).collect() };
    /// assert_eq!(s.coarsened(&fine, &coarse).active, vec![true, false, false, false]);
    /// ```
    pub fn coarsened(&self, grid: &SpaceTimeGrid, coarse: &SpaceTimeGrid) -> Support {
        let mut active = vec![false; coarse.n_cells()];
        for c in (0..grid.n_cells()).filter(|&c| self.active[c]) {
            let parent: usize = (0..grid.dims()).map(|a| grid.coord(c, a) / 2 * coarse.strides()[a]).sum();
            active[parent] = true;
        }
        Support { active }
    }
    /// Number of active cells.
    pub fn count(&self) -> usize {
        self.active.iter().filter(|&&a| a).count()
    }
    /// Whether face `f` normal to axis `a` separates two active cells (a free unknown of the field).
    #[inline]
    pub fn is_interior(&self, grid: &SpaceTimeGrid, f: usize, a: usize) -> bool {
        match grid.face_cells(f, a) {
            (Some(b), Some(c), _) => self.active[b] && self.active[c],
            _ => false,
        }
    }
}

/// Per-cell divergence `sum_a (W_a(upper) - W_a(lower)) / h_a` (zero on inactive cells).
pub fn divergence(grid: &SpaceTimeGrid, support: &Support, w: &FaceField, out: &mut [f64]) {
    let d = grid.dims();
    par_fill(out, |c, o| {
        if !support.active[c] {
            *o = 0.0;
            return;
        }
        let mut s = 0.0;
        for a in 0..d {
            let lo = grid.lower_face(c, a);
            let hi = lo + grid.strides()[a];
            s += (w.comps[a][hi] - w.comps[a][lo]) / grid.spacing()[a];
        }
        *o = s;
    });
}

/// Gradient of a cell field on the interior faces (zero on every other face).
pub fn gradient(grid: &SpaceTimeGrid, support: &Support, phi: &[f64], out: &mut FaceField) {
    for a in 0..grid.dims() {
        let h = grid.spacing()[a];
        par_fill(&mut out.comps[a], |f, o| {
            *o = match grid.face_cells(f, a) {
                (Some(b), Some(c), _) if support.active[b] && support.active[c] => (phi[c] - phi[b]) / h,
                _ => 0.0,
            };
        });
    }
}

/// Cell average of component `a`: `(W_a(lower) + W_a(upper)) / 2`.
#[inline]
pub fn cell_average(grid: &SpaceTimeGrid, w: &FaceField, c: usize, a: usize) -> f64 {
    let lo = grid.lower_face(c, a);
    0.5 * (w.comps[a][lo] + w.comps[a][lo + grid.strides()[a]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every fine cell of a prolonged field has its coarse parent's divergence, whatever the field.
    #[test]
    fn prolonged_fields_keep_the_parent_divergence() {
        let coarse = SpaceTimeGrid::new(3, &[4, 5]).unwrap();
        let fine = SpaceTimeGrid::new(6, &[8, 10]).unwrap();
        let mut w = FaceField::zeros(&coarse);
        for (a, comp) in w.comps.iter_mut().enumerate() {
            comp.iter_mut().enumerate().for_each(|(f, x)| *x = ((f * 7919 + a * 104729) % 97) as f64 / 13.0 - 3.0);
        }
        let wf = prolong(&coarse, &fine, &w);
        let (mut dc, mut df) = (vec![0.0; coarse.n_cells()], vec![0.0; fine.n_cells()]);
        divergence(&coarse, &Support::full(&coarse), &w, &mut dc);
        divergence(&fine, &Support::full(&fine), &wf, &mut df);
        for c in 0..fine.n_cells() {
            let parent: usize = (0..3).map(|a| fine.coord(c, a) / 2 * coarse.strides()[a]).sum();
            assert!((df[c] - dc[parent]).abs() <= 1e-12 * dc[parent].abs().max(1.0), "cell {c}");
        }
        // The faces of the box carry the coarse values.
        assert_eq!(wf.comps[0][0], w.comps[0][0]);
        assert_eq!(wf.comps[0][fine.n_faces(0) - 1], w.comps[0][coarse.n_faces(0) - 1]);
    }
}
