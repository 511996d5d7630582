//! Space-time OT against closed forms: translation, dilation, Gaussians; Solver A against Solver B; bad input.
//!
//! Solver B (the paper's descent) runs on compact supports (the swept supports of the exact solutions);
//! Solver A (Benamou–Brenier, proximal splitting) on the box, where densities vanish on part of the domain.

use monge_transport::spacetime::bb::{solve_bb, BbOptions, MaskedSplitting};
use monge_transport::spacetime::descent::{solve_fixed_support, DescentOptions, Direction, Metric, Problem, Solution};
use monge_transport::spacetime::{Density, SpaceTimeGrid, SpacetimeError, Support};

mod spacetime_common;
use spacetime_common::{in_disk, rel, spread};

#[test]
fn translation_of_a_disk_by_whole_cells_on_the_oblique_cylinder() {
    let (n, nt, r) = (32, 8, 0.2);
    // One cell per time step: 8 cells = 0.25 in total.
    let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    {
        let smooth = false;
        let make = |j: usize| Density::ball(&[n, n], &c(j), r);
        let (r0, r1) = (make(0).unwrap(), make(nt).unwrap());
        let cyl = Support::swept(&g, |j, x| in_disk(x, c(j), r));
        let p = Problem::new(&r0, &r1, nt, Some(cyl)).unwrap();
        let b = solve_fixed_support(&p, &DescentOptions::default()).unwrap();
        eprintln!(
            "translation (smooth {smooth}): W2^2 {} its {} continuity {:e}",
            b.w2_squared, b.iterations, b.continuity_residual
        );
        assert!(rel(b.w2_squared, 0.0625) < 1e-6, "W2^2 {}", b.w2_squared);
        assert!(b.continuity_residual < 1e-6);
        assert_eq!(b.endpoint_mismatch, 0.0);
        // rho at every time face is rho0 shifted by j cells.
        for j in 0..=nt {
            let rho = b.density_at(j as f64 / nt as f64);
            let exact = make(j).unwrap();
            let err = rho.iter().zip(&exact.values).map(|(a, e)| (a - e).abs()).fold(0.0, f64::max);
            assert!(err < 1e-6 * exact.values.iter().cloned().fold(0.0, f64::max), "face {j}: {err}");
        }
        // Kinetic energy of every slice is W2^2.
        for ke in b.slice_kinetic_energy() {
            assert!(rel(ke, 0.0625) < 1e-6);
        }
    }
}

#[test]
fn translation_of_a_smooth_bump_on_the_box() {
    let (n, nt) = (24, 6);
    let r0 = Density::bump(&[n, n], &[0.5, 0.375], 0.2).unwrap();
    let r1 = Density::bump(&[n, n], &[0.5, 0.625], 0.2).unwrap(); // 6 cells
    let p = Problem::new(&r0, &r1, nt, None).unwrap();
    let a = solve_bb(&p, &BbOptions { iterations: 300, ..Default::default() }).unwrap();
    eprintln!("bump translation (A): W2^2 {} coupling {:e}", a.w2_squared, a.stationarity);
    assert!(rel(a.w2_squared, 0.0625) < 0.05);
    // rho(1/2) is the bump shifted by 3 cells, up to the numerical diffusion of the staggered scheme.
    let mid = a.density_at(0.5);
    let exact = Density::bump(&[n, n], &[0.5, 0.5], 0.2).unwrap();
    let l1 = mid.iter().zip(&exact.values).map(|(x, e)| (x - e).abs()).sum::<f64>() / exact.values.iter().sum::<f64>();
    // 300 Douglas-Rachford iterations leave the shape of rho(1/2) diffused (relative L1 error 0.37 measured), but
    // its mass and centroid are those of the shifted bump.
    let mass: f64 = mid.iter().sum::<f64>() / (n * n) as f64;
    let cx: f64 = mid.iter().enumerate().map(|(i, v)| v * exact.centre(i)[1]).sum::<f64>() / (n * n) as f64;
    eprintln!("bump translation (A): relative L1 error of rho(1/2) {l1}, mass {mass}, centroid {cx}");
    assert!((mass - 1.0).abs() < 1e-6);
    assert!((cx - 0.5).abs() < 0.01);
}

#[test]
fn dilation_of_a_uniform_disk() {
    let (n, nt) = (32, 6);
    let (ra, rb) = (0.15, 0.3);
    let r0 = Density::ball(&[n, n], &[0.5, 0.5], ra).unwrap();
    let r1 = Density::ball(&[n, n], &[0.5, 0.5], rb).unwrap();
    // (R1 - R0)^2 d / (d + 2): with the sampled disks, sqrt(E|x|^2) plays R sqrt(d / (d + 2)).
    let exact = (spread(&r1).sqrt() - spread(&r0).sqrt()).powi(2);
    let nominal = (rb - ra).powi(2) * 2.0 / 4.0;
    let p = Problem::new(&r0, &r1, nt, None).unwrap();
    let a = solve_bb(&p, &BbOptions { iterations: 300, ..Default::default() }).unwrap();
    eprintln!(
        "dilation (A): W2^2 {} sampled exact {exact} nominal {nominal}, coupling {:e}",
        a.w2_squared, a.stationarity
    );
    // The 4.8-cell-radius sampled disk is 8% off the continuous formula; the solver is compared with the sampled one.
    assert!(rel(exact, nominal) < 0.1);
    assert!(rel(a.w2_squared, exact) < 0.05);
    assert!(a.continuity_residual < 1e-5);
}

#[test]
fn gaussian_to_gaussian_on_the_box_and_constant_slice_energy() {
    let n = 24;
    let (m0, m1) = ([0.4, 0.4], [0.6, 0.55]);
    let (s0, s1) = ([0.07, 0.09], [0.09, 0.06]);
    let g0 = Density::gaussian(&[n, n], &m0, &s0).unwrap();
    let g1 = Density::gaussian(&[n, n], &m1, &s1).unwrap();
    // Commuting covariances: |m1 - m0|^2 + tr(S0 + S1 - 2 (S0^1/2 S1 S0^1/2)^1/2) = |dm|^2 + sum (s0 - s1)^2.
    let exact: f64 = (0..2).map(|a| (m1[a] - m0[a]).powi(2) + (s0[a] - s1[a]).powi(2)).sum();
    let p = Problem::new(&g0, &g1, 8, None).unwrap();
    // gamma = 1 rather than the default (the peak density, ~25 here): at 500 iterations the default is closer in
    // density and W2^2 (-0.5%) but its face field U still carries a 2e-3 coupling residual, which unbalances the
    // slice energies of U by up to 16%; gamma = 1 gives +1.3% and slices within 4%.
    let a = solve_bb(&p, &BbOptions { iterations: 500, gamma: Some(1.0), ..Default::default() }).unwrap();
    let ke = a.slice_kinetic_energy();
    let (lo, hi) = ke.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
    eprintln!(
        "gaussians (A): W2^2 {} exact {exact}, slices in [{lo}, {hi}], coupling {:e}",
        a.w2_squared, a.stationarity
    );
    assert!(rel(a.w2_squared, exact) < 0.03);
    assert!(rel(lo, exact) < 0.06 && rel(hi, exact) < 0.06);
    assert!(a.continuity_residual < 1e-5);
    assert_eq!(a.endpoint_mismatch, 0.0);
}

/// Solver A's parallel passes (the per-cell proximal map, the line sweeps, the transform Poisson solve) give the
/// same bits for any thread count: 16 x 32 x 32 cells is above their parallel threshold.
#[test]
fn solver_a_does_not_depend_on_the_thread_count() {
    let n = 32;
    let g0 = Density::gaussian(&[n, n], &[0.4, 0.4], &[0.07, 0.09]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.6, 0.55], &[0.09, 0.06]).unwrap();
    let p = Problem::new(&g0, &g1, 16, None).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| solve_bb(&p, &BbOptions { iterations: 40, ..Default::default() }).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.w2_squared.to_bits(), b.w2_squared.to_bits());
    assert_eq!(a.w.comps, b.w.comps);
    assert!(a.continuity_residual < 1e-9, "{}", a.continuity_residual);
}

/// Solver A's multilevel start (16 x 32^2 from 8 x 16^2, which runs twice the iterations): after 100 fine
/// iterations the Gaussians' density error on the time faces is 1.7% against the single level's 6.1%, and W2^2
/// is 0.9% below the closed form (single level: 3.2% below). The start gives the same bits for any thread count.
#[test]
fn solver_a_multilevel_start_on_gaussians() {
    let (n, nt) = (32, 16);
    let (m0, m1, s0, s1): ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) =
        ([0.35, 0.4], [0.65, 0.6], [0.08, 0.06], [0.06, 0.09]);
    let exact: f64 = (0..2).map(|a| (m1[a] - m0[a]).powi(2) + (s0[a] - s1[a]).powi(2)).sum();
    let lerp = |t: f64, x: [f64; 2], y: [f64; 2]| [(1.0 - t) * x[0] + t * y[0], (1.0 - t) * x[1] + t * y[1]];
    let at = |t: f64| Density::gaussian(&[n, n], &lerp(t, m0, m1), &lerp(t, s0, s1)).unwrap();
    let p = Problem::new(&at(0.0), &at(1.0), nt, None).unwrap();
    let run = |p: &Problem, multilevel: bool, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| solve_bb(p, &BbOptions { iterations: 100, multilevel, ..Default::default() }).unwrap())
    };
    let (single, multi) = (run(&p, false, 2), run(&p, true, 1));
    let (es, em) = (single.density_error(at).unwrap(), multi.density_error(at).unwrap());
    eprintln!(
        "gaussians {nt}x{n}^2, 100 its: single level {es:.4} W2^2 {}, multilevel {em:.4} W2^2 {} (exact {exact})",
        single.w2_squared, multi.w2_squared
    );
    assert!(es > 0.05 && em < 0.02, "density errors {es} {em}");
    assert!(rel(single.w2_squared, exact) > 0.025 && rel(multi.w2_squared, exact) < 0.01);
    assert!(multi.continuity_residual < 1e-9 && multi.endpoint_mismatch == 0.0);
    let again = run(&p, true, 3);
    assert_eq!(again.w2_squared.to_bits(), multi.w2_squared.to_bits());
    assert_eq!(again.w.comps, multi.w.comps);
}

/// Solver A on masked supports (issue 36): a bump moved and dilated inside a disk cylinder, with a wall one cell
/// thick across the path in the middle time row, open at one cell (the density must vanish there at that time).
///
/// The oracle is the reference splitting ([`MaskedSplitting::Poisson`], a masked Poisson solve per iteration)
/// run for 1200 iterations. The default splitting (the mask in the coupling, box transform solves) reaches the
/// same action within 1e-4 in as many iterations, and its densities within 1%. Its multilevel start (the coarse
/// support has no wall: a coarse cell is in when any child is, so the fine iteration must impose it) is within
/// 0.1% of the reference action after 150 fine iterations (0.09%; the single level: 0.40% off) and closer to its
/// densities. Both splittings meet the constraint exactly (no flux through a face beside the wall or the disk's
/// rim, the end densities kept), and give the same bits on 1 and 3 threads.
#[test]
fn solver_a_on_a_masked_support() {
    let (n, nt) = (32, 16);
    let r0 = Density::bump(&[n, n], &[0.4, 0.42], 0.22).unwrap();
    let r1 = Density::bump(&[n, n], &[0.58, 0.56], 0.26).unwrap();
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let mut support = Support::from_predicate(&g, |x| in_disk(&x[1..], [0.5, 0.5], 0.45));
    // The wall: space row n / 2 of time row nt / 2, but for one cell; (t row, x row, y) -> cell.
    let cell = |k: usize, i: usize, j: usize| (k * n + i) * n + j;
    for j in 0..n {
        if j != n / 2 + 3 {
            support.active[cell(nt / 2, n / 2, j)] = false;
        }
    }
    let p = Problem::new(&r0, &r1, nt, Some(support.clone())).unwrap();
    let run = |masked: MaskedSplitting, multilevel: bool, threads: usize, iterations: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| solve_bb(&p, &BbOptions { iterations, multilevel, masked, ..Default::default() }).unwrap())
    };
    use MaskedSplitting::{Coupling, Poisson};
    let reference = run(Poisson, false, 2, 1200);
    let long = run(Coupling, false, 2, 1200);
    let (single, multi) = (run(Coupling, false, 2, 150), run(Coupling, true, 1, 150));
    let off = |x: &Solution| {
        let (r, y) = (&reference.w.comps[0], &x.w.comps[0]);
        (r.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / r.iter().map(|a| a * a).sum::<f64>()).sqrt()
    };
    eprintln!(
        "masked bump {nt}x{n}^2: reference (Poisson splitting) 1200 its {} (coupling {:.1e}); coupling splitting \
         1200 its {} ({:.4} off); 150 its: single {} ({:.4} off), multilevel {} ({:.4} off)",
        reference.action,
        reference.stationarity,
        long.action,
        off(&long),
        single.action,
        off(&single),
        multi.action,
        off(&multi)
    );
    assert!(rel(long.action, reference.action) < 1e-4 && off(&long) < 0.01);
    assert!(rel(multi.action, reference.action) < 1e-3, "multilevel {} against {}", multi.action, reference.action);
    assert!(rel(single.action, reference.action) > 2e-3, "the single level is no longer slow: a weaker test");
    assert!(off(&multi) < off(&single));
    for x in [&reference, &long, &multi] {
        // The continuity equation to the masked Poisson solves' tolerance.
        assert!(x.continuity_residual < 1e-5 && x.endpoint_mismatch == 0.0, "{:e}", x.continuity_residual);
        // No flux through the wall's faces: every face with an inactive cell beside it carries nothing.
        for a in 1..3 {
            for (f, &y) in x.w.comps[a].iter().enumerate() {
                if !support.is_interior(&g, f, a) {
                    assert_eq!(y, 0.0, "space axis {a} face {f}");
                }
            }
        }
    }
    let again = run(Coupling, true, 3, 150);
    assert_eq!(again.w2_squared.to_bits(), multi.w2_squared.to_bits());
    assert_eq!(again.w.comps, multi.w.comps);
    let again = run(Poisson, false, 3, 150);
    assert_eq!(again.w.comps, run(Poisson, false, 1, 150).w.comps);
}

/// A Gaussian-like bump moved and dilated inside a fixed convex support (a disk cylinder), 6 x 24^2.
fn bump_in_a_disk_cylinder() -> Problem {
    let (n, nt) = (24, 6);
    let r0 = Density::bump(&[n, n], &[0.42, 0.45], 0.25).unwrap();
    let r1 = Density::bump(&[n, n], &[0.55, 0.55], 0.3).unwrap();
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let cyl = Support::from_predicate(&g, |x| in_disk(&x[1..], [0.5, 0.5], 0.42));
    Problem::new(&r0, &r1, nt, Some(cyl)).unwrap()
}

#[test]
fn solvers_a_and_b_agree_on_a_convex_fixed_support() {
    let p = bump_in_a_disk_cylinder();
    let b = solve_fixed_support(&p, &DescentOptions { tol: 1e-5, max_iter: 250, ..Default::default() }).unwrap();
    let a = solve_bb(&p, &BbOptions { iterations: 400, ..Default::default() }).unwrap();
    eprintln!(
        "A: action {} coupling {:e} continuity {:e}; B: action {} stationarity {:e} continuity {:e} ({} its)",
        a.action, a.stationarity, a.continuity_residual, b.action, b.stationarity, b.continuity_residual, b.iterations
    );
    assert!(rel(a.action, b.action) < 5e-3);
    assert!(a.continuity_residual < 1e-5 && b.continuity_residual < 1e-6);
    let da: f64 = a.w.comps[0].iter().zip(&b.w.comps[0]).map(|(x, y)| (x - y).abs()).sum::<f64>()
        / b.w.comps[0].iter().map(|x| x.abs()).sum::<f64>();
    eprintln!("A vs B relative L1 density difference {da}");
    assert!(da < 0.1);
}

/// Solver B on Gaussians on the box, where the densities fall to 1e-30 of the peak in the corners: with the
/// density metric's floor at 1e-15 (the default) 400 iterations come within 1.0% of Solver A's W2^2 on the same
/// grid, 0.1333 against 0.1319 (the closed form, 0.1313, is that of the continuous problem). With the floor at
/// 1e-9, as before, cells far below it set the step bound and the descent stalls at 0.1579 (+20%).
#[test]
fn solver_b_reaches_solver_a_on_gaussians_on_the_box() {
    let n = 16;
    let g0 = Density::gaussian(&[n, n], &[0.35, 0.4], &[0.08, 0.06]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.65, 0.6], &[0.06, 0.09]).unwrap();
    let p = Problem::new(&g0, &g1, n, None).unwrap();
    let a = solve_bb(&p, &BbOptions { iterations: 2000, ..Default::default() }).unwrap();
    let run = |density_floor: f64| {
        let opts = DescentOptions { max_iter: 400, tol: 0.0, density_floor, ..Default::default() };
        solve_fixed_support(&p, &opts).unwrap()
    };
    let (b, old) = (run(DescentOptions::default().density_floor), run(1e-9));
    eprintln!(
        "gaussians 16^3: A {} (coupling {:.1e}), B {} (stationarity {:.1e}), B with the 1e-9 floor {}",
        a.w2_squared, a.stationarity, b.w2_squared, b.stationarity, old.w2_squared
    );
    assert!(b.w2_squared > a.w2_squared * (1.0 - 2e-3) && rel(b.w2_squared, a.w2_squared) < 0.015);
    assert!(rel(old.w2_squared, a.w2_squared) > 0.1);
    assert!(b.continuity_residual < 1e-6 && b.endpoint_mismatch == 0.0);
}

#[test]
fn the_papers_steepest_descent_decreases_the_action() {
    let p = bump_in_a_disk_cylinder();
    let opts = DescentOptions {
        direction: Direction::Steepest,
        metric: Metric::Euclidean,
        max_iter: 60,
        ..Default::default()
    };
    let b = solve_fixed_support(&p, &opts).unwrap();
    assert!(b.log.len() > 5);
    for w in b.log.windows(2) {
        assert!(w[1].action <= w[0].action * (1.0 + 1e-12), "action rose: {:?}", w);
    }
    assert!(b.action < b.log[0].action);
}

#[test]
fn bad_input_is_a_typed_error() {
    let a = Density::gaussian(&[8, 8], &[0.5, 0.5], &[0.1, 0.1]).unwrap();
    let b = Density::gaussian(&[8, 9], &[0.5, 0.5], &[0.1, 0.1]).unwrap();
    assert!(matches!(Problem::new(&a, &b, 4, None), Err(SpacetimeError::SizeMismatch { .. })));
    let zero = Density::from_values(vec![8, 8], vec![0.0; 64]).unwrap();
    assert!(matches!(Problem::new(&a, &zero, 4, None), Err(SpacetimeError::ZeroMass { .. })));
    let mut neg = a.clone();
    neg.values[5] = -1.0;
    assert!(matches!(Problem::new(&neg, &a, 4, None), Err(SpacetimeError::Negative { index: 5, .. })));
    let mut nan = a.clone();
    nan.values[3] = f64::NAN;
    assert!(matches!(Problem::new(&nan, &a, 4, None), Err(SpacetimeError::NonFinite { index: 3, .. })));
    let empty = Support { active: vec![false; 4 * 64] };
    assert!(matches!(Problem::new(&a, &a, 4, Some(empty)), Err(SpacetimeError::EmptySupport)));
    let g = SpaceTimeGrid::new(4, &[8, 8]).unwrap();
    let disk = Support::from_predicate(&g, |x| in_disk(&x[1..], [0.5, 0.5], 0.3));
    assert!(matches!(Problem::new(&a, &a, 4, Some(disk)), Err(SpacetimeError::MassOutsideSupport { .. })));
    // Two support components (left and right halves) with different masses.
    let halves = Support::from_predicate(&g, |x| (x[2] - 0.5).abs() > 0.07);
    let l = Density::ball(&[8, 8], &[0.5, 0.2], 0.15).unwrap();
    let r = Density::ball(&[8, 8], &[0.5, 0.8], 0.15).unwrap();
    assert!(matches!(Problem::new(&l, &r, 4, Some(halves)), Err(SpacetimeError::Unbalanced { .. })));
    assert!(matches!(Density::from_values(vec![3, 3], vec![1.0; 8]), Err(SpacetimeError::SizeMismatch { .. })));
    assert!(matches!(SpaceTimeGrid::new(0, &[4]), Err(SpacetimeError::BadGrid(_))));
}
