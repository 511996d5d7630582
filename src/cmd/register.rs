//! `monge register --mesh MESH --points POINTS [--out DIR] [--json]`: rigid registration of a point cloud to a
//! surface by OT-ICP (matching by Laguerre-cell centroids, simplex-soup paper Section 6.2) and by plain ICP
//! (closest points), with the same Kabsch step and stopping rule. Without `--points`, a demo: samples of the
//! surface moved by a known rigid motion, and the error of the recovered motion.

use super::ot_common::{self as common, OutDir};
use super::sdot::{solve_error, spinner};
use super::CliError;
use monge_transport::applications::register::{register, Matching, RegisterOptions, RegisterStep, RigidMotion};
use monge_transport::applications::sampling::sample_surface;
use monge_transport::semi_discrete::{SolveOptions, SoupSource};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `monge register`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The surface: a mesh file or `builtin:torus`.
    #[arg(long)]
    pub mesh: String,
    /// The cloud to register (`x y z` per line or a mesh file's vertices); a demo cloud when absent.
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Demo cloud size.
    #[arg(short = 'n', default_value_t = 2000)]
    pub n: usize,
    /// Demo motion: rotation angle in degrees (about the axis (1, 2, 3)) ...
    #[arg(long, default_value_t = 15.0)]
    pub demo_angle: f64,
    /// ... and translation as a fraction of the surface's bounding-box diagonal (along (1, -1, 0.5)).
    #[arg(long, default_value_t = 0.03)]
    pub demo_shift: f64,
    /// Stop when a step moves no point by more than this fraction of the diagonal.
    #[arg(long, default_value_t = 1e-4)]
    pub tol: f64,
    /// Iteration cap for each method.
    #[arg(long, default_value_t = 100)]
    pub max_iterations: usize,
    /// Which methods: both, ot, icp.
    #[arg(long, default_value = "both")]
    pub method: String,
    /// Output directory.
    #[arg(long, default_value = "monge-register")]
    pub out: PathBuf,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct MethodReport {
    matching: Matching,
    iterations: usize,
    converged: bool,
    rms_distance: f64,
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
    /// Demo only: angle of (recovered motion) o (applied motion), degrees, and the residual translation.
    rotation_error_degrees: Option<f64>,
    translation_error: Option<f64>,
    newton_iterations: usize,
    seconds: f64,
    steps: Vec<RegisterStep>,
}

#[derive(Serialize)]
struct Report {
    n_sites: usize,
    n_simplices: usize,
    methods: Vec<MethodReport>,
    seconds: f64,
    files: Vec<String>,
}

/// Run `monge register`.
pub fn run(args: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let methods: Vec<Matching> = match args.method.as_str() {
        "both" => vec![Matching::OptimalTransport, Matching::ClosestPoint],
        "ot" => vec![Matching::OptimalTransport],
        "icp" => vec![Matching::ClosestPoint],
        m => return Err(CliError::InvalidArgument(format!("--method {m}: expected both, ot or icp"))),
    };
    let src = common::load_source(&args.mesh)?;
    common::require_surface(&src, "register")?;
    let source = SoupSource::new(&src.soup);
    let diag = {
        use monge_transport::semi_discrete::CellOracle;
        source.diameter()
    };
    let (cloud, applied) = match &args.points {
        Some(p) => (common::read_points(p)?, None),
        None => {
            let samples = sample_surface(&src.mesh, args.n, 0.0, 7);
            let s = args.demo_shift * diag;
            let m = RigidMotion::from_axis_angle([1.0, 2.0, 3.0], args.demo_angle.to_radians(), [s, -s, 0.5 * s]);
            (samples.iter().map(|&p| m.apply(p)).collect::<Vec<_>>(), Some(m))
        }
    };
    let names: Vec<String> = methods.iter().map(|m| format!("registered_{}.ply", tag(*m))).collect();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut out = OutDir::prepare(&args.out, &name_refs, args.force)?;
    let options = RegisterOptions { tol: args.tol, max_iterations: args.max_iterations, solve: SolveOptions::default() };
    let mut reports = Vec::new();
    for &m in &methods {
        let t = Instant::now();
        let bar = spinner(tag(m));
        let reg = register(&source, &cloud, m, &options, &mut |s| {
            bar.set_message(format!("step {} rms {:.3e}", s.iteration, s.rms_distance));
            bar.tick();
        })
        .map_err(solve_error)?;
        bar.finish_and_clear();
        let moved: Vec<[f64; 3]> = cloud.iter().map(|&p| reg.motion.apply(p)).collect();
        out.write(&format!("registered_{}.ply", tag(m)), |w| common::write_points_ply(w, &moved))?;
        let (rot_err, tr_err) = match &applied {
            Some(a) => {
                let total = reg.motion.compose(a);
                let t = total.translation;
                (Some(total.angle().to_degrees()), Some((t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()))
            }
            None => (None, None),
        };
        reports.push(MethodReport {
            matching: m,
            iterations: reg.steps.len(),
            converged: reg.converged,
            rms_distance: reg.steps.last().map(|s| s.rms_distance).unwrap_or(0.0),
            rotation: reg.motion.rotation,
            translation: reg.motion.translation,
            rotation_error_degrees: rot_err,
            translation_error: tr_err,
            newton_iterations: reg.steps.iter().filter_map(|s| s.newton_iterations).sum(),
            seconds: t.elapsed().as_secs_f64(),
            steps: reg.steps,
        });
    }
    let report = Report { n_sites: cloud.len(), n_simplices: src.soup.len(), methods: reports, seconds: start.elapsed().as_secs_f64(), files: out.written() };
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        eprintln!("register: {} points to {} ({} triangles)", report.n_sites, src.name, report.n_simplices);
        for r in &report.methods {
            eprintln!(
                "  {:>4}: {} iterations (converged {}), rms distance {:.3e}{}, {:.2} s",
                tag(r.matching),
                r.iterations,
                r.converged,
                r.rms_distance,
                match (r.rotation_error_degrees, r.translation_error) {
                    (Some(a), Some(t)) => format!(", rotation error {a:.3} deg, translation error {t:.2e}"),
                    _ => String::new(),
                },
                r.seconds
            );
        }
        for f in &report.files {
            eprintln!("  wrote {f}");
        }
    }
    Ok(())
}

fn tag(m: Matching) -> &'static str {
    match m {
        Matching::OptimalTransport => "ot-icp",
        Matching::ClosestPoint => "icp",
    }
}
