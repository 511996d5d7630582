//! The evolving support as an active set: Solver A ([`bb`](super::bb)) on a domain that grows until the solution
//! stays clear of its edge.
//!
//! The space-time paper (Yezzi, arXiv:2105.12300, Sections 3.4.4–3.4.5) evolves the support `Omega` with the field,
//! a descent of thousands of short stages ([`evolving`](super::evolving)). Here the support is instead the unknown
//! of an outer loop whose every step is a fixed-support solve, the way active-set and shielding methods treat
//! sparse supports in discrete optimal transport (B. Schmitzer, *A sparse multiscale algorithm for dense optimal
//! transport*, J. Math. Imaging Vis. 56, 2016):
//!
//! 1. the start `Omega_0` is one of the paper's initial supports ([`InitialSupport`]), by default the space-time
//!    convex hull of the end supports, with the forbidden cells out and the required ones in. Without forbidden
//!    cells the hull holds the support of the continuous optimum: a displacement interpolation's point
//!    `(t, (1 - t) x + t T(x))` is a convex combination of `(0, x)` and `(1, T(x))`. The paper's interpolated
//!    start (`InterpolatedDistance`) is narrower for a translation and then grows;
//! 2. Solver A solves the problem on the domain `D`, `Omega` dilated by `2 m` cells ([`ActiveOptions::margin`]
//!    `m`, face neighbours, never through a forbidden cell): the first solve with the multilevel start, each later
//!    one warm-started from the last Douglas–Rachford iterate;
//! 3. the support found is `Omega = {rho > threshold * rho_bar} ∪ required` (`rho` the solution's cell-centred
//!    density, `rho_bar` the mean of the end densities over their supports);
//! 4. if `Omega` dilated by `m` cells lies in `D` and the solve met Solver A's stopping rule, the loop ends; if
//!    `Omega` does not fit, `D` grows by `Omega` dilated by `2 m`; either way the solve goes on from its iterate.
//!
//! **Why the test is an optimality condition.** Let `x_D` be the minimiser on `D` and `x*` the one on the whole
//! allowed region `A` (a convex problem: the action is jointly convex in `(rho, m)` and the constraints are
//! linear). If `supp x*` lies in `D`, then `x*` is feasible on `D` and `x_D = x*`: the domain does not bind. The loop
//! reads the converse from the solution: it stops when `x_D`'s support keeps `m` cells of slack to every free
//! edge of `D`, so no cell at the edge carries mass and enlarging `D` there by up to `m` cells changes nothing. The
//! test reads only the solution's density, not a solver's error estimate (every Poisson solve of the coupling
//! splitting is a transform solve, exact to rounding); a less converged solve blurs the support's rim by about a
//! cell but gives the same verdict (`transport/tests/spacetime_active.rs`). It is a local certificate:
//! a detour more than `m` cells outside `D` that pays off only as a whole is not excluded; no such case arises in
//! the paper's examples (translations, dilations, evacuations), where the optimum's support is within a few cells
//! of the start. [`solve_bb`](super::bb::solve_bb) on the whole allowed region is the global reference.
//!
//! Each solve costs what Solver A costs on the box: the mask lives in the coupling, so the projection stays one
//! transform solve. The gain over the paper's descent is the iteration count (a few hundred Douglas–Rachford
//! iterations in all, against thousands of descent stages); the gain over Solver A on the box is the support
//! itself, certified, and the swept surface it bounds.

use super::bb::{default_iterations, grid_levels, solve_bb_from, BbOptions};
use super::density::Density;
use super::descent::Problem;
use super::evolving::{initial_level_set, neighbours, EvolvingSolution, InitialSupport, Pins, SupportUpdate};
use super::grid::{SpaceTimeGrid, Support};
use super::levelset::{signed_distance, LevelGrid};
use super::report::SpacetimeProgress;
use super::SpacetimeError;
use std::time::Instant;

/// Options of [`solve_active`].
#[derive(Clone, Debug)]
pub struct ActiveOptions {
    /// Solver A's options for every solve: `multilevel` applies to the first solve only, and `iterations` is
    /// replaced by [`ActiveOptions::iterations`] and [`ActiveOptions::update_iterations`].
    pub solve: BbOptions,
    /// Douglas–Rachford iterations of the first solve; `None`: [`default_iterations`] of its grid levels.
    pub iterations: Option<usize>,
    /// Douglas–Rachford iterations of each later solve (warm-started from the last iterate).
    pub update_iterations: usize,
    /// Slack `m` in cells: the support must keep `m` cells to the domain's free edge; the domain is the support
    /// dilated by `2 m`.
    pub margin: usize,
    /// A cell is in the support when its density exceeds this fraction of the end densities' mean over their
    /// supports (or when it is required).
    pub threshold: f64,
    /// Solves at most.
    pub max_updates: usize,
    /// The initial support.
    pub initial: InitialSupport,
    /// Space-time cells that may never be in the support, `None` for none.
    pub forbidden: Option<Vec<bool>>,
    /// Space-time cells that must stay in the support (and in every domain), `None` for none.
    pub required: Option<Vec<bool>>,
}

impl Default for ActiveOptions {
    fn default() -> Self {
        ActiveOptions {
            solve: BbOptions { multilevel: true, ..Default::default() },
            iterations: None,
            update_iterations: 100,
            margin: 2,
            threshold: 1e-2,
            max_updates: 12,
            initial: InitialSupport::ConvexHull,
            forbidden: None,
            required: None,
        }
    }
}

/// Optimal transport from `from` to `to` on `nt` time cells with the support found as an active set (module
/// documentation). The result's `solution` is Solver A's on the last domain (`solution.support` is that domain),
/// `support` the cells the mass occupies, `psi` their signed distance, `history` one line per solve.
/// `progress` is called with Solver A's reports (phase `"bb"`, numbered across the solves) and after every solve
/// (phase `"support"`, numbered from 1, with the support's cells).
///
/// ```
/// use monge_transport::spacetime::active::{solve_active, ActiveOptions};
/// use monge_transport::spacetime::Density;
/// // A disk of radius 0.15 moved by 0.25: W2^2 = 0.0625.
/// let from = Density::ball(&[32, 32], &[0.35, 0.5], 0.15).unwrap();
/// let to = Density::ball(&[32, 32], &[0.6, 0.5], 0.15).unwrap();
/// let sol = solve_active(&from, &to, 16, &ActiveOptions::default(), &mut |_| {}).unwrap();
/// assert!((sol.solution.w2_squared - 0.0625).abs() < 0.01 * 0.0625);
/// assert!(sol.solution.converged);
/// ```
pub fn solve_active(
    from: &Density,
    to: &Density,
    nt: usize,
    opts: &ActiveOptions,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<EvolvingSolution, SpacetimeError> {
    let start = Instant::now();
    if !(opts.threshold > 0.0 && opts.threshold < 1.0) {
        return Err(SpacetimeError::BadParameter(format!("threshold {} is not in (0, 1)", opts.threshold)));
    }
    if opts.margin == 0 || opts.max_updates == 0 || opts.update_iterations == 0 || opts.iterations == Some(0) {
        return Err(SpacetimeError::BadParameter("margin, max_updates and iterations must be positive".into()));
    }
    let boxed = Problem::new(from, to, nt, None)?;
    let g = boxed.grid.clone();
    let n = g.n_cells();
    let pins = Pins::new(&g, &boxed, opts.forbidden.as_ref(), opts.required.as_ref())?;
    let (psi0, initial) = initial_level_set(&g, &boxed, &opts.initial, &pins)?;
    let initial_support = pins.apply(&psi0);
    let mut domain = dilate(&g, &initial_support, 2 * opts.margin, &pins.forbidden);
    // Forbidden cells can cut the dilated start in pieces of unequal masses: widen it until the flow can pass.
    loop {
        match (Problem { support: domain.clone(), ..boxed.clone() }).check_support() {
            Ok(()) => break,
            Err(e @ SpacetimeError::Unbalanced { .. }) => {
                let wider = dilate(&g, &domain, opts.margin, &pins.forbidden);
                if wider == domain {
                    return Err(e);
                }
                domain = wider;
            }
            Err(e) => return Err(e),
        }
    }
    let rho_bar = end_mean(&boxed);
    let cut = opts.threshold * rho_bar;
    let mut z = None;
    let mut history = Vec::new();
    let mut iterations = 0;
    let mut levels = 1;
    let mut settled = false;
    let mut last = None;
    for k in 0..opts.max_updates {
        let problem = Problem { support: domain.clone(), ..boxed.clone() };
        let bopts = if k == 0 {
            let mut o = opts.solve.clone();
            levels = grid_levels(&problem, &o);
            o.iterations = opts.iterations.unwrap_or(default_iterations(levels));
            o
        } else {
            BbOptions { iterations: opts.update_iterations, multilevel: false, ..opts.solve.clone() }
        };
        // Solver A's progress numbered across the solves, so that its iterations keep increasing.
        let (sol, zk) = solve_bb_from(&problem, z.take(), &bopts, &mut |p| {
            progress(&SpacetimeProgress { iteration: iterations + p.iteration, ..*p })
        })?;
        iterations += sol.iterations;
        let rho = sol.centred_density.as_deref().unwrap_or(&[]);
        let occupied = Support {
            active: (0..n)
                .map(|c| domain.active[c] && (pins.required[c] || rho.get(c).is_some_and(|&r| r > cut)))
                .collect(),
        };
        let wanted = dilate(&g, &occupied, opts.margin, &pins.forbidden);
        let short = (0..n).filter(|&c| wanted.active[c] && !domain.active[c]).count();
        let grown = if short == 0 {
            0
        } else {
            let next = dilate(&g, &occupied, 2 * opts.margin, &pins.forbidden);
            let before = domain.count();
            (0..n).for_each(|c| domain.active[c] |= next.active[c]);
            domain.count() - before
        };
        history.push(SupportUpdate { action: sol.action, cells: occupied.count(), added: grown, removed: 0 });
        progress(&SpacetimeProgress {
            phase: "support",
            iteration: history.len(),
            action: sol.action,
            stationarity: None,
            support_cells: Some(occupied.count()),
        });
        // A domain that no longer binds but a solve short of Solver A's own stopping rule: iterate on.
        settled = short == 0;
        let done = settled && sol.converged;
        last = Some((sol, occupied));
        if done {
            break;
        }
        z = Some(zk);
    }
    let (mut solution, support) = last.expect("max_updates is positive");
    solution.converged &= settled;
    solution.iterations = iterations;
    solution.seconds = start.elapsed().as_secs_f64();
    let psi = signed_distance(&LevelGrid { shape: g.shape(), h: g.spacing() }, &support.active);
    Ok(EvolvingSolution { solution, support, psi, initial_support, initial, history, levels })
}

/// `s` grown by `r` layers of face neighbours, never into a forbidden cell.
pub fn dilate(g: &SpaceTimeGrid, s: &Support, r: usize, forbidden: &[bool]) -> Support {
    let mut out = s.clone();
    for _ in 0..r {
        let prev = out.active.clone();
        for c in 0..g.n_cells() {
            if !prev[c] && !forbidden[c] && neighbours(g, c).any(|m| prev[m]) {
                out.active[c] = true;
            }
        }
    }
    out
}

/// The mean of the end densities over their supports (the scale of "empty" for [`ActiveOptions::threshold`]).
fn end_mean(p: &Problem) -> f64 {
    let (mut sum, mut cells) = (0.0, 0usize);
    for &r in p.rho0.iter().chain(&p.rho1).filter(|&&r| r > 0.0) {
        sum += r;
        cells += 1;
    }
    sum / cells.max(1) as f64
}
