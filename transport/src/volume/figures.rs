//! Figures of a ball map: volume ratios, folded tets, transport cost.

use super::prepare::Prepared;
use crate::map_geometry::{dot, sub, tet_volume, P3};
use crate::unfold::folded;

/// Volume ratios `(|f(tau)| / |f(M)|) / (mu(tau) / mu(M))` (the inverse of the stretch factor (2.3)), and the
/// number of folded tets (exact orientation).
pub(super) fn figures(p: &Prepared, f: &[P3]) -> (Vec<f64>, usize) {
    let vols: Vec<f64> = p
        .mesh
        .tets
        .iter()
        .map(|t| tet_volume(f[t[0] as usize], f[t[1] as usize], f[t[2] as usize], f[t[3] as usize]))
        .collect();
    let vt: f64 = vols.iter().sum();
    let mt: f64 = p.mu.iter().sum();
    let sigma = vols.iter().zip(&p.mu).map(|(v, m)| (v / vt) / (m / mt)).collect();
    (sigma, p.mesh.tets.iter().filter(|t| folded(t, f)).count())
}

/// The image's total signed volume.
pub(super) fn image_volume(p: &Prepared, f: &[P3]) -> f64 {
    p.mesh.tets.iter().map(|t| tet_volume(f[t[0] as usize], f[t[1] as usize], f[t[2] as usize], f[t[3] as usize])).sum()
}

pub(super) fn cost(p: &Prepared, f: &[P3]) -> f64 {
    f.iter().zip(&p.mesh.vertices).zip(&p.nu).map(|((a, b), m)| m * dot(sub(*a, *b), sub(*a, *b))).sum()
}
