//! `monge ball --mesh TETS [--method vsem|vomt] [--iters K] [--out DIR] [--json]`: a volume-preserving (VSEM) or
//! volume-preserving optimal-transport (VOMT) map of a ball-like tet mesh onto the unit ball
//! (`monge_transport::volume`).
//!
//! Writes into `--out DIR`: `ball.vtu` (the image mesh with the per-tet `stretch` field), `ball.mesh` (MEDIT),
//! `report.json` (the `--json` object) and `ball.svg` (the boundary sphere and the mid slice `z = 0` of the
//! image, coloured by the local volume ratio). `--json` prints one object with the fields `method`,
//! `iterations`, `stretch_mean`, `stretch_std`, `energy`, `folded_tets`, `transport_cost`, `seconds`, `n_tets`,
//! `n_vertices` and `history` (plus `energy_optimum`, `inverse_stretch_mean`, `inverse_stretch_std`,
//! `removed_tets`, `input_volume`, `boundary_energy_excess`, `boundary_stretch_std`, `lu_fallbacks`, `pcg_solves`,
//! and for the unfolding stage `folded_tets_raw`, `stretch_mean_raw`, `stretch_std_raw` and `unfold`, `null` with
//! `--no-unfold`). `folded_tets` counts the final map's folds.

use super::outdir::OutDir;
use super::CliError;
use monge_geometry::io::{read_mesh, write_mesh, WriteOptions};
use monge_geometry::mesh::{Mesh, TetMesh};
use monge_transport::sphere::svg;
use monge_transport::volume::BallReport;
use monge_transport::volume::{map_to_ball_with_progress, BallMethod, BallOptions, BallResult};
use std::path::PathBuf;
use std::time::Instant;

/// Map method.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Volume-preserving map (Algorithm 4.1).
    Vsem,
    /// Volume-preserving optimal transport map (Algorithm 5.1 with FISTA).
    Vomt,
}

/// Arguments of `monge ball`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The tet mesh (TetGen .node/.ele, MEDIT .mesh, Gmsh .msh).
    #[arg(long)]
    pub mesh: PathBuf,
    /// VSEM or VOMT.
    #[arg(long, value_enum, default_value = "vsem")]
    pub method: Method,
    /// VSEM iterations K after the harmonic start (also per VOMT projection); the paper takes 5.
    #[arg(long, default_value_t = 5, value_parser = super::values::whole)]
    pub iters: usize,
    /// Outer VOMT iterations (the paper's practical setting: 2).
    #[arg(long, default_value_t = 2, value_parser = super::values::whole)]
    pub outer: usize,
    /// Plain projected gradient instead of FISTA in VOMT.
    #[arg(long)]
    pub no_fista: bool,
    /// Cap the VOMT step at S / L (L the Lipschitz constant of the cost's gradient; Theorem 5.1 assumes S <= 2).
    /// Without it, the exact line search (5.2b) alone.
    #[arg(long, value_name = "S", value_parser = super::values::positive)]
    pub step_cap: Option<f64>,
    /// Keep tets with all four vertices on the boundary.
    #[arg(long)]
    pub keep_boundary_tets: bool,
    /// Report the raw VSEM/VOMT map, folds and all, instead of unfolding it (by default the vertices near folded
    /// tets move, boundary ones on the sphere, until every tet is positively oriented: Garanzha et al.'s
    /// foldover-free barrier).
    #[arg(long)]
    pub no_unfold: bool,
    /// Output folder for ball.vtu, ball.mesh, report.json and ball.svg.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

const OUTPUTS: [&str; 4] = ["ball.vtu", "ball.mesh", "report.json", "ball.svg"];

fn picture(r: &BallResult) -> String {
    let b = r.mesh.boundary();
    let tris: Vec<[u32; 3]> = b.mesh.triangles.iter().map(|t| t.map(|v| b.vertex_map[v as usize])).collect();
    let values: Vec<f64> = b.faces.iter().map(|&(t, _)| r.stretch[t as usize]).collect();
    let front = svg::sphere_panel(&r.positions, &tris, &values, [1.0, -1.0, 0.6], "boundary sphere (boundary tets)");
    let slice = svg::slice_panel(&r.positions, &r.mesh.tets, &r.stretch, 0.0, "image slice z = 0");
    svg::render_svg(&[front, slice], "local volume ratio |f(tau)| / |tau|")
}

/// Runs `monge ball`.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut out = args.out.as_deref().map(|dir| OutDir::prepare(dir, &OUTPUTS, args.force)).transpose()?;
    let mesh: TetMesh = match read_mesh(&args.mesh)? {
        Mesh::Volume(m) => m,
        Mesh::Surface(_) => {
            return Err(CliError::Input(format!(
                "{}: a triangle mesh, not a tet mesh (use monge sphere)",
                args.mesh.display()
            )))
        }
    };
    let opts = BallOptions {
        method: match args.method {
            Method::Vsem => BallMethod::Vsem,
            Method::Vomt => BallMethod::Vomt,
        },
        vsem_iterations: args.iters,
        vomt_iterations: args.outer,
        fista: !args.no_fista,
        step_cap: args.step_cap,
        remove_boundary_tets: !args.keep_boundary_tets,
        unfold: if args.no_unfold { None } else { BallOptions::default().unfold },
        ..Default::default()
    };
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message(format!("mapping {} tets onto the ball", mesh.tets.len()));
    spinner.enable_steady_tick(std::time::Duration::from_millis(200));
    let start = Instant::now();
    let result = map_to_ball_with_progress(&mesh, &opts, &mut |h| {
        spinner.set_message(format!(
            "{} iteration {}: E_V {:.6e}, stretch std {:.4}, {} folded tets",
            h.stage, h.iteration, h.energy, h.stretch_std, h.folded_tets
        ))
    });
    spinner.finish_and_clear();
    let r = result.map_err(|e| CliError::Input(format!("{}: {e}", args.mesh.display())))?;
    let seconds = start.elapsed().as_secs_f64();
    let rep = BallReport::new(&r, opts.method, seconds);
    eprintln!(
        "{}: {} tets, {} vertices ({} boundary tets removed)",
        args.mesh.display(),
        r.mesh.tets.len(),
        r.mesh.vertices.len(),
        r.removed_tets
    );
    eprintln!(
        "  {:?}: E_V {:.5} (optimum for the image volume {:.5}, 2 pi = {:.5})  stretch mean {:.4} std {:.4}  folded {}  cost {:.5}  {:.2} s",
        args.method, r.energy, r.energy_optimum, 2.0 * std::f64::consts::PI, r.stretch_mean, r.stretch_std, r.folded_tets, r.transport_cost, seconds
    );
    if let Some(u) = &r.unfold {
        if u.folded_before > 0 {
            eprintln!(
                "  unfolded: {} folded tets -> {} ({} vertices moved, at most {:.2e}; raw stretch std {:.4}; {:.2} s)",
                u.folded_before, u.folded_after, u.moved_vertices, u.max_displacement, r.stretch_raw.1, u.seconds
            );
        }
    }
    if let Some(out) = &mut out {
        let wo = WriteOptions { overwrite: true, ..Default::default() };
        let image = Mesh::Volume(r.image_mesh());
        out.write_path("ball.vtu", |p| Ok(write_mesh(p, &image, wo)?))?;
        out.write_path("ball.mesh", |p| Ok(write_mesh(p, &image, wo)?))?;
        out.write_bytes("report.json", serde_json::to_string_pretty(&rep)?.as_bytes())?;
        out.write_bytes("ball.svg", picture(&r).as_bytes())?;
        eprintln!("  wrote {}/{{{}}}", out.dir().display(), OUTPUTS.join(","));
    }
    if args.json {
        println!("{}", serde_json::to_string(&rep)?);
    }
    Ok(())
}
