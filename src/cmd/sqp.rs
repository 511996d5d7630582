//! `monge sqp --from A --to B [--beta 100] [--out DIR] [--json]`: the L2 optimal map between two grid densities by
//! the inexact SQP method of Haber–Rehman–Tannenbaum ([`monge_transport::sqp`]).
//!
//! Inputs: any grid file of [`monge_geometry::io::grid`] (`.npy`, PNG, NIfTI-1 `.nii`, or a directory of
//! same-sized PNGs, a 3D stack with slices in file-name order), read by the same readers and rules as
//! `monge spacetime`. Shapes are in C order and printed so: an image or 2-axis array `(ny, nx)` is a 2D grid,
//! a 3-axis array `(nz, ny, nx)` (or a stack `(slices, rows, columns)`) is a 3D volume — never frames. Values
//! are cell-centred samples on the unit square (cube), x along the last axis; masses are normalised to 1.
//!
//! Outputs in `--out DIR`: `map.npy` (u at the nodes, shape `(d, ..nodes)`), `jacobian.npy`, `warped.npy` (the
//! target pulled back, `det(grad u) mu_1(u)`, to compare with the source), and in 2D also `jacobian.png`,
//! `warped.png` and `grid.svg` (the deformed grid). Existing files are not overwritten without `--force`.

use super::outdir::OutDir;
use super::CliError;
use monge_geometry::io::grid::{npy_bytes, png_bytes, read_grid, shape_text, Grid};
use monge_transport::sqp::SqpReport;
use monge_transport::sqp::{solve_with_progress, Interpolation, LinearSolver, Quadrature, SqpOptions, SqpResult};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `monge sqp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Source density mu_0 (PNG, .npy, NIfTI-1 .nii, or a directory of PNG slices).
    #[arg(long = "from")]
    pub from: PathBuf,
    /// Target density mu_1 (same grid as the source).
    #[arg(long = "to")]
    pub to: PathBuf,
    /// Curl penalty beta of (2.3).
    #[arg(long, default_value_t = 100.0, value_parser = super::values::positive)]
    pub beta: f64,
    /// Add this fraction of each density's mean to it (the method needs densities bounded away from zero).
    #[arg(long, default_value_t = 0.0, value_parser = super::values::non_negative)]
    pub floor: f64,
    /// Interpolation of the target at the moved points: `cubic` (C^1, default) or `linear` (the paper's).
    #[arg(long, default_value = "cubic")]
    pub interpolation: String,
    /// Cell quadrature: `gauss` (2^d points per cell, a consistent cost mass matrix; default: for smooth densities
    /// its W2 and map errors are several times smaller than the midpoint rule's, BENCHMARKS.md) or `midpoint` (the
    /// paper's).
    #[arg(long, default_value = "gauss")]
    pub quadrature: String,
    /// Solve coarse-to-fine (multilevel start).
    #[arg(long)]
    pub multilevel: bool,
    /// The coarsest grid of `--multilevel`, cells per axis (a level too coarse for the densities stops
    /// unconverged, and the next level then starts from the map it was given).
    #[arg(long, default_value_t = 8, value_parser = super::values::count)]
    pub min_multilevel_cells: usize,
    /// The step's linear solve: `direct` (sparse L D L^T of the KKT system, default; a grid whose factor would
    /// exceed 3.2 GB falls back to gmres, and the JSON's `linear_solver` says which ran) or `gmres` (the paper's
    /// preconditioned GMRES on the augmented system, with the hourglass control it needs: JSON `hourglass`).
    #[arg(long, default_value = "direct")]
    pub solver: String,
    /// SQP iteration cap.
    #[arg(long, default_value_t = 100, value_parser = super::values::count)]
    pub max_iterations: usize,
    /// Write the map, Jacobian, warped image and deformed grid here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout instead of the summary on stderr.
    #[arg(long)]
    pub json: bool,
}

/// A lower bound of the solver's memory per grid cell (the map, its Jacobian and the KKT system's factor or
/// Krylov basis; a direct solve's measured peak per cell: BENCHMARKS.md, 'Figures moved from the code').
const BYTES_PER_CELL: u128 = 1024;

/// A grid file as an sqp density: its grid (C order) and the solver's cell counts (`dims`, axis 0 = x fastest:
/// the shape reversed).
fn read_density(path: &Path) -> Result<(Grid, Vec<usize>), CliError> {
    let g = read_grid(path)?;
    // Checked here, not only by the solver, so that the message names the shape in the file's own order.
    if !(g.shape.len() == 2 || g.shape.len() == 3) || g.shape.iter().any(|&n| n < 2) {
        return Err(CliError::Input(format!(
            "{}: shape {}: sqp needs a 2D (ny, nx) or 3D (nz, ny, nx) grid with at least 2 cells per axis",
            path.display(),
            g.shape_text()
        )));
    }
    let dims = g.shape.iter().rev().copied().collect();
    Ok((g, dims))
}

/// The deformed grid as SVG: the images of every `step`-th node line, y down like the image rows.
fn grid_svg(r: &SqpResult, px: f64) -> String {
    let g = &r.grid;
    let (n0, n1) = (g.n[0], g.n[1]);
    let step = (n0.max(n1) / 32).max(1);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{px}\" height=\"{px}\" viewBox=\"0 0 {px} {px}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let pt = |i: usize, j: usize| {
        let u = r.map_at_node(g.node_index([i, j, 0]));
        format!("{:.2},{:.2}", u[0] * px, u[1] * px)
    };
    for j in (0..=n1).step_by(step) {
        let pts: Vec<String> = (0..=n0).map(|i| pt(i, j)).collect();
        s += &format!("<polyline fill=\"none\" stroke=\"black\" stroke-width=\"0.6\" points=\"{}\"/>\n", pts.join(" "));
    }
    for i in (0..=n0).step_by(step) {
        let pts: Vec<String> = (0..=n1).map(|j| pt(i, j)).collect();
        s += &format!("<polyline fill=\"none\" stroke=\"black\" stroke-width=\"0.6\" points=\"{}\"/>\n", pts.join(" "));
    }
    s + "</svg>\n"
}

/// Run `monge sqp`.
pub fn run(args: Args) -> Result<(), CliError> {
    let interpolation = match args.interpolation.as_str() {
        "cubic" => Interpolation::Cubic,
        "linear" => Interpolation::Linear,
        other => return Err(CliError::InvalidArgument(format!("--interpolation {other}: need cubic or linear"))),
    };
    let quadrature = match args.quadrature.as_str() {
        "gauss" => Quadrature::Gauss,
        "midpoint" => Quadrature::Midpoint,
        other => return Err(CliError::InvalidArgument(format!("--quadrature {other}: need gauss or midpoint"))),
    };
    let linear_solver = match args.solver.as_str() {
        "direct" => LinearSolver::Direct,
        "gmres" => LinearSolver::Gmres,
        other => return Err(CliError::InvalidArgument(format!("--solver {other}: need direct or gmres"))),
    };
    if !(args.floor.is_finite() && args.floor >= 0.0) {
        return Err(CliError::InvalidArgument(format!("--floor {}: need a non-negative number", args.floor)));
    }
    let (mut a, dims) = read_density(&args.from)?;
    let (mut b, _) = read_density(&args.to)?;
    let cells = a.values.len() as u128;
    monge_geometry::limits::check(&format!("sqp on a {} grid", a.shape_text()), cells, "cells", BYTES_PER_CELL)?;
    if a.shape != b.shape {
        return Err(CliError::Input(format!(
            "{} is {} cells but {} is {}",
            args.from.display(),
            a.shape_text(),
            args.to.display(),
            b.shape_text()
        )));
    }
    for d in [&mut a, &mut b] {
        if args.floor > 0.0 {
            let mean = d.values.iter().sum::<f64>() / d.values.len().max(1) as f64;
            d.values.iter_mut().for_each(|v| *v += args.floor * mean);
        }
    }
    let names: &[&str] = if dims.len() == 2 {
        &["map.npy", "jacobian.npy", "warped.npy", "jacobian.png", "warped.png", "grid.svg"]
    } else {
        &["map.npy", "jacobian.npy", "warped.npy"]
    };
    let mut out = args.out.as_deref().map(|dir| OutDir::prepare(dir, names, args.force)).transpose()?;
    let opts = SqpOptions {
        beta: args.beta,
        interpolation,
        quadrature,
        multilevel: args.multilevel,
        min_multilevel_cells: args.min_multilevel_cells,
        linear_solver,
        max_iterations: args.max_iterations,
        ..SqpOptions::default()
    };
    let bar = indicatif::ProgressBar::new(args.max_iterations as u64);
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("SQP {pos} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let r = solve_with_progress(&a.values, &b.values, &dims, &opts, &mut |l| {
        bar.set_position(l.iteration as u64);
        bar.set_message(format!(
            "constraint {:.1e} step {:.1e} gmres {}",
            l.constraint_residual, l.step_inf, l.gmres_iterations
        ));
    })
    .map_err(|e| CliError::Input(format!("{} -> {}: {e}", args.from.display(), args.to.display())))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    if let Some(out) = &mut out {
        let g = &r.grid;
        let d = g.d;
        let mut shape = vec![d];
        shape.extend(g.node_dims()[..d].iter().rev());
        let nn = g.nodes();
        let mut map = Vec::with_capacity(d * nn);
        for k in 0..d {
            for node in 0..nn {
                map.push(r.map_at_node(node)[k]);
            }
        }
        let mut npy = |name: &str, shape: Vec<usize>, values: Vec<f64>| -> Result<(), CliError> {
            let path = out.dir().join(name);
            let grid = Grid::new(shape, values).map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
            out.write_bytes(name, &npy_bytes(&grid, &path.display().to_string())?)
        };
        npy("map.npy", shape, map)?;
        npy("jacobian.npy", a.shape.clone(), r.jacobian.clone())?;
        let source_mean = a.values.iter().sum::<f64>() / a.values.len() as f64;
        let warped: Vec<f64> = r.warp(&b.values, interpolation).iter().map(|v| v * source_mean).collect();
        npy("warped.npy", a.shape.clone(), warped.clone())?;
        if d == 2 {
            let mut png = |name: &str, values: &[f64], hi: f64| -> Result<(), CliError> {
                let path = out.dir().join(name);
                let grid = Grid { shape: a.shape.clone(), values: values.to_vec() };
                out.write_bytes(name, &png_bytes(&grid, 0.0, hi, &path.display().to_string())?)
            };
            let jmax = r.jacobian.iter().cloned().fold(0.0f64, f64::max);
            png("jacobian.png", &r.jacobian, jmax)?;
            let hi = a.values.iter().chain(&warped).cloned().fold(0.0f64, f64::max);
            png("warped.png", &warped, hi)?;
            out.write_bytes("grid.svg", grid_svg(&r, 800.0).as_bytes())?;
        }
    }
    let report = SqpReport::new(&r, quadrature, a.shape.clone(), seconds);
    if args.json {
        let mut out = std::io::stdout().lock();
        serde_json::to_writer(&mut out, &report)?;
        writeln!(out).map_err(|source| CliError::Io { path: "stdout".into(), source })?;
    } else {
        eprintln!(
            "grid {}: {} SQP iterations ({}), {} GMRES iterations, W2^2 = {:.6e}, curl reduction {:.2e}, min det {:.4}, {:.2} s",
            shape_text(&a.shape),
            r.sqp_iterations,
            if r.converged { "converged" } else { "not converged" },
            r.gmres_iterations,
            r.w2_squared,
            r.curl_reduction,
            r.min_jacobian,
            seconds
        );
    }
    if !r.converged {
        return Err(CliError::Unconverged(format!(
            "sqp stopped after {} SQP iterations without meeting its tolerance (W2^2 {:.6e} is not the optimum; \
             --max-iterations to raise the cap, --floor for densities with empty regions); the outputs are written",
            r.sqp_iterations, r.w2_squared
        )));
    }
    Ok(())
}
