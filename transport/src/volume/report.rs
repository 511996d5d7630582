//! The report of a ball map ([`BallReport`]): the `--json` object of `monge ball` and the `.report` dict of
//! Python's `monge.ball_map`. Its field names and order are a stable interface; the fields keep the alphabetical
//! order the `--json` output always had (it was built as a JSON map, whose keys serde_json sorts).

use crate::unfold::UnfoldReport;
use super::{BallMethod, BallRecord, BallResult};
use serde::Serialize;

/// One entry of [`BallReport::history`] (a [`BallRecord`]; fields in alphabetical order).
#[derive(Clone, Debug, Serialize)]
pub struct BallHistoryEntry {
    /// `E_V` (3.4).
    pub energy: f64,
    /// Folded tets.
    pub folded_tets: usize,
    /// Iteration within the stage.
    pub iteration: usize,
    /// Seconds since the start of the map.
    pub seconds: f64,
    /// `"harmonic"`, `"vsem"` or `"vomt"`.
    pub stage: &'static str,
    /// Standard deviation of the volume ratios.
    pub stretch_std: f64,
    /// Transport cost `C(f)` (5.1).
    pub transport_cost: f64,
}

impl From<&BallRecord> for BallHistoryEntry {
    fn from(h: &BallRecord) -> Self {
        BallHistoryEntry {
            energy: h.energy,
            folded_tets: h.folded_tets,
            iteration: h.iteration,
            seconds: h.seconds,
            stage: h.stage,
            stretch_std: h.stretch_std,
            transport_cost: h.transport_cost,
        }
    }
}

/// The report of a map onto the ball ([`BallReport::new`]; fields in alphabetical order).
#[derive(Clone, Debug, Serialize)]
pub struct BallReport {
    /// The boundary sphere map's stretch energy excess.
    pub boundary_energy_excess: f64,
    /// The boundary sphere map's standard deviation of the area ratios.
    pub boundary_stretch_std: f64,
    /// `E_V` of the final map.
    pub energy: f64,
    /// The optimum of `E_V` for the image volume.
    pub energy_optimum: f64,
    /// Folded tets of the final map (after the unfolding stage).
    pub folded_tets: usize,
    /// Folded tets of the raw VSEM/VOMT map.
    pub folded_tets_raw: usize,
    /// The per-iteration log.
    pub history: Vec<BallHistoryEntry>,
    /// The input mesh's volume.
    pub input_volume: f64,
    /// Mean of the inverse volume ratios.
    pub inverse_stretch_mean: f64,
    /// Standard deviation of the inverse volume ratios.
    pub inverse_stretch_std: f64,
    /// Iterations of the method's own stage (`vsem` or `vomt`), its start not counted.
    pub iterations: usize,
    /// Linear solves that fell back to LU.
    pub lu_fallbacks: usize,
    /// `"vsem"` or `"vomt"`.
    pub method: &'static str,
    /// Tets of the mapped mesh (boundary tets removed).
    pub n_tets: usize,
    /// Vertices of the mapped mesh.
    pub n_vertices: usize,
    /// Linear solves by preconditioned CG.
    pub pcg_solves: usize,
    /// Tets with four boundary vertices removed before the map.
    pub removed_tets: usize,
    /// Seconds, as the caller timed them.
    pub seconds: f64,
    /// Mean of the volume ratios.
    pub stretch_mean: f64,
    /// Mean of the raw map's volume ratios.
    pub stretch_mean_raw: f64,
    /// Standard deviation of the volume ratios.
    pub stretch_std: f64,
    /// Standard deviation of the raw map's volume ratios.
    pub stretch_std_raw: f64,
    /// Transport cost `C(f)`.
    pub transport_cost: f64,
    /// What the unfolding stage did (`null` when it was off).
    pub unfold: Option<UnfoldReport>,
}

impl BallReport {
    /// The report of `r`, found by `method` in `seconds`.
    pub fn new(r: &BallResult, method: BallMethod, seconds: f64) -> BallReport {
        let stage = match method {
            BallMethod::Vsem => "vsem",
            BallMethod::Vomt => "vomt",
        };
        BallReport {
            boundary_energy_excess: r.boundary.energy_excess,
            boundary_stretch_std: r.boundary.stretch_std,
            energy: r.energy,
            energy_optimum: r.energy_optimum,
            folded_tets: r.folded_tets,
            folded_tets_raw: r.folded_tets_raw,
            history: r.history.iter().map(BallHistoryEntry::from).collect(),
            input_volume: r.input_volume,
            inverse_stretch_mean: r.inverse_stretch_mean,
            inverse_stretch_std: r.inverse_stretch_std,
            iterations: r.history.iter().filter(|h| h.stage == stage && h.iteration > 0).count(),
            lu_fallbacks: r.lu_fallbacks,
            method: stage,
            n_tets: r.mesh.tets.len(),
            n_vertices: r.mesh.vertices.len(),
            pcg_solves: r.pcg_solves,
            removed_tets: r.removed_tets,
            seconds,
            stretch_mean: r.stretch_mean,
            stretch_mean_raw: r.stretch_raw.0,
            stretch_std: r.stretch_std,
            stretch_std_raw: r.stretch_raw.1,
            transport_cost: r.transport_cost,
            unfold: r.unfold.clone(),
        }
    }
}
