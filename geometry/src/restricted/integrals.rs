//! What the restricted Laguerre cells give the OT solver: per-site integrals and the sparse Hessian.
//!
//! Conventions (simplex-soup paper, Section 3 and formula (3.4)): the Laguerre cell of site `i` is
//! `Lag_i(psi) = {x in K : |x - y_i|^2 + psi_i <= |x - y_j|^2 + psi_j for all j}`, so raising `psi_i` shrinks cell `i`.
//! `G_i(psi) = integral of rho over Lag_i(psi)`; for `j != i`, `dG_i/dpsi_j = coefficient(i, j) >= 0`, the
//! density-weighted measure of `Lag_i ∩ Lag_j ∩ sigma` summed over simplices, each divided by
//! `2 |Pi_sigma(y_i - y_j)|`; and `dG_i/dpsi_i = -sum_j coefficient(i, j)`.

/// One off-diagonal entry of the Hessian `DG(psi)`: `dG_i/dpsi_j = dG_j/dpsi_i = coefficient`, with `i < j`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interface {
    /// The smaller site index.
    pub i: u32,
    /// The larger site index.
    pub j: u32,
    /// `sum over simplices sigma of (integral of rho over Lag_i ∩ Lag_j ∩ sigma) / (2 |Pi_sigma(y_i - y_j)|)`.
    pub coefficient: f64,
}

/// Per-site integrals of the density over the restricted Laguerre cells, and the Hessian's off-diagonal entries.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellIntegrals {
    /// `mass[i]`: the integral of rho over `Lag_i` (the cell's mass, `G_i(psi)`).
    pub mass: Vec<f64>,
    /// `moment[i]`: the integral of `rho(x) x` over `Lag_i`; the centroid is `moment[i] / mass[i]`.
    pub moment: Vec<[f64; 3]>,
    /// `cost[i]`: the integral of `rho(x) |x - y_i|^2` over `Lag_i` (its transport cost).
    pub cost: Vec<f64>,
    /// The Hessian's off-diagonal entries, sorted by `(i, j)`, each pair once, only non-zero coefficients.
    pub hessian: Vec<Interface>,
}

impl CellIntegrals {
    /// Integrals for `n` sites, all zero.
    pub fn zeros(n: usize) -> CellIntegrals {
        CellIntegrals { mass: vec![0.0; n], moment: vec![[0.0; 3]; n], cost: vec![0.0; n], hessian: Vec::new() }
    }

    /// The number of sites.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// Whether there are no sites.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// The centroid of cell `i` (its first moment over its mass), or `None` for an empty cell.
    pub fn centroid(&self, i: usize) -> Option<[f64; 3]> {
        let m = self.mass[i];
        (m > 0.0).then(|| {
            let c = self.moment[i];
            [c[0] / m, c[1] / m, c[2] / m]
        })
    }

    /// The total transport cost `sum_i integral over Lag_i of rho |x - y_i|^2`.
    pub fn transport_cost(&self) -> f64 {
        self.cost.iter().sum()
    }
}
