//! Algorithm 1 of the simplex-soup paper: damped Newton with the Kitagawa–Mérigot–Thibert step rule.

use super::error::SolveError;
use super::linear::{DirectCache, Laplacian, LinearSolver};
use super::oracle::CellOracle;
use monge_geometry::restricted::CellIntegrals;
use monge_geometry::triangulation::hilbert_order;
use rayon::prelude::*;
use std::time::Instant;

/// The norm of `G(psi) - nu` compared with the tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ResidualNorm {
    /// The Euclidean norm, the one of Algorithm 1 (masses normalised to total 1).
    #[default]
    L2,
    /// The largest absolute mass error (masses normalised to total 1).
    Max,
    /// The largest relative mass error `max_i |G_i - nu_i| / nu_i` (the peers' criterion).
    MaxRelative,
}

/// Rounds of the empty-cell perturbation without fewer empty cells after which it gives up.
const STALLED_ROUNDS: u32 = 6;

/// From this many sites on, [`LinearSolver::Auto`] is [`LinearSolver::Amg`] (see the `linear` module's
/// measurements).
const AMG_FROM: usize = 10_000;

/// Options of [`solve`].
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Stop when the residual, in `norm`, is at most this (masses normalised to total 1). Default `1e-6`.
    pub tol: f64,
    /// The stopping norm. Default [`ResidualNorm::L2`].
    pub norm: ResidualNorm,
    /// The Newton linear solver. Default [`LinearSolver::Auto`].
    pub linear_solver: LinearSolver,
    /// Relative residual of the CG solve. Default `1e-10`.
    pub cg_tol: f64,
    /// Inexact Newton for the CG solver: each solve stops at the relative residual
    /// `max(cg_tol, min(cg_forcing, |G(psi) - nu|_2 / |nu|_2))`, so early iterations, far from the solution, do not
    /// solve to `cg_tol` a system whose answer the next iteration replaces (inexact Newton, with the forcing term
    /// capped at `cg_forcing`); a direction that no damping accepts is solved again to `cg_tol`. `0` solves every
    /// system to `cg_tol`. Default `0.01`: it cut the CG time severalfold with the same number of Newton iterations,
    /// where `0.1` needed one iteration more (measured: BENCHMARKS.md, 'Figures moved from the code').
    pub cg_forcing: f64,
    /// Iteration cap of the CG solve. Default `100_000`.
    pub cg_max_iterations: usize,
    /// Newton iteration cap. Default `200`.
    pub max_iterations: usize,
    /// Largest `l` tried in the damping `2^-l`. Default `40`.
    pub max_halvings: u32,
    /// Rounds of the initial-weight perturbation for cells empty at `psi0`, at most (it also stops after six rounds
    /// without fewer empty cells, and the continuation takes over). Default `40`.
    pub perturbation_rounds: u32,
    /// Initial weights to use instead of Proposition 25's `psi0_i = -d(y_i, K)^2`.
    pub initial_weights: Option<Vec<f64>>,
    /// When the direct solve cannot start (cells empty at `psi0` that the perturbation cannot fill) or stalls (no
    /// damping step, no convergence), continue instead: a similarity of the targets onto the source, then a homotopy
    /// from their projections and from the start's cell masses (`semi_discrete::continuation`). Default `true`.
    pub continuation: bool,
    /// Merge coincident targets into one with their summed mass (their common cell is split between them in the
    /// solution, in proportion to their masses); with `false`, coincident targets are
    /// [`SolveError::DuplicateTargets`]. Default `true`.
    pub merge_duplicates: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            tol: 1e-6,
            norm: ResidualNorm::L2,
            linear_solver: LinearSolver::Auto,
            cg_tol: 1e-10,
            cg_forcing: 0.01,
            cg_max_iterations: 100_000,
            max_iterations: 200,
            max_halvings: 40,
            perturbation_rounds: 40,
            initial_weights: None,
            continuation: true,
            merge_duplicates: true,
        }
    }
}

/// One Newton iteration of the log (iteration 0 is the initial state).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IterationLog {
    /// The iteration number (0: initial weights).
    pub iteration: usize,
    /// `max_i |G_i(psi) - nu_i|` after this iteration (normalised masses).
    pub residual_max: f64,
    /// `|G(psi) - nu|_2` after this iteration.
    pub residual_l2: f64,
    /// `max_i |G_i - nu_i| / nu_i`.
    pub residual_max_relative: f64,
    /// The accepted step `2^-l` (1 for iteration 0).
    pub step: f64,
    /// The smallest normalised cell mass.
    pub min_cell_mass: f64,
    /// Seconds spent computing cells in this iteration (all trial steps).
    pub seconds_cells: f64,
    /// Seconds spent in the linear solve.
    pub seconds_linear: f64,
    /// CG iterations, when CG is the solver.
    pub cg_iterations: Option<usize>,
    /// Number of Hessian off-diagonal entries (pairs of adjacent cells).
    pub hessian_entries: usize,
}

/// What a stage of the solve was (see [`StageLog`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StageKind {
    /// Algorithm 1 from Proposition 25's weights on the given targets.
    Direct,
    /// The same on the targets moved by a similarity onto the source (centroid and spread matched), which leaves the
    /// Laguerre cells unchanged under a change of weights.
    Similarity,
    /// One step of the homotopy from a start whose cells are all non-empty (the targets' projections onto the
    /// support, and the start's own cell masses) to the problem.
    Homotopy,
    /// Algorithm 1 on the given targets from the weights the similarity's solution maps to.
    Polish,
    /// A solve on the density `rho^t` (see [`super::solve_soup`]), from the last one's weights.
    Density,
}

/// One stage of the solve: what it was, the homotopy parameter it reached (1: the problem itself), its Newton
/// iterations, its final residual (`|G - nu|_2` for that stage's targets), whether it met its tolerance, its time.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StageLog {
    /// What the stage was.
    pub kind: StageKind,
    /// The homotopy parameter reached (1 for the stages that solve the problem itself).
    pub t: f64,
    /// Newton iterations of the stage.
    pub newton_iterations: usize,
    /// The residual at its end, in the Euclidean norm.
    pub residual_l2: f64,
    /// Whether it met its tolerance (a failed stage is followed by another).
    pub converged: bool,
    /// Its seconds.
    pub seconds: f64,
}

/// The result of [`solve`].
#[derive(Clone, Debug)]
pub struct Solution {
    /// The weights `psi` (power distance `|x - y_i|^2 + psi_i`), normalised to zero mean.
    pub psi: Vec<f64>,
    /// The normalised target masses `nu` (total 1).
    pub target_masses: Vec<f64>,
    /// The normalised cell masses `G_i(psi)` (total 1).
    pub masses: Vec<f64>,
    /// The cell centroids.
    pub centroids: Vec<[f64; 3]>,
    /// `W2^2(mu, nu)` for the normalised measures: `sum_i integral over Lag_i of |x - y_i|^2 dmu / mu(K)`.
    pub transport_cost: f64,
    /// `epsilon0 = min(min_i G_i(psi0), min_i nu_i) / 2` (Proposition 24).
    pub epsilon0: f64,
    /// How many sites had their initial weight perturbed because their cell was empty at `psi0`.
    pub perturbed_sites: usize,
    /// How many targets coincided with an earlier one and were merged into it ([`SolveOptions::merge_duplicates`]).
    pub merged_targets: usize,
    /// `|sum_i mass_i - mu(K)| / mu(K)` at the solution: the cells' partition check.
    pub partition_error: f64,
    /// The per-iteration log over all stages; `log.len() - 1` Newton iterations were done.
    pub log: Vec<IterationLog>,
    /// The stages: one `Direct` stage when Algorithm 1 solved the problem as given, else the continuation's.
    pub stages: Vec<StageLog>,
    /// The raw integrals (oracle units) at the solution, Hessian included.
    pub integrals: CellIntegrals,
    /// Total seconds.
    pub seconds: f64,
}

impl Solution {
    /// The number of Newton iterations done.
    pub fn newton_iterations(&self) -> usize {
        self.log.len().saturating_sub(1)
    }
    /// The final state of the log.
    pub fn last(&self) -> &IterationLog {
        self.log.last().expect("the log holds at least iteration 0")
    }
}

struct Residual {
    max: f64,
    l2: f64,
    max_rel: f64,
    min_mass: f64,
}

fn residual(g: &[f64], nu: &[f64]) -> Residual {
    let mut r = Residual { max: 0.0, l2: 0.0, max_rel: 0.0, min_mass: f64::INFINITY };
    for (a, b) in g.iter().zip(nu) {
        let d = (a - b).abs();
        r.max = r.max.max(d);
        r.l2 += d * d;
        r.max_rel = r.max_rel.max(d / b);
        r.min_mass = r.min_mass.min(*a);
    }
    r.l2 = r.l2.sqrt();
    r
}

impl Residual {
    fn in_norm(&self, norm: ResidualNorm) -> f64 {
        match norm {
            ResidualNorm::L2 => self.l2,
            ResidualNorm::Max => self.max,
            ResidualNorm::MaxRelative => self.max_rel,
        }
    }
}

/// Check and normalise the targets: finite, distinct points; positive finite masses summing to 1.
pub fn normalized_targets(points: &[[f64; 3]], masses: Option<&[f64]>) -> Result<Vec<f64>, SolveError> {
    let nu = validated_masses(points, masses)?;
    let first = first_equal(points);
    match (0..points.len()).find(|&i| first[i] != i) {
        Some(second) => Err(SolveError::DuplicateTargets { first: first[second], second, point: points[second] }),
        None => Ok(nu),
    }
}

/// For each point, the smallest index of a point equal to it.
fn first_equal(points: &[[f64; 3]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (points[a], points[b]);
        p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])).then(p[2].total_cmp(&q[2])).then(a.cmp(&b))
    });
    let mut first: Vec<usize> = (0..points.len()).collect();
    for w in order.windows(2) {
        if points[w[0]] == points[w[1]] {
            first[w[1]] = first[w[0]];
        }
    }
    first
}

/// Check and normalise the targets: finite points; positive finite masses summing to 1 (coincident points allowed).
fn validated_masses(points: &[[f64; 3]], masses: Option<&[f64]>) -> Result<Vec<f64>, SolveError> {
    let n = points.len();
    if n == 0 {
        return Err(SolveError::NoTargets);
    }
    if let Some(index) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(SolveError::NonFinite { what: "target point", index });
    }
    let nu: Vec<f64> = match masses {
        Some(m) => {
            if m.len() != n {
                return Err(SolveError::MassCount { masses: m.len(), points: n });
            }
            if let Some(index) = m.iter().position(|x| !x.is_finite()) {
                return Err(SolveError::NonFinite { what: "target mass", index });
            }
            let count = m.iter().filter(|&&x| x <= 0.0).count();
            if let Some(index) = m.iter().position(|&x| x <= 0.0) {
                return Err(SolveError::NonPositiveMass { index, value: m[index], count });
            }
            // Scaled by a power of two first (exact), so that the sum neither overflows (masses of 1e308) nor
            // underflows; wherever the plain sum is finite the quotients are bit for bit the same.
            let s = monge_geometry::scale::power_of_two_inverse(m.iter().cloned().fold(0.0, f64::max));
            let total: f64 = m.iter().map(|x| x * s).sum();
            let nu: Vec<f64> = m.iter().map(|x| x * s / total).collect();
            if let Some(index) = nu.iter().position(|&x| !(x >= f64::MIN_POSITIVE)) {
                return Err(SolveError::NegligibleMass { index, value: m[index] });
            }
            nu
        }
        None => vec![1.0 / n as f64; n],
    };
    Ok(nu)
}

/// A deterministic pseudo-random number in [0, 1) from two integers (SplitMix64).
fn unit_hash(a: u64, b: u64) -> f64 {
    let mut z = a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_add(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

fn integrate<O: CellOracle>(oracle: &O, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, SolveError> {
    oracle.integrate(sites, psi).map_err(cells_error)
}

fn cells_error<E: std::error::Error + Send + Sync + 'static>(e: E) -> SolveError {
    SolveError::Cells(Box::new(e))
}

/// Solve the semi-discrete OT problem between the source `oracle` and the points `sites` with masses `masses`
/// (uniform when `None`; both measures are normalised to total mass 1) by Algorithm 1.
///
/// Initial weights follow Proposition 25 (`psi0_i = -d(y_i, K)^2`); cells still empty are enlarged by lowering
/// their weight in growing steps (Section 6.1, "in practice ... we slightly perturb psi0"). Each iteration solves
/// `L v = G(psi) - nu` (`L = -DG(psi)`, on `{cst}⊥`) and takes the largest `2^-l` with
/// `min_i G_i >= epsilon0` and `|G - nu| <= (1 - 2^-(l+1)) |G(psi_k) - nu|` (the KMT rule, Euclidean norm).
///
/// ```
/// use monge_transport::semi_discrete::{reference::Segment, solve, SolveOptions};
/// // The segment [0, 1] x {0} x {0} with uniform density, to three points with masses 1/2, 1/4, 1/4.
/// let source = Segment::uniform([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
/// let sites = [[0.1, 0.2, 0.0], [0.5, -0.1, 0.3], [0.9, 0.0, 0.0]];
/// let sol = solve(&source, &sites, Some(&[2.0, 1.0, 1.0]), &SolveOptions::default()).unwrap();
/// assert!((sol.masses[0] - 0.5).abs() < 1e-6);
/// assert!(sol.newton_iterations() < 20);
/// ```
pub fn solve<O: CellOracle>(
    oracle: &O,
    sites: &[[f64; 3]],
    masses: Option<&[f64]>,
    options: &SolveOptions,
) -> Result<Solution, SolveError> {
    solve_with_progress(oracle, sites, masses, options, &mut |_| {})
}

/// [`solve`], calling `progress` after every iteration (iteration 0 included).
///
/// The oracle sees the sites in Hilbert order ([`hilbert_order`]), not in the caller's: cells that are neighbours
/// in space are then neighbours in every per-site array, for fewer cache misses in the cells and in the Newton solve
/// (measured: BENCHMARKS.md, 'Figures moved from the code'). The solution and the errors are given back in the caller's
/// order.
pub fn solve_with_progress<O: CellOracle>(
    oracle: &O,
    sites: &[[f64; 3]],
    masses: Option<&[f64]>,
    options: &SolveOptions,
    progress: &mut dyn FnMut(&IterationLog),
) -> Result<Solution, SolveError> {
    let start = Instant::now();
    if !(options.tol > 0.0) || !options.tol.is_finite() {
        return Err(SolveError::InvalidOption(format!("tolerance {} must be positive", options.tol)));
    }
    let nu = validated_masses(sites, masses)?;
    let n = sites.len();
    if let Some(w) = &options.initial_weights {
        if w.len() != n {
            return Err(SolveError::InvalidOption(format!("{} initial weights for {n} points", w.len())));
        }
        if let Some(index) = w.iter().position(|x| !x.is_finite()) {
            return Err(SolveError::NonFinite { what: "initial weight", index });
        }
    }
    let first = first_equal(sites);
    if let Some(second) = (0..n).find(|&i| first[i] != i) {
        if !options.merge_duplicates {
            return Err(SolveError::DuplicateTargets { first: first[second], second, point: sites[second] });
        }
        return solve_merged(oracle, sites, &nu, &first, options, progress);
    }
    let order = hilbert_order(sites);
    let sorted_sites: Vec<[f64; 3]> = order.iter().map(|&i| sites[i as usize]).collect();
    let sorted_nu: Vec<f64> = order.iter().map(|&i| nu[i as usize]).collect();
    let initial: Option<Vec<f64>> =
        options.initial_weights.as_ref().map(|w| order.iter().map(|&i| w[i as usize]).collect());
    let original = |i: usize| order[i] as usize;
    let mut solution =
        solve_sorted(oracle, &sorted_sites, sorted_nu, initial, &order, options, progress).map_err(|e| match e {
            SolveError::DisconnectedCells { iteration, components, example, connected } => {
                SolveError::DisconnectedCells {
                    iteration,
                    components,
                    example: original(example),
                    connected: original(connected),
                }
            }
            SolveError::InseparableTargets { sites } => {
                let mut sites: Vec<usize> = sites.into_iter().map(original).collect();
                sites.sort_unstable();
                SolveError::InseparableTargets { sites }
            }
            other => other,
        })?;
    solution.unsort(&order);
    solution.seconds = start.elapsed().as_secs_f64();
    Ok(solution)
}

/// [`solve_with_progress`] with coincident targets: each group is solved as one target with the group's summed mass,
/// then its cell is shared by the group's points in proportion to their masses (weights and centroids shared; the
/// Hessian's entries between groups are given to each group's first point).
fn solve_merged<O: CellOracle>(
    oracle: &O,
    sites: &[[f64; 3]],
    nu: &[f64],
    first: &[usize],
    options: &SolveOptions,
    progress: &mut dyn FnMut(&IterationLog),
) -> Result<Solution, SolveError> {
    let unique: Vec<usize> = (0..sites.len()).filter(|&i| first[i] == i).collect();
    let mut slot = vec![usize::MAX; sites.len()];
    for (k, &i) in unique.iter().enumerate() {
        slot[i] = k;
    }
    let group = |i: usize| slot[first[i]];
    let mut summed = vec![0.0; unique.len()];
    for (i, m) in nu.iter().enumerate() {
        summed[group(i)] += m;
    }
    let points: Vec<[f64; 3]> = unique.iter().map(|&i| sites[i]).collect();
    let mut inner = options.clone();
    inner.initial_weights = options.initial_weights.as_ref().map(|w| unique.iter().map(|&i| w[i]).collect());
    let back = |k: usize| unique[k];
    let mut sol = solve_with_progress(oracle, &points, Some(&summed), &inner, progress).map_err(|e| match e {
        SolveError::DisconnectedCells { iteration, components, example, connected } => {
            SolveError::DisconnectedCells { iteration, components, example: back(example), connected: back(connected) }
        }
        SolveError::InseparableTargets { sites } => {
            SolveError::InseparableTargets { sites: sites.into_iter().map(back).collect() }
        }
        other => other,
    })?;
    let share = |i: usize| nu[i] / summed[group(i)];
    let n = sites.len();
    sol.psi = (0..n).map(|i| sol.psi[group(i)]).collect();
    sol.target_masses = nu.to_vec();
    sol.masses = (0..n).map(|i| sol.masses[group(i)] * share(i)).collect();
    sol.centroids = (0..n).map(|i| sol.centroids[group(i)]).collect();
    let cells = &mut sol.integrals;
    cells.mass = (0..n).map(|i| cells.mass[group(i)] * share(i)).collect();
    cells.cost = (0..n).map(|i| cells.cost[group(i)] * share(i)).collect();
    cells.moment = (0..n).map(|i| cells.moment[group(i)].map(|c| c * share(i))).collect();
    for e in cells.hessian.iter_mut() {
        (e.i, e.j) = (back(e.i as usize) as u32, back(e.j as usize) as u32);
    }
    sol.merged_targets = n - unique.len();
    Ok(sol)
}

impl Solution {
    /// Renumbers a solution of the sites in `order` (`order[k]` is the caller's index of site `k`) back to the
    /// caller's numbering.
    fn unsort(&mut self, order: &[u32]) {
        fn back<T: Copy + Default>(sorted: &[T], order: &[u32]) -> Vec<T> {
            let mut out = vec![T::default(); sorted.len()];
            for (k, &i) in order.iter().enumerate() {
                out[i as usize] = sorted[k];
            }
            out
        }
        self.psi = back(&self.psi, order);
        self.target_masses = back(&self.target_masses, order);
        self.masses = back(&self.masses, order);
        self.centroids = back(&self.centroids, order);
        let cells = &mut self.integrals;
        cells.mass = back(&cells.mass, order);
        cells.moment = back(&cells.moment, order);
        cells.cost = back(&cells.cost, order);
        for e in cells.hessian.iter_mut() {
            let (i, j) = (order[e.i as usize], order[e.j as usize]);
            (e.i, e.j) = (i.min(j), i.max(j));
        }
        cells.hessian.sort_unstable_by_key(|e| (e.i, e.j));
    }
}

/// Algorithm 1 on sites in Hilbert order with their normalised masses `nu` and initial weights; `order[k]` is the
/// caller's index of site `k` (the per-site hash of the empty-cell perturbation reads it, so the perturbation
/// follows the caller's sites, not their order). When the direct solve cannot start or stalls, the continuation of
/// [`super::continuation`] takes over (unless [`SolveOptions::continuation`] is off).
fn solve_sorted<O: CellOracle>(
    oracle: &O,
    sites: &[[f64; 3]],
    nu: Vec<f64>,
    initial_weights: Option<Vec<f64>>,
    order: &[u32],
    options: &SolveOptions,
    progress: &mut dyn FnMut(&IterationLog),
) -> Result<Solution, SolveError> {
    let start = Instant::now();
    let n = sites.len();
    let total = oracle.total_mass();
    if !(total > 0.0 && total.is_finite()) {
        return Err(SolveError::EmptySource(total));
    }
    if let Some(components) = oracle.support_components() {
        if components.len() > 1 {
            return Err(SolveError::DisconnectedSupport { components });
        }
    }
    let mut run = Run::new(oracle, options, n, progress);
    let direct = run
        .start(sites, initial_weights, order)
        .and_then(|(psi, cells)| run.newton(sites, &nu, psi, cells, options.tol, options.norm, options.max_iterations));
    let (psi, cells) = match direct {
        Ok(found) => {
            run.stage(StageKind::Direct, 1.0, true);
            found
        }
        Err(e) if options.continuation && super::continuation::recoverable(&e) => {
            run.stage(StageKind::Direct, 0.0, false);
            super::continuation::solve(&mut run, sites, &nu, order, e)?
        }
        Err(e) => return Err(e),
    };
    run.finish(sites, nu, psi, cells, start)
}

/// The damped Newton iteration and its bookkeeping, shared by the direct solve and every stage of the continuation:
/// the log (iterations numbered across stages), the stages, the cached factorisation or multigrid hierarchy, and the
/// time spent.
pub(super) struct Run<'a, O: CellOracle> {
    pub oracle: &'a O,
    pub options: &'a SolveOptions,
    pub total: f64,
    linear_solver: LinearSolver,
    direct: DirectCache,
    log: Vec<IterationLog>,
    pub stages: Vec<StageLog>,
    /// Newton iterations and seconds at the end of the last recorded stage.
    stage_mark: (usize, Instant),
    epsilon0: f64,
    perturbed: usize,
    /// Seconds of cell evaluations in starts not yet logged (they go to the next iteration-0 entry).
    start_seconds: f64,
    progress: &'a mut dyn FnMut(&IterationLog),
}

impl<'a, O: CellOracle> Run<'a, O> {
    fn new(oracle: &'a O, options: &'a SolveOptions, n: usize, progress: &'a mut dyn FnMut(&IterationLog)) -> Self {
        let linear_solver = match options.linear_solver {
            LinearSolver::Auto if n >= AMG_FROM => LinearSolver::Amg,
            LinearSolver::Auto if oracle.volumetric() => LinearSolver::Cg,
            LinearSolver::Auto => LinearSolver::Cholesky,
            chosen => chosen,
        };
        Run {
            oracle,
            options,
            total: oracle.total_mass(),
            linear_solver,
            direct: DirectCache::default(),
            log: Vec::new(),
            stages: Vec::new(),
            stage_mark: (0, Instant::now()),
            epsilon0: 0.0,
            perturbed: 0,
            start_seconds: 0.0,
            progress,
        }
    }

    /// Newton iterations done so far, all stages together.
    pub fn iterations(&self) -> usize {
        self.log.len().saturating_sub(1)
    }

    /// Records a stage that ended at homotopy parameter `t` (converged or not) since the last one.
    pub fn stage(&mut self, kind: StageKind, t: f64, converged: bool) {
        let (iterations, since) = self.stage_mark;
        let residual_l2 = self.log.last().map_or(f64::NAN, |l| l.residual_l2);
        self.stages.push(StageLog {
            kind,
            t,
            newton_iterations: self.iterations() - iterations,
            residual_l2,
            converged,
            seconds: since.elapsed().as_secs_f64(),
        });
        self.stage_mark = (self.iterations(), Instant::now());
    }

    /// Initial weights with every cell non-empty: `initial` or Proposition 25's `psi0_i = -d(y_i, K)^2`, then the
    /// perturbation of Section 6.1 ("in practice ... we slightly perturb psi0") for cells still empty: lower `psi_i`
    /// of every still-empty cell by its own amount, doubled each round the cell stays empty, with a per-site factor
    /// in [1/2, 3/2) so that ties between sites sharing a closest point break. A cell empty at psi0 has a closest
    /// point x_i of K where its power is minimal (Proposition 25); lowering its weight alone gives it a
    /// neighbourhood of x_i. [`SolveError::InseparableTargets`] when cells stay empty.
    pub fn start(
        &mut self,
        sites: &[[f64; 3]],
        initial: Option<Vec<f64>>,
        order: &[u32],
    ) -> Result<(Vec<f64>, CellIntegrals), SolveError> {
        let n = sites.len();
        let oracle = self.oracle;
        let started = Instant::now();
        let scale = oracle.diameter().max(f64::MIN_POSITIVE);
        let mut psi: Vec<f64> = match initial {
            Some(w) => w,
            // Independent closest-point queries, in parallel: serially they were a visible share of a small solve's
            // first iteration (measured: BENCHMARKS.md, 'Figures moved from the code').
            None => sites.par_iter().with_min_len(1024).map(|&p| -oracle.squared_distance_to_support(p)).collect(),
        };
        let mut cells = integrate(oracle, sites, &psi)?;
        let mut lowered = vec![0.0f64; n];
        let mut round = 0;
        let mut fewest = (usize::MAX, 0);
        loop {
            let empty: Vec<usize> = (0..n).filter(|&i| !(cells.mass[i] > 0.0)).collect();
            if empty.is_empty() {
                break;
            }
            // The lowered cells take mass from their neighbours, which may empty in turn: when the count of empty
            // cells has not fallen for `STALLED_ROUNDS` rounds the perturbation is not converging, and the
            // continuation (which needs no perturbation) does better than further rounds.
            if empty.len() < fewest.0 {
                fewest = (empty.len(), round);
            }
            if round >= self.options.perturbation_rounds || round >= fewest.1 + STALLED_ROUNDS {
                return Err(SolveError::InseparableTargets { sites: empty });
            }
            for &i in &empty {
                let factor = 0.5 + unit_hash(u64::from(order[i]), round as u64);
                let next = if lowered[i] == 0.0 { 1e-10 * scale * scale * factor } else { 2.0 * lowered[i] * factor };
                psi[i] -= next - lowered[i];
                lowered[i] = next;
            }
            cells = integrate(oracle, sites, &psi)?;
            round += 1;
        }
        self.perturbed = self.perturbed.max(lowered.iter().filter(|&&p| p > 0.0).count());
        self.start_seconds += started.elapsed().as_secs_f64();
        Ok((psi, cells))
    }

    /// Algorithm 1 from weights `psi` whose cells `cells` are all non-empty, to the residual `tol` in `norm` within
    /// `max_iterations` Newton iterations. Each iteration solves `L v = G(psi) - nu` (`L = -DG(psi)`, on `{cst}⊥`)
    /// and takes the largest `2^-l` with `min_i G_i >= epsilon0` and `|G - nu| <= (1 - 2^-(l+1)) |G(psi_k) - nu|`
    /// (the KMT rule, Euclidean norm), `epsilon0 = min(min_i G_i(psi), min_i nu_i) / 2` (Proposition 24).
    #[allow(clippy::too_many_arguments)]
    pub fn newton(
        &mut self,
        sites: &[[f64; 3]],
        nu: &[f64],
        mut psi: Vec<f64>,
        mut cells: CellIntegrals,
        tol: f64,
        norm: ResidualNorm,
        max_iterations: usize,
    ) -> Result<(Vec<f64>, CellIntegrals), SolveError> {
        let (oracle, options, total, n) = (self.oracle, self.options, self.total, sites.len());
        let mut g: Vec<f64> = cells.mass.iter().map(|m| m / total).collect();
        let mut res = residual(&g, nu);
        self.epsilon0 = 0.5 * res.min_mass.min(nu.iter().cloned().fold(f64::INFINITY, f64::min));
        let epsilon0 = self.epsilon0;
        if self.log.is_empty() {
            self.log.push(IterationLog {
                iteration: 0,
                residual_max: res.max,
                residual_l2: res.l2,
                residual_max_relative: res.max_rel,
                step: 1.0,
                min_cell_mass: res.min_mass,
                seconds_cells: std::mem::take(&mut self.start_seconds),
                seconds_linear: 0.0,
                cg_iterations: None,
                hessian_entries: cells.hessian.len(),
            });
            (self.progress)(&self.log[0]);
        }
        let nu_l2 = nu.iter().map(|x| x * x).sum::<f64>().sqrt();
        let target_l2 = match norm {
            ResidualNorm::L2 | ResidualNorm::Max => tol,
            ResidualNorm::MaxRelative => tol * nu.iter().fold(f64::INFINITY, |m, &x| m.min(x)),
        };
        let mut iteration = 0;
        while res.in_norm(norm) > tol {
            iteration += 1;
            let global = self.iterations() + 1;
            if iteration > max_iterations {
                return Err(SolveError::NotConverged { iterations: max_iterations, residual: res.in_norm(norm), tol });
            }
            let t = Instant::now();
            // The Laplacian holds the Hessian now; its list and the cells' integrals are not needed again (an
            // accepted step brings its own), so they are freed before the line search's diagrams are built.
            let mut lap = Some(Laplacian::new(n, &std::mem::take(&mut cells.hessian), total));
            drop(std::mem::take(&mut cells));
            let (components, example) = lap.as_ref().expect("just built").components();
            if components > 1 {
                let example = example.unwrap_or(0);
                return Err(SolveError::DisconnectedCells { iteration: global, components, example, connected: 0 });
            }
            let rhs: Vec<f64> = g.iter().zip(nu).map(|(a, b)| a - b).collect();
            let mut seconds_linear = t.elapsed().as_secs_f64();
            let mut seconds_cells = 0.0;
            let mut accepted = None;
            let mut cg_iterations = None;
            // An inexact direction that no damping accepts is solved again to `cg_tol`, Algorithm 1's own direction
            // (a direct solve is exact already). Nor more accurately than the stopping test needs: a full step along
            // a direction with relative residual r leaves about r |G - nu|_2 of mass error (to first order), and a
            // tenth of the tolerance in l2 bounds every norm of the test (the max norm is at most the l2 one; a
            // relative error at most it over the least target).
            let enough = 0.1 * target_l2 / res.l2;
            let inexact = options.cg_tol.max(options.cg_forcing.min((res.l2 / nu_l2).max(enough)));
            for cg_tol in [inexact, options.cg_tol] {
                let t = Instant::now();
                if lap.is_none() {
                    // The second solve, which few steps need: the Laplacian at `psi` again, from its cells.
                    let again = integrate(oracle, sites, &psi)?;
                    seconds_cells += t.elapsed().as_secs_f64();
                    lap = Some(Laplacian::new(n, &again.hessian, total));
                }
                let t = Instant::now();
                let (v, its) = lap
                    .as_ref()
                    .expect("just built")
                    .solve(&rhs, self.linear_solver, cg_tol, options.cg_max_iterations, &mut self.direct)
                    .map_err(|error| SolveError::LinearSolve { iteration: global, error })?;
                // Freed for the line search, whose diagrams are the largest arrays of a step.
                lap = None;
                seconds_linear += t.elapsed().as_secs_f64();
                cg_iterations = its.map(|k| k + cg_iterations.unwrap_or(0));
                for l in 0..=options.max_halvings {
                    let step = 0.5f64.powi(l as i32);
                    let trial: Vec<f64> = psi.iter().zip(&v).map(|(p, d)| p + step * d).collect();
                    let t = Instant::now();
                    let trial_cells = oracle.integrate_unless_empty(sites, &trial).map_err(cells_error)?;
                    seconds_cells += t.elapsed().as_secs_f64();
                    let Some(trial_cells) = trial_cells else {
                        continue; // an empty cell: below epsilon0
                    };
                    let trial_g: Vec<f64> = trial_cells.mass.iter().map(|m| m / total).collect();
                    let trial_res = residual(&trial_g, nu);
                    if trial_res.min_mass >= epsilon0 && trial_res.l2 <= (1.0 - 0.5 * step) * res.l2 {
                        accepted = Some((step, trial, trial_cells, trial_g, trial_res));
                        break;
                    }
                }
                if accepted.is_some() || its.is_none() || cg_tol <= options.cg_tol {
                    break;
                }
            }
            let Some((step, trial, trial_cells, trial_g, trial_res)) = accepted else {
                return Err(SolveError::StepFailed { iteration: global, halvings: options.max_halvings });
            };
            psi = trial;
            cells = trial_cells;
            g = trial_g;
            res = trial_res;
            self.log.push(IterationLog {
                iteration: global,
                residual_max: res.max,
                residual_l2: res.l2,
                residual_max_relative: res.max_rel,
                step,
                min_cell_mass: res.min_mass,
                seconds_cells,
                seconds_linear,
                cg_iterations,
                hessian_entries: cells.hessian.len(),
            });
            (self.progress)(self.log.last().expect("just pushed"));
        }
        Ok((psi, cells))
    }

    /// The solution at `psi` (cells `cells`) of the sites with normalised masses `nu`.
    fn finish(
        self,
        sites: &[[f64; 3]],
        nu: Vec<f64>,
        mut psi: Vec<f64>,
        cells: CellIntegrals,
        start: Instant,
    ) -> Result<Solution, SolveError> {
        let (n, total) = (sites.len(), self.total);
        let mean = psi.iter().sum::<f64>() / n as f64;
        for p in &mut psi {
            *p -= mean;
        }
        let g: Vec<f64> = cells.mass.iter().map(|m| m / total).collect();
        // The last entry describes the state returned (a last stage that needed no iteration ends where it started,
        // for sites or masses other than the previous stage's).
        let mut log = self.log;
        let res = residual(&g, &nu);
        if let Some(last) = log.last_mut() {
            (last.residual_max, last.residual_l2, last.residual_max_relative) = (res.max, res.l2, res.max_rel);
            last.min_cell_mass = res.min_mass;
        }
        let centroids = (0..n).map(|i| cells.centroid(i).unwrap_or(sites[i])).collect();
        let sum: f64 = cells.mass.iter().sum();
        Ok(Solution {
            psi,
            target_masses: nu,
            masses: g,
            centroids,
            transport_cost: cells.transport_cost() / total,
            epsilon0: self.epsilon0,
            perturbed_sites: self.perturbed,
            merged_targets: 0,
            partition_error: (sum - total).abs() / total,
            log,
            stages: self.stages,
            integrals: cells,
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}
