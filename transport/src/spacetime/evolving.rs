//! Solver B with an evolving support: the joint descent on `W` and on the swept surface `Gamma` (paper, Sections
//! 3.4.4 and 3.4.5), the support kept as the level set `Omega = {Psi < 0}` of [`levelset`](super::levelset).
//!
//! The loop, after the paper's recommendation to optimise `W` on the initial support first (Section 3.4.5):
//!
//! 1. **Initial support.** `Psi(t, x) = (1 - t) d_0(x) + t d_1(x)` with `d_i` the signed distance of the support of
//!    `rho_i` (the linear interpolation of the two end curves), or the space-time convex hull of the two
//!    supports. The end supports are always in it at their time rows, forbidden cells (Section 4.2) never,
//!    required cells always. A start cut in pieces by forbidden cells is widened layer by layer until every piece
//!    carries equal masses; cells where the Laplace field (32)–(33) flows backwards in time leave it.
//! 2. **Field on the support.** The fixed-support descent of [`descent`](super::descent) (Neumann projection (27)),
//!    warm-started from the previous field.
//! 3. **Flux through `Gamma`.** The paper's Dirichlet update (30)–(31) releases the zero-flux condition on
//!    `Gamma` so that the descent develops a flux `W . N` through it, and `Gamma` is then moved where it does.
//!    Here the condition is released one cell further out: the band of cells sharing a face with the support
//!    (and not forbidden) joins the domain, seeded with a small fraction of the domain's Laplace field (a descent
//!    cannot move mass into an exactly empty cell, which sits on the edge `rho = 0` of the feasible set), and a
//!    stage of the descent runs on it. The flux it sends through the old `Gamma` is the mass it moves into band
//!    cells. Posing the Dirichlet data on `Gamma` itself gives no usable speed: with `W . N = 0`, the transport
//!    equation (30) makes the tangential derivative of `phi = -alpha` along `W` equal `W . V`, so the speed (36)
//!    `W . (V - grad phi)` vanishes on `Gamma` before the step.
//! 4. **Boundary velocity (36).** `F > 0` (growth) on band cells whose density the stage multiplied (the descent
//!    drains a band cell the optimum leaves empty), `F < 0` on cells of `Gamma` it emptied: the sign of the flux
//!    through that stretch of `Gamma`. `Psi` is advanced by one cell width with Godunov's upwind scheme and
//!    reinitialised as a signed distance, so the support moves as a surface (no isolated cells join or leave, and
//!    small protrusions do not break off, the point of Section 4.1).
//! 5. The stage's field is carried to the new support, the mass left in the band cells that did not join routed
//!    back by one density-weighted Neumann projection (then an exact unweighted one); when that leaves a negative
//!    density, the removals are refused and only the additions kept. A support that stops moving is tested again
//!    with a stage four times longer (not on the refined levels of [`EvolvingOptions::multilevel`]), then the loop
//!    ends and a last fixed-support descent polishes the field, cells the mass has not reached being seeded first
//!    (or dropped, when nothing can reach them).
//!
//! Adding cells never raises the optimal action (a larger feasible set) and cells leave only when empty;
//! [`EvolvingSolution::history`] records the action of every stage. The stages are inexact (short descents), so
//! that record need not decrease at every line.

use super::density::Density;
use super::descent::{solve_fixed_support_from, DescentOptions, Problem, Solution, DENSITY_FLOOR_EVOLVING};
use super::grid::{
    cell_average, divergence, gradient, prolong, FaceField, SpaceTimeGrid, Support, MULTILEVEL_MIN_SPACE,
};
use super::levelset::{advance, reinitialise, signed_distance, LevelGrid};
use super::poisson::{Cycle, Lateral, PoissonSolver};
use super::report::SpacetimeProgress;
use super::SpacetimeError;
use std::time::Instant;

/// How the initial support is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialSupport {
    /// The linear interpolation `(1 - t) d_0 + t d_1` of the end supports' signed distances; when it is not one
    /// balanced piece (end supports far apart compared with their size), the convex hull instead.
    InterpolatedDistance,
    /// The space-time convex hull of `supp rho_0 x {0}` and `supp rho_1 x {1}`.
    ConvexHull,
    /// A given support (it must contain the end supports at the first and last time rows).
    Given(Support),
}

/// Options of [`solve_evolving`].
#[derive(Clone, Debug)]
pub struct EvolvingOptions {
    /// Support updates at most.
    pub max_updates: usize,
    /// The fixed-support descent of each stage (its iteration limit is per stage).
    pub stage: DescentOptions,
    /// The final polish on the last support.
    pub polish: DescentOptions,
    /// The initial support.
    pub initial: InitialSupport,
    /// Space-time cells that may never be in the support (Section 4.2.1), `None` for none.
    pub forbidden: Option<Vec<bool>>,
    /// Space-time cells that must stay in the support, `None` for none. The support keeps them; mass goes there
    /// only where the descent takes it. Those outside the interpolated start, or where the start field would flow
    /// backwards in time, start empty, and a descent leaves out the ones still empty (at `rho = 0` every step that
    /// moves mass next to them would be refused), unless leaving them out would cut every path of the start: then
    /// the flow starts through them.
    pub required: Option<Vec<bool>>,
    /// A cell on `Gamma` leaves the support when a stage drains it (divides its density by 4) below this fraction
    /// of the support's mean density. (A band cell joins when a stage multiplies its seeded density by 4.)
    pub threshold: f64,
    /// Start from the support and field found on the grid coarsened by 2 along every axis (recursively, while the
    /// coarse grid keeps at least `MULTILEVEL_MIN_SPACE` cells per space axis and 4 time cells, all sizes even):
    /// the coarse support refined, the coarse field carried over divergence free (Raviart–Thomas interpolation),
    /// one support test per refined level instead of two, and coarse polishes a stage long. Ignored with masks or
    /// a given start.
    /// On the disk translation (`examples/evolving_profile.rs`) it was faster and closer in W2^2, but its support
    /// is much larger (measured: BENCHMARKS.md, 'Figures moved from the code'): the refined start overshoots by up
    /// to a coarse cell, and removing those cells is refused (routing their little mass back leaves a negative
    /// density). Hence off by default.
    pub multilevel: bool,
}

impl Default for EvolvingOptions {
    fn default() -> Self {
        EvolvingOptions {
            max_updates: 40,
            // Stages only have to show where mass wants to go: short, and with looser Poisson solves (the field
            // is made exactly divergence free again at every support update and polished at the end).
            stage: DescentOptions {
                max_iter: 60,
                tol: 1e-3,
                poisson_tol: 1e-6,
                continuity_tol: 1e-4,
                density_floor: DENSITY_FLOOR_EVOLVING,
                cycle: EVOLVING_CYCLE,
                ..Default::default()
            },
            polish: DescentOptions {
                density_floor: DENSITY_FLOOR_EVOLVING,
                cycle: EVOLVING_CYCLE,
                ..Default::default()
            },
            initial: InitialSupport::InterpolatedDistance,
            forbidden: None,
            required: None,
            threshold: 0.02,
            multilevel: false,
        }
    }
}

/// One support update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportUpdate {
    /// Action of the field after the stage that decided this update.
    pub action: f64,
    /// Cells of the support after the update.
    pub cells: usize,
    /// Cells that joined.
    pub added: usize,
    /// Cells that left.
    pub removed: usize,
}

/// The result of [`solve_evolving`].
#[derive(Clone, Debug)]
pub struct EvolvingSolution {
    /// The field, its figures and the support it lives on (`solution.support`: the final support here, the last
    /// domain for [`solve_active`](super::active::solve_active)).
    pub solution: Solution,
    /// The support found: the final support here; the cells the mass occupies for
    /// [`solve_active`](super::active::solve_active).
    pub support: Support,
    /// The level set of the final support (negative inside), a signed distance, per cell.
    pub psi: Vec<f64>,
    /// The initial support.
    pub initial_support: Support,
    /// Which initial support was used (the fallback of [`InitialSupport::InterpolatedDistance`] shows here).
    pub initial: InitialSupport,
    /// One line per support update (of this grid; the coarse levels' are not kept).
    pub history: Vec<SupportUpdate>,
    /// Grids solved: 1, plus the coarse levels of the multilevel start.
    pub levels: usize,
}

/// Solver B with the support evolving: optimal transport from `from` to `to` on `nt` time cells with the
/// support found by the joint descent (module documentation).
///
/// ```
/// use monge_transport::spacetime::evolving::{solve_evolving, EvolvingOptions};
/// use monge_transport::spacetime::Density;
/// // An interval of half-width 0.1 moved by 0.25: the interpolated start is the exact (oblique) support here.
/// let from = Density::ball(&[64], &[0.3], 0.1).unwrap();
/// let to = Density::ball(&[64], &[0.55], 0.1).unwrap();
/// let sol = solve_evolving(&from, &to, 16, &EvolvingOptions::default()).unwrap();
/// assert!((sol.solution.w2_squared - 0.0625).abs() < 1e-3);
/// ```
pub fn solve_evolving(
    from: &Density,
    to: &Density,
    nt: usize,
    opts: &EvolvingOptions,
) -> Result<EvolvingSolution, SpacetimeError> {
    solve_evolving_with_progress(from, to, nt, opts, &mut |_| {})
}

/// [`solve_evolving`], calling `progress` after every support update of the finest grid with the update's
/// number (from 1), the action of the stage that decided it and the support's cells (phase `"support"`).
pub fn solve_evolving_with_progress(
    from: &Density,
    to: &Density,
    nt: usize,
    opts: &EvolvingOptions,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<EvolvingSolution, SpacetimeError> {
    let start = Instant::now();
    if !(opts.threshold > 0.0 && opts.threshold < 1.0) {
        return Err(SpacetimeError::BadParameter(format!("threshold {} is not in (0, 1)", opts.threshold)));
    }
    // The problem on the full box gives the grid and the normalised end densities.
    let boxed = Problem::new(from, to, nt, None)?;
    let g = boxed.grid.clone();
    let n = g.n_cells();
    let pinned = Pins::new(&g, &boxed, opts.forbidden.as_ref(), opts.required.as_ref())?;
    let coarse = coarse_support(from, to, nt, opts)?;
    let levels = coarse.as_ref().map_or(1, |c| c.levels + 1);
    let (mut psi, initial, coarse_field) = match coarse {
        Some(c) => {
            (signed_distance(&LevelGrid { shape: g.shape(), h: g.spacing() }, &c.support.active), c.initial, Some(c.w))
        }
        None => {
            let (psi, initial) = initial_level_set(&g, &boxed, &opts.initial, &pinned)?;
            (psi, initial, None)
        }
    };
    let lg = LevelGrid { shape: g.shape(), h: g.spacing() };
    let mut support = pinned.apply(&psi);
    // A start cut in pieces by forbidden cells (or one whose pieces carry unequal masses) is widened cell layer by
    // cell layer until every piece balances: the layers go round the obstacles.
    let mut problem = Problem { support: support.clone(), ..boxed.clone() };
    let mut widened = false;
    while let Err(e) = problem.check_support() {
        let band = band_of(&g, &support, &pinned);
        if band.is_empty() || !matches!(e, SpacetimeError::Unbalanced { .. }) {
            return Err(e);
        }
        band.iter().for_each(|&c| support.active[c] = true);
        problem.support = support.clone();
        widened = true;
    }
    // The Laplace field (32)–(33) can flow backwards in time near obstacles (a cell with a negative density and
    // moving mass, an infinite action): such cells leave the start, and the evolution may take them back.
    // Required cells outside the interpolated support, and those the Laplace field would leave non-positive, stay
    // in the support but empty, outside the flow (see `seeded`).
    let asked = |c: usize| opts.required.as_ref().map_or(false, |r| r[c]);
    let mut flow = Support { active: (0..n).map(|c| support.active[c] && !(asked(c) && psi[c] >= 0.0)).collect() };
    // Unless the flow cannot pass without them: where the required cells are all the start has at some time (a
    // start that leaves a time row empty, joined only by the pins), leaving them out cuts every path, and the flow
    // goes through them.
    if (Problem { support: flow.clone(), ..boxed.clone() }).check_support().is_err() {
        flow = support.clone();
    }
    let start_field = loop {
        let fp = Problem { support: flow.clone(), ..boxed.clone() };
        let ps = PoissonSolver::with_cycle(&g, &flow, Lateral::Neumann, None, EVOLVING_CYCLE)?;
        let (laplace, _) = super::descent::initial_field(&fp, &ps, opts.stage.poisson_tol)?;
        // (Cells pinned by the end densities stay, as before: they carry mass.)
        let bad: Vec<usize> = (0..n)
            .filter(|&c| flow.active[c] && (asked(c) || !pinned.required[c]) && cell_average(&g, &laplace, c, 0) <= 0.0)
            .collect();
        if bad.is_empty() {
            // The coarse level's field, carried to this grid, is a far better start than the Laplace field.
            let prolonged =
                coarse_field.as_ref().filter(|_| flow == support).and_then(|w| restrict(&g, &flow, w, &boxed).ok());
            break prolonged.unwrap_or(laplace);
        }
        for &c in &bad {
            flow.active[c] = false;
            if !asked(c) {
                support.active[c] = false;
                widened = true;
            }
        }
        Problem { support: flow.clone(), ..boxed.clone() }.check_support()?;
        problem.support = support.clone();
    };
    if widened {
        psi = signed_distance(&lg, &support.active);
    }
    let initial_support = support.clone();
    let stage0 =
        solve_fixed_support_from(&flowing(&g, &problem, &start_field, &asked), Some(start_field), &opts.stage)?;
    let mut w = stage0.w;
    let mut poisson_iterations = stage0.poisson_iterations;
    let mut iterations = stage0.iterations;
    let mut history = Vec::new();
    let hmin = g.spacing().iter().cloned().fold(f64::INFINITY, f64::min);
    let mut unchanged = 0;
    let mut settled = false;
    for _ in 0..opts.max_updates {
        // Release the zero-flux condition one band further out and descend there.
        let (band, wp, start_field) = open_band(&g, &support, &pinned, &boxed, &w, opts.stage.poisson_tol)?;
        let seeded: Vec<f64> = (0..n).map(|c| cell_average(&g, &start_field, c, 0)).collect();
        // A support that stopped moving is tested again with a longer stage: near the optimum, the mass the band
        // should take arrives slowly.
        let stage_opts = DescentOptions { max_iter: opts.stage.max_iter << (2 * unchanged), ..opts.stage.clone() };
        let stage = solve_fixed_support_from(&flowing(&g, &wp, &start_field, &asked), Some(start_field), &stage_opts)?;
        poisson_iterations += stage.poisson_iterations;
        iterations += stage.iterations;
        let after: Vec<f64> = (0..n).map(|c| cell_average(&g, &stage.w, c, 0)).collect();
        // Boundary velocity: grow where the descent pulled mass into the band (it drains a band cell the optimum
        // leaves empty), shrink where it emptied a cell on Gamma.
        let cut = opts.threshold * mean_density(&g, &support, &stage.w);
        let mut speed = vec![0.0; n];
        for &c in &band {
            if after[c] > GROWTH * seeded[c] {
                speed[c] = 1.0;
            }
        }
        for c in boundary_cells(&g, &support) {
            if !pinned.required[c] && after[c] < cut && after[c] * GROWTH < seeded[c] {
                speed[c] = -1.0;
            }
        }
        // The front crosses one cell per update where the speed is set (both sides of the front move it).
        spread_speed(&g, &psi, &mut speed);
        let dims = g.dims() as f64;
        let tau = 0.5 * hmin / dims;
        for _ in 0..(2.0 * dims).ceil() as usize {
            advance(&lg, &mut psi, &speed, tau);
        }
        reinitialise(&lg, &mut psi);
        pinned.clamp(&mut psi, hmin);
        let next = pinned.apply(&psi);
        let previous = support.clone();
        // The stage's field on the new support: the mass left in dropped band (or emptied) cells is routed back.
        match restrict(&g, &next, &stage.w, &boxed) {
            Ok(r) => {
                w = r;
                support = next;
            }
            Err(_) => {
                // That drove a density negative: keep the previous field (exact on any superset of its support)
                // and every cell it lives on; `Psi` follows the support it got.
                let mut grown = next.clone();
                (0..n).for_each(|c| grown.active[c] |= support.active[c]);
                w = restrict_exact(&g, &grown, &w, &boxed);
                if grown != next {
                    psi = signed_distance(&lg, &grown.active);
                }
                support = grown;
            }
        }
        // What the update changed (a refused removal changes nothing: the loop must not take it for progress,
        // or it proposes the same removal again at every update).
        let added = (0..n).filter(|&c| support.active[c] && !previous.active[c]).count();
        let removed = (0..n).filter(|&c| !support.active[c] && previous.active[c]).count();
        history.push(SupportUpdate { action: stage.action, cells: support.count(), added, removed });
        progress(&SpacetimeProgress {
            phase: "support",
            iteration: history.len(),
            action: stage.action,
            stationarity: None,
            support_cells: Some(support.count()),
        });
        if added == 0 && removed == 0 {
            unchanged += 1;
            // A refined start already passed the coarse level's longer test.
            if unchanged >= 2 || coarse_field.is_some() {
                settled = true;
                break;
            }
        } else {
            unchanged = 0;
        }
    }
    // Cells the mass has not reached yet are seeded; those that cannot be (and carry nothing) leave.
    let (final_support, w) = seeded(&g, support, &pinned, &boxed, &w, opts.polish.poisson_tol)?;
    let support = final_support;
    problem.support = support.clone();
    problem.check_support()?;
    let mut sol = solve_fixed_support_from(&flowing(&g, &problem, &w, &asked), Some(w), &opts.polish)?;
    // Required cells left empty are outside the flow; were they all the support has at some time, the flow would
    // be cut and no field on it would keep the continuity equation. The start now routes the flow through such
    // cells (the fuzz-found case), and a field that still breaks the equation is not returned.
    if !(sol.continuity_residual <= BROKEN_FLOW) {
        return Err(SpacetimeError::BrokenFlow { residual: sol.continuity_residual });
    }
    sol.support = problem.support.clone();
    sol.converged &= settled;
    sol.iterations += iterations;
    sol.poisson_iterations += poisson_iterations;
    sol.seconds = start.elapsed().as_secs_f64();
    // Psi of the final support, consistent with it cell by cell.
    let psi =
        if (0..n).all(|c| (psi[c] < 0.0) == support.active[c]) { psi } else { signed_distance(&lg, &support.active) };
    Ok(EvolvingSolution { solution: sol, support, psi, initial_support, initial, history, levels })
}

/// A final continuity residual above this (normalised masses; the projections leave about 1e-14) means the flow
/// was cut.
const BROKEN_FLOW: f64 = 1e-8;

/// The solution of the grid coarsened by 2 along every axis, carried to the fine grid.
struct CoarseStart {
    /// The coarse support refined (a fine cell is in when its coarse parent is).
    support: Support,
    /// The coarse field prolonged ([`prolong`]): divergence free, but with the coarse end densities.
    w: FaceField,
    /// The coarsest level's initial support.
    initial: InitialSupport,
    /// Coarse levels solved.
    levels: usize,
}

/// The start of the multilevel solve; `None` when it does not apply.
fn coarse_support(
    from: &Density,
    to: &Density,
    nt: usize,
    opts: &EvolvingOptions,
) -> Result<Option<CoarseStart>, SpacetimeError> {
    let applies = opts.multilevel
        && opts.initial == InitialSupport::InterpolatedDistance
        && opts.forbidden.is_none()
        && opts.required.is_none()
        && nt % 2 == 0
        && nt / 2 >= 4
        && from.shape.iter().all(|&k| k % 2 == 0 && k / 2 >= MULTILEVEL_MIN_SPACE);
    if !applies || from.shape != to.shape {
        return Ok(None);
    }
    // A coarse level only has to give the next one its start: its polish is a stage's length, not a full descent
    // (a full polish took several times the rest of that level; measured: BENCHMARKS.md, 'Figures moved from the
    // code').
    let coarse_opts = EvolvingOptions {
        polish: DescentOptions { max_iter: opts.stage.max_iter, ..opts.polish.clone() },
        ..opts.clone()
    };
    let sol = solve_evolving(&from.halved()?, &to.halved()?, nt / 2, &coarse_opts)?;
    let cg = &sol.solution.grid;
    let fine = SpaceTimeGrid::new(nt, &from.shape)?;
    let active = (0..fine.n_cells())
        .map(|c| {
            let parent: usize = (0..fine.dims()).map(|a| fine.coord(c, a) / 2 * cg.strides()[a]).sum();
            sol.solution.support.active[parent]
        })
        .collect();
    let w = prolong(cg, &fine, &sol.solution.w);
    Ok(Some(CoarseStart { support: Support { active }, w, initial: sol.initial, levels: sol.levels }))
}

/// Which cells the support must and must not contain.
pub(super) struct Pins {
    pub(super) forbidden: Vec<bool>,
    pub(super) required: Vec<bool>,
}

impl Pins {
    /// The pins of `p` from the caller's masks (one flag per cell of `g`): the end densities' cells are required
    /// too.
    pub(super) fn new(
        g: &SpaceTimeGrid,
        p: &Problem,
        forbidden: Option<&Vec<bool>>,
        required: Option<&Vec<bool>>,
    ) -> Result<Self, SpacetimeError> {
        let n = g.n_cells();
        for (name, m) in [("forbidden", forbidden), ("required", required)] {
            if let Some(m) = m.filter(|m| m.len() != n) {
                return Err(SpacetimeError::SizeMismatch {
                    what: format!("{name} mask"),
                    a: vec![m.len()],
                    b: g.shape().to_vec(),
                });
            }
        }
        let ns = g.n_space();
        let forbidden = forbidden.cloned().unwrap_or_else(|| vec![false; n]);
        let mut required = required.cloned().unwrap_or_else(|| vec![false; n]);
        // The end densities sit on the first and last time rows.
        let last = (g.nt() - 1) * ns;
        for i in 0..ns {
            if p.rho0[i] > 0.0 {
                required[i] = true;
            }
            if p.rho1[i] > 0.0 {
                required[last + i] = true;
            }
        }
        if let Some(c) = (0..n).find(|&c| required[c] && forbidden[c]) {
            return Err(SpacetimeError::BadParameter(format!(
                "space-time cell {c} is both required (or carries an end density) and forbidden"
            )));
        }
        Ok(Pins { forbidden, required })
    }

    /// The support of `psi` with the pins applied.
    pub(super) fn apply(&self, psi: &[f64]) -> Support {
        Support {
            active: psi.iter().enumerate().map(|(c, &p)| !self.forbidden[c] && (self.required[c] || p < 0.0)).collect(),
        }
    }

    /// Keep `psi` negative on required and positive on forbidden cells.
    fn clamp(&self, psi: &mut [f64], h: f64) {
        for c in 0..psi.len() {
            if self.required[c] {
                psi[c] = psi[c].min(-0.5 * h);
            } else if self.forbidden[c] {
                psi[c] = psi[c].max(0.5 * h);
            }
        }
    }
}

/// The initial level set and the choice actually used.
pub(super) fn initial_level_set(
    g: &SpaceTimeGrid,
    p: &Problem,
    choice: &InitialSupport,
    pins: &Pins,
) -> Result<(Vec<f64>, InitialSupport), SpacetimeError> {
    let lg = LevelGrid { shape: g.shape(), h: g.spacing() };
    match choice {
        InitialSupport::Given(s) => {
            if s.active.len() != g.n_cells() {
                return Err(SpacetimeError::SizeMismatch {
                    what: "initial support".into(),
                    a: vec![s.active.len()],
                    b: g.shape().to_vec(),
                });
            }
            Ok((signed_distance(&lg, &s.active), choice.clone()))
        }
        InitialSupport::ConvexHull => Ok((convex_hull_level_set(g, p), InitialSupport::ConvexHull)),
        InitialSupport::InterpolatedDistance => {
            let psi = interpolated_level_set(g, p);
            let trial = Problem { support: pins.apply(&psi), ..p.clone() };
            match trial.check_support() {
                Ok(()) => Ok((psi, InitialSupport::InterpolatedDistance)),
                Err(SpacetimeError::Unbalanced { .. }) | Err(SpacetimeError::EmptySupport) => {
                    Ok((convex_hull_level_set(g, p), InitialSupport::ConvexHull))
                }
                Err(e) => Err(e),
            }
        }
    }
}

/// `(1 - t) d_0(x) + t d_1(x)` at the cell centres.
fn interpolated_level_set(g: &SpaceTimeGrid, p: &Problem) -> Vec<f64> {
    let space = LevelGrid { shape: &g.shape()[1..], h: &g.spacing()[1..] };
    let d0 = signed_distance(&space, &p.rho0.iter().map(|&r| r > 0.0).collect::<Vec<_>>());
    let d1 = signed_distance(&space, &p.rho1.iter().map(|&r| r > 0.0).collect::<Vec<_>>());
    let ns = g.n_space();
    (0..g.n_cells())
        .map(|c| {
            let t = (g.coord(c, 0) as f64 + 0.5) / g.nt() as f64;
            let i = c % ns;
            (1.0 - t) * d0[i] + t * d1[i]
        })
        .collect()
}

/// The signed distance of the space-time convex hull of the two end supports (their cell squares), through
/// support functions over a fixed set of directions: `x` is inside at time `t` when `u . x <= (1 - t) h_0(u) +
/// t h_1(u)` for every direction `u`.
fn convex_hull_level_set(g: &SpaceTimeGrid, p: &Problem) -> Vec<f64> {
    let dims = g.space_dims();
    let dirs = directions(dims);
    let ns = g.n_space();
    let hx = &g.spacing()[1..];
    let space_centre = |i: usize| -> Vec<f64> {
        let strides = super::grid::strides_of(&g.shape()[1..]);
        (0..dims).map(|a| ((i / strides[a]) % g.shape()[a + 1]) as f64 * hx[a] + 0.5 * hx[a]).collect()
    };
    let support_fn = |rho: &[f64]| -> Vec<f64> {
        dirs.iter()
            .map(|u| {
                (0..ns)
                    .filter(|&i| rho[i] > 0.0)
                    .map(|i| {
                        let x = space_centre(i);
                        (0..dims).map(|a| u[a] * x[a] + 0.5 * hx[a] * u[a].abs()).sum::<f64>()
                    })
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect()
    };
    let (h0, h1) = (support_fn(&p.rho0), support_fn(&p.rho1));
    let inside: Vec<bool> = (0..g.n_cells())
        .map(|c| {
            let t = (g.coord(c, 0) as f64 + 0.5) / g.nt() as f64;
            let x = space_centre(c % ns);
            dirs.iter().enumerate().all(|(k, u)| {
                let ux: f64 = (0..dims).map(|a| u[a] * x[a]).sum();
                ux <= (1.0 - t) * h0[k] + t * h1[k]
            })
        })
        .collect();
    signed_distance(&LevelGrid { shape: g.shape(), h: g.spacing() }, &inside)
}

/// Unit directions for the support functions: both signs in 1D, 64 on the circle, a 256-point Fibonacci sphere.
fn directions(dims: usize) -> Vec<Vec<f64>> {
    match dims {
        1 => vec![vec![1.0], vec![-1.0]],
        2 => (0..64)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 64.0;
                vec![a.cos(), a.sin()]
            })
            .collect(),
        _ => {
            let m = 256;
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            (0..m)
                .map(|k| {
                    let z = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
                    let r = (1.0 - z * z).sqrt();
                    let a = golden * k as f64;
                    vec![r * a.cos(), r * a.sin(), z]
                })
                .collect()
        }
    }
}

/// The multigrid cycle of every Poisson solve of the evolving loop (the start, the stages, the seeding, the
/// restriction and the polish): the V-cycle its growth rule was tuned with. The K-cycle ([`Cycle::K`]) needs
/// fewer iterations and converges where the V-cycle stalls, but the support decisions follow the solves' errors.
/// On the dilation test, with K-cycle solves to 1e-7..1e-10 and with exact (faer) ones, the support stops after
/// one update, further short of the cone and further from the optimum than with the V-cycle; a lower growth
/// factor (2) then fixes the dilation but overshoots the translation. The rule needs a criterion that does not
/// depend on the solver's error before it can take the faster cycle. The polish alone with the K-cycle passed the
/// tests but did worse on the larger disk translation, so it keeps the V-cycle too (measured: BENCHMARKS.md,
/// 'Figures moved from the code').
const EVOLVING_CYCLE: Cycle = Cycle::V;

/// A band cell joins the support when the stage multiplied its seeded density by at least this.
const GROWTH: f64 = 4.0;

/// Mass fraction of the Laplace field (32)–(33) mixed into the field when the band opens.
const BAND_SEED: f64 = 1e-2;

/// The domain of a stage: the support widened by its band, seeded by [`seeded`]. Returns the band cells kept, the
/// stage's problem and its start.
fn open_band(
    g: &SpaceTimeGrid,
    support: &Support,
    pins: &Pins,
    boxed: &Problem,
    w: &FaceField,
    tol: f64,
) -> Result<(Vec<usize>, Problem, FaceField), SpacetimeError> {
    let mut domain = support.clone();
    band_of(g, support, pins).into_iter().for_each(|c| domain.active[c] = true);
    let (domain, start) = seeded(g, domain, pins, boxed, w, tol)?;
    let band = (0..g.n_cells()).filter(|&c| domain.active[c] && !support.active[c]).collect();
    Ok((band, Problem { support: domain, ..boxed.clone() }, start))
}

/// A start with a positive density in every cell of `domain`: `w` (zero outside its own support) mixed with
/// `BAND_SEED` of the Laplace field (32)–(33) of the domain. A descent cannot start from `w` itself when it leaves
/// cells empty: they sit at `rho = 0`, the edge of the feasible set, where every step that lowers their density is
/// refused, so they would stay empty. Empty cells where the Laplace field flows backwards in time (around
/// obstacles) leave the domain and the Laplace field is taken again; when a cell that carries mass would be left
/// non-positive, or the domain falls apart, the smallest domain tried so far that holds `w` is returned with `w`.
fn seeded(
    g: &SpaceTimeGrid,
    mut domain: Support,
    pins: &Pins,
    boxed: &Problem,
    w: &FaceField,
    tol: f64,
) -> Result<(Support, FaceField), SpacetimeError> {
    let holds_nothing = empty_cells(g, w);
    let empty = |c: usize| !pins.required[c] && holds_nothing(c);
    let fallback = |domain: &Support| {
        // The cells `w` lives on: every non-empty cell of the domain.
        let held = Support { active: (0..g.n_cells()).map(|c| domain.active[c] && !empty(c)).collect() };
        let wp = Problem { support: held.clone(), ..boxed.clone() };
        (held, restrict_exact(g, &wp.support, w, &wp))
    };
    // Required cells `w` leaves empty are kept in the domain but left out of the seeding flow: the Laplace field
    // need not reach them (cut off from the mass it is zero there; beside the path it can flow backwards in
    // time), and they stay empty, with no flux through their faces, until a stage moves mass in.
    let pocket = |c: usize| pins.required[c] && holds_nothing(c);
    loop {
        let flow = Support { active: (0..g.n_cells()).map(|c| domain.active[c] && !pocket(c)).collect() };
        let wp = Problem { support: flow.clone(), ..boxed.clone() };
        if wp.check_support().is_err() {
            return Ok(fallback(&domain));
        }
        let ps = PoissonSolver::with_cycle(g, &wp.support, Lateral::Neumann, None, EVOLVING_CYCLE)?;
        let (laplace, _) = super::descent::initial_field(&wp, &ps, tol)?;
        let mut start = restrict_exact(g, &wp.support, w, &wp);
        for (x, y) in start.comps.iter_mut().zip(&laplace.comps) {
            x.iter_mut().zip(y).for_each(|(x, y)| *x = (1.0 - BAND_SEED) * *x + BAND_SEED * y);
        }
        let bad: Vec<usize> =
            (0..g.n_cells()).filter(|&c| flow.active[c] && cell_average(g, &start, c, 0) <= 0.0).collect();
        if bad.is_empty() && super::descent::action(g, &domain, &start).is_finite() {
            return Ok((domain, start));
        }
        if bad.is_empty() || !bad.iter().all(|&c| empty(c)) {
            return Ok(fallback(&domain));
        }
        bad.iter().for_each(|&c| domain.active[c] = false);
    }
}

/// Whether `w` carries nothing through any face of a cell (every flux within 1e-14 of its peak density).
fn empty_cells<'a>(g: &'a SpaceTimeGrid, w: &'a FaceField) -> impl Fn(usize) -> bool + 'a {
    let peak = w.comps[0].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    move |c| cell_faces(g, c).all(|(a, f)| w.comps[a][f].abs() <= 1e-14 * peak)
}

/// `p` with the required cells `w` leaves empty taken out of its support for a descent: in it they would sit at
/// `rho = 0`, the edge of the feasible set, where every step that moves mass next to them is refused.
fn flowing(g: &SpaceTimeGrid, p: &Problem, w: &FaceField, asked: &dyn Fn(usize) -> bool) -> Problem {
    let empty = empty_cells(g, w);
    let active = (0..g.n_cells()).map(|c| p.support.active[c] && !(asked(c) && empty(c))).collect();
    Problem { support: Support { active }, ..p.clone() }
}

/// The field on the faces of support `s` (the end densities on its temporal faces), unprojected: exact when `w`
/// has no flux through the faces `s` drops.
fn restrict_exact(g: &SpaceTimeGrid, s: &Support, w: &FaceField, p: &Problem) -> FaceField {
    let mut out = Problem { support: s.clone(), ..p.clone() }.boundary_field();
    for a in 0..g.dims() {
        for f in 0..g.n_faces(a) {
            if s.is_interior(g, f, a) {
                out.comps[a][f] = w.comps[a][f];
            }
        }
    }
    out
}

/// The cells sharing a face with the support, neither in it nor forbidden.
fn band_of(g: &SpaceTimeGrid, s: &Support, pins: &Pins) -> Vec<usize> {
    (0..g.n_cells()).filter(|&c| !s.active[c] && !pins.forbidden[c] && neighbours(g, c).any(|m| s.active[m])).collect()
}

/// Support cells with a face on `Gamma` (a neighbour outside the support; the box faces do not count).
fn boundary_cells(g: &SpaceTimeGrid, s: &Support) -> Vec<usize> {
    (0..g.n_cells()).filter(|&c| s.active[c] && neighbours(g, c).any(|m| !s.active[m])).collect()
}

/// The cells sharing a face with cell `c`.
pub(super) fn neighbours(g: &SpaceTimeGrid, c: usize) -> impl Iterator<Item = usize> + '_ {
    (0..g.dims()).flat_map(move |a| {
        let i = g.coord(c, a);
        let st = g.strides()[a];
        [(i > 0).then(|| c - st), (i + 1 < g.shape()[a]).then(|| c + st)].into_iter().flatten()
    })
}

/// The `2 d` faces of cell `c` as `(axis, face)`.
fn cell_faces(g: &SpaceTimeGrid, c: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
    (0..g.dims()).flat_map(move |a| {
        let lo = g.lower_face(c, a);
        [(a, lo), (a, lo + g.strides()[a])]
    })
}

/// Carry the speed to the cells on the other side of the front, so that Godunov's scheme sees it on both sides
/// (a growing band cell pushes its support neighbours' values down too, a shrinking boundary cell its outside
/// neighbours' values up).
fn spread_speed(g: &SpaceTimeGrid, psi: &[f64], speed: &mut [f64]) {
    let src = speed.to_vec();
    for c in 0..g.n_cells() {
        if src[c] == 0.0 {
            continue;
        }
        for m in neighbours(g, c) {
            if (psi[m] < 0.0) != (psi[c] < 0.0) && speed[m] == 0.0 {
                speed[m] = src[c];
            }
        }
    }
}

/// Mean of the cell densities over the support.
fn mean_density(g: &SpaceTimeGrid, s: &Support, w: &FaceField) -> f64 {
    let cells: Vec<usize> = (0..g.n_cells()).filter(|&c| s.active[c]).collect();
    cells.iter().map(|&c| cell_average(g, w, c, 0)).sum::<f64>() / cells.len().max(1) as f64
}

/// The field restricted to support `s` (faces of the support only, the end densities on the temporal faces),
/// made divergence free again by one Neumann projection; an error when that leaves a cell with a non-positive
/// density and moving mass.
fn restrict(g: &SpaceTimeGrid, s: &Support, w: &FaceField, p: &Problem) -> Result<FaceField, SpacetimeError> {
    let mut out = restrict_exact(g, s, w, p);
    let mut div = vec![0.0; g.n_cells()];
    divergence(g, s, &out, &mut div);
    if div.iter().any(|&d| d != 0.0) {
        // The correction `omega grad Phi` in the density metric: the mass left in the dropped cells is routed
        // through the dense part of the support, not pushed through nearly empty cells (where any momentum costs
        // an enormous action and stalls the next descent).
        let omega =
            super::descent::face_weights(g, s, &out, &super::descent::averages(g, &out), DENSITY_FLOOR_EVOLVING);
        let ps = PoissonSolver::with_cycle(g, s, Lateral::Neumann, Some(&omega), EVOLVING_CYCLE)?;
        let mut phi = vec![0.0; g.n_cells()];
        ps.solve(&div, &mut phi, 1e-12, 2000)?;
        let mut gp = FaceField::zeros(g);
        gradient(g, s, &phi, &mut gp);
        for ((x, gpa), o) in out.comps.iter_mut().zip(&gp.comps).zip(&omega.comps) {
            x.iter_mut().zip(gpa).zip(o).for_each(|((x, gpa), o)| *x += o * gpa);
        }
        // The weighted solve is less accurate on strong contrasts: finish with the unweighted one.
        let ps = PoissonSolver::with_cycle(g, s, Lateral::Neumann, None, EVOLVING_CYCLE)?;
        super::descent::restore_continuity(g, s, &ps, &mut out, 1e-13)?;
    }
    if super::descent::action(g, s, &out).is_finite() {
        Ok(out)
    } else {
        Err(SpacetimeError::InfiniteAction)
    }
}
