//! The whole map: preparation, the boundary sphere map, VSEM and optionally VOMT, then the figures.

use super::figures::{cost, figures, image_volume};
use super::laplacian::stretch_energy;
use super::prepare::prepare;
use super::vomt::vomt;
use super::vsem::Run;
use super::{BallError, BallMethod, BallOptions, BallRecord, BallResult};
use crate::history::History;
use crate::linalg::dirichlet::DirichletSystem;
use crate::map_geometry::{mean_std, P3};
use crate::sphere::{self, SphereMethod};
use crate::unfold::{edges, unfold, UnfoldMesh};
use monge_geometry::mesh::TetMesh;
use std::time::Instant;

/// Maps a ball-like tet mesh onto the unit ball by VSEM or VOMT (see the module docs).
pub fn map_to_ball(input: &TetMesh, opts: &BallOptions) -> Result<BallResult, BallError> {
    map_to_ball_with_progress(input, opts, &mut |_| {})
}

/// [`map_to_ball`], showing `progress` each record of [`BallResult::history`] as it is made (the harmonic start,
/// then every VSEM and VOMT iteration; the boundary's sphere map reports none).
pub fn map_to_ball_with_progress(
    input: &TetMesh,
    opts: &BallOptions,
    progress: &mut dyn FnMut(&BallRecord),
) -> Result<BallResult, BallError> {
    if let Some(s) = opts.step_cap.filter(|s| !(*s > 0.0 && s.is_finite())) {
        return Err(BallError::StepCap(s));
    }
    let start = Instant::now();
    let (p, input_volume, removed_tets) = prepare(input, opts)?;
    let t_prepare = start.elapsed().as_secs_f64();
    let n = p.mesh.vertices.len();
    // Boundary sphere map.
    let mut sopts = opts.sphere.clone();
    // The ball's own unfolding slides the boundary on the sphere with the interior; the boundary map alone is not
    // unfolded first (the ball figures are those of the raw boundary map).
    sopts.unfold = None;
    sopts.method = match opts.method {
        BallMethod::Vsem => SphereMethod::Sem,
        BallMethod::Vomt => SphereMethod::Aomt,
    };
    let target: Vec<P3> = p.boundary_map.iter().map(|&v| p.mesh.vertices[v as usize]).collect();
    let bres =
        sphere::map_to_sphere_with(&p.boundary_mesh, &sopts, Some(target), &mut |_| {}).map_err(BallError::Boundary)?;
    let mut f = vec![[0.0; 3]; n];
    for (i, &v) in p.boundary_map.iter().enumerate() {
        f[v as usize] = bres.positions[i];
    }
    let t_boundary = start.elapsed().as_secs_f64();
    let sys = DirichletSystem::new(n, &p.te.edges, &p.is_boundary)
        .with_reuse_threshold(opts.factor_reuse_threshold)
        .with_coordinates(&p.mesh.vertices);
    let mut run = Run { p: &p, sys, history: History::new(progress), start, lu: bres.lu_fallbacks, pcg: 0 };
    let src = p.mesh.vertices.clone();
    let start_iterations = match opts.method {
        BallMethod::Vomt => opts.start_vsem_iterations.unwrap_or(opts.vsem_iterations),
        BallMethod::Vsem => opts.vsem_iterations,
    };
    let mut energy = run.vsem(&src, &mut f, start_iterations, opts.tolerance, "vsem", true)?;
    if opts.method == BallMethod::Vomt {
        energy = vomt(&mut run, &mut f, opts, energy)?;
    }
    let t_interior = start.elapsed().as_secs_f64();
    let volume = image_volume(&p, &f);
    if !(volume > 0.0 && volume.is_finite()) {
        return Err(BallError::Collapsed { volume });
    }
    let (raw_stretch, folded_tets_raw) = figures(&p, &f);
    let stretch_raw = mean_std(&raw_stretch);
    let unfold = opts.unfold.as_ref().map(|o| {
        let src = &p.mesh.vertices;
        let source = |t: usize| edges(p.mesh.tets[t].map(|v| src[v as usize]));
        let pinned = vec![false; n];
        let mesh =
            UnfoldMesh { tets: &p.mesh.tets, source: &source, mu: &p.mu, on_sphere: &p.is_boundary, pinned: &pinned };
        unfold(&mesh, &mut f, folded_tets_raw, o)
    });
    // The figures change only where the stage moved a vertex.
    let (stretch, folded_tets) = if unfold.as_ref().is_some_and(|u| u.moved_vertices > 0) {
        energy = stretch_energy(&p.mesh.tets, &p.mu, &f);
        figures(&p, &f)
    } else {
        (raw_stretch, folded_tets_raw)
    };
    let t_unfold = start.elapsed().as_secs_f64();
    let (stretch_mean, stretch_std) = mean_std(&stretch);
    let (inverse_stretch_mean, inverse_stretch_std) = mean_std(&stretch.iter().map(|x| 1.0 / x).collect::<Vec<_>>());
    let transport_cost = cost(&p, &f);
    let volume = image_volume(&p, &f);
    let energy_optimum = 1.5 * volume * volume / p.mu.iter().sum::<f64>();
    let (history, lu_fallbacks, pcg_solves) = (run.history.into_records(), run.lu, run.pcg);
    Ok(BallResult {
        positions: f,
        masses: p.mu,
        input_volume,
        removed_tets,
        stretch,
        stretch_mean,
        stretch_std,
        inverse_stretch_mean,
        inverse_stretch_std,
        energy,
        energy_optimum,
        folded_tets,
        folded_tets_raw,
        stretch_raw,
        unfold,
        transport_cost,
        history,
        boundary: bres,
        lu_fallbacks,
        pcg_solves,
        timings: [t_prepare, t_boundary - t_prepare, t_interior - t_boundary, t_unfold - t_interior],
        mesh: p.mesh,
    })
}
