//! The evolving support as an active set (`spacetime::active`): Solver A on a growing domain, against closed forms,
//! against Solver A on the whole allowed region, and its stopping test against the iteration count.

use monge_transport::spacetime::active::{dilate, solve_active, ActiveOptions};
use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::Problem;
use monge_transport::spacetime::evolving::{EvolvingSolution, InitialSupport};
use monge_transport::spacetime::{Density, SpaceTimeGrid, SpacetimeError, Support};

mod spacetime_common;
use spacetime_common::{in_disk, rel, spread, walled_path};

/// Cells of `want` missing from `s`.
fn missing(want: &Support, s: &Support) -> usize {
    want.active.iter().zip(&s.active).filter(|(w, a)| **w && !**a).count()
}

/// Solver A on the whole box (or on `allowed`), converged further than the active set's solves.
fn reference(r0: &Density, r1: &Density, nt: usize, allowed: Option<Support>) -> f64 {
    let p = Problem::new(r0, r1, nt, allowed).unwrap();
    solve_bb(&p, &BbOptions { iterations: 200, multilevel: true, ..Default::default() }).unwrap().w2_squared
}

/// A disk of radius 0.2 moved by 0.25 on `n`^2 x `nt` (W2^2 = 0.0625), and its swept cylinder.
fn translation(n: usize, nt: usize) -> (Density, Density, Support) {
    let r = 0.2;
    let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let cylinder = Support::swept(&g, |j, x| in_disk(x, c(j), r));
    (Density::ball(&[n, n], &c(0), r).unwrap(), Density::ball(&[n, n], &c(nt), r).unwrap(), cylinder)
}

/// The stopping test holds on the result: the support keeps `margin` cells of slack inside the domain.
fn certified(sol: &EvolvingSolution, margin: usize) {
    let g = &sol.solution.grid;
    let none = vec![false; g.n_cells()];
    let grown = dilate(g, &sol.support, margin, &none);
    assert_eq!(missing(&grown, &sol.solution.support), 0, "the support reaches the domain's edge");
    assert!(sol.solution.converged);
    assert_eq!(sol.solution.endpoint_mismatch, 0.0);
    assert!(sol.solution.continuity_residual < 1e-6, "{}", sol.solution.continuity_residual);
    let n = g.n_cells();
    assert!((0..n).all(|c| (sol.psi[c] < 0.0) == sol.support.active[c]));
    assert!((0..n).all(|c| !sol.support.active[c] || sol.solution.support.active[c]));
}

/// From the paper's interpolated start (a lens, narrower than the disks at mid-time) the domain grows until the
/// support holds the oblique cylinder; from the convex hull (the default, which holds every displacement
/// interpolation) one solve suffices. Under refinement (32^2 x 8, 64^2 x 16: one and two cells per time step) both
/// stay within 0.5% of Solver A on the box and of the closed form.
#[test]
fn a_translation_grows_to_the_oblique_cylinder_under_refinement() {
    for (n, nt) in [(32, 8), (64, 16)] {
        let (r0, r1, cylinder) = translation(n, nt);
        let box_w2 = reference(&r0, &r1, nt, None);
        for initial in [InitialSupport::InterpolatedDistance, InitialSupport::ConvexHull] {
            let opts = ActiveOptions { initial: initial.clone(), ..Default::default() };
            let sol = solve_active(&r0, &r1, nt, &opts, &mut |_| {}).unwrap();
            let w2 = sol.solution.w2_squared;
            let (m0, m1) = (missing(&cylinder, &sol.initial_support), missing(&cylinder, &sol.support));
            eprintln!(
                "{n}^2 x {nt} {initial:?}: {} solves, cylinder cells missing {m0} -> {m1} (of {}), support {} \
                 cells, domain {}, W2^2 {w2} (box {box_w2}, exact 0.0625), {} DR its, {:.2} s",
                sol.history.len(),
                cylinder.count(),
                sol.support.count(),
                sol.solution.support.count(),
                sol.solution.iterations,
                sol.solution.seconds
            );
            certified(&sol, opts.margin);
            assert!(rel(w2, box_w2) < 5e-3 && rel(w2, 0.0625) < 5e-3, "W2^2 {w2}, box {box_w2}");
            // Only the rim's cells, cut by the circle, may fall below the density threshold.
            assert!(m1 * 20 < cylinder.count() / nt, "{m1} cylinder cells missing");
            if initial == InitialSupport::InterpolatedDistance {
                assert!(m0 > 10 * m1.max(1), "the lens start already held the cylinder ({m0} missing)");
                assert!(sol.history.len() >= 2 && sol.history[0].added > 0, "{:?}", sol.history);
            } else {
                assert!(m0 * 20 < cylinder.count() / nt, "{m0} cylinder cells missing from the hull");
                assert_eq!(sol.history[0].added, 0, "{:?}", sol.history);
            }
        }
    }
}

/// The stopping test reads the minimiser, not the solver's error: four times the Douglas–Rachford iterations of
/// every solve give the same verdict and a support that differs only on the cylinder's rim (the cells within one
/// cell of its edge, where the shorter solve leaves a little more diffused mass above the threshold), the same
/// W2^2 to 0.2%.
#[test]
fn the_support_found_does_not_depend_on_the_iteration_count() {
    let (r0, r1, cylinder) = translation(32, 8);
    let run = |k: usize| {
        let opts = ActiveOptions {
            initial: InitialSupport::InterpolatedDistance,
            iterations: Some(100 * k),
            update_iterations: 100 * k,
            ..Default::default()
        };
        solve_active(&r0, &r1, 8, &opts, &mut |_| {}).unwrap()
    };
    let (short, long) = (run(1), run(4));
    let differ = short.support.active.iter().zip(&long.support.active).filter(|(a, b)| a != b).count();
    eprintln!(
        "iterations x1: {} cells, W2^2 {}; x4: {} cells, W2^2 {}; {differ} cells differ (cylinder {})",
        short.support.count(),
        short.solution.w2_squared,
        long.support.count(),
        long.solution.w2_squared,
        cylinder.count()
    );
    certified(&short, 2);
    certified(&long, 2);
    let g = &short.solution.grid;
    let none = vec![false; g.n_cells()];
    let outside = Support { active: cylinder.active.iter().map(|a| !a).collect() };
    let (near_out, near_in) = (dilate(g, &cylinder, 1, &none), dilate(g, &outside, 1, &none));
    let off_rim = (0..g.n_cells())
        .filter(|&c| short.support.active[c] != long.support.active[c] && !(near_out.active[c] && near_in.active[c]))
        .count();
    assert_eq!(off_rim, 0, "{differ} cells differ, {off_rim} of them off the rim");
    assert!(rel(short.solution.w2_squared, long.solution.w2_squared) < 2e-3);
}

/// A uniform disk dilated from radius 0.15 to 0.3: the interpolated start is the cone itself; W2^2 within 1.5%
/// of the sampled closed form at 32^2 x 6 and closer at 64^2 x 12, and within 0.5% of Solver A on the box.
#[test]
fn a_dilation_under_refinement() {
    let mut errs = Vec::new();
    for (n, nt) in [(32, 6), (64, 12)] {
        let (ra, rb) = (0.15, 0.3);
        let r0 = Density::ball(&[n, n], &[0.5, 0.5], ra).unwrap();
        let r1 = Density::ball(&[n, n], &[0.5, 0.5], rb).unwrap();
        let exact = (spread(&r1).sqrt() - spread(&r0).sqrt()).powi(2);
        let box_w2 = reference(&r0, &r1, nt, None);
        let sol = solve_active(&r0, &r1, nt, &ActiveOptions::default(), &mut |_| {}).unwrap();
        let w2 = sol.solution.w2_squared;
        eprintln!(
            "dilation {n}^2 x {nt}: W2^2 {w2}, box {box_w2}, sampled exact {exact}, {} solves",
            sol.history.len()
        );
        certified(&sol, 2);
        assert!(rel(w2, box_w2) < 5e-3, "W2^2 {w2}, box {box_w2}");
        errs.push(rel(w2, exact));
    }
    assert!(errs[0] < 0.015 && errs[1] < errs[0], "errors {errs:?}");
}

/// A wall across half the path (x < 0.5, |y - 0.5| < 0.1, 0.2 < t < 0.8): the support goes round it, never into
/// it, and W2^2 is within 0.5% of Solver A on the box minus the wall (and above the free 0.25).
#[test]
fn a_wall_is_never_entered_and_solver_a_agrees() {
    let (g, r0, r1, forbidden) = walled_path();
    let nt = g.nt();
    let allowed = Support { active: forbidden.iter().map(|&f| !f).collect() };
    let a = reference(&r0, &r1, nt, Some(allowed));
    let opts = ActiveOptions { forbidden: Some(forbidden.clone()), ..Default::default() };
    let sol = solve_active(&r0, &r1, nt, &opts, &mut |_| {}).unwrap();
    let w2 = sol.solution.w2_squared;
    eprintln!("wall: W2^2 {w2}, Solver A on the allowed region {a}, {} solves", sol.history.len());
    assert!((0..g.n_cells()).all(|c| !forbidden[c] || !sol.solution.support.active[c]));
    assert!(w2 > 0.26 && rel(w2, a) < 5e-3, "W2^2 {w2}, A {a}");
    let grown = dilate(&g, &sol.support, 2, &forbidden);
    assert_eq!(missing(&grown, &sol.solution.support), 0);
}

/// Required cells stay in the support, on the path or off it, and the cost barely moves.
#[test]
fn required_cells_stay_in_the_support() {
    let (n, nt) = (16usize, 4usize);
    let r0 = Density::ball(&[n, n], &[0.5, 0.35], 0.2).unwrap();
    let r1 = Density::ball(&[n, n], &[0.5, 0.65], 0.2).unwrap();
    let free = solve_active(&r0, &r1, nt, &ActiveOptions::default(), &mut |_| {}).unwrap().solution.w2_squared;
    for (rows, cols) in [(7..10, 7..10), (13..16, 13..16)] {
        let required: Vec<bool> = (0..nt * n * n)
            .map(|c| c / (n * n) == 2 && rows.contains(&((c % (n * n)) / n)) && cols.contains(&(c % n)))
            .collect();
        let opts = ActiveOptions { required: Some(required.clone()), ..Default::default() };
        let sol = solve_active(&r0, &r1, nt, &opts, &mut |_| {}).unwrap();
        assert!(required.iter().zip(&sol.support.active).all(|(r, a)| !r || *a));
        assert!(rel(sol.solution.w2_squared, free) < 1e-2, "{} against {free}", sol.solution.w2_squared);
    }
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let (r0, r1, _) = translation(32, 8);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let opts = ActiveOptions { initial: InitialSupport::InterpolatedDistance, ..Default::default() };
        pool.install(|| solve_active(&r0, &r1, 8, &opts, &mut |_| {}).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.solution.w, two.solution.w);
    assert_eq!(one.support, two.support);
    assert_eq!(one.history, two.history);
}

#[test]
fn bad_options_are_typed_errors() {
    let from = Density::ball(&[16], &[0.3], 0.1).unwrap();
    let to = Density::ball(&[16], &[0.6], 0.1).unwrap();
    let solve = |o: ActiveOptions| solve_active(&from, &to, 4, &o, &mut |_| {});
    for o in [
        ActiveOptions { threshold: 1.5, ..Default::default() },
        ActiveOptions { margin: 0, ..Default::default() },
        ActiveOptions { max_updates: 0, ..Default::default() },
        ActiveOptions { iterations: Some(0), ..Default::default() },
    ] {
        assert!(matches!(solve(o), Err(SpacetimeError::BadParameter(_))));
    }
    let short = ActiveOptions { forbidden: Some(vec![false; 3]), ..Default::default() };
    assert!(matches!(solve(short), Err(SpacetimeError::SizeMismatch { .. })));
    let mut forbidden = vec![false; 4 * 16];
    forbidden[4] = true;
    assert!(matches!(
        solve(ActiveOptions { forbidden: Some(forbidden), ..Default::default() }),
        Err(SpacetimeError::BadParameter(_))
    ));
}
