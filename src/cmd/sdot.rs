//! `monge sdot --source MESH --target POINTS [--masses FILE] [--tol 1e-6] [--out DIR] [--json]`: semi-discrete
//! OT from the uniform (or per-vertex affine) measure on a surface or planar soup to a point cloud, by
//! Algorithm 1 of the simplex-soup paper.

use super::ot_common::{self as common, OutDir};
use super::CliError;
use monge_geometry::io::{cells, points};
use monge_transport::semi_discrete::{
    solve_soup, write_convergence_svg, LinearSolver, ResidualNorm, SdotReport, Solution, SolveError, SolveOptions,
    SoupSource, StageKind,
};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `monge sdot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The source: a mesh file (surface or tets), or `builtin:torus`, `builtin:square[:K]`, `builtin:cube[:K]`.
    #[arg(long)]
    pub source: String,
    /// The targets: `x y z` (or `x y`) per line, or the vertices of a mesh file.
    #[arg(long)]
    pub target: PathBuf,
    /// Target masses, one per line (uniform when absent; normalised to the source's total).
    #[arg(long)]
    pub masses: Option<PathBuf>,
    /// Source density: uniform, exp-y, exp-y:K, linear-x, file:PATH (per-vertex values).
    #[arg(long, default_value = "uniform")]
    pub density: String,
    /// Stop when the residual (in --norm, masses normalised to total 1) is at most this.
    #[arg(long, default_value_t = 1e-6, value_parser = super::values::positive)]
    pub tol: f64,
    /// Stopping norm: l2 (Algorithm 1), max, max-relative.
    #[arg(long, default_value = "l2", value_parser = common::parse_norm)]
    pub norm: ResidualNorm,
    /// Newton linear solver: auto (multigrid CG from 10,000 points, else CG for tet volumes and Cholesky
    /// otherwise), cholesky, cg or amg.
    #[arg(long, default_value = "auto", value_parser = common::parse_solver)]
    pub solver: LinearSolver,
    /// Newton iteration cap of each stage (the direct solve, and each stage of the continuation that takes over
    /// when it stops).
    #[arg(long, default_value_t = 200, value_parser = super::values::whole)]
    pub max_iterations: usize,
    /// Refuse coincident targets (a typed error) instead of merging them into one with their summed mass.
    #[arg(long)]
    pub no_merge: bool,
    /// Write weights, masses, centroids, cells (PLY), points (PLY) and SVG pictures here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The `--json` report of a solve: the library's ([`Solution::report`]), with the files written.
pub fn report(sol: &Solution, n_simplices: usize, files: Vec<String>) -> SdotReport {
    SdotReport { files, ..sol.report(n_simplices) }
}

/// A progress spinner on stderr (hidden when stderr is not a terminal).
pub fn spinner(prefix: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {prefix} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.set_prefix(prefix.to_string());
    bar
}

/// The output file names of a solve.
pub const FILES: [&str; 7] =
    ["weights.txt", "masses.txt", "centroids.txt", "cells.ply", "points.ply", "convergence.svg", "cells.svg"];

/// Write the files of a solve into `out`.
pub fn write_solution_files(
    out: &mut OutDir,
    title: &str,
    source: &SoupSource<'_>,
    sites: &[[f64; 3]],
    sol: &Solution,
    tol: f64,
) -> Result<(), CliError> {
    out.write("weights.txt", |w| {
        points::write_values(w, "psi_i: cell i is |x - y_i|^2 + psi_i <= |x - y_j|^2 + psi_j", &sol.psi)
    })?;
    out.write("masses.txt", |w| points::write_values(w, "normalised cell masses G_i(psi) (total 1)", &sol.masses))?;
    out.write("centroids.txt", |w| points::write_points(w, "cell centroids", &sol.centroids))?;
    let pieces = source.pieces(sites, &sol.psi).map_err(|e| CliError::Failed(format!("cells: {e}")))?;
    out.write("cells.ply", |w| cells::write_cells_ply(w, &pieces))?;
    out.write("points.ply", |w| cells::write_points_ply(w, sites))?;
    out.write("convergence.svg", |w| write_convergence_svg(w, &format!("{title}: convergence"), &sol.log, tol))?;
    out.write("cells.svg", |w| cells::write_cells_svg(w, title, &pieces, source.soup().kind(), Some(sites)))?;
    Ok(())
}

/// Typed solver errors as one-line CLI errors.
pub fn solve_error(e: SolveError) -> CliError {
    match e {
        // The problem as given has no solution: an input to change, not a computation that failed.
        e if e.is_in_the_input() => CliError::Input(e.to_string()),
        SolveError::InvalidOption(_) => CliError::InvalidArgument(e.to_string()),
        // Unlike the grid solvers, the Newton solve gives back no partial solution, so nothing was written.
        SolveError::NotConverged { .. } => CliError::Unconverged(format!("{e}; no outputs written")),
        e => CliError::Failed(e.to_string()),
    }
}

/// Run `monge sdot`.
pub fn run(args: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let src = common::load_source(&args.source)?;
    let soup = common::apply_density(src.soup, &args.density)?;
    let sites = common::read_points(&args.target)?;
    let masses = args.masses.as_deref().map(common::read_values).transpose()?;
    let mut out = match &args.out {
        Some(d) => Some(OutDir::prepare(d, &FILES, args.force)?),
        None => None,
    };
    let source = SoupSource::new(&soup);
    let options = SolveOptions {
        tol: args.tol,
        norm: args.norm,
        linear_solver: args.solver,
        max_iterations: args.max_iterations,
        merge_duplicates: !args.no_merge,
        ..Default::default()
    };
    let bar = spinner("sdot");
    // One evaluation of the cells takes minutes at 1e7 sites: the spinner ticks and its clock runs meanwhile.
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    bar.set_message(format!("{} sites: the cells at the starting weights", sites.len()));
    let sol = solve_soup(&soup, &sites, masses.as_deref(), &options, &mut |l| {
        bar.set_message(format!(
            "iteration {} residual {:.2e} (next: the Newton direction and the cells of its step)",
            l.iteration, l.residual_l2
        ));
    })
    .map_err(solve_error)?;
    bar.finish_and_clear();
    if let Some(out) = &mut out {
        write_solution_files(
            out,
            &format!("sdot: {} to {} points", src.name, sites.len()),
            &source,
            &sites,
            &sol,
            args.tol,
        )?;
    }
    let files = out.as_ref().map(|o| o.written()).unwrap_or_default();
    let r = report(&sol, soup.len(), files);
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        eprintln!(
            "sdot: {} simplices -> {} points: {} Newton iterations, residual l2 {:.2e} max {:.2e}, min cell mass {:.3e}, W2^2 {:.6e}, {:.2} s (cells {:.2} s, linear {:.2} s), total {:.2} s",
            r.n_simplices, r.n_sites, r.newton_iterations, r.residual_l2, r.residual_max, r.min_cell_mass,
            r.transport_cost, r.seconds, r.seconds_cells, r.seconds_linear, start.elapsed().as_secs_f64()
        );
        print_stages(&r);
        for f in &r.files {
            eprintln!("  wrote {f}");
        }
    }
    Ok(())
}

/// The continuation's stages and the merged targets on stderr (nothing for a direct solve of distinct targets).
pub fn print_stages(r: &SdotReport) {
    if r.merged_targets > 0 {
        eprintln!("  {} coincident targets merged into earlier ones (masses summed)", r.merged_targets);
    }
    if r.stages.len() > 1 || r.stages.iter().any(|s| s.kind != StageKind::Direct) {
        for s in &r.stages {
            eprintln!(
                "  stage {:<10} t {:.4}: {} Newton iterations, residual l2 {:.2e}, {}, {:.2} s",
                serde_json::to_value(s.kind).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
                s.t,
                s.newton_iterations,
                s.residual_l2,
                if s.converged { "solved" } else { "failed, continuing" },
                s.seconds
            );
        }
    }
}
