//! The checks the space-time fuzz targets run (also replayed over the committed corpora by a test). The
//! `spacetime_density` target's: arbitrary bytes as a grid file (PNG, `.npy` or NIfTI-1, by signature, parsed by
//! [`monge_geometry::io::grid::parse_grid`]) must give a density or a typed error,
//! never a panic, and a density that parses and validates must go through a small Solver B run on the box
//! without panicking.

use super::density::Density;
use super::descent::{solve_fixed_support, DescentOptions, Problem};

/// Parse `data` (the format by its signature); when it yields a density of at most
/// 64 samples, run a 2-time-cell transport from it to its mirror image.
pub fn check(data: &[u8]) {
    let parsed = monge_geometry::io::grid::parse_grid(data, "fuzz").map_err(super::SpacetimeError::from);
    let Ok(d) = parsed.and_then(Density::from_grid) else { return };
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
/// evolving-support solvers (the descent and the active set), on a short budget, must each return a finite result
/// that keeps the continuity equation, never enters a forbidden cell and keeps every required one, or a typed
/// error (a cell both forbidden and required is one), and never panic.
pub fn check_evolving(data: &[u8]) {
    use super::active::{solve_active, ActiveOptions};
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
        check_evolved(&sol, forbidden.as_deref(), required.as_deref());
    }
    let opts = ActiveOptions {
        iterations: Some(5),
        update_iterations: 5,
        max_updates: 3,
        forbidden: forbidden.clone(),
        required: required.clone(),
        ..Default::default()
    };
    if let Ok(sol) = solve_active(&a, &b, nt, &opts, &mut |_| {}) {
        check_evolved(&sol, forbidden.as_deref(), required.as_deref());
    }
}

/// An evolving solver's result (either solver's): finite, continuity kept, the field's support (the descent's
/// final support, the active set's domain) free of forbidden cells and holding the support found, which keeps
/// every required cell and matches `psi`.
fn check_evolved(sol: &super::evolving::EvolvingSolution, forbidden: Option<&[bool]>, required: Option<&[bool]>) {
    let s = &sol.solution;
    assert!(s.w2_squared.is_finite() && s.w2_squared >= 0.0, "W2^2 {}", s.w2_squared);
    assert!(s.continuity_residual < 1e-6, "continuity residual {}", s.continuity_residual);
    if let Some(f) = forbidden {
        assert!(f.iter().zip(&s.support.active).all(|(f, a)| !(f & a)), "a forbidden cell is in the support");
    }
    if let Some(r) = required {
        assert!(r.iter().zip(&sol.support.active).all(|(r, a)| !r | a), "a required cell is not in the support");
    }
    assert!(sol.support.active.iter().zip(&s.support.active).all(|(o, d)| !o | d));
    assert!(sol.psi.iter().zip(&sol.support.active).all(|(p, a)| (*p < 0.0) == *a));
}

/// The check of the `spacetime_prox` fuzz target: 40 bytes as five little-endian `f64`s `(r, m_1, m_2, m_3,
/// gamma)` for Solver A's pointwise proximal map [`prox_j`](super::bb::prox_j). On finite inputs within `1e100`
/// (and `gamma > 0`) it must return, with a finite density `x >= 0`, momenta `m x / (x + gamma)`, and `x` the
/// root of its cubic `(x - r)(x + gamma)^2 = gamma |m|^2 / 2` to a relative `1e-9` (or 0 when that root is not
/// positive; roots below `1e-250` are not checked). A hang is the failure this target was written for: a
/// momentum below one ulp of the density once looped for ever.
pub fn check_prox(data: &[u8]) {
    if data.len() < 40 {
        return;
    }
    let v: Vec<f64> = data[..40].chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    let (r, m, gamma) = (v[0], [v[1], v[2], v[3]], v[4]);
    if !v.iter().all(|x| x.is_finite() && x.abs() < 1e100) || !(gamma > 1e-100) {
        return;
    }
    let (x, p) = super::bb::prox_j(r, m, gamma);
    assert!(x.is_finite() && x >= 0.0, "density {x}");
    for a in 0..3 {
        assert!(p[a].abs() <= m[a].abs() && p[a] * m[a] >= 0.0, "momentum {p:?} of {m:?}");
    }
    let q = 0.5 * gamma * m.iter().map(|y| y * y).sum::<f64>();
    let f = |y: f64| (y - r) * (y + gamma) * (y + gamma) - q;
    if x > 1e-250 {
        // f increases past max(r, 0) and is negative below r, so the root is bracketed by x (1 -+ 1e-9). (Not
        // near the subnormals, where x (1 - 1e-9) rounds to x.)
        assert!(f(x * (1.0 - 1e-9)) <= 0.0 && f(x * (1.0 + 1e-9)) >= 0.0, "{x} is not the root (r {r}, q {q})");
    } else if x == 0.0 {
        assert!(f(1e-250) >= 0.0, "0 returned with a root above 1e-250 (r {r}, q {q})");
    }
}

/// The check of the `spacetime_bb` fuzz target: bytes as two densities on 32 cells (1D) or 32 x 32 (2D), bytes
/// below 64 empty and the rest repeated when short, on 8 time cells (1D: 8 or 16), through Solver A with and
/// without the multilevel start (10 fine iterations). Both must return a finite, non-negative `W2^2` with the
/// continuity equation kept to `1e-8` (the projection is exact on the box) and the end densities exact on the
/// time faces, or the typed error of an empty density, and never panic. Returns the two `W2^2` and the grids
/// solved.
pub fn check_bb(data: &[u8]) -> Option<(f64, f64, usize)> {
    use super::bb::{grid_levels, solve_bb, BbOptions};
    if data.len() < 3 {
        return None;
    }
    let dims = 1 + (data[0] & 1) as usize;
    // 2D on 16 time cells is 16,384 cells, already seconds a run under the fuzzer's instrumentation (measured:
    // BENCHMARKS.md, 'Figures moved from the code').
    let nt = if dims == 1 && data[1] & 1 == 1 { 16 } else { 8 };
    let rest = &data[2..];
    let ns = 32usize.pow(dims as u32);
    let density = |offset: usize| -> Vec<f64> {
        (0..ns)
            .map(|i| {
                let b = rest[(offset + i) % rest.len()];
                if b < 64 {
                    0.0
                } else {
                    b as f64 / 255.0
                }
            })
            .collect()
    };
    let shape = vec![32; dims];
    let a = Density::from_values(shape.clone(), density(0)).ok()?;
    let b = Density::from_values(shape, density(rest.len() / 2)).ok()?;
    let p = Problem::new(&a, &b, nt, None).ok()?;
    let mut w2 = [0.0; 2];
    let mut levels = 0;
    for (k, multilevel) in [false, true].into_iter().enumerate() {
        let opts = BbOptions { iterations: 10, multilevel, ..Default::default() };
        levels = grid_levels(&p, &opts);
        let sol = solve_bb(&p, &opts).expect("Solver A on a valid problem");
        assert!(sol.w2_squared.is_finite() && sol.w2_squared >= 0.0, "W2^2 {}", sol.w2_squared);
        assert!(sol.continuity_residual < 1e-8, "continuity residual {}", sol.continuity_residual);
        assert_eq!(sol.endpoint_mismatch, 0.0);
        w2[k] = sol.w2_squared;
    }
    Some((w2[0], w2[1], levels))
}
