//! CEM and SEM: conformal and stretch energy minimisation by alternating hemispheres in stereographic
//! coordinates.

use super::error::solve_err;
use super::stereographic::{inverse_stereographic, stereographic};
use super::surface::SurfaceData;
use super::{Factorization, SphereError, SphereOptions, SphereRecord};
use crate::history::History;
use crate::linalg::dirichlet::DirichletSystem;
use crate::map_geometry::{median, P3};

/// Which Laplacian a hemisphere iteration uses.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Refine {
    Conformal,
    Stretch,
}

/// CEM or SEM by alternating hemispheres; returns the log and the number of LU fallbacks.
pub(super) fn refine(
    data: &SurfaceData,
    s: &mut Vec<P3>,
    kind: Refine,
    iterations: usize,
    radius: f64,
    tol: f64,
    history: &mut History<'_, SphereRecord>,
) -> Result<usize, SphereError> {
    let (stage, energy): (&'static str, fn(&SurfaceData, &[P3]) -> f64) = match kind {
        Refine::Conformal => ("cem", SurfaceData::conformal_excess),
        Refine::Stretch => ("sem", SurfaceData::stretch_excess),
    };
    let mut e = energy(data, s);
    history.push(SphereRecord { stage, iteration: 0, energy: e, cost: f64::NAN });
    let mut lu = 0;
    let mut north = s.iter().map(|p| p[2]).sum::<f64>() > 0.0;
    let mut rejected = 0;
    let mut cache: Vec<(Vec<bool>, DirichletSystem)> = Vec::new();
    for it in 1..=iterations {
        north = !north;
        let mut z: Vec<[f64; 2]> = s.iter().map(|&p| stereographic(p, north)).collect();
        let weights = match kind {
            Refine::Conformal => data.cot_source.clone(),
            Refine::Stretch => data.stretch_weights(s),
        };
        let fixed: Vec<bool> = z.iter().map(|p| p[0] * p[0] + p[1] * p[1] >= radius * radius).collect();
        // The free sets alternate between two hemispheres and settle: reuse a pattern (and its symbolic
        // factorization, deterministic, so the result is the same) when the free set repeats.
        let slot = match cache.iter().position(|(m, _)| *m == fixed) {
            Some(k) => k,
            None => {
                if cache.len() == 2 {
                    cache.remove(0);
                }
                let sys = DirichletSystem::new(z.len(), &data.edges.edges, &fixed);
                cache.push((fixed, sys));
                cache.len() - 1
            }
        };
        let sys = &mut cache[slot].1;
        if sys.n_free() == 0 {
            break;
        }
        let kind_used = sys.solve(&weights, &mut z).map_err(|e| solve_err(stage, e))?;
        if kind_used == Factorization::Lu {
            lu += 1;
        }
        // CEM rescales by the median radius (a Moebius dilation, free for conformal maps); SEM does not: a
        // dilation changes areas, and SEM with it stays much further from area-preserving (BENCHMARKS.md).
        let r = match kind {
            Refine::Conformal => median(z.iter().map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt()).collect()),
            Refine::Stretch => 1.0,
        };
        let cand: Vec<P3> = z.iter().map(|p| inverse_stereographic([p[0] / r, p[1] / r], north)).collect();
        let e_new = energy(data, &cand);
        // Both energy excesses also vanish on a map collapsed to a point (no area, no Dirichlet energy), the
        // degenerate end of the Moebius group; on small meshes the iteration can slide there (the ball_vsem fuzz
        // target found a cube's boundary whose CEM reached 1e-30). A step that halves the image's area is refused
        // like a rise in energy: the area of a map onto the sphere that stays an embedding changes little.
        let shrinks = area(data, &cand) < 0.5 * area(data, s);
        if !(e_new <= e) || shrinks {
            // Keep the previous iterate; give the other hemisphere one more chance.
            rejected += 1;
            if rejected >= 2 {
                break;
            }
            continue;
        }
        rejected = 0;
        let done = e - e_new <= tol * e.abs().max(1e-300);
        *s = cand;
        e = e_new;
        history.push(SphereRecord { stage, iteration: it, energy: e, cost: f64::NAN });
        if done {
            break;
        }
    }
    Ok(lu)
}

/// Total chordal area of the image `s`.
fn area(data: &SurfaceData, s: &[P3]) -> f64 {
    data.image_areas(s).iter().sum()
}

/// SEM from a given start on the sphere (no validation): the projection of AOMT and the boundary of VSEM.
pub(crate) fn sem_from(
    data: &SurfaceData,
    s: &mut Vec<P3>,
    opts: &SphereOptions,
    iterations: usize,
    history: &mut History<'_, SphereRecord>,
) -> Result<usize, SphereError> {
    refine(data, s, Refine::Stretch, iterations, opts.sem_radius, opts.tolerance, history)
}
