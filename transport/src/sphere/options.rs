//! The parameters of [`super::map_to_sphere`] and the figures it reports.

use crate::unfold::{UnfoldOptions, UnfoldReport};

/// Which spherical map to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SphereMethod {
    /// Area-preserving: linear map, CEM, then SEM.
    Sem,
    /// Area-preserving optimal transport: SEM, then projected gradient with FISTA and SEM as the projection.
    Aomt,
}

/// Parameters of [`map_to_sphere`](super::map_to_sphere).
#[derive(Clone, Debug)]
pub struct SphereOptions {
    /// SEM or AOMT.
    pub method: SphereMethod,
    /// Maximal CEM iterations (the note: about 20).
    pub cem_iterations: usize,
    /// Radius of the free set in CEM (1.2).
    pub cem_radius: f64,
    /// Maximal SEM iterations (the note: up to about 50).
    pub sem_iterations: usize,
    /// Radius of the free set in SEM (1.3).
    pub sem_radius: f64,
    /// Relative energy decrease below which CEM/SEM stop.
    pub tolerance: f64,
    /// Outer AOMT iterations.
    pub aomt_iterations: usize,
    /// SEM iterations per AOMT projection.
    pub aomt_sem_iterations: usize,
    /// FISTA acceleration (5.17) in AOMT (otherwise the plain projected gradient).
    pub fista: bool,
    /// Unfold the final map when a triangle is flipped ([`crate::unfold`]: the cones over the triangles from the
    /// centre under the foldover-free barrier, the vertices sliding on the sphere); `None` keeps the raw map.
    pub unfold: Option<UnfoldOptions>,
}

impl Default for SphereOptions {
    fn default() -> Self {
        SphereOptions {
            method: SphereMethod::Sem,
            cem_iterations: 20,
            cem_radius: 1.2,
            sem_iterations: 50,
            sem_radius: 1.3,
            tolerance: 1e-6,
            aomt_iterations: 10,
            aomt_sem_iterations: 10,
            fista: true,
            unfold: Some(UnfoldOptions::default()),
        }
    }
}

/// One entry of the energy/cost log.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereRecord {
    /// "linear", "cem", "sem" or "aomt".
    pub stage: &'static str,
    /// Iteration within the stage (0 for the stage's start).
    pub iteration: usize,
    /// Conformal energy excess (linear, cem) or stretch energy excess (sem, aomt).
    pub energy: f64,
    /// Transport cost `C(S)` (aomt only, NaN otherwise).
    pub cost: f64,
}

/// A spherical map and its figures.
#[derive(Clone, Debug)]
pub struct SphereResult {
    /// Image of every vertex on the unit sphere.
    pub positions: Vec<[f64; 3]>,
    /// Stretch energy excess `E_S - A` of the final map (0 when area-preserving).
    pub energy_excess: f64,
    /// Mean of the area ratios `(|f(tau)| / |f(M)|) / (|tau| / |M|)`.
    pub stretch_mean: f64,
    /// Standard deviation of the area ratios.
    pub stretch_std: f64,
    /// Image triangles with non-positive orientation seen from the centre (decided exactly), after unfolding.
    pub folded_triangles: usize,
    /// The same for the raw map (before unfolding).
    pub folded_triangles_raw: usize,
    /// [`stretch_mean`](Self::stretch_mean) and [`stretch_std`](Self::stretch_std) of the raw map.
    pub stretch_raw: (f64, f64),
    /// What the unfolding did (`None` when [`SphereOptions::unfold`] is off).
    pub unfold: Option<UnfoldReport>,
    /// Transport cost `sum m_v |S_v - V_v|^2` against the normalised surface (area 4 pi, centred).
    pub transport_cost: f64,
    /// Energy/cost log.
    pub history: Vec<SphereRecord>,
    /// Which factorizations the solves used (count of LU fallbacks).
    pub lu_fallbacks: usize,
}
