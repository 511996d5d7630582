//! The check the `spacetime_density` fuzz target runs (also replayed over the committed corpus by a test):
//! arbitrary bytes as a `.npy` or PNG density must give a value or a typed error, never a panic, and a density
//! that parses and validates must go through a small Solver B run on the box without panicking.

use super::density::{parse_npy, parse_png, Density};
use super::descent::{solve_fixed_support, DescentOptions, Problem};

/// Parse `data` (PNG when it starts with the PNG signature, `.npy` otherwise); when it yields a density of at most
/// 64 samples, run a 2-time-cell transport from it to its mirror image.
pub fn check(data: &[u8]) {
    let parsed: Result<Density, String> =
        if data.starts_with(b"\x89PNG") { parse_png(data) } else { parse_npy(data) };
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
