//! Solver B with an evolving support (`spacetime::evolving`) against closed forms and against Solver A.
//!
//! Figures measured when these tests were written (32 x 32 space cells, 6 or 8 time cells): the translation's
//! support grows from the interpolated start, 264 cells off the oblique cylinder, to 8 off, and W2^2 from +8.2%
//! (the start held fixed) to +0.015%; the dilation from +9.5% to +0.88% of the sampled closed form (Solver A on
//! the box: +0.52%), with the cone cells missing from the support going from 124 to 20; the walled translation
//! lands 0.17% above Solver A on the box minus the wall.

use monge_transport::spacetime::bb::{solve_bb, BbOptions};
use monge_transport::spacetime::descent::{solve_fixed_support, DescentOptions, Problem};
use monge_transport::spacetime::evolving::{solve_evolving, EvolvingOptions, InitialSupport};
use monge_transport::spacetime::{Density, SpaceTimeGrid, SpacetimeError, Support};

mod spacetime_common;
use spacetime_common::{in_disk, rel, spread, walled_path};

fn off(a: &Support, b: &Support) -> usize {
    a.active.iter().zip(&b.active).filter(|(x, y)| x != y).count()
}

/// W2^2 of the fixed-support descent on `s`.
fn fixed_w2(r0: &Density, r1: &Density, nt: usize, s: &Support) -> f64 {
    solve_fixed_support(&Problem::new(r0, r1, nt, Some(s.clone())).unwrap(), &DescentOptions::default())
        .unwrap()
        .w2_squared
}

/// A disk of radius 0.2 moved by 0.25, one cell per time step on 32^2 x 8 (W2^2 = 0.0625), and its swept
/// cylinder: the grid, the two densities and the cylinder.
fn translation() -> (SpaceTimeGrid, Density, Density, Support) {
    let (n, nt, r) = (32, 8, 0.2);
    let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let r0 = Density::ball(&[n, n], &c(0), r).unwrap();
    let r1 = Density::ball(&[n, n], &c(nt), r).unwrap();
    let cylinder = Support::swept(&g, |j, x| in_disk(x, c(j), r));
    (g, r0, r1, cylinder)
}

#[test]
fn translation_grows_the_interpolated_support_to_the_oblique_cylinder() {
    let (g, r0, r1, cylinder) = translation();
    let nt = g.nt();
    let sol = solve_evolving(&r0, &r1, nt, &EvolvingOptions::default()).unwrap();
    let start = fixed_w2(&r0, &r1, nt, &sol.initial_support);
    let (off0, off1) = (off(&sol.initial_support, &cylinder), off(&sol.solution.support, &cylinder));
    eprintln!(
        "translation: {:?} start {} cells, {off0} off the cylinder ({} cells), W2^2 {start} held fixed; evolved \
         {} cells, {off1} off, W2^2 {} (exact 0.0625), {} updates, {:.2} s",
        sol.initial,
        sol.initial_support.count(),
        cylinder.count(),
        sol.solution.support.count(),
        sol.solution.w2_squared,
        sol.history.len(),
        sol.solution.seconds
    );
    assert_eq!(sol.initial, InitialSupport::InterpolatedDistance);
    // The interpolated start is a lens, narrower than the disks at mid-time: the squeezed transport costs 8% more.
    assert!(off0 > 200 && rel(start, 0.0625) > 0.05, "start {off0} off, W2^2 {start}");
    assert!(off1 < 40, "{off1} cells off the cylinder");
    assert!(rel(sol.solution.w2_squared, 0.0625) < 2e-3, "W2^2 {}", sol.solution.w2_squared);
    assert!(sol.history.iter().map(|h| h.added).sum::<usize>() > 200);
    history_is_consistent(&sol);
    assert!(sol.solution.continuity_residual < 1e-5);
    assert_eq!(sol.solution.endpoint_mismatch, 0.0);
    // Psi is a signed distance consistent with the support.
    assert!((0..g.n_cells()).all(|k| (sol.psi[k] < 0.0) == sol.solution.support.active[k]));
}

#[test]
fn dilation_grows_towards_the_truncated_cone() {
    let (n, nt) = (32, 6);
    let (ra, rb) = (0.15, 0.3);
    let r0 = Density::ball(&[n, n], &[0.5, 0.5], ra).unwrap();
    let r1 = Density::ball(&[n, n], &[0.5, 0.5], rb).unwrap();
    // (R1 - R0)^2 d / (d + 2) for the sampled disks (sqrt(E|x|^2) plays R sqrt(d / (d + 2))).
    let exact = (spread(&r1).sqrt() - spread(&r0).sqrt()).powi(2);
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let half = 0.5 / n as f64;
    let cone = Support::from_predicate(&g, |x| in_disk(&x[1..], [0.5, 0.5], ra + (rb - ra) * x[0] + half));
    let sol = solve_evolving(&r0, &r1, nt, &EvolvingOptions::default()).unwrap();
    let start = fixed_w2(&r0, &r1, nt, &sol.initial_support);
    let (off0, off1) = (off(&sol.initial_support, &cone), off(&sol.solution.support, &cone));
    eprintln!(
        "dilation: start {off0} off the cone ({} cells), W2^2 {start} held fixed; evolved {off1} off, W2^2 {} \
         (sampled exact {exact}), continuity {:e}, {:.2} s",
        cone.count(),
        sol.solution.w2_squared,
        sol.solution.continuity_residual,
        sol.solution.seconds
    );
    let missing = |s: &Support| (0..g.n_cells()).filter(|&k| cone.active[k] && !s.active[k]).count();
    let (miss0, miss1) = (missing(&sol.initial_support), missing(&sol.solution.support));
    eprintln!("dilation: cone cells missing {miss0} -> {miss1}; {:?}", sol.history);
    assert!(rel(start, exact) > 0.05);
    assert!(rel(sol.solution.w2_squared, exact) < 0.015, "W2^2 {} against {exact}", sol.solution.w2_squared);
    assert!(miss1 * 4 < miss0, "{miss0} -> {miss1} cone cells missing");
    assert!(sol.solution.continuity_residual < 1e-5);
}

#[test]
fn a_wall_is_never_entered_and_solver_a_agrees() {
    let (g, r0, r1, forbidden) = walled_path();
    let nt = g.nt();
    let opts = EvolvingOptions { forbidden: Some(forbidden.clone()), ..Default::default() };
    let b = solve_evolving(&r0, &r1, nt, &opts).unwrap();
    let allowed = Support { active: forbidden.iter().map(|&f| !f).collect() };
    let a = solve_bb(
        &Problem::new(&r0, &r1, nt, Some(allowed)).unwrap(),
        &BbOptions { iterations: 800, ..Default::default() },
    )
    .unwrap();
    // Solver A on the support B evolved to: B's field is (near) optimal on it.
    let on_b = solve_bb(
        &Problem::new(&r0, &r1, nt, Some(b.solution.support.clone())).unwrap(),
        &BbOptions { iterations: 800, ..Default::default() },
    )
    .unwrap();
    let entered = (0..g.n_cells()).filter(|&c| forbidden[c] && b.solution.support.active[c]).count();
    eprintln!(
        "wall: evolving W2^2 {} ({:.2} s), Solver A on the box minus the wall {} ({:.2} s), on B's support {}; free \
         0.25",
        b.solution.w2_squared, b.solution.seconds, a.w2_squared, a.seconds, on_b.w2_squared
    );
    assert_eq!(entered, 0);
    assert!(b.solution.w2_squared > 0.26, "the detour must cost more than the straight 0.25");
    assert!(rel(b.solution.w2_squared, a.w2_squared) < 5e-3, "B {} A {}", b.solution.w2_squared, a.w2_squared);
    assert!(rel(b.solution.w2_squared, on_b.w2_squared) < 5e-3);
    assert!(b.solution.continuity_residual < 1e-4);
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let from = Density::ball(&[40], &[0.3], 0.1).unwrap();
    let to = Density::ball(&[40], &[0.6], 0.15).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| solve_evolving(&from, &to, 10, &EvolvingOptions::default()).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.solution.w, two.solution.w);
    assert_eq!(one.solution.support, two.solution.support);
    assert_eq!(one.history, two.history);
}

#[test]
fn bad_options_are_typed_errors() {
    let from = Density::ball(&[16], &[0.3], 0.1).unwrap();
    let to = Density::ball(&[16], &[0.6], 0.1).unwrap();
    let bad_threshold = EvolvingOptions { threshold: 1.5, ..Default::default() };
    assert!(matches!(solve_evolving(&from, &to, 4, &bad_threshold), Err(SpacetimeError::BadParameter(_))));
    let short_mask = EvolvingOptions { forbidden: Some(vec![false; 3]), ..Default::default() };
    assert!(matches!(solve_evolving(&from, &to, 4, &short_mask), Err(SpacetimeError::SizeMismatch { .. })));
    // Forbidding a cell that carries the source density.
    let mut forbidden = vec![false; 4 * 16];
    forbidden[4] = true;
    let conflict = EvolvingOptions { forbidden: Some(forbidden), ..Default::default() };
    assert!(matches!(solve_evolving(&from, &to, 4, &conflict), Err(SpacetimeError::BadParameter(_))));
    let other = Density::ball(&[8], &[0.5], 0.2).unwrap();
    assert!(matches!(solve_evolving(&from, &other, 4, &Default::default()), Err(SpacetimeError::SizeMismatch { .. })));
}

#[test]
fn the_multilevel_start_refines_the_coarse_support() {
    let (g, r0, r1, cylinder) = translation();
    let nt = g.nt();
    let sol = solve_evolving(&r0, &r1, nt, &EvolvingOptions { multilevel: true, ..Default::default() }).unwrap();
    let missing = (0..g.n_cells()).filter(|&k| cylinder.active[k] && !sol.initial_support.active[k]).count();
    eprintln!(
        "multilevel: {} levels, start {} cells ({missing} cylinder cells missing), W2^2 {}",
        sol.levels,
        sol.initial_support.count(),
        sol.solution.w2_squared
    );
    assert_eq!(sol.levels, 2);
    assert_eq!(sol.initial, InitialSupport::InterpolatedDistance);
    // The refined coarse support already holds nearly all of the cylinder (it overshoots by up to a coarse cell).
    assert!(missing < 20, "{missing} cylinder cells missing from the refined start");
    assert!(rel(sol.solution.w2_squared, 0.0625) < 1e-3, "W2^2 {}", sol.solution.w2_squared);
    history_is_consistent(&sol);
}

/// Every update's record adds up: the cells it reports are the previous count plus what joined less what left (a
/// refused removal once showed as a change at every update, and the loop ran to its update limit proposing it
/// again).
fn history_is_consistent(sol: &monge_transport::spacetime::evolving::EvolvingSolution) {
    let mut cells = sol.initial_support.count();
    for (k, u) in sol.history.iter().enumerate() {
        assert_eq!(u.cells, cells + u.added - u.removed, "update {k}: {:?}", sol.history);
        cells = u.cells;
    }
    assert!(sol.history.len() < EvolvingOptions::default().max_updates, "{:?}", sol.history);
}

#[test]
fn a_ball_moves_in_three_space_dimensions() {
    // A ball moved by 4 of 16 cells in 3D, 4 time cells: W2^2 = 0.0625 (measured +0.4%; 12^3 cells gave +5%).
    let n = 16;
    let from = Density::ball(&[n, n, n], &[0.5, 0.5, 0.375], 0.2).unwrap();
    let to = Density::ball(&[n, n, n], &[0.5, 0.5, 0.625], 0.2).unwrap();
    let sol = solve_evolving(&from, &to, 4, &EvolvingOptions::default()).unwrap();
    eprintln!("3D: W2^2 {}, {} updates, {:.2} s", sol.solution.w2_squared, sol.history.len(), sol.solution.seconds);
    assert!(rel(sol.solution.w2_squared, 0.0625) < 0.02, "W2^2 {}", sol.solution.w2_squared);
    assert!(sol.solution.continuity_residual < 1e-6);
}

/// Required regions (Section 4.2, `EvolvingOptions::required`): cells the support must keep, whether or not
/// mass goes there. A 3 x 3 block at t = 1/2 on a translated disk's path (16^2 x 4), beside it, and cut off from
/// it in a far corner: the block stays in the support every time; on the path it carries mass, off the path it
/// stays empty, and the cost barely moves (the optimum is free to leave it empty). Before required cells were kept
/// out of the descents while empty, the block beside the path failed with `InfiniteAction` and the far one stalled
/// the descent at W2^2 0.123 (+39%).
#[test]
fn required_regions_stay_in_the_support() {
    let (n, nt) = (16usize, 4usize);
    let r0 = Density::ball(&[n, n], &[0.5, 0.35], 0.2).unwrap();
    let r1 = Density::ball(&[n, n], &[0.5, 0.65], 0.2).unwrap();
    let free = solve_evolving(&r0, &r1, nt, &EvolvingOptions::default()).unwrap().solution.w2_squared;
    for (name, rows, cols, carries, within) in [
        ("on the path", 7..10, 7..10, true, 1e-4),
        ("beside it", 7..10, 12..15, false, 0.03),
        ("far", 13..16, 13..16, false, 1e-9),
    ] {
        let required: Vec<bool> = (0..nt * n * n)
            .map(|c| c / (n * n) == 2 && rows.contains(&((c % (n * n)) / n)) && cols.contains(&(c % n)))
            .collect();
        let opts = EvolvingOptions { required: Some(required.clone()), ..Default::default() };
        let e = solve_evolving(&r0, &r1, nt, &opts).unwrap();
        let s = &e.solution;
        assert!(required.iter().zip(&s.support.active).all(|(r, a)| !r || *a), "{name}: a required cell left");
        let mass: f64 =
            (0..nt * n * n).filter(|&c| required[c]).map(|c| s.w.comps[0][c] + s.w.comps[0][c + n * n]).sum();
        eprintln!("{name}: W2^2 {} (free {free}), density there {mass:e}, {} updates", s.w2_squared, e.history.len());
        assert_eq!(mass > 0.0, carries, "{name}: density {mass}");
        assert!(s.continuity_residual < 1e-8, "{name}: continuity {}", s.continuity_residual);
        assert!(
            s.w2_squared >= free * (1.0 - 1e-4) && rel(s.w2_squared, free) <= within,
            "{name}: W2^2 {} vs {free}",
            s.w2_squared
        );
    }
}

/// Found by the `spacetime_evolving` fuzz target once it drew required masks (its corpus keeps the input): a 1D
/// bump moving right over 5 time cells, two cells required at t = 1/2 on its path. The interpolated start leaves
/// the t = 1/2 row empty, so the required cells are all it has there; the solver kept them empty and outside the
/// flow, which cut every path, and the field it returned broke the continuity equation (residual 5.16). The start
/// now lets the flow through required cells whenever leaving them out would cut it: the problem solves, through
/// them, at the free run's cost.
#[test]
fn required_cells_that_are_the_only_path_carry_the_flow() {
    let a: Vec<f64> = [0.0, 0.0, 200.0, 200.0, 0.0, 0.0, 0.0, 0.0].iter().map(|x| x / 255.0).collect();
    let b: Vec<f64> = [0.0, 0.0, 0.0, 0.0, 91.0, 200.0, 0.0, 0.0].iter().map(|x| x / 255.0).collect();
    let (a, b) = (Density::from_values(vec![8], a).unwrap(), Density::from_values(vec![8], b).unwrap());
    let mut required = vec![false; 5 * 8];
    required[2 * 8 + 3] = true;
    required[2 * 8 + 4] = true;
    let mut opts = EvolvingOptions { max_updates: 3, ..Default::default() };
    opts.stage.max_iter = 5;
    opts.polish.max_iter = 5;
    let free = solve_evolving(&a, &b, 5, &opts).unwrap();
    assert!(free.solution.continuity_residual < 1e-12);
    opts.required = Some(required);
    let s = solve_evolving(&a, &b, 5, &opts).unwrap().solution;
    eprintln!("required on the only path: W2^2 {} (free {})", s.w2_squared, free.solution.w2_squared);
    assert!(s.continuity_residual < 1e-12, "{}", s.continuity_residual);
    assert!(s.support.active[2 * 8 + 3] && s.support.active[2 * 8 + 4]);
    // Mass crosses the t = 1/2 row through the required cells (the time faces below and above them).
    for c in [2 * 8 + 3, 2 * 8 + 4] {
        assert!(s.w.comps[0][c] + s.w.comps[0][c + 8] > 0.1, "cell {c}");
    }
    assert!(rel(s.w2_squared, free.solution.w2_squared) < 0.05, "{} vs {}", s.w2_squared, free.solution.w2_squared);
}
