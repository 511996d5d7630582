//! The report of a sphere map ([`SphereReport`]): the `--json` object of `monge sphere` and the `.report` dict of
//! Python's `monge.sphere_map`. Its field names and order are a stable interface; the fields keep the alphabetical
//! order the `--json` output always had (it was built as a JSON map, whose keys serde_json sorts).

use super::{SphereMethod, SphereRecord, SphereResult};
use crate::unfold::UnfoldReport;
use monge_geometry::mesh::TriMesh;
use serde::Serialize;

/// One entry of [`SphereReport::history`] (a [`SphereRecord`]; fields in alphabetical order).
#[derive(Clone, Debug, Serialize)]
pub struct SphereHistoryEntry {
    /// Conformal energy excess (linear, cem) or stretch energy excess (sem, aomt).
    pub energy: f64,
    /// Iteration within the stage (0 for the stage's start).
    pub iteration: usize,
    /// `"linear"`, `"cem"`, `"sem"` or `"aomt"`.
    pub stage: &'static str,
    /// Transport cost `C(S)` (aomt only, `None` otherwise).
    pub transport_cost: Option<f64>,
}

impl From<&SphereRecord> for SphereHistoryEntry {
    fn from(h: &SphereRecord) -> Self {
        SphereHistoryEntry {
            energy: h.energy,
            iteration: h.iteration,
            stage: h.stage,
            transport_cost: if h.cost.is_finite() { Some(h.cost) } else { None },
        }
    }
}

/// The report of a map onto the sphere ([`SphereReport::new`]; fields in alphabetical order).
#[derive(Clone, Debug, Serialize)]
pub struct SphereReport {
    /// The stretch energy excess `E_S - A` (0 when area-preserving).
    pub energy: f64,
    /// Image triangles with non-positive orientation (after unfolding).
    pub folded_triangles: usize,
    /// The same before unfolding.
    pub folded_triangles_raw: usize,
    /// The energy/cost log.
    pub history: Vec<SphereHistoryEntry>,
    /// Iterations of the method's own stage (`sem` or `aomt`), its start not counted.
    pub iterations: usize,
    /// `"sem"` or `"aomt"`.
    pub method: &'static str,
    /// Triangles of the mapped surface.
    pub n_triangles: usize,
    /// Vertices of the mapped surface.
    pub n_vertices: usize,
    /// Seconds, as the caller timed them.
    pub seconds: f64,
    /// Mean of the area ratios.
    pub stretch_mean: f64,
    /// [`stretch_mean`](Self::stretch_mean) before unfolding.
    pub stretch_mean_raw: f64,
    /// Standard deviation of the area ratios.
    pub stretch_std: f64,
    /// [`stretch_std`](Self::stretch_std) before unfolding.
    pub stretch_std_raw: f64,
    /// Transport cost against the normalised surface.
    pub transport_cost: f64,
    /// What the unfolding did (`null` when it was off).
    pub unfold: Option<UnfoldReport>,
}

impl SphereReport {
    /// The report of `r`, the map of `mesh` by `method`, found in `seconds`.
    pub fn new(r: &SphereResult, mesh: &TriMesh, method: SphereMethod, seconds: f64) -> SphereReport {
        let stage = match method {
            SphereMethod::Sem => "sem",
            SphereMethod::Aomt => "aomt",
        };
        SphereReport {
            energy: r.energy_excess,
            folded_triangles: r.folded_triangles,
            folded_triangles_raw: r.folded_triangles_raw,
            history: r.history.iter().map(SphereHistoryEntry::from).collect(),
            iterations: r.history.iter().filter(|h| h.stage == stage && h.iteration > 0).count(),
            method: stage,
            n_triangles: mesh.triangles.len(),
            n_vertices: mesh.vertices.len(),
            seconds,
            stretch_mean: r.stretch_mean,
            stretch_std: r.stretch_std,
            stretch_mean_raw: r.stretch_raw.0,
            stretch_std_raw: r.stretch_raw.1,
            transport_cost: r.transport_cost,
            unfold: r.unfold.clone(),
        }
    }
}
