//! `monge spacetime --from A --to B [--frames 64] [--support-constraint MASK] [--required MASK]
//! [--method auto|bb|fixed|evolving|evolving-descent] [--out DIR] [--json]`: dynamic (space-time) optimal transport
//! between two grid densities (any file of [`monge_geometry::io::grid`]: PNG, `.npy`, NIfTI-1, a directory of PNG
//! slices; read by the same readers and rules as `monge sqp`).
//!
//! `--method evolving` finds the support as an active set ([`monge_transport::spacetime::active`]): Solver A on a
//! domain grown from the convex hull of the end supports until the solution keeps clear of its edge.
//! `--method evolving-descent` is Solver B, the paper's descent on the solenoidal field with the support evolving
//! as a level set (the reference, much slower). `--support-constraint` (a grey image of the space grid: white =
//! allowed at all times, or a `.npy` of the space-time grid, frames first) marks the rest forbidden, and
//! `--required` (the same forms) marks cells the support must keep. `--method fixed` is Solver B on the fixed
//! support the constraint allows (the box when absent); `--method bb` is Solver A (Benamou–Brenier by proximal
//! splitting) on that support. `--method auto` (the default) runs the fastest solver for the problem given
//! ([`Method::chosen`]) and the report's `method` says which ran.

use super::outdir::OutDir;
use super::CliError;
use monge_geometry::io::grid::read_grid;
use monge_transport::spacetime::active::{solve_active, ActiveOptions};
use monge_transport::spacetime::bb::{default_iterations, grid_levels, solve_bb_with_progress, BbOptions};
use monge_transport::spacetime::descent::{solve_fixed_support_with_progress, DescentOptions, Problem, Solution};
use monge_transport::spacetime::evolving::{solve_evolving_with_progress, EvolvingOptions};
use monge_transport::spacetime::mask::space_time_mask;
use monge_transport::spacetime::output::{level_set_surface, swept_surface, write_gif, write_png, write_surface};
use monge_transport::spacetime::{Density, SpacetimeError, SpacetimeProgress, SpacetimeReport, Support};
use std::path::PathBuf;
use std::time::Instant;

/// The solver.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The fastest that solves the problem given: Solver A with its multilevel start, or with `--required`
    /// (which only the evolving solvers keep) the active-set evolving support.
    Auto,
    /// Solver A: Benamou–Brenier, Douglas–Rachford proximal splitting on the staggered grid.
    Bb,
    /// Solver B: descent on W with the Newton line search, on the fixed allowed support.
    Fixed,
    /// The support evolving as an active set: Solver A on a domain grown until the solution keeps clear of its
    /// edge.
    Evolving,
    /// Solver B with the support evolving (level set), the paper's joint descent (the reference).
    EvolvingDescent,
}

impl Method {
    /// The solver [`Method::Auto`] stands for, given whether cells are required; any other method itself. Solver
    /// A with its multilevel start is the fast one, on the box and on masked supports alike (64 x 128^2 in tens of
    /// seconds where the evolving solver takes half an hour; measured: BENCHMARKS.md, 'Figures moved from the
    /// code' and 'Space-time on masked supports'). Without required cells the evolving solver computes the same
    /// transport: the support of the box's (or the allowed region's) optimum.
    pub fn chosen(self, required: bool) -> Method {
        match self {
            Method::Auto if required => Method::Evolving,
            Method::Auto => Method::Bb,
            m => m,
        }
    }

    /// The name the report gives.
    fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Bb => "bb",
            Method::Fixed => "fixed",
            Method::Evolving => "evolving",
            Method::EvolvingDescent => "evolving-descent",
        }
    }
}

/// Arguments of `monge spacetime`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Source density at t = 0 (PNG, .npy, NIfTI-1 .nii, or a directory of PNG slices).
    #[arg(long = "from")]
    pub from: PathBuf,
    /// Target density at t = 1 (same size as --from).
    #[arg(long = "to")]
    pub to: PathBuf,
    /// Number of time slices (time cells).
    #[arg(long, default_value_t = 64, value_parser = super::values::count)]
    pub frames: usize,
    /// Allowed region (> half the mask's peak is allowed): a grey image or .npy of the space grid (the same at
    /// every time), or a .npy of the space-time grid (frames first, then the space axes).
    #[arg(long = "support-constraint")]
    pub support_constraint: Option<PathBuf>,
    /// Region the support must keep (evolving and evolving-descent only), in the same forms as
    /// --support-constraint.
    #[arg(long)]
    pub required: Option<PathBuf>,
    /// Solver (auto: Solver A with its multilevel start, or the evolving solver when --required is given; the
    /// report says which ran).
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    pub method: Method,
    /// Iterations (Douglas–Rachford iterations for bb and for each solve of evolving; descent iterations for
    /// fixed; support updates for evolving-descent).
    #[arg(long, value_parser = super::values::whole)]
    pub iterations: Option<usize>,
    /// Solve coarse to fine (evolving-descent and bb; always on for evolving and for bb chosen by auto): start
    /// from the solution found on the grid coarsened by 2 along every axis, recursively while the coarse grid
    /// keeps 16 cells per space axis and 4 frames (all sizes even; evolving-descent ignores it with
    /// --support-constraint or --required, bb coarsens the constraint too). Several times faster on large grids.
    /// With bb, each coarser level runs twice the iterations of the one above, --iterations counts the finest
    /// level's, and the default is 100 instead of 1000.
    #[arg(long)]
    pub multilevel: bool,
    /// Write PNG frames, an animated GIF and the swept surface (VTK) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Grids from this many space-time cells up get a note on the evolving-descent solver's cost (a quarter of it
/// already takes minutes; measured: BENCHMARKS.md, 'Figures moved from the code').
const LARGE_GRID: usize = 1 << 18;
/// A lower bound of the solvers' memory per space-time cell (the staggered fields, the density and its iterates:
/// at least 16 arrays of f64; an evolving solve's measured peak is higher: BENCHMARKS.md, 'Figures moved from the
/// code').
const BYTES_PER_SPACETIME_CELL: u128 = 128;

fn input(e: SpacetimeError) -> CliError {
    CliError::Input(e.to_string())
}

/// The mask file `path` over the space-time grid (`monge_transport::spacetime::mask`).
fn read_mask(path: &std::path::Path, space: &[usize], frames: usize) -> Result<Vec<bool>, CliError> {
    let m = read_grid(path)?;
    space_time_mask(&path.display().to_string(), &m.shape, &m.values, space, frames).map_err(input)
}

/// Run `monge spacetime`.
pub fn run(args: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let a = Density::read(&args.from).map_err(input)?;
    let b = Density::read(&args.to).map_err(input)?;
    if a.shape != b.shape {
        return Err(CliError::Input(format!(
            "{} is {:?} but {} is {:?}: the densities must have the same size",
            args.from.display(),
            a.shape,
            args.to.display(),
            b.shape
        )));
    }
    if args.frames == 0 {
        return Err(CliError::InvalidArgument("--frames must be at least 1".into()));
    }
    let cells = a.shape.iter().fold(args.frames as u128, |c, &n| c.saturating_mul(n as u128));
    monge_geometry::limits::check(
        &format!("spacetime with {} frames of {:?}", args.frames, a.shape),
        cells,
        "space-time cells",
        BYTES_PER_SPACETIME_CELL,
    )?;
    let allowed = args.support_constraint.as_deref().map(|p| read_mask(p, &a.shape, args.frames)).transpose()?;
    let required = args.required.as_deref().map(|p| read_mask(p, &a.shape, args.frames)).transpose()?;
    let method = args.method.chosen(required.is_some());
    let multilevel = args.multilevel || (args.method == Method::Auto && method == Method::Bb);
    if required.is_some() && !matches!(method, Method::Evolving | Method::EvolvingDescent) {
        return Err(CliError::InvalidArgument(
            "--required applies to --method evolving and evolving-descent only (the other methods keep the allowed \
             support fixed)"
                .into(),
        ));
    }
    if multilevel && method == Method::Fixed {
        return Err(CliError::InvalidArgument(
            "--multilevel applies to --method evolving, evolving-descent and bb only".into(),
        ));
    }
    let support = allowed.as_ref().map(|active| Support { active: active.clone() });
    let problem = Problem::new(&a, &b, args.frames, support).map_err(input)?;
    // Refuse to overwrite before computing.
    let names = ["frame_0000.png", "transport.gif", "swept_surface.vtk"];
    let mut out = args.out.as_deref().map(|dir| OutDir::prepare(dir, &names, args.force)).transpose()?;
    // The evolving-descent solver takes tens of minutes at the paper's resolution, where Solver A's multilevel
    // start takes seconds for the same problem (measured on this project's 2-core machine: BENCHMARKS.md, 'Figures
    // moved from the code').
    let cells = problem.grid.n_cells();
    if method == Method::EvolvingDescent && cells >= LARGE_GRID {
        eprintln!(
            "note: {cells} space-time cells; the evolving-descent solver takes minutes at this size (about 30 on 2 \
             cores for 64 x 128^2); --method evolving finds the support with Solver A in seconds"
        );
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message("solving");
    let mut progress = |p: &SpacetimeProgress| {
        bar.set_message(match p.support_cells {
            Some(cells) => format!("support update {}: action {:.6e}, {cells} cells", p.iteration, p.action),
            None => format!(
                "{} iteration {}: action {:.6e}, residual {:.2e}",
                p.phase,
                p.iteration,
                p.action,
                p.stationarity.unwrap_or(f64::NAN)
            ),
        });
        bar.tick();
    };
    let mut evolved = None;
    let mut bb_levels = None;
    let sol: Solution = match method {
        Method::Bb => {
            let mut opts = BbOptions { multilevel, ..Default::default() };
            let levels = grid_levels(&problem, &opts);
            opts.iterations = args.iterations.unwrap_or(default_iterations(levels));
            bb_levels = Some(levels);
            solve_bb_with_progress(&problem, &opts, &mut progress)
        }
        Method::Fixed => {
            let opts = DescentOptions { max_iter: args.iterations.unwrap_or(400), ..Default::default() };
            solve_fixed_support_with_progress(&problem, &opts, &mut progress)
        }
        // `chosen` never gives Auto; it shares the evolving arm only to keep the match whole.
        Method::Evolving | Method::Auto => {
            let opts = ActiveOptions {
                forbidden: allowed.as_ref().map(|a| a.iter().map(|&x| !x).collect()),
                required,
                iterations: args.iterations,
                update_iterations: args.iterations.unwrap_or(ActiveOptions::default().update_iterations),
                ..Default::default()
            };
            solve_active(&a, &b, args.frames, &opts, &mut progress).map(|e| {
                let sol = e.solution.clone();
                evolved = Some(e);
                sol
            })
        }
        Method::EvolvingDescent => {
            let mut opts = EvolvingOptions {
                forbidden: allowed.as_ref().map(|a| a.iter().map(|&x| !x).collect()),
                required,
                multilevel,
                ..Default::default()
            };
            if let Some(k) = args.iterations {
                opts.max_updates = k;
            }
            solve_evolving_with_progress(&a, &b, args.frames, &opts, &mut progress).map(|e| {
                let sol = e.solution.clone();
                evolved = Some(e);
                sol
            })
        }
    }
    .map_err(|e| CliError::Failed(e.to_string()))?;
    bar.finish_and_clear();
    if let Some(out) = &mut out {
        // The evolving solver's surface is the zero level set of its Psi; the others show where the density lives.
        write_outputs(out, &sol, &a.shape, evolved.as_ref().map(|e| e.psi.as_slice()))?;
    }
    let mut report =
        SpacetimeReport::new(&sol, method.name(), start.elapsed().as_secs_f64(), evolved.as_ref(), bb_levels);
    report.requested_method = args.method.name().to_string();
    eprintln!(
        "spacetime ({}{}): grid {:?}, action {:.6e}, W2^2 {:.6e}, {} iterations ({}), continuity residual {:.2e}, {:.2} s",
        report.method,
        if args.method == Method::Auto { ", chosen by --method auto" } else { "" },
        report.grid,
        report.action,
        report.w2_squared,
        report.iterations,
        if report.converged { "converged" } else { "NOT converged" },
        report.continuity_residual,
        report.seconds
    );
    if let Some(e) = &evolved {
        eprintln!(
            "support: {} cells from {} ({:?} start) after {} updates",
            e.solution.support.count(),
            e.initial_support.count(),
            e.initial,
            e.history.len()
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    if !report.converged {
        return Err(CliError::Unconverged(format!(
            "spacetime ({}) stopped at {} iterations (--iterations to raise the cap); the outputs are written",
            report.method, report.iterations
        )));
    }
    Ok(())
}

fn write_outputs(out_dir: &mut OutDir, sol: &Solution, shape: &[usize], psi: Option<&[f64]>) -> Result<(), CliError> {
    let out = |e: SpacetimeError| CliError::Failed(e.to_string());
    let nt = sol.grid.nt();
    let frames: Vec<Vec<f64>> = (0..=nt).map(|j| sol.density_at(j as f64 / nt as f64)).collect();
    let vmax = frames.iter().flatten().cloned().fold(0.0, f64::max);
    if shape.len() == 2 {
        let (rows, cols) = (shape[0], shape[1]);
        for (j, f) in frames.iter().enumerate() {
            out_dir.write_path(&format!("frame_{j:04}.png"), |p| write_png(p, rows, cols, f, vmax).map_err(out))?;
        }
        out_dir.write_path("transport.gif", |p| write_gif(p, rows, cols, &frames, vmax, 8).map_err(out))?;
        // The swept surface: the zero level set of the evolved support, or the boundary of the cells with density
        // above 1% of the peak.
        let mesh = match psi {
            Some(psi) => Some(level_set_surface(&sol.grid, psi).map_err(out)?),
            None => {
                let inside: Vec<bool> = (0..sol.grid.n_cells())
                    .map(|c| {
                        sol.support.active[c]
                            && monge_transport::spacetime::grid::cell_average(&sol.grid, &sol.w, c, 0) > 0.01 * vmax
                    })
                    .collect();
                inside.iter().any(|&x| x).then(|| swept_surface(&sol.grid, &inside)).transpose().map_err(out)?
            }
        };
        if let Some(mesh) = mesh.filter(|m| !m.triangles.is_empty()) {
            out_dir.write_path("swept_surface.vtk", |p| write_surface(p, mesh, true).map_err(out))?;
        }
    }
    Ok(())
}
