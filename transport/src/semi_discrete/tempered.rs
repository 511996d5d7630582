//! Continuation in the density, for sources whose density varies over many orders of magnitude.
//!
//! A density of large dynamic range (`exp(-K |y|)` on the torus with `K = 15` spans 1e19) gives the cells in its
//! low-density regions masses of that order at the start, and Algorithm 1's Newton matrix (the cells' interface
//! densities) the same spread: its damped steps stall at the first iteration. The density `rho^s` joins the uniform
//! density (`s = 0`) to the given one (`s = 1`) through densities of growing range; each stage starts from the last
//! stage's weights ([`SolveOptions::initial_weights`]), and `s` advances by a step that doubles after each solved stage
//! and halves after a failed one (as the homotopy of module `continuation` does; peers such as sdot use the same
//! device). Stages before `s = 1` are solved to a tenth of the least target mass in the Euclidean norm.

use super::continuation::recoverable;
use super::error::SolveError;
use super::solver::{solve_with_progress, IterationLog, ResidualNorm, Solution, SolveOptions, StageKind, StageLog};
use super::soup::SoupSource;
use monge_geometry::restricted::SimplexSoup;

/// The smallest step of the density exponent tried.
const MIN_STEP: f64 = 1.0 / 1024.0;
/// Stages the density continuation may take in all (each is a whole solve).
const MAX_STAGES: usize = 64;

/// [`solve_with_progress`] on the soup's own measure; when that fails on a non-uniform density in a way the
/// continuation can get past, the density continuation of the module docs. Its stages are recorded in
/// [`Solution::stages`] as [`StageKind::Density`] (each with the exponent reached as `t`), followed by the last
/// stage's own.
///
/// ```
/// use monge_geometry::mesh::TriMesh;
/// use monge_geometry::restricted::SimplexSoup;
/// use monge_transport::semi_discrete::{solve_soup, SolveOptions};
/// let torus = TriMesh::torus(40, 20);
/// let density: Vec<f64> = torus.vertices.iter().map(|p| (-2.0 * p[1].abs()).exp()).collect();
/// let soup = SimplexSoup::from_tri_mesh(&torus).unwrap().with_density(density).unwrap();
/// let sites: Vec<[f64; 3]> = torus.vertices.iter().step_by(9).copied().collect();
/// let sol = solve_soup(&soup, &sites, None, &SolveOptions::default(), &mut |_| {}).unwrap();
/// assert!(sol.last().residual_l2 <= 1e-6);
/// ```
pub fn solve_soup(
    soup: &SimplexSoup,
    sites: &[[f64; 3]],
    masses: Option<&[f64]>,
    options: &SolveOptions,
    progress: &mut dyn FnMut(&IterationLog),
) -> Result<Solution, SolveError> {
    let direct = solve_with_progress(&SoupSource::new(soup), sites, masses, options, progress);
    let (Err(cause), Some(density)) = (&direct, soup.density()) else {
        return direct;
    };
    if !options.continuation || !recoverable_or_continued(cause) {
        return direct;
    }
    let density = density.to_vec();
    let least = match masses {
        Some(m) => {
            let total: f64 = m.iter().sum();
            m.iter().fold(f64::INFINITY, |a, &b| a.min(b / total))
        }
        None => 1.0 / sites.len() as f64,
    };
    let start = std::time::Instant::now();
    let mut stages: Vec<StageLog> = Vec::new();
    // Every stage's iterations, numbered on from the first stage's start.
    let mut log: Vec<IterationLog> = Vec::new();
    let mut weights: Option<Vec<f64>> = None;
    let (mut s, mut step) = (0.0f64, 0.25f64);
    let mut first = true;
    loop {
        // The uniform density first, then exponents growing by `step`.
        let next = if first { 0.0 } else { (s + step).min(1.0) };
        let last = next == 1.0;
        let tempered: Vec<f64> = density.iter().map(|&r| if next == 0.0 { 1.0 } else { r.powf(next) }).collect();
        let stage_soup = soup.clone().with_density(tempered).map_err(|e| SolveError::Cells(Box::new(e)))?;
        let stage_options = SolveOptions {
            initial_weights: weights.clone(),
            tol: if last { options.tol } else { options.tol.max(0.1 * least) },
            norm: if last { options.norm } else { ResidualNorm::L2 },
            ..options.clone()
        };
        match solve_with_progress(&SoupSource::new(&stage_soup), sites, masses, &stage_options, progress) {
            Ok(mut sol) => {
                let skip = usize::from(!log.is_empty()); // a later stage's start is the last stage's end
                for entry in sol.log.iter().skip(skip) {
                    log.push(IterationLog { iteration: log.len(), ..entry.clone() });
                }
                if last {
                    stages.append(&mut sol.stages);
                    sol.stages = stages;
                    sol.log = log;
                    sol.seconds = start.elapsed().as_secs_f64();
                    return Ok(sol);
                }
                stages.push(density_stage(next, &sol, true));
                weights = Some(sol.psi);
                if !first {
                    step *= 2.0;
                }
                (s, first) = (next, false);
            }
            Err(e) if recoverable_or_continued(&e) && !first => {
                stages.push(StageLog {
                    kind: StageKind::Density,
                    t: next,
                    newton_iterations: 0,
                    residual_l2: f64::NAN,
                    converged: false,
                    seconds: 0.0,
                });
                step /= 2.0;
                if step < MIN_STEP || stages.len() >= MAX_STAGES {
                    return Err(SolveError::ContinuationFailed { t: s, cause: Box::new(e) });
                }
            }
            Err(e) => return Err(e),
        }
    }
}

/// Whether a failure is one a density continuation may get past (those of [`recoverable`], and a continuation in
/// positions that stopped).
fn recoverable_or_continued(e: &SolveError) -> bool {
    recoverable(e) || matches!(e, SolveError::ContinuationFailed { .. })
}

/// The record of a solved stage of the density continuation.
fn density_stage(s: f64, sol: &Solution, converged: bool) -> StageLog {
    StageLog {
        kind: StageKind::Density,
        t: s,
        newton_iterations: sol.newton_iterations(),
        residual_l2: sol.last().residual_l2,
        converged,
        seconds: sol.seconds,
    }
}
