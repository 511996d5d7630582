//! Solver A: Benamou–Brenier by proximal splitting on the staggered grid (the reference solver).
//!
//! Papadakis, Peyré, Oudet, *Optimal transport with proximal splitting*, SIAM J. Imaging Sci. 7(1) 2014,
//! Section 4 (staggered grid): the unknowns are `U` (density on time faces, momentum on space faces) and
//! `V = (rho, p)` at cell centres, with
//!
//! `min J(V) + i_C(U) + i_{V = I U}`, `J(V) = sum_cells |p|^2 / (2 rho)`,
//!
//! where `C` is the affine set of face fields with `div U = 0`, `U = rho0, rho1` on the temporal faces and zero
//! flux through the rest of the boundary, and `I` averages faces to cell centres. Douglas–Rachford on
//! `G1 = J + i_C`, `G2 = i_{V = I U}`:
//!
//! - `prox G1`: the projection on `C` (one Neumann Poisson solve, [`super::poisson`]: by transforms on the box) and
//!   the pointwise proximal map of `J` (the largest real root of `(rho - r)(rho + gamma)^2 = gamma |m|^2 / 2`,
//!   then `p = rho m / (rho + gamma)`, and `(0, 0)` when that root is not positive);
//! - `prox G2`: the projection on `{V = I U}`, `U = (Id + I^T I)^-1 (U + I^T V)`, tridiagonal along each axis.
//!
//! `z <- z + alpha (prox_G2(2 w - z) - w)` with `w = prox_G1(z)`. The reported field is the `U` part of `w`
//! (it satisfies the continuity equation to the Poisson tolerance) and the action is `J` of the `V` part, times
//! the cell volume; `stationarity` reports the coupling residual `||V - I U||`.
//!
//! The discrete problem is the one Solver B ([`super::descent`]) minimises, so both must agree.
//!
//! A masked support (support constraints, Section 4.2 of the space-time paper) can enter the splitting in two
//! places ([`MaskedSplitting`]): in `C` (a masked Poisson solve, by multigrid CG, every iteration), or, by default,
//! in `G2` and `J`: `C` stays the box's affine set (transform solves), `prox G2` holds the faces beside forbidden
//! cells at zero and `prox J` keeps `V = 0` on those cells. A field of the box's `C` that carries no flux beside
//! the forbidden cells is a field of the masked `C`, so both splittings have the masked problem's minimiser.
//!
//! Douglas–Rachford removes the smooth part of the error slowly, and more slowly the finer the grid. With
//! [`BbOptions::multilevel`] the problem is first solved on the grid coarsened by 2 along every axis (the end
//! densities summed over each coarse cell's children, recursively; a masked support coarsened so that a coarse
//! cell is in when any child is), and its iterate `z`, not only its solution, starts the fine iteration (a
//! cascadic start: nothing is sent back to the coarse grids). On the full box each Poisson solve is a transform
//! solve; on a masked support it is the K-cycle multigrid CG of [`super::poisson`], warm-started from the last.

use super::density::Density;
use super::descent::{finish, IterationLog, Problem, Solution};
use super::grid::{
    cell_average, divergence, gradient, par_fill, prolong, FaceField, SpaceTimeGrid, Support, MULTILEVEL_MIN_SPACE,
    PAR_MIN,
};
use super::poisson::{Lateral, PoissonSolver};
use super::report::SpacetimeProgress;
use super::SpacetimeError;
use rayon::prelude::*;
use std::time::Instant;

/// Options of [`solve_bb`].
#[derive(Clone, Debug)]
pub struct BbOptions {
    /// Douglas–Rachford iterations.
    pub iterations: usize,
    /// Proximal parameter `gamma`; `None` takes the peak of the end densities (the scale of `rho`: on unit-mass
    /// Gaussians, gamma = 1 left a far larger density error than gamma about their peak in the same iterations;
    /// measured: BENCHMARKS.md, 'Figures moved from the code').
    pub gamma: Option<f64>,
    /// Relaxation `alpha` in `(0, 2)`.
    pub alpha: f64,
    /// Relative residual of each Poisson solve.
    pub poisson_tol: f64,
    /// Stop early when the relative change of the action over 10 iterations is below this (0: never).
    pub action_tol: f64,
    /// The solution is reported converged when, at the end, both the coupling residual `||V - I U||` relative
    /// to `||V||` and the relative change of the action over the last 10 iterations are at most `tol` (a
    /// Douglas–Rachford iterate has no other certificate; the iteration count is set by `iterations`).
    pub tol: f64,
    /// Called every 10 iterations with `(iteration, action, coupling residual)`.
    pub progress: Option<fn(usize, f64, f64)>,
    /// Start from the iterate of the problem coarsened by 2 along every axis, solved the same way (recursively,
    /// while the coarse grid keeps 4 time cells and 16 space cells per axis, all sizes even), each coarser level
    /// running [`COARSE_ITERATION_FACTOR`] times the iterations of the one above; `iterations` is the finest
    /// level's count. The coarse iterate is carried over whole: its face part by the Raviart–Thomas
    /// interpolation, its cell part constant on each coarse cell's children. On a masked support the coarse
    /// support is [`Support::coarsened`] (a coarse cell is in when any child is, so no path is cut), the carried
    /// iterate is restricted to the fine support (the prescribed fluxes off its interior faces, zero off its
    /// cells), and the fine iteration imposes the fine constraint as on any other iterate.
    ///
    /// Douglas–Rachford removes smooth errors slowly on fine grids, and a coarse grid removes them cheaply: on the
    /// bench's Gaussians (`cargo bench --bench spacetime -- multilevel`) at the paper's resolution, half the fine
    /// iterations after the multilevel start take less time and leave a smaller density error than a single level
    /// (measured: BENCHMARKS.md, 'Figures moved from the code').
    ///
    /// The solution's `iterations`, `log` and `poisson_iterations` are the finest level's; its `seconds` covers
    /// every level.
    pub multilevel: bool,
    /// Where a masked support (not the whole box) enters the splitting; the box ignores it.
    pub masked: MaskedSplitting,
}

/// How Solver A keeps a masked support ([`BbOptions::masked`]). Both solve the same discrete problem (the same
/// minimiser); they split it differently, so their iterates differ before convergence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MaskedSplitting {
    /// In the coupling (default): `C` is the box's affine set, so `prox G1`'s projection is one transform solve as
    /// on the box; `prox G2` projects onto `{V = I U, U = 0 on every face beside a cell off the support}` (still
    /// one tridiagonal solve per line of faces, the held faces eliminated); `prox J` keeps `V = 0` off the
    /// support. A field of `C` with no flux beside the forbidden cells is exactly a field of the masked affine
    /// set, so the fixed points are those of the masked problem. The reported field is `U` projected once onto
    /// the masked affine set (one masked Poisson solve), so it meets the constraint exactly whatever the
    /// iteration count.
    #[default]
    Coupling,
    /// In `C`: `prox G1`'s projection is a masked Neumann Poisson solve (the K-cycle multigrid CG of
    /// [`super::poisson`], warm-started) every iteration. The reference; several times slower per iteration on
    /// large grids.
    Poisson,
}

impl Default for BbOptions {
    fn default() -> Self {
        BbOptions {
            iterations: 2000,
            gamma: None,
            alpha: 1.9,
            poisson_tol: 1e-7,
            action_tol: 0.0,
            tol: 1e-3,
            progress: None,
            multilevel: false,
            masked: MaskedSplitting::Coupling,
        }
    }
}

/// Each coarser level of [`BbOptions::multilevel`] runs this many times the iterations of the level above it. A
/// level has an eighth of the cells of the one above (a quarter of its cost at twice the iterations). Factor 2
/// balances the density error left against the time: 1 leaves much more error, 3 gains little for more time
/// (measured: BENCHMARKS.md, 'Figures moved from the code').
pub const COARSE_ITERATION_FACTOR: usize = 2;

/// The iteration count of the CLI and the Python package when none is given, from the number of grids
/// [`grid_levels`] solves: 100 finest-level iterations after a multilevel start, 1000 on a single grid (also when
/// [`BbOptions::multilevel`] is asked for a grid too small or odd to coarsen).
pub fn default_iterations(levels: usize) -> usize {
    if levels > 1 {
        100
    } else {
        1000
    }
}

/// Solver A on the support of `problem` (normally the full box).
pub fn solve_bb(problem: &Problem, opts: &BbOptions) -> Result<Solution, SpacetimeError> {
    solve_bb_with_progress(problem, opts, &mut |_| {})
}

/// [`solve_bb`], calling `progress` every 10 iterations of the finest level (and after the last) with the
/// iteration, the action and the coupling residual (phase `"bb"`), where [`BbOptions::progress`] is called.
pub fn solve_bb_with_progress(
    problem: &Problem,
    opts: &BbOptions,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<Solution, SpacetimeError> {
    let start = Instant::now();
    Ok(solve_levels(problem, opts, start, progress)?.0)
}

/// The Douglas–Rachford iterate `z`: its face part `U` and its cell-centred part `V`. Any iterate is a valid start
/// (the splitting converges from every `z`), so the iterate of one support starts the solve on a larger one.
pub(crate) struct Iterate {
    u: FaceField,
    v: Vec<Vec<f64>>,
}

/// Solver A from `z0`, the final iterate of an earlier solve on the same grid (its support may differ), or with
/// [`BbOptions::multilevel`]'s start when `None`; also returns the final iterate.
pub(crate) fn solve_bb_from(
    problem: &Problem,
    z0: Option<Iterate>,
    opts: &BbOptions,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<(Solution, Iterate), SpacetimeError> {
    let start = Instant::now();
    match z0 {
        Some(z) => douglas_rachford(problem, Some(z), opts, start, progress),
        None => solve_levels(problem, opts, start, progress),
    }
}

/// Solver A from the coarse levels' iterate (when [`BbOptions::multilevel`] applies); also returns the final
/// iterate, for the next finer level.
fn solve_levels(
    problem: &Problem,
    opts: &BbOptions,
    start: Instant,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<(Solution, Iterate), SpacetimeError> {
    let z0 = match coarse_problem(problem, opts)? {
        Some(coarse) => {
            let copts =
                BbOptions { iterations: COARSE_ITERATION_FACTOR * opts.iterations, progress: None, ..opts.clone() };
            let (_, z) = solve_levels(&coarse, &copts, start, &mut |_| {})?;
            Some(prolong_iterate(&coarse.grid, problem, &z))
        }
        None => None,
    };
    douglas_rachford(problem, z0, opts, start, progress)
}

/// Whether [`BbOptions::multilevel`] solves a coarser grid below `g`.
fn coarsens(g: &SpaceTimeGrid) -> bool {
    g.nt() % 2 == 0 && g.nt() / 2 >= 4 && g.shape()[1..].iter().all(|&k| k % 2 == 0 && k / 2 >= MULTILEVEL_MIN_SPACE)
}

/// The grids [`solve_bb`] solves with these options: 1, plus the coarse levels of [`BbOptions::multilevel`].
///
/// ```
/// use monge_transport::spacetime::bb::{grid_levels, BbOptions};
/// use monge_transport::spacetime::descent::Problem;
/// use monge_transport::spacetime::Density;
/// let d = Density::gaussian(&[128, 128], &[0.5, 0.5], &[0.1, 0.1]).unwrap();
/// let p = Problem::new(&d, &d, 64, None).unwrap();
/// // 64 x 128^2, 32 x 64^2, 16 x 32^2, 8 x 16^2.
/// assert_eq!(grid_levels(&p, &BbOptions { multilevel: true, ..Default::default() }), 4);
/// assert_eq!(grid_levels(&p, &BbOptions::default()), 1);
/// ```
pub fn grid_levels(problem: &Problem, opts: &BbOptions) -> usize {
    let mut g = problem.grid.clone();
    let mut levels = 1;
    while opts.multilevel && coarsens(&g) {
        let space: Vec<usize> = g.shape()[1..].iter().map(|&k| k / 2).collect();
        g = match SpaceTimeGrid::new(g.nt() / 2, &space) {
            Ok(g) => g,
            Err(_) => break,
        };
        levels += 1;
    }
    levels
}

/// The problem on the grid coarsened by 2 along every axis, when [`BbOptions::multilevel`] asks for it and the
/// grid allows it ([`coarsens`]): the end densities summed over each coarse cell's children, and a masked support
/// coarsened by [`Support::coarsened`] (a coarse cell is in when any child is).
fn coarse_problem(problem: &Problem, opts: &BbOptions) -> Result<Option<Problem>, SpacetimeError> {
    let g = &problem.grid;
    if !opts.multilevel || !coarsens(g) {
        return Ok(None);
    }
    let space = g.shape()[1..].to_vec();
    let end = |v: &[f64]| Density::from_values(space.clone(), v.to_vec())?.halved();
    let half: Vec<usize> = space.iter().map(|&k| k / 2).collect();
    let coarse = SpaceTimeGrid::new(g.nt() / 2, &half)?;
    let support = (problem.support.count() < g.n_cells()).then(|| problem.support.coarsened(g, &coarse));
    Ok(Some(Problem::new(&end(&problem.rho0)?, &end(&problem.rho1)?, coarse.nt(), support)?))
}

/// The coarse iterate on `fine`'s grid: `U` by the Raviart–Thomas interpolation ([`prolong`]) on the faces
/// between two cells of `fine`'s support and the prescribed fluxes on every other face, `V` constant on the
/// children of each coarse cell of the support and zero off it (the form of the single-level start).
fn prolong_iterate(coarse: &SpaceTimeGrid, fine: &Problem, z: &Iterate) -> Iterate {
    let (g, s) = (&fine.grid, &fine.support);
    let parent = |c: usize| -> usize { (0..g.dims()).map(|a| g.coord(c, a) / 2 * coarse.strides()[a]).sum() };
    let v =
        z.v.iter()
            .map(|va| {
                let mut out = vec![0.0; g.n_cells()];
                par_fill(&mut out, |c, o| *o = if s.active[c] { va[parent(c)] } else { 0.0 });
                out
            })
            .collect();
    let mut u = prolong(coarse, g, &z.u);
    if s.count() < g.n_cells() {
        let bd = fine.boundary_field();
        for a in 0..g.dims() {
            let ba = &bd.comps[a];
            par_fill(&mut u.comps[a], |f, x| {
                if !s.is_interior(g, f, a) {
                    *x = ba[f];
                }
            });
        }
    }
    Iterate { u, v }
}

/// The iteration itself, from `z0` (the Laplace initial field and its averages when `None`).
fn douglas_rachford(
    problem: &Problem,
    z0: Option<Iterate>,
    opts: &BbOptions,
    start: Instant,
    progress: &mut dyn FnMut(&SpacetimeProgress),
) -> Result<(Solution, Iterate), SpacetimeError> {
    let peak = problem.rho0.iter().chain(&problem.rho1).fold(0.0f64, |m, &x| m.max(x));
    let gamma = opts.gamma.unwrap_or(peak);
    if !(gamma > 0.0) || !(opts.alpha > 0.0 && opts.alpha < 2.0) || !(opts.poisson_tol > 0.0) {
        return Err(SpacetimeError::BadParameter("need gamma > 0, 0 < alpha < 2, poisson_tol > 0".into()));
    }
    let g = &problem.grid;
    let mask = &problem.support;
    let d = g.dims();
    let n = g.n_cells();
    let bd = problem.boundary_field();
    // With the mask in the coupling, `C` and its projection are the box's; the masked solver is needed only for
    // the initial field and the final projection.
    let in_coupling = mask.count() < n && opts.masked == MaskedSplitting::Coupling;
    let full = Support::full(g);
    let s = if in_coupling { &full } else { mask };
    let ps = PoissonSolver::new(g, s, Lateral::Neumann)?;
    let masked_ps = if in_coupling { Some(PoissonSolver::new(g, mask, Lateral::Neumann)?) } else { None };
    let held = in_coupling.then(|| held_faces(g, mask));
    // z = (zu, zv): by default the Laplace initial field and its averages.
    let (mut zu, mut zv, mut pit) = match z0 {
        Some(z) => (z.u, z.v, 0),
        None => {
            let (zu, pit) =
                super::descent::initial_field(problem, masked_ps.as_ref().unwrap_or(&ps), opts.poisson_tol)?;
            let zv = interp(g, &zu);
            (zu, zv, pit)
        }
    };
    let mut phi = vec![0.0; n];
    let mut log = Vec::new();
    let mut wu = zu.clone();
    let mut wv = zv.clone();
    let mut last_action = f64::INFINITY;
    let mut converged = false;
    let mut coupling = 0.0;
    let mut iters = 0;
    let vol = g.cell_volume();
    // The iteration's buffers, allocated once: on large grids fresh ones cost a large share of the time in page
    // faults (measured: BENCHMARKS.md, 'Figures moved from the code').
    let mut prox = vec![(0.0, [0.0; 3]); n];
    let (mut ru, mut yu) = (zu.clone(), zu.clone());
    let (mut rv, mut yv) = (zv.clone(), zv.clone());
    let mut scratch = (vec![0.0; n], FaceField::zeros(g));
    let mut thomas = held.as_ref().map(|_| FaceField::zeros(g));
    for k in 0..opts.iterations {
        // w = prox_G1(z).
        wu.copy_from(&zu);
        pit += project_affine(g, s, &ps, &bd, &mut wu, &mut phi, &mut scratch, opts.poisson_tol)?;
        // Cell by cell (independent, so the same for any thread count).
        prox.par_iter_mut().with_min_len(4096).enumerate().for_each(|(c, out)| {
            *out = if mask.active[c] {
                let mut mz = [0.0; 3];
                for a in 1..d {
                    mz[a - 1] = zv[a][c];
                }
                prox_j(zv[0][c], mz, gamma)
            } else {
                (0.0, [0.0; 3])
            };
        });
        par_fill(&mut wv[0], |c, w| *w = prox[c].0);
        for a in 1..d {
            par_fill(&mut wv[a], |c, w| *w = prox[c].1[a - 1]);
        }
        // y = prox_G2(2 w - z).
        for a in 0..d {
            let (w, z) = (&wu.comps[a], &zu.comps[a]);
            par_fill(&mut ru.comps[a], |i, r| *r = 2.0 * w[i] - z[i]);
            let (w, z) = (&wv[a], &zv[a]);
            par_fill(&mut rv[a], |i, r| *r = 2.0 * w[i] - z[i]);
        }
        project_coupling(g, &ru, &rv, &mut yu, held.as_ref().zip(thomas.as_mut()));
        interp_into(g, &yu, &mut yv);
        let al = opts.alpha;
        for a in 0..d {
            let (y, w) = (&yu.comps[a], &wu.comps[a]);
            par_fill(&mut zu.comps[a], |i, z| *z += al * (y[i] - w[i]));
            let (y, w) = (&yv[a], &wv[a]);
            par_fill(&mut zv[a], |i, z| *z += al * (y[i] - w[i]));
        }
        iters = k + 1;
        if k % 10 == 9 || k + 1 == opts.iterations {
            let act = vol * j_value(mask, &wv, d);
            let iu = interp(g, &wu);
            coupling = (vol
                * (0..d).map(|a| iu[a].iter().zip(&wv[a]).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()).sum::<f64>())
            .sqrt();
            log.push(IterationLog {
                iteration: k,
                action: act,
                stationarity: coupling,
                step: 0.0,
                poisson_iterations: 0,
            });
            if let Some(cb) = opts.progress {
                cb(k, act, coupling);
            }
            progress(&SpacetimeProgress {
                phase: "bb",
                iteration: k,
                action: act,
                stationarity: Some(coupling),
                support_cells: None,
            });
            let size = (vol * (0..d).map(|a| wv[a].iter().map(|x| x * x).sum::<f64>()).sum::<f64>()).sqrt();
            let change = (last_action - act).abs() / act.abs().max(f64::MIN_POSITIVE);
            converged = coupling <= opts.tol * size && change <= opts.tol;
            if opts.action_tol > 0.0 && change <= opts.action_tol {
                break;
            }
            last_action = act;
        }
    }
    if let Some(mps) = &masked_ps {
        // The reported field on the masked affine set itself (U is in the box's `C`, and its flux beside the
        // forbidden cells only tends to zero as the iteration converges).
        let mut phi = vec![0.0; n];
        pit += project_affine(g, mask, mps, &bd, &mut wu, &mut phi, &mut scratch, opts.poisson_tol)?;
    }
    let mut sol = finish(problem, wu, iters, coupling, converged, pit, log, start);
    sol.action = vol * j_value(mask, &wv, d);
    sol.w2_squared = 2.0 * sol.action;
    sol.centred_density = Some(std::mem::take(&mut wv[0]));
    Ok((sol, Iterate { u: zu, v: zv }))
}

fn j_value(s: &Support, v: &[Vec<f64>], d: usize) -> f64 {
    let mut e = 0.0;
    for c in 0..v[0].len() {
        if !s.active[c] {
            continue;
        }
        let m2: f64 = (1..d).map(|a| v[a][c] * v[a][c]).sum();
        if m2 > 0.0 && v[0][c] > 0.0 {
            e += m2 / (2.0 * v[0][c]);
        }
    }
    e
}

/// The proximal map of `(rho, m) -> |m|^2 / (2 rho)` (with value `+inf` for `rho < 0`, and for `rho = 0 != m`).
/// `m` holds up to 3 momentum components (unused ones zero); the returned momentum has the same layout.
pub fn prox_j(r: f64, m: [f64; 3], gamma: f64) -> (f64, [f64; 3]) {
    let m2: f64 = m.iter().map(|x| x * x).sum();
    let q = 0.5 * gamma * m2;
    // f(x) = (x - r)(x + gamma)^2 - q, increasing and convex for x >= max(r, 0); find its root there.
    let f = |x: f64| (x - r) * (x + gamma) * (x + gamma) - q;
    let mut lo = r.max(0.0);
    if f(lo) >= 0.0 {
        // Root below max(r, 0): only possible when r > 0 and q = 0, or the root is <= 0.
        if q == 0.0 && r > 0.0 {
            return (r, [0.0; 3]);
        }
        return (0.0, [0.0; 3]);
    }
    // One Newton step from `lo` overshoots the root (f is convex there): a tight upper bracket.
    let slope = (lo + gamma) * (3.0 * lo + gamma - 2.0 * r);
    let mut hi = if slope > 0.0 { lo - f(lo) / slope } else { lo + 1.0 };
    // Far from `lo` that step can overshoot by decades, and Halley's iteration only divides such a distance by 2 or
    // 3 per step. Each regime of the cubic has its own upper bracket: `lo + cbrt(q)` (then `x - r >= cbrt(q)` and
    // `x + gamma >= cbrt(q)`), `lo + q / (lo + gamma)^2` (then `x - r` and `(x + gamma)^2` are above their values at
    // `lo`), and, when `lo > r`, `sqrt(q / (lo - r)) - gamma` (at the root `(x + gamma)^2 = q / (x - r)`, at most
    // `q / (lo - r)`): the tightest is within a small factor of the root.
    hi = hi.min(lo + q.cbrt()).min(lo + q / ((lo + gamma) * (lo + gamma)));
    if lo > r {
        hi = hi.min(((q / (lo - r)).sqrt() - gamma).max(lo));
    }
    // A momentum so small that the Newton step is below one ulp of `lo` leaves `hi == lo`, and doubling a zero
    // width never brackets: start from the next float up (the root is then `lo` to rounding).
    if !(hi > lo) {
        hi = lo.next_up();
    }
    while f(hi) < 0.0 {
        hi = lo + 2.0 * (hi - lo);
    }
    let mut x = hi;
    for _ in 0..100 {
        let fx = f(x);
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        // Halley's step (cubic convergence, 3.4 steps per call on the 32^3 Gaussians against Newton's 6.4).
        let df = (x + gamma) * (3.0 * x + gamma - 2.0 * r);
        let ddf = 6.0 * x + 4.0 * gamma - 2.0 * r;
        let mut nx = x - 2.0 * fx * df / (2.0 * df * df - fx * ddf);
        if !(nx > lo && nx < hi) {
            nx = 0.5 * (lo + hi);
        }
        if (nx - x).abs() <= 1e-15 * x.abs().max(1e-300) {
            x = nx;
            break;
        }
        x = nx;
    }
    if x <= 0.0 {
        return (0.0, [0.0; 3]);
    }
    let s = x / (x + gamma);
    (x, m.map(|mi| mi * s))
}

/// Face-to-cell averages of every component.
fn interp(g: &SpaceTimeGrid, u: &FaceField) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; g.n_cells()]; g.dims()];
    interp_into(g, u, &mut out);
    out
}

/// [`interp`] into `out` (one vector of cells per component).
fn interp_into(g: &SpaceTimeGrid, u: &FaceField, out: &mut [Vec<f64>]) {
    for (a, out) in out.iter_mut().enumerate() {
        par_fill(out, |c, o| *o = cell_average(g, u, c, a));
    }
}

/// The projection on the affine set `C`: boundary faces set to the prescribed fluxes, then `U + grad phi` with
/// `-div grad phi = div U` (Neumann).
fn project_affine(
    g: &SpaceTimeGrid,
    s: &Support,
    ps: &PoissonSolver,
    bd: &FaceField,
    u: &mut FaceField,
    phi: &mut [f64],
    (div, gp): &mut (Vec<f64>, FaceField),
    tol: f64,
) -> Result<usize, SpacetimeError> {
    for a in 0..g.dims() {
        let (ua, ba) = (&mut u.comps[a], &bd.comps[a]);
        par_fill(ua, |f, x| {
            if !s.is_interior(g, f, a) {
                *x = ba[f];
            }
        });
        // par_fill hands out &mut of the same slot it computes; `x` keeps its value on interior faces.
    }
    divergence(g, s, u, div);
    let stats = ps.solve(div, phi, tol, 500)?;
    gradient(g, s, phi, gp);
    u.axpy(1.0, gp);
    Ok(stats.iterations)
}

/// The right-hand side `U + I^T V` of one block of `na + 1` face rows of `st` faces: face row `j` takes half of the
/// cell rows `j - 1` and `j`.
fn add_cell_halves(blk: &mut [f64], cells: &[f64], na: usize, st: usize) {
    for j in 0..=na {
        let row = &mut blk[j * st..(j + 1) * st];
        if j > 0 {
            row.iter_mut().zip(&cells[(j - 1) * st..j * st]).for_each(|(f, c)| *f += 0.5 * c);
        }
        if j < na {
            row.iter_mut().zip(&cells[j * st..(j + 1) * st]).for_each(|(f, c)| *f += 0.5 * c);
        }
    }
}

/// Per axis, the faces beside a cell off `support` (the faces [`MaskedSplitting::Coupling`] holds at zero).
fn held_faces(g: &SpaceTimeGrid, support: &Support) -> Vec<Vec<bool>> {
    (0..g.dims())
        .map(|a| {
            (0..g.n_faces(a))
                .into_par_iter()
                .with_min_len(4096)
                .map(|f| {
                    let (b, c, _) = g.face_cells(f, a);
                    b.is_some_and(|b| !support.active[b]) || c.is_some_and(|c| !support.active[c])
                })
                .collect()
        })
        .collect()
}

/// `out = (Id + I^T I)^-1 (U + I^T V)`: per line of faces along each axis, a tridiagonal solve (Thomas algorithm).
/// With `held` (the held faces and a face-sized buffer for the elimination's coefficients), the minimiser over
/// the fields that vanish on the held faces: their rows become `x = 0`, which leaves every other row as it was.
fn project_coupling(
    g: &SpaceTimeGrid,
    u: &FaceField,
    v: &[Vec<f64>],
    out: &mut FaceField,
    held: Option<(&Vec<Vec<bool>>, &mut FaceField)>,
) {
    if let Some((held, cp)) = held {
        return project_coupling_held(g, u, v, out, held, cp);
    }
    out.copy_from(u);
    for a in 0..g.dims() {
        let na = g.shape()[a];
        let st = g.strides()[a];
        let va = &v[a];
        // The matrix is the same on every line: diagonal 1 + 1/4 at the ends and 1 + 1/2 inside, off-diagonal
        // 1/4. Its Thomas coefficients are computed once; a block of `na + 1` face rows of `st` faces each is
        // swept row by row, all `st` lines at once.
        let off = 0.25;
        let diag = |j: usize| if j == 0 || j == na { 1.25 } else { 1.5 };
        let (mut cp, mut inv) = (vec![0.0; na + 1], vec![0.0; na + 1]);
        inv[0] = 1.0 / diag(0);
        cp[0] = off * inv[0];
        for j in 1..=na {
            inv[j] = 1.0 / (diag(j) - off * cp[j - 1]);
            cp[j] = off * inv[j];
        }
        let block = (na + 1) * st;
        let sweep = |q: usize, blk: &mut [f64]| {
            let cells = &va[q * na * st..(q + 1) * na * st];
            add_cell_halves(blk, cells, na, st);
            blk[..st].iter_mut().for_each(|x| *x *= inv[0]);
            for j in 1..=na {
                let (done, rest) = blk.split_at_mut(j * st);
                let prev = &done[(j - 1) * st..];
                rest[..st].iter_mut().zip(prev).for_each(|(x, p)| *x = (*x - off * p) * inv[j]);
            }
            for j in (0..na).rev() {
                let (head, next) = blk.split_at_mut((j + 1) * st);
                head[j * st..].iter_mut().zip(&next[..st]).for_each(|(x, n)| *x -= cp[j] * n);
            }
        };
        let comp = &mut out.comps[a];
        if comp.len() < PAR_MIN {
            comp.chunks_mut(block).enumerate().for_each(|(q, blk)| sweep(q, blk));
        } else {
            comp.par_chunks_mut(block).enumerate().for_each(|(q, blk)| sweep(q, blk));
        }
    }
}

/// [`project_coupling`] with held faces: the same sweeps, each line with its own coefficients (stored in `cp`).
fn project_coupling_held(
    g: &SpaceTimeGrid,
    u: &FaceField,
    v: &[Vec<f64>],
    out: &mut FaceField,
    held: &[Vec<bool>],
    cp: &mut FaceField,
) {
    out.copy_from(u);
    for a in 0..g.dims() {
        let na = g.shape()[a];
        let st = g.strides()[a];
        let (va, ha) = (&v[a], &held[a]);
        let off = 0.25;
        let diag = |j: usize| if j == 0 || j == na { 1.25 } else { 1.5 };
        let block = (na + 1) * st;
        let sweep = |q: usize, blk: &mut [f64], cpb: &mut [f64]| {
            let cells = &va[q * na * st..(q + 1) * na * st];
            let hb = &ha[q * block..(q + 1) * block];
            add_cell_halves(blk, cells, na, st);
            // Forward: row j's pivot is diag(j) - off cp(j - 1), cp(j) = off / pivot; a held row is x = 0, so its
            // cp is 0 and the next row sees no coupling back.
            for j in 0..=na {
                for l in 0..st {
                    let i = j * st + l;
                    if hb[i] {
                        blk[i] = 0.0;
                        cpb[i] = 0.0;
                        continue;
                    }
                    let (cprev, xprev) = if j > 0 { (cpb[i - st], blk[i - st]) } else { (0.0, 0.0) };
                    let inv = 1.0 / (diag(j) - off * cprev);
                    blk[i] = (blk[i] - off * xprev) * inv;
                    cpb[i] = if j < na { off * inv } else { 0.0 };
                }
            }
            for j in (0..na).rev() {
                for l in 0..st {
                    let i = j * st + l;
                    blk[i] -= cpb[i] * blk[i + st];
                }
            }
        };
        let (comp, cpc) = (&mut out.comps[a], &mut cp.comps[a]);
        if comp.len() < PAR_MIN {
            comp.chunks_mut(block).zip(cpc.chunks_mut(block)).enumerate().for_each(|(q, (b, c))| sweep(q, b, c));
        } else {
            comp.par_chunks_mut(block)
                .zip(cpc.par_chunks_mut(block))
                .enumerate()
                .for_each(|(q, (b, c))| sweep(q, b, c));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::prox_j;

    /// The proximal point minimises `|m'|^2 / (2 rho') + (|rho' - r|^2 + |m' - m|^2) / (2 gamma)`: checked against
    /// the objective at the returned point and at nearby points, and against the root of the cubic by bisection.
    #[test]
    fn prox_j_is_the_minimiser() {
        let obj = |r: f64, m: [f64; 3], g: f64, x: f64, p: [f64; 3]| {
            let p2: f64 = p.iter().map(|v| v * v).sum();
            let kin = if x > 0.0 {
                p2 / (2.0 * x)
            } else if p2 == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            kin + ((x - r).powi(2) + (0..3).map(|a| (p[a] - m[a]).powi(2)).sum::<f64>()) / (2.0 * g)
        };
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let r = 20.0 * next() - 5.0;
            let m = [8.0 * next() - 4.0, 8.0 * next() - 4.0, if next() < 0.5 { 0.0 } else { next() }];
            let g = 0.01 + 30.0 * next();
            let (x, p) = prox_j(r, m, g);
            assert!(x >= 0.0 && x.is_finite());
            let best = obj(r, m, g, x, p);
            for dx in [-1e-4, 1e-4] {
                let y = (x + dx).max(0.0);
                let q = m.map(|v| v * y / (y + g));
                assert!(obj(r, m, g, y, q) >= best - 1e-12 * best.abs().max(1.0), "r {r} m {m:?} g {g}");
            }
            if x > 0.0 {
                let q2 = 0.5 * g * m.iter().map(|v| v * v).sum::<f64>();
                let f = |y: f64| (y - r) * (y + g) * (y + g) - q2;
                let (mut lo, mut hi) = (r.max(0.0), r.max(0.0) + 1.0);
                while f(hi) < 0.0 {
                    hi *= 2.0;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid) < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                assert!((x - lo).abs() <= 1e-12 * lo.max(1.0), "r {r} m {m:?} g {g}: {x} vs {lo}");
            }
        }
        assert_eq!(prox_j(2.0, [0.0; 3], 1.0), (2.0, [0.0; 3]));
        assert_eq!(prox_j(-1.0, [1e-3, 0.0, 0.0], 1.0), (0.0, [0.0; 3]));
    }

    /// A momentum whose Newton step is below one ulp of the density used to loop for ever (the far field of the
    /// evacuation example on a 16^2 grid hung Solver A): the root is the density itself, to rounding.
    #[test]
    fn prox_j_of_a_vanishing_or_huge_momentum_is_its_root() {
        for (r, m, g) in [(1.0, 1e-20, 1.0), (3.0, 1e-30, 0.5), (1e6, 1e-3, 1e-3), (0.0, 1e-200, 2.0)] {
            let (x, p) = prox_j(r, [m, 0.0, 0.0], g);
            assert!(x >= r.max(0.0) && x - r.max(0.0) <= 4.0 * f64::EPSILON * r.max(1e-300), "{r} {m} {g}: {x}");
            assert!(p[0] >= 0.0 && p[0] <= m, "{r} {m} {g}: {p:?}");
        }
        // The other end (found by the `spacetime_prox` fuzz target): a huge momentum, where the first Newton
        // bracket was 43 decades too high and 100 Halley steps, each halving the distance, stopped far from the
        // root; and a root far below a large negative `r`, 10x off after 100 steps. Roots of the cubic now.
        for (r, m, g) in [
            (0.0, -1.0384593727949988e34, 1.0),
            (1.0, 1e30, 1e-6),
            (-5.0, 1e40, 1e-3),
            (-6.257521799511586e92, 3.653754093327341e46, 4.4759382218204396e-91),
        ] {
            let (x, _) = prox_j(r, [m, 0.0, 0.0], g);
            let f = |y: f64| (y - r) * (y + g) * (y + g) - 0.5 * g * m * m;
            assert!(f(x * (1.0 - 1e-12)) < 0.0 && f(x * (1.0 + 1e-12)) > 0.0, "{r} {m} {g}: {x}");
        }
    }
}
