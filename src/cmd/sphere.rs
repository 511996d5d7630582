//! `monge sphere --mesh SURFACE [--method sem|aomt] [--iters K] [--no-unfold] [--out DIR] [--json]`: an
//! area-preserving (SEM) or area-preserving optimal-transport (AOMT) map of a closed genus-0 surface onto the unit
//! sphere (`monge_transport::sphere`), unfolded when a triangle is flipped (`--no-unfold`: the raw map).
//!
//! Writes into `--out DIR`: `sphere.ply` (the image surface), `report.json` (the `--json` object) and
//! `sphere.svg` (two opposite views coloured by the area ratio). `--json` fields: `method`, `iterations`,
//! `stretch_mean`, `stretch_std` (of the area ratios), `energy` (the stretch energy excess `E_S - A`, 0 when
//! area-preserving), `folded_triangles` (after unfolding) and `folded_triangles_raw`, `stretch_mean_raw`,
//! `stretch_std_raw` (before), `unfold` (what it did; `null` with `--no-unfold`), `transport_cost`, `seconds`,
//! `n_triangles`, `n_vertices`, `history`.

use super::outdir::OutDir;
use super::CliError;
use monge_geometry::io::{read_mesh, write_mesh, WriteOptions};
use monge_geometry::mesh::{Mesh, TriMesh};
use monge_transport::sphere::SphereReport;
use monge_transport::sphere::{map_to_sphere_with_progress, svg, SphereMethod, SphereOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Map method.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Area-preserving map: linear map, CEM, SEM.
    Sem,
    /// Area-preserving optimal transport map: SEM then projected gradient with FISTA.
    Aomt,
}

/// Arguments of `monge sphere`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The closed genus-0 surface (.obj .off .ply .mesh).
    #[arg(long)]
    pub mesh: PathBuf,
    /// SEM or AOMT.
    #[arg(long, value_enum, default_value = "sem")]
    pub method: Method,
    /// Maximal SEM iterations (AOMT: outer iterations).
    #[arg(long, value_parser = super::values::whole)]
    pub iters: Option<usize>,
    /// Plain projected gradient instead of FISTA in AOMT.
    #[arg(long)]
    pub no_fista: bool,
    /// Report the raw map, flipped triangles and all, instead of unfolding it (by default the vertices near
    /// flipped triangles slide on the sphere until every triangle is positively oriented seen from the centre:
    /// Garanzha et al.'s foldover-free barrier on the cones from the centre).
    #[arg(long)]
    pub no_unfold: bool,
    /// Output folder for sphere.ply, report.json and sphere.svg.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

const OUTPUTS: [&str; 3] = ["sphere.ply", "report.json", "sphere.svg"];

/// Runs `monge sphere`.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut out = args.out.as_deref().map(|dir| OutDir::prepare(dir, &OUTPUTS, args.force)).transpose()?;
    let mesh: TriMesh = match read_mesh(&args.mesh)? {
        Mesh::Surface(m) => m,
        Mesh::Volume(m) => m.boundary().mesh,
    };
    let mut opts = SphereOptions { fista: !args.no_fista, ..Default::default() };
    if args.no_unfold {
        opts.unfold = None;
    }
    opts.method = match args.method {
        Method::Sem => SphereMethod::Sem,
        Method::Aomt => SphereMethod::Aomt,
    };
    if let Some(k) = args.iters {
        match args.method {
            Method::Sem => opts.sem_iterations = k,
            Method::Aomt => opts.aomt_iterations = k,
        }
    }
    let start = Instant::now();
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message(format!("mapping {} triangles onto the sphere", mesh.triangles.len()));
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let result = map_to_sphere_with_progress(&mesh, &opts, &mut |h| {
        spinner.set_message(format!("{} iteration {}: energy excess {:.3e}", h.stage, h.iteration, h.energy))
    });
    spinner.finish_and_clear();
    let r = result.map_err(|e| CliError::Input(format!("{}: {e}", args.mesh.display())))?;
    let seconds = start.elapsed().as_secs_f64();
    let rep = SphereReport::new(&r, &mesh, opts.method, seconds);
    eprintln!("{}: {} triangles, {} vertices", args.mesh.display(), mesh.triangles.len(), mesh.vertices.len());
    eprintln!(
        "  {:?}: energy excess {:.3e}  area ratio mean {:.4} std {:.4}  folded {} (raw {})  cost {:.5}  {:.2} s",
        args.method,
        r.energy_excess,
        r.stretch_mean,
        r.stretch_std,
        r.folded_triangles,
        r.folded_triangles_raw,
        r.transport_cost,
        seconds
    );
    if let Some(out) = &mut out {
        let image = TriMesh { vertices: r.positions.clone(), triangles: mesh.triangles.clone(), ..Default::default() };
        let surface = Mesh::Surface(image.clone());
        let wo = WriteOptions { overwrite: true, ..Default::default() };
        out.write_path("sphere.ply", |p| Ok(write_mesh(p, &surface, wo)?))?;
        out.write_bytes("report.json", serde_json::to_string_pretty(&rep)?.as_bytes())?;
        let (sa, ia) = (mesh.area(), image.area());
        let ratio: Vec<f64> =
            (0..mesh.triangles.len()).map(|t| (image.triangle_area(t) / ia) / (mesh.triangle_area(t) / sa)).collect();
        let a = svg::sphere_panel(&r.positions, &mesh.triangles, &ratio, [1.0, -1.0, 0.6], "front");
        let b = svg::sphere_panel(&r.positions, &mesh.triangles, &ratio, [-1.0, 1.0, -0.6], "back");
        out.write_bytes("sphere.svg", svg::render_svg(&[a, b], "area ratio |f(tau)| / |tau|").as_bytes())?;
        eprintln!("  wrote {}/{{{}}}", out.dir().display(), OUTPUTS.join(","));
    }
    if args.json {
        println!("{}", serde_json::to_string(&rep)?);
    }
    Ok(())
}
