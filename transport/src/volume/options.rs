//! The parameters of [`super::map_to_ball`] and the figures it reports.

use crate::unfold::{UnfoldOptions, UnfoldReport};
use crate::linalg::dirichlet::REUSE_THRESHOLD;
use crate::sphere::{self, SphereOptions};
use monge_geometry::mesh::TetMesh;

/// VSEM or VOMT.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BallMethod {
    /// Volume-/mass-preserving map (Algorithm 4.1), boundary by SEM.
    Vsem,
    /// Volume-/mass-preserving optimal transport map (Algorithm 5.1, FISTA (5.17)), boundary by AOMT.
    Vomt,
}

/// Parameters of [`map_to_ball`](super::map_to_ball).
#[derive(Clone, Debug)]
pub struct BallOptions {
    /// VSEM or VOMT.
    pub method: BallMethod,
    /// VSEM iterations `K` after the harmonic start (the paper: 5), also per VOMT projection.
    pub vsem_iterations: usize,
    /// VSEM iterations of the map VOMT starts from, when not `vsem_iterations` (`None`). A converged start makes
    /// the capped plain projected gradient fall from its first step on (`BENCHMARKS.md`, `vomt_curves`).
    pub start_vsem_iterations: Option<usize>,
    /// Outer VOMT iterations (the paper's practical setting: 2).
    pub vomt_iterations: usize,
    /// FISTA (5.17) in VOMT; otherwise the plain projected gradient (5.2).
    pub fista: bool,
    /// Stop VOMT at the first step whose projected map does not lower the cost, Algorithm 5.1's rule (default).
    /// `false` runs all `vomt_iterations` from each projected map, logs every cost, and returns the cheapest map
    /// met: the cost-against-iteration curves of the paper's Figures 6.4-6.5.
    pub stop_on_rise: bool,
    /// Cap on the VOMT step: `alpha = min(alpha_exact, s / L)` with `L = 2 max nu` the Lipschitz constant of the
    /// cost's gradient (Theorem 5.1 assumes `alpha <= 2/L`, i.e. `s <= 2`). `None` (default): the exact line
    /// search (5.2b) alone, which on the meshes of `data/` takes steps beyond `2/L`; the plain projected gradient
    /// then ends in a two-step cycle and FISTA climbs away from its best. With `Some(1.0)` the plain method falls
    /// monotonically after its first step, and FISTA reaches the cost the plain method ends at much sooner
    /// (Figures 6.4-6.5; `transport/tests/ball_maps.rs`; measured figures in `BENCHMARKS.md`). With `Some(2.0)` FISTA's
    /// extrapolation is unstable again.
    pub step_cap: Option<f64>,
    /// Remove tets with all four vertices on the boundary first.
    pub remove_boundary_tets: bool,
    /// Per-tet masses (mass-preserving variant); `None`: the tet volumes.
    pub masses: Option<Vec<f64>>,
    /// Relative `E_V` decrease below which VSEM stops early (0: run all `K` iterations unless `E_V` rises).
    pub tolerance: f64,
    /// Options of the boundary map (its method is set from `method`).
    pub sphere: SphereOptions,
    /// From this many interior vertices on, a Cholesky factor is kept and later VSEM steps are solved by CG
    /// preconditioned with it (refactoring when CG needs more than 60 iterations to reach a relative residual of
    /// 1e-12); below it every step is a fresh direct solve. Default `usize::MAX` (off): on the meshes of `data/` it
    /// was slower than refactoring (`BENCHMARKS.md`).
    pub factor_reuse_threshold: usize,
    /// The unfolding stage after VSEM/VOMT ([`UnfoldOptions`], the module `unfold`: Garanzha et al.'s
    /// foldover-free barrier on the vertices near the folds, boundary ones kept on the sphere); `None` keeps the raw map, folds and all.
    pub unfold: Option<UnfoldOptions>,
}

impl Default for BallOptions {
    fn default() -> Self {
        BallOptions {
            method: BallMethod::Vsem,
            vsem_iterations: 5,
            start_vsem_iterations: None,
            vomt_iterations: 2,
            fista: true,
            stop_on_rise: true,
            step_cap: None,
            remove_boundary_tets: true,
            masses: None,
            tolerance: 0.0,
            sphere: SphereOptions::default(),
            factor_reuse_threshold: REUSE_THRESHOLD,
            unfold: Some(UnfoldOptions::default()),
        }
    }
}

/// One entry of the per-iteration log.
#[derive(Clone, Debug, PartialEq)]
pub struct BallRecord {
    /// "harmonic", "vsem" or "vomt".
    pub stage: &'static str,
    /// Iteration within the stage.
    pub iteration: usize,
    /// `E_V` (3.4).
    pub energy: f64,
    /// Standard deviation of the volume ratios (see [`BallResult::stretch`]).
    pub stretch_std: f64,
    /// Folded tets.
    pub folded_tets: usize,
    /// Transport cost `C(f)` (5.1).
    pub transport_cost: f64,
    /// Seconds since the start of [`map_to_ball`](super::map_to_ball).
    pub seconds: f64,
}

/// A map onto the ball and its figures.
#[derive(Clone, Debug)]
pub struct BallResult {
    /// The mesh that was mapped: centred, scaled to volume `4 pi / 3`, boundary tets removed.
    pub mesh: TetMesh,
    /// Image of every vertex of `mesh`.
    pub positions: Vec<[f64; 3]>,
    /// Tet masses `mu` used (total `4 pi / 3`).
    pub masses: Vec<f64>,
    /// Volume of the input mesh before scaling.
    pub input_volume: f64,
    /// Tets removed because all four vertices were on the boundary.
    pub removed_tets: usize,
    /// Local volume distortion per tet: `(|f(tau)| / |f(M)|) / (mu(tau) / mu(M))`, the inverse of the stretch
    /// factor `sigma(tau) = mu(tau) / |f(tau)|` (2.3) with both totals normalised (1 everywhere for a volume-/
    /// mass-preserving map). Negative on folded tets.
    pub stretch: Vec<f64>,
    /// Mean of `stretch` over the tets.
    pub stretch_mean: f64,
    /// Standard deviation of `stretch` over the tets.
    pub stretch_std: f64,
    /// Mean of the stretch factors `sigma` of (2.3) themselves (`1 / stretch`; dominated by near-flat image tets).
    pub inverse_stretch_mean: f64,
    /// Standard deviation of `sigma`.
    pub inverse_stretch_std: f64,
    /// `E_V` (3.4).
    pub energy: f64,
    /// The smallest `E_V` any map with this image volume can have, `3 |f(M)|^2 / (2 mu(M))` (the minimum of
    /// (3.9), reached exactly by volume-/mass-preserving maps; `2 pi` when `|f(M)| = mu(M) = 4 pi / 3`). The
    /// image of a finite mesh is the polyhedron inscribed in the sphere, slightly smaller than the ball.
    pub energy_optimum: f64,
    /// Image tets with non-positive orientation (exact `orient3d`), after the unfolding stage.
    pub folded_tets: usize,
    /// Folded tets of the raw VSEM/VOMT map, before the unfolding stage.
    pub folded_tets_raw: usize,
    /// [`stretch_mean`](Self::stretch_mean) and [`stretch_std`](Self::stretch_std) of the raw map.
    pub stretch_raw: (f64, f64),
    /// What the unfolding stage did (`None` when it was off).
    pub unfold: Option<UnfoldReport>,
    /// Transport cost `C(f)` (5.1) against `mesh`.
    pub transport_cost: f64,
    /// Per-iteration log.
    pub history: Vec<BallRecord>,
    /// Figures of the boundary sphere map.
    pub boundary: sphere::SphereResult,
    /// Linear solves that fell back to LU.
    pub lu_fallbacks: usize,
    /// Interior solves done by CG preconditioned with an earlier factor (see
    /// [`BallOptions::factor_reuse_threshold`]).
    pub pcg_solves: usize,
    /// Wall-clock seconds: checks and preparation, boundary sphere map, interior (VSEM/VOMT) iterations, unfolding.
    pub timings: [f64; 4],
}

impl BallResult {
    /// The image mesh (same tets, image positions) with the stretch factors as a cell field `stretch`.
    pub fn image_mesh(&self) -> TetMesh {
        let mut m = TetMesh { vertices: self.positions.clone(), tets: self.mesh.tets.clone(), ..Default::default() };
        m.cell_data
            .scalars
            .push(monge_geometry::mesh::ScalarField { name: "stretch".into(), values: self.stretch.clone() });
        m
    }
}
