//! Compressed sparse row matrices: assembly from triplets, products, transposes and the Galerkin triple product
//! `P^T A P` that builds the coarse multigrid operators.
//!
//! Every operation is row-wise and sequential within a row, so results do not depend on the thread count.

use rayon::prelude::*;

/// A real sparse matrix in compressed sparse row form, column indices sorted within each row, no duplicates.
#[derive(Clone, Debug, PartialEq)]
pub struct Csr {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// Row start offsets into `cols`/`vals` (length `nrows + 1`).
    pub ptr: Vec<usize>,
    /// Column index of each stored entry.
    pub cols: Vec<usize>,
    /// Value of each stored entry.
    pub vals: Vec<f64>,
}

impl Csr {
    /// Assemble from `(row, col, value)` triplets; duplicates are summed (in a fixed order, so the sum is
    /// reproducible) and explicit zeros are kept.
    pub fn from_triplets(nrows: usize, ncols: usize, t: Vec<(usize, usize, f64)>) -> Csr {
        // bucket by row (stable: a row keeps the order its triplets came in), then a stable sort of each short row
        let mut start = vec![0usize; nrows + 1];
        for &(r, _, _) in &t {
            start[r + 1] += 1;
        }
        for i in 0..nrows {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        let mut bucketed = vec![(0usize, 0.0f64); t.len()];
        for (r, c, v) in t {
            bucketed[next[r]] = (c, v);
            next[r] += 1;
        }
        let mut ptr = Vec::with_capacity(nrows + 1);
        ptr.push(0);
        let mut cols = Vec::with_capacity(bucketed.len());
        let mut vals: Vec<f64> = Vec::with_capacity(bucketed.len());
        for r in 0..nrows {
            let row = &mut bucketed[start[r]..start[r + 1]];
            row.sort_by_key(|e| e.0);
            let first = cols.len();
            for &(c, v) in row.iter() {
                if cols.len() > first && cols.last() == Some(&c) {
                    *vals.last_mut().expect("an entry was pushed") += v;
                } else {
                    cols.push(c);
                    vals.push(v);
                }
            }
            ptr.push(cols.len());
        }
        Csr { nrows, ncols, ptr, cols, vals }
    }

    /// The identity of size `n`.
    pub fn identity(n: usize) -> Csr {
        Csr { nrows: n, ncols: n, ptr: (0..=n).collect(), cols: (0..n).collect(), vals: vec![1.0; n] }
    }

    /// `y = A x`.
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().with_min_len(4096).enumerate().for_each(|(i, yi)| {
            let mut s = 0.0;
            for k in self.ptr[i]..self.ptr[i + 1] {
                s += self.vals[k] * x[self.cols[k]];
            }
            *yi = s;
        });
    }

    /// `y = A^T x` (sequential scatter).
    pub fn matvec_t(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.nrows {
            let xi = x[i];
            if xi != 0.0 {
                for k in self.ptr[i]..self.ptr[i + 1] {
                    y[self.cols[k]] += self.vals[k] * xi;
                }
            }
        }
    }

    /// The transpose.
    pub fn transpose(&self) -> Csr {
        let mut cnt = vec![0usize; self.ncols + 1];
        for &c in &self.cols {
            cnt[c + 1] += 1;
        }
        for j in 0..self.ncols {
            cnt[j + 1] += cnt[j];
        }
        let mut next = cnt.clone();
        let mut cols = vec![0usize; self.cols.len()];
        let mut vals = vec![0.0; self.vals.len()];
        for i in 0..self.nrows {
            for k in self.ptr[i]..self.ptr[i + 1] {
                let c = self.cols[k];
                cols[next[c]] = i;
                vals[next[c]] = self.vals[k];
                next[c] += 1;
            }
        }
        Csr { nrows: self.ncols, ncols: self.nrows, ptr: cnt, cols, vals }
    }

    /// The product `A B` (Gustavson's row-by-row algorithm; rows in parallel, each row sequential).
    pub fn matmul(&self, b: &Csr) -> Csr {
        assert_eq!(self.ncols, b.nrows, "inner dimensions of a sparse product");
        let rows: Vec<(Vec<usize>, Vec<f64>)> = (0..self.nrows)
            .into_par_iter()
            .with_min_len(256)
            .map_init(
                || (vec![f64::NAN; b.ncols], Vec::<usize>::new()),
                |(acc, touched), i| {
                    touched.clear();
                    for k in self.ptr[i]..self.ptr[i + 1] {
                        let a = self.vals[k];
                        let r = self.cols[k];
                        for kk in b.ptr[r]..b.ptr[r + 1] {
                            let c = b.cols[kk];
                            if acc[c].is_nan() {
                                acc[c] = 0.0;
                                touched.push(c);
                            }
                            acc[c] += a * b.vals[kk];
                        }
                    }
                    touched.sort_unstable();
                    let vals: Vec<f64> = touched.iter().map(|&c| acc[c]).collect();
                    for &c in touched.iter() {
                        acc[c] = f64::NAN;
                    }
                    (touched.clone(), vals)
                },
            )
            .collect();
        let mut ptr = Vec::with_capacity(self.nrows + 1);
        ptr.push(0);
        let mut cols = Vec::new();
        let mut vals = Vec::new();
        for (c, v) in rows {
            cols.extend_from_slice(&c);
            vals.extend_from_slice(&v);
            ptr.push(cols.len());
        }
        Csr { nrows: self.nrows, ncols: b.ncols, ptr, cols, vals }
    }

    /// The Galerkin coarse operator `P^T A P`.
    pub fn galerkin(&self, p: &Csr) -> Csr {
        let ap = self.matmul(p);
        p.transpose().matmul(&ap)
    }

    /// `alpha A + beta B` for matrices of the same shape (row-wise merge of the sorted patterns).
    pub fn add(&self, alpha: f64, b: &Csr, beta: f64) -> Csr {
        assert!(self.nrows == b.nrows && self.ncols == b.ncols, "shapes of a sparse sum");
        let mut ptr = Vec::with_capacity(self.nrows + 1);
        ptr.push(0);
        let mut cols = Vec::with_capacity(self.cols.len().max(b.cols.len()));
        let mut vals = Vec::with_capacity(cols.capacity());
        for i in 0..self.nrows {
            let (mut ka, ea) = (self.ptr[i], self.ptr[i + 1]);
            let (mut kb, eb) = (b.ptr[i], b.ptr[i + 1]);
            while ka < ea || kb < eb {
                let ca = if ka < ea { self.cols[ka] } else { usize::MAX };
                let cb = if kb < eb { b.cols[kb] } else { usize::MAX };
                if ca == cb {
                    cols.push(ca);
                    vals.push(alpha * self.vals[ka] + beta * b.vals[kb]);
                    ka += 1;
                    kb += 1;
                } else if ca < cb {
                    cols.push(ca);
                    vals.push(alpha * self.vals[ka]);
                    ka += 1;
                } else {
                    cols.push(cb);
                    vals.push(beta * b.vals[kb]);
                    kb += 1;
                }
            }
            ptr.push(cols.len());
        }
        Csr { nrows: self.nrows, ncols: self.ncols, ptr, cols, vals }
    }

    /// The diagonal (zero where no entry is stored).
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.nrows)
            .map(|i| {
                (self.ptr[i]..self.ptr[i + 1]).find(|&k| self.cols[k] == i).map(|k| self.vals[k]).unwrap_or(0.0)
            })
            .collect()
    }

    /// A dense row-major copy (for coarse direct solves and tests).
    pub fn to_dense(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.nrows * self.ncols];
        for i in 0..self.nrows {
            for k in self.ptr[i]..self.ptr[i + 1] {
                d[i * self.ncols + self.cols[k]] += self.vals[k];
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_mul(a: &[f64], b: &[f64], n: usize, m: usize, l: usize) -> Vec<f64> {
        let mut c = vec![0.0; n * l];
        for i in 0..n {
            for k in 0..m {
                for j in 0..l {
                    c[i * l + j] += a[i * m + k] * b[k * l + j];
                }
            }
        }
        c
    }

    #[test]
    fn product_and_transpose_match_dense() {
        let a = Csr::from_triplets(3, 4, vec![(0, 1, 2.0), (0, 1, 1.0), (2, 3, -1.0), (1, 0, 4.0), (2, 0, 0.5)]);
        let b = Csr::from_triplets(4, 2, vec![(0, 0, 1.0), (1, 1, 3.0), (3, 0, 2.0), (3, 1, -2.0)]);
        let c = a.matmul(&b);
        assert_eq!(c.to_dense(), dense_mul(&a.to_dense(), &b.to_dense(), 3, 4, 2));
        let at = a.transpose();
        for i in 0..3 {
            for j in 0..4 {
                assert_eq!(a.to_dense()[i * 4 + j], at.to_dense()[j * 3 + i]);
            }
        }
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut y = [0.0; 3];
        a.matvec(&x, &mut y);
        assert_eq!(y, [-6.0, 4.0, -2.5]);
        let s2 = a.add(2.0, &a, -1.0);
        assert_eq!(s2.to_dense(), a.to_dense());
        let mut z = [0.0; 4];
        a.matvec_t(&[1.0, 1.0, 1.0], &mut z);
        assert_eq!(z, [4.5, 3.0, 0.0, -1.0]);
    }
}
