//! What the solver needs from a source measure: its restricted Laguerre cells (simplex-soup paper, (2.3)).

use super::error::SupportComponent;
use monge_geometry::restricted::CellIntegrals;

/// A source measure `mu` that can integrate over its restricted Laguerre cells `Lag_i(psi) = Pow_i(psi) ∩ K`.
///
/// Conventions are those of [`CellIntegrals`]: raising `psi_i` shrinks cell `i`; the Hessian coefficients are
/// `dG_i/dpsi_j` for `i != j`. Masses are in the oracle's own units (the solver normalises by
/// [`CellOracle::total_mass`]).
pub trait CellOracle: Sync {
    /// The error of [`CellOracle::integrate`].
    type Error: std::error::Error + Send + Sync + 'static;

    /// Mass, first moment, cost and Hessian coefficients of every cell at weights `psi`.
    fn integrate(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, Self::Error>;

    /// [`CellOracle::integrate`], or `None` when some cell is empty, known without integrating (a site hidden in the
    /// regular triangulation has no cell at all). The solver asks this of its trial steps: a trial with an empty
    /// cell fails the damping test (`min_i G_i >= epsilon0 > 0`) whatever the other cells are.
    fn integrate_unless_empty(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<Option<CellIntegrals>, Self::Error> {
        self.integrate(sites, psi).map(Some)
    }

    /// The total mass of the source, `mu(K)`.
    fn total_mass(&self) -> f64;

    /// The squared distance from `p` to the support `K` (for the initial weights of Proposition 25).
    fn squared_distance_to_support(&self, p: [f64; 3]) -> f64;

    /// The point of the support `K` closest to `p` and the centroid of a simplex it lies on, where the oracle can
    /// tell (the continuation's homotopy starts from these; see `semi_discrete::continuation`). `None` by default.
    fn closest_point(&self, p: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let _ = p;
        None
    }

    /// Distinct points spread over the support, one per simplex (their centroids), where the oracle has them: the
    /// continuation's homotopy starts from as many of them as there are targets. `None` by default.
    fn support_points(&self) -> Option<Vec<[f64; 3]>> {
        None
    }

    /// The connected components of the support in the sense of Definition 5 (simplices joined through
    /// facets, not through single points), or `None` when the oracle knows its support is connected.
    fn support_components(&self) -> Option<Vec<SupportComponent>> {
        None
    }

    /// A length scale of the support (its bounding-box diagonal), used to size the initial-weight perturbation.
    fn diameter(&self) -> f64;

    /// Whether the support is a volume (tetrahedra), whose cell adjacency is a 3D graph: [`LinearSolver::Auto`]
    /// then solves the Newton system by conjugate gradients rather than by a Cholesky factor.
    ///
    /// [`LinearSolver::Auto`]: super::LinearSolver::Auto
    fn volumetric(&self) -> bool {
        false
    }
}

impl<T: CellOracle + ?Sized> CellOracle for &T {
    type Error = T::Error;
    fn integrate(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, Self::Error> {
        (**self).integrate(sites, psi)
    }
    fn integrate_unless_empty(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<Option<CellIntegrals>, Self::Error> {
        (**self).integrate_unless_empty(sites, psi)
    }
    fn total_mass(&self) -> f64 {
        (**self).total_mass()
    }
    fn squared_distance_to_support(&self, p: [f64; 3]) -> f64 {
        (**self).squared_distance_to_support(p)
    }
    fn closest_point(&self, p: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        CellOracle::closest_point(*self, p)
    }
    fn support_points(&self) -> Option<Vec<[f64; 3]>> {
        (**self).support_points()
    }
    fn support_components(&self) -> Option<Vec<SupportComponent>> {
        (**self).support_components()
    }
    fn diameter(&self) -> f64 {
        (**self).diameter()
    }
    fn volumetric(&self) -> bool {
        (**self).volumetric()
    }
}
