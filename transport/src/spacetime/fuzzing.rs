//! The check the `spacetime_density` fuzz target runs (also replayed over the committed corpus by a test):
//! arbitrary bytes as a `.npy` or PNG density must give a value or a typed error, never a panic, and a density
//! that parses and validates must go through a small Solver B run on the box without panicking.

use super::density::{parse_npy, parse_png, Density};
use super::descent::{solve_fixed_support, DescentOptions, Problem};

/// Parse `data` (PNG when it starts with the PNG signature, `.npy` otherwise); when it yields a density of at most
/// 64 samples, run a 2-time-cell transport from it to its mirror image.
pub fn check(data: &[u8]) {
    let parsed: Result<Density, String> = if data.starts_with(b"\x89PNG") { parse_png(data) } else { parse_npy(data) };
    let Ok(d) = parsed else { return };
    if d.values.len() > 64 {
        return;
    }
    let Ok(a) = d.normalised("source") else { return };
    let mut b = a.clone();
    b.values.reverse();
    if let Ok(p) = Problem::new(&a, &b, 2, None) {
        let _ = solve_fixed_support(&p, &DescentOptions { max_iter: 3, ..Default::default() });
    }
}

/// The check of the `spacetime_evolving` fuzz target: bytes as two tiny compactly supported densities (1D or 2D,
/// 2 to 8 cells per axis, 1 to 5 time cells), an optional forbidden and an optional required space-time mask; the
/// evolving-support solver, on a short budget, must return a finite result that keeps the continuity equation,
/// never enters a forbidden cell and keeps every required one, or a typed error (a cell both forbidden and
/// required is one), and never panic.
pub fn check_evolving(data: &[u8]) {
    use super::evolving::{solve_evolving, EvolvingOptions};
    if data.len() < 3 {
        return;
    }
    let dims = 1 + (data[0] & 1) as usize;
    let n = 2 + (data[1] % 7) as usize;
    let nt = 1 + (data[2] % 5) as usize;
    let ns = n.pow(dims as u32);
    let rest = &data[3..];
    // Bytes below 64 are empty cells, so supports are compact; missing bytes are empty too.
    let density = |offset: usize| -> Vec<f64> {
        (0..ns).map(|i| rest.get(offset + i).map_or(0.0, |&b| if b < 64 { 0.0 } else { b as f64 / 255.0 })).collect()
    };
    let shape = vec![n; dims];
    let (Ok(a), Ok(b)) = (Density::from_values(shape.clone(), density(0)), Density::from_values(shape, density(ns)))
    else {
        return;
    };
    // After the densities: the forbidden mask's bits, then the required mask's (each `nt * ns` bits, whole bytes).
    let cells = nt * ns;
    let mask_bytes = &rest[(2 * ns).min(rest.len())..];
    let mask = |bytes: &[u8]| -> Option<Vec<bool>> {
        let bit = |k: usize| bytes.get(k / 8).is_some_and(|m| m >> (k % 8) & 1 == 1);
        (!bytes.is_empty()).then(|| (0..cells).map(bit).collect())
    };
    let forbidden = mask(mask_bytes);
    let required = mask(&mask_bytes[cells.div_ceil(8).min(mask_bytes.len())..]);
    let mut opts = EvolvingOptions {
        max_updates: 3,
        forbidden: forbidden.clone(),
        required: required.clone(),
        ..Default::default()
    };
    opts.stage.max_iter = 5;
    opts.polish.max_iter = 5;
    if let Ok(sol) = solve_evolving(&a, &b, nt, &opts) {
        let s = &sol.solution;
        assert!(s.w2_squared.is_finite() && s.w2_squared >= 0.0, "W2^2 {}", s.w2_squared);
        assert!(s.continuity_residual < 1e-6, "continuity residual {}", s.continuity_residual);
        if let Some(f) = &forbidden {
            assert!(f.iter().zip(&s.support.active).all(|(f, a)| !(f & a)), "a forbidden cell is in the support");
        }
        if let Some(r) = &required {
            assert!(r.iter().zip(&s.support.active).all(|(r, a)| !r | a), "a required cell is not in the support");
        }
        assert!(sol.psi.iter().zip(&s.support.active).all(|(p, a)| (*p < 0.0) == *a));
    }
}
