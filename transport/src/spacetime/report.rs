//! What the space-time solvers tell their callers: the report of a solve (the `--json` object of
//! `monge spacetime`, the `.report` dict of the Python `monge.spacetime`; its field names and order are a stable
//! interface) and the progress they report while they run.

use super::descent::Solution;
use super::evolving::EvolvingSolution;
use serde::Serialize;

/// One progress report of a space-time solver, passed to the `progress` callback of
/// [`solve_bb_with_progress`](super::bb::solve_bb_with_progress),
/// [`solve_fixed_support_with_progress`](super::descent::solve_fixed_support_with_progress) and
/// [`solve_evolving_with_progress`](super::evolving::solve_evolving_with_progress).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpacetimeProgress {
    /// `"bb"` (every 10 Douglas–Rachford iterations of the finest level), `"descent"` (every iteration of the
    /// fixed-support descent) or `"support"` (every support update of the evolving solver).
    pub phase: &'static str,
    /// The Douglas–Rachford or descent iteration (from 0), or the support update (from 1): increasing within a
    /// solve.
    pub iteration: usize,
    /// The action: of the iterate (bb), after the step (descent), or after the stage that decided the update
    /// (support).
    pub action: f64,
    /// The coupling residual `||V - I U||` (bb) or the relative stationarity (descent); `None` for a support
    /// update.
    pub stationarity: Option<f64>,
    /// Cells of the support after the update (support updates only).
    pub support_cells: Option<usize>,
}

/// The report of a space-time solve ([`SpacetimeReport::new`]), serialised field by field in this order.
#[derive(Clone, Debug, Serialize)]
pub struct SpacetimeReport {
    /// The action `int_0^1 int rho |v|^2 / 2` (unit mass).
    pub action: f64,
    /// `W2^2 = 2 * action`.
    pub w2_squared: f64,
    /// Outer iterations.
    pub iterations: usize,
    /// Whether the solver's stopping rule was met before its cap (else the CLI's exit code is 4).
    pub converged: bool,
    /// `||d_t rho + div p||` (L2 over the space-time support).
    pub continuity_residual: f64,
    /// Max-norm of the difference between the time-face densities and the end densities.
    pub endpoint_mismatch: f64,
    /// The final stationarity (Solver B) or coupling residual (Solver A).
    pub stationarity: f64,
    /// Seconds, as the caller timed them.
    pub seconds: f64,
    /// The space-time grid's cells per axis, time first.
    pub grid: Vec<usize>,
    /// The solver that ran: `"bb"`, `"fixed"`, `"evolving"` or `"evolving-descent"`.
    pub method: String,
    /// The method asked for: the same, or `"auto"` (the CLI's default) when it chose `method`.
    pub requested_method: String,
    /// Evolving methods only: cells of the final support.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_cells: Option<usize>,
    /// Evolving methods only: cells of the initial support.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_support_cells: Option<usize>,
    /// Evolving methods only: the support updates made (the solves, for `"evolving"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support_updates: Option<usize>,
    /// Grids solved, coarse levels included (the evolving methods and bb; 1 without multilevel).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub levels: Option<usize>,
}

impl SpacetimeReport {
    /// The report of `sol`, found by `method` in `seconds`; `evolved` is the evolving solver's whole result (for
    /// its support figures and levels), `levels` the grids Solver A solved
    /// ([`grid_levels`](super::bb::grid_levels)), used when `evolved` is `None`.
    pub fn new(
        sol: &Solution,
        method: &str,
        seconds: f64,
        evolved: Option<&EvolvingSolution>,
        levels: Option<usize>,
    ) -> SpacetimeReport {
        SpacetimeReport {
            action: sol.action,
            w2_squared: sol.w2_squared,
            iterations: sol.iterations,
            converged: sol.converged,
            continuity_residual: sol.continuity_residual,
            endpoint_mismatch: sol.endpoint_mismatch,
            stationarity: sol.stationarity,
            seconds,
            grid: sol.grid.shape().to_vec(),
            method: method.to_string(),
            requested_method: method.to_string(),
            support_cells: evolved.map(|e| e.support.count()),
            initial_support_cells: evolved.map(|e| e.initial_support.count()),
            support_updates: evolved.map(|e| e.history.len()),
            levels: evolved.map(|e| e.levels).or(levels),
        }
    }
}
