//! Issue 8 benchmark: space-time OT on grids.
//!
//! `cargo bench --bench spacetime [-- quick] [-- evolving | gaussian | multilevel | poisson]` prints, for each
//! case, the median wall time of its runs and the quality figures:
//!
//! 1. Gaussian to Gaussian on a 32^3 space-time grid (32 time cells x 32 x 32): Solver A (Douglas–Rachford, PPO)
//!    and Solver B (descent), relative L2 density error against the exact (McCann) interpolation sampled on the
//!    time faces, W2^2 against the closed form. Reference: the PPO Douglas–Rachford figure the issue quotes,
//!    about 528 s in Octave on this machine (Octave is not installable here: the figure is quoted, not measured).
//! 2. The paper's resolution, 64 time slices of 128 x 128: a disk translation on its oblique cylinder
//!    (Solver B, exact answer) and a Gaussian pair on the box (Solver B, 10 descent iterations; time per iteration).
//! 3. The evacuation example of Section 4.2.
//! 4. The evolving support on a disk translation from the interpolated start (32^2 x 8, and 64^2 x 16 unless
//!    `quick`), against the fixed-support descent on that start and on the exact cylinder; then with the multilevel
//!    start (`EvolvingOptions::multilevel`), the single-level run as its baseline.
//!
//! `-- masked [reference]` runs only the evacuation example at the paper's resolution with Solver A, single level and after
//! its multilevel start on the masked support ([`masked_section`]).
//!
//! `-- multilevel` runs only Solver A at the paper's resolution with and without its multilevel start
//! (`BbOptions::multilevel`), on the Gaussians and on a disk translation.
//!
//! `-- poisson` runs only the multigrid comparison: the K-cycle with semi-coarsening against the V-cycle (the
//! baseline, in the same process), on a disk's swept cylinder and on the box, plain and with density weights
//! (a Gaussian interpolation floored at 1e-9 of its peak, as Solver B's metric), to a relative residual of 1e-9;
//! then Solver B on the Gaussians (fixed support, 100 descent iterations) with either cycle.

use monge_transport::spacetime::bb::{solve_bb, BbOptions, MaskedSplitting};
use monge_transport::spacetime::descent::{reflected_problem, solve_fixed_support, DescentOptions, Problem, Solution};
use monge_transport::spacetime::evolving::{solve_evolving, EvolvingOptions};
use monge_transport::spacetime::poisson::{Cycle, Lateral, PoissonSolver};
use monge_transport::spacetime::{Density, FaceField, SpaceTimeGrid, Support};
use std::time::Instant;

const PPO_OCTAVE_SECONDS: f64 = 528.0;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// Relative L2 error of Solver A's cell-centred (proximal) density against the exact interpolation at the
/// cell-centre times.
fn gaussian_error_centred(sol: &Solution, n: usize, m0: [f64; 2], m1: [f64; 2], s0: [f64; 2], s1: [f64; 2]) -> f64 {
    let Some(rho) = &sol.centred_density else { return f64::NAN };
    let nt = sol.grid.nt();
    let ns = n * n;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..nt {
        let t = (k as f64 + 0.5) / nt as f64;
        let m = [(1.0 - t) * m0[0] + t * m1[0], (1.0 - t) * m0[1] + t * m1[1]];
        let s = [(1.0 - t) * s0[0] + t * s1[0], (1.0 - t) * s0[1] + t * s1[1]];
        let exact = Density::gaussian(&[n, n], &m, &s).unwrap();
        for (a, e) in rho[k * ns..(k + 1) * ns].iter().zip(&exact.values) {
            num += (a - e) * (a - e);
            den += e * e;
        }
    }
    (num / den).sqrt()
}

/// Relative L2 error of the time-face densities against the exact Gaussian interpolation.
fn gaussian_error(sol: &Solution, n: usize, m0: [f64; 2], m1: [f64; 2], s0: [f64; 2], s1: [f64; 2]) -> f64 {
    let lerp = |t: f64, x: [f64; 2], y: [f64; 2]| [(1.0 - t) * x[0] + t * y[0], (1.0 - t) * x[1] + t * y[1]];
    sol.density_error(|t| Density::gaussian(&[n, n], &lerp(t, m0, m1), &lerp(t, s0, s1)).unwrap()).unwrap()
}

/// Face weights of a Gaussian interpolation (the bench's pair), floored at 1e-9 of the peak: the contrast of
/// Solver B's density metric on the box.
fn gaussian_face_weights(grid: &SpaceTimeGrid) -> FaceField {
    let cell: Vec<f64> = (0..grid.n_cells())
        .map(|c| {
            let x: Vec<f64> = (0..3).map(|a| (grid.coord(c, a) as f64 + 0.5) * grid.spacing()[a]).collect();
            let t = x[0];
            let (m, s) = ([0.35 + 0.3 * t, 0.4 + 0.2 * t], [0.08 - 0.02 * t, 0.06 + 0.03 * t]);
            let e = ((x[1] - m[0]) / s[0]).powi(2) + ((x[2] - m[1]) / s[1]).powi(2);
            (-0.5 * e).exp().max(1e-9)
        })
        .collect();
    let mut w = FaceField::zeros(grid);
    for a in 0..3 {
        for f in 0..grid.n_faces(a) {
            w.comps[a][f] = match grid.face_cells(f, a) {
                (Some(b), Some(c), _) => 0.5 * (cell[b] + cell[c]),
                (Some(b), None, _) | (None, Some(b), _) => cell[b],
                (None, None, _) => 1.0,
            };
        }
    }
    w
}

/// Multigrid CG with either cycle on the same operators and right-hand side: iterations and median seconds.
fn poisson_section(runs: usize, quick: bool) {
    let sizes: &[(usize, usize)] = if quick { &[(16, 64)] } else { &[(16, 64), (64, 128)] };
    for &(nt, n) in sizes {
        let grid = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
        let cylinder = Support::swept(&grid, |j, x| {
            let cy = 0.375 + 0.25 * j as f64 / nt as f64;
            (x[0] - 0.5).powi(2) + (x[1] - cy).powi(2) < 0.04
        });
        let weights = gaussian_face_weights(&grid);
        let cases: [(&str, Support, Option<&FaceField>); 3] = [
            ("cylinder", cylinder.clone(), None),
            ("cylinder, density weights", cylinder, Some(&weights)),
            ("box, density weights", Support::full(&grid), Some(&weights)),
        ];
        for (name, support, w) in cases {
            // A deterministic rough right-hand side (every frequency present).
            let b: Vec<f64> = (0..grid.n_cells())
                .map(|c| if support.active[c] { ((c * 7919) % 1000) as f64 / 1000.0 - 0.5 } else { 0.0 })
                .collect();
            let mut line = format!("poisson {nt}x{n}^2 {name}:");
            let mut secs = Vec::new();
            for cycle in [Cycle::V, Cycle::K] {
                let t = Instant::now();
                let ps = PoissonSolver::with_cycle(&grid, &support, Lateral::Neumann, w, cycle).unwrap();
                let build = t.elapsed().as_secs_f64();
                let mut times = Vec::new();
                let mut outcome = String::new();
                for _ in 0..runs {
                    let mut x = vec![0.0; grid.n_cells()];
                    let t = Instant::now();
                    outcome = match ps.solve(&b, &mut x, 1e-9, 2000) {
                        Ok(st) => format!("{} its", st.iterations),
                        Err(e) => format!("failed ({e})"),
                    };
                    times.push(t.elapsed().as_secs_f64());
                }
                let med = median(times);
                secs.push(med);
                line += &format!(" {cycle:?}: {} levels, build {build:.3} s, {outcome}, {med:.3} s;", ps.n_levels());
            }
            println!("{line} V / K time ratio {:.1}", secs[0] / secs[1]);
        }
    }
    // Solver B on the Gaussians of section 1, 100 descent iterations, either cycle.
    let n = 32;
    let g0 = Density::gaussian(&[n, n], &[0.35, 0.4], &[0.08, 0.06]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.65, 0.6], &[0.06, 0.09]).unwrap();
    let p = Problem::new(&g0, &g1, 32, None).unwrap();
    let mut secs = Vec::new();
    for cycle in [Cycle::V, Cycle::K] {
        let opts = DescentOptions { max_iter: 100, tol: 0.0, cycle, ..Default::default() };
        let t = Instant::now();
        let b = solve_fixed_support(&p, &opts).unwrap();
        secs.push(t.elapsed().as_secs_f64());
        println!(
            "gaussian 32^3 solver B, 100 its, {cycle:?}-cycle: {:.2} s, W2^2 {:.5}, {} Poisson CG its",
            secs[secs.len() - 1],
            b.w2_squared,
            b.poisson_iterations
        );
    }
    println!("gaussian 32^3 solver B: V / K time ratio {:.1}", secs[0] / secs[1]);
}

/// Solver A at the paper's resolution (64 x 128^2; `quick`: 32 x 64^2) on the Gaussians of section 1 and on a
/// disk translation (exact W2^2 = 0.0625): 100 iterations after the multilevel start against 200 single-level
/// iterations (the baseline, in the same process; one run each).
fn multilevel_section(quick: bool) {
    let (n, nt) = if quick { (64, 32) } else { (128, 64) };
    let (m0, m1, s0, s1): ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) =
        ([0.35, 0.4], [0.65, 0.6], [0.08, 0.06], [0.06, 0.09]);
    let exact: f64 = (0..2).map(|a| (m1[a] - m0[a]).powi(2) + (s0[a] - s1[a]).powi(2)).sum();
    let gaussians = Problem::new(
        &Density::gaussian(&[n, n], &m0, &s0).unwrap(),
        &Density::gaussian(&[n, n], &m1, &s1).unwrap(),
        nt,
        None,
    )
    .unwrap();
    let disk = |y: f64| Density::ball(&[n, n], &[0.5, y], 0.2).unwrap();
    let translation = Problem::new(&disk(0.375), &disk(0.625), nt, None).unwrap();
    let run = |p: &Problem, iterations: usize, multilevel: bool| {
        let t = Instant::now();
        let a = solve_bb(p, &BbOptions { iterations, multilevel, ..Default::default() }).unwrap();
        (t.elapsed().as_secs_f64(), a)
    };
    let ((ts, single), (tm, multi)) = (run(&gaussians, 200, false), run(&gaussians, 100, true));
    println!(
        "solver A gaussians {nt}x{n}^2: 200 single-level its {ts:.2} s, density error {:.3}%, W2^2 {:+.3}%; 100 its after the multilevel start {tm:.2} s, density error {:.3}%, W2^2 {:+.3}% (exact {exact:.5}), continuity {:.1e}; time ratio single / multilevel {:.2}",
        100.0 * gaussian_error(&single, n, m0, m1, s0, s1),
        100.0 * (single.w2_squared - exact) / exact,
        100.0 * gaussian_error(&multi, n, m0, m1, s0, s1),
        100.0 * (multi.w2_squared - exact) / exact,
        multi.continuity_residual,
        ts / tm
    );
    let ((ts, single), (tm, multi)) = (run(&translation, 200, false), run(&translation, 100, true));
    println!(
        "solver A disk translation {nt}x{n}^2 (box): 200 single-level its {ts:.2} s, W2^2 {:+.3}%; 100 its after the multilevel start {tm:.2} s, W2^2 {:+.3}% of 0.0625, continuity {:.1e}; time ratio single / multilevel {:.2}",
        100.0 * (single.w2_squared - 0.0625) / 0.0625,
        100.0 * (multi.w2_squared - 0.0625) / 0.0625,
        multi.continuity_residual,
        ts / tm
    );
}

/// `-- masked`: the evacuation example of Section 4.2 (uniform density on a disk of radius `R = 0.4`, kept inside
/// the disk, a hole of radius `a = 0.1` forbidden in the time row just after `t = 1/2`, so the density on the face
/// `t = 1/2` vanishes there) at the paper's resolution, with Solver A single-level and after its multilevel start on
/// the masked support. Reported: time, the peak rise at `t = 1/2` in the paper's units, the mass within two cells
/// of the hole's circle, and `W2^2(rho0, rho(1/2))` (a quarter of the reported W2^2 of the round trip) against
/// the exact `a^4 / (6 R^2)` of the centred hole (the W2 projection onto the disk minus the hole). The default
/// splitting ([`MaskedSplitting::Coupling`]); with `reference`, also the masked-Poisson splitting.
fn masked_section(quick: bool) {
    let (n, nt) = if quick { (64, 32) } else { (128, 64) };
    let (big, a) = (0.4, 0.1);
    let rho = Density::ball(&[n, n], &[0.5, 0.5], big).unwrap();
    let inside = |x: &[f64], c: [f64; 2], r: f64| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) < r * r;
    let grid = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let u = rho.values.iter().cloned().fold(0.0, f64::max);
    for (name, hc) in [("centre", [0.5, 0.5]), ("near boundary", [0.5, 0.76])] {
        let support = Support::from_predicate(&grid, |x| {
            inside(&x[1..], [0.5, 0.5], big) && !((x[0] * nt as f64) as usize == nt / 2 && inside(&x[1..], hc, a))
        });
        let p = Problem::new(&rho, &rho, nt, Some(support)).unwrap();
        let mut runs = vec![(200, false, MaskedSplitting::Coupling), (100, true, MaskedSplitting::Coupling)];
        if std::env::args().any(|a| a == "reference") {
            runs.extend([(200, false, MaskedSplitting::Poisson), (100, true, MaskedSplitting::Poisson)]);
        }
        for (iterations, multilevel, masked) in runs {
            let t = Instant::now();
            let b = solve_bb(&p, &BbOptions { iterations, multilevel, masked, ..Default::default() }).unwrap();
            let secs = t.elapsed().as_secs_f64();
            let mid = b.density_at(0.5);
            let peak = mid.iter().cloned().fold(0.0, f64::max);
            let h = 1.0 / n as f64;
            let near: f64 = (0..n * n)
                .filter(|&i| {
                    let x = rho.centre(i);
                    let d = ((x[0] - hc[0]).powi(2) + (x[1] - hc[1]).powi(2)).sqrt();
                    d >= a && d < a + 2.0 * h
                })
                .map(|i| mid[i] * h * h)
                .sum();
            let exact = if name == "centre" {
                format!(" (exact {:.3e})", a.powi(4) / (6.0 * big * big))
            } else {
                String::new()
            };
            println!(
                "evacuation {name} {nt}x{n}^2, solver A ({masked:?} splitting) {}: {secs:.2} s, {} its, peak rise {:.2} (paper units), mass within 2 cells of the circle {:.4}, W2^2(rho0, rho(1/2)) {:.3e}{exact}, coupling {:.1e}, continuity {:.1e}",
                if multilevel { "after the multilevel start" } else { "single level" },
                b.iterations,
                3.0 * (peak - u) / u,
                near,
                b.w2_squared / 4.0,
                b.stationarity,
                b.continuity_residual
            );
        }
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let runs = if quick { 1 } else { 3 };
    println!("threads: {}", rayon::current_num_threads());
    if std::env::args().any(|a| a == "poisson") {
        poisson_section(runs, quick);
        return;
    }
    if std::env::args().any(|a| a == "masked") {
        masked_section(quick);
        return;
    }
    if std::env::args().any(|a| a == "multilevel") {
        multilevel_section(quick);
        return;
    }

    // 4. The evolving support (Solver B, joint descent) on a disk translation from the interpolated (lens-shaped)
    // start, against the fixed-support descent held on that start and on the exact swept cylinder.
    let gaussian_only = std::env::args().any(|a| a == "gaussian");
    let sizes: &[(usize, usize)] = if gaussian_only {
        &[]
    } else if quick {
        &[(32, 8)]
    } else {
        &[(32, 8), (64, 16)]
    };
    for &(n, nt) in sizes {
        let r = 0.2;
        let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
        let r0 = Density::ball(&[n, n], &c(0), r).unwrap();
        let r1 = Density::ball(&[n, n], &c(nt), r).unwrap();
        let grid = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
        let cyl = Support::swept(&grid, |j, x| (x[0] - c(j)[0]).powi(2) + (x[1] - c(j)[1]).powi(2) < r * r);
        let t = Instant::now();
        let e = solve_evolving(&r0, &r1, nt, &EvolvingOptions::default()).unwrap();
        let te = t.elapsed().as_secs_f64();
        let off = |s: &Support| s.active.iter().zip(&cyl.active).filter(|(a, b)| a != b).count();
        let t = Instant::now();
        let held = solve_fixed_support(
            &Problem::new(&r0, &r1, nt, Some(e.initial_support.clone())).unwrap(),
            &DescentOptions::default(),
        )
        .unwrap();
        let th = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let on_cyl =
            solve_fixed_support(&Problem::new(&r0, &r1, nt, Some(cyl.clone())).unwrap(), &DescentOptions::default())
                .unwrap();
        let tc = t.elapsed().as_secs_f64();
        println!(
            "evolving support, disk translation {nt}x{n}x{n}: {te:.2} s, {} updates, W2^2 {:+.3}% of 0.0625, support {} cells off the cylinder (start {}); fixed on the start {th:.2} s {:+.2}%; fixed on the exact cylinder {tc:.2} s {:+.4}% (time ratio evolving / fixed-on-cylinder {:.1})",
            e.history.len(),
            100.0 * (e.solution.w2_squared - 0.0625) / 0.0625,
            off(&e.solution.support),
            off(&e.initial_support),
            100.0 * (held.w2_squared - 0.0625) / 0.0625,
            100.0 * (on_cyl.w2_squared - 0.0625) / 0.0625,
            te / tc
        );
        let t = Instant::now();
        let m = solve_evolving(&r0, &r1, nt, &EvolvingOptions { multilevel: true, ..Default::default() }).unwrap();
        let tm = t.elapsed().as_secs_f64();
        println!(
            "evolving support, multilevel start ({} levels) {nt}x{n}x{n}: {tm:.2} s, W2^2 {:+.3}% of 0.0625, support {} cells ({} off the cylinder) against {} single-level; time ratio single-level / multilevel {:.1}",
            m.levels,
            100.0 * (m.solution.w2_squared - 0.0625) / 0.0625,
            m.solution.support.count(),
            off(&m.solution.support),
            e.solution.support.count(),
            te / tm
        );
    }

    if std::env::args().any(|a| a == "evolving") {
        return; // `-- evolving`: this section only
    }

    // 1. Gaussians on 32^3.
    let n = 32;
    let (m0, m1, s0, s1): ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) =
        ([0.35, 0.4], [0.65, 0.6], [0.08, 0.06], [0.06, 0.09]);
    let exact: f64 = (0..2).map(|a| (m1[a] - m0[a]).powi(2) + (s0[a] - s1[a]).powi(2)).sum();
    let g0 = Density::gaussian(&[n, n], &m0, &s0).unwrap();
    let g1 = Density::gaussian(&[n, n], &m1, &s1).unwrap();
    let p = Problem::new(&g0, &g1, 32, None).unwrap();
    // 500-600 iterations reach the 0.64% density error.
    for iters in [300usize, 500, 600, 1000] {
        let mut times = Vec::new();
        let mut last = None;
        let runs = if iters == 1000 { 1 } else { runs };
        for _ in 0..runs {
            let t = Instant::now();
            let a = solve_bb(&p, &BbOptions { iterations: iters, ..Default::default() }).unwrap();
            times.push(t.elapsed().as_secs_f64());
            last = Some(a);
        }
        let a = last.unwrap();
        let med = median(times);
        println!(
            "gaussian 32^3 solver A ({iters} DR its): median of {runs} {med:.2} s, density error {:.3}% (faces) {:.3}% (centred V), W2^2 {:.5} (exact {exact:.5}, {:+.2}%), continuity {:.1e}, ratio vs PPO Octave 528 s (quoted) {:.0}x",
            100.0 * gaussian_error(&a, n, m0, m1, s0, s1),
            100.0 * gaussian_error_centred(&a, n, m0, m1, s0, s1),
            a.w2_squared,
            100.0 * (a.w2_squared - exact) / exact,
            a.continuity_residual,
            PPO_OCTAVE_SECONDS / med
        );
    }
    // With the multilevel start (one coarse level, 16 x 16^2, at 600 iterations): 300 fine iterations.
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let a = solve_bb(&p, &BbOptions { iterations: 300, multilevel: true, ..Default::default() }).unwrap();
        times.push(t.elapsed().as_secs_f64());
        last = Some(a);
    }
    let (a, med) = (last.unwrap(), median(times));
    println!(
        "gaussian 32^3 solver A (300 DR its after the multilevel start): median of {runs} {med:.2} s, density error {:.3}% (faces), W2^2 {:.5} ({:+.2}%), ratio vs PPO Octave 528 s (quoted) {:.0}x",
        100.0 * gaussian_error(&a, n, m0, m1, s0, s1),
        a.w2_squared,
        100.0 * (a.w2_squared - exact) / exact,
        PPO_OCTAVE_SECONDS / med
    );
    if gaussian_only {
        return; // `-- gaussian`: Solver A on the Gaussians only
    }
    for iters in [100usize, 400] {
        let mut times = Vec::new();
        let mut last = None;
        let runs = if iters == 100 { runs } else { 1 };
        for _ in 0..runs {
            let t = Instant::now();
            let b =
                solve_fixed_support(&p, &DescentOptions { max_iter: iters, tol: 0.0, ..Default::default() }).unwrap();
            times.push(t.elapsed().as_secs_f64());
            last = Some(b);
        }
        let b = last.unwrap();
        let med = median(times);
        println!(
            "gaussian 32^3 solver B ({} descent its): median of {runs} {med:.2} s, density error {:.3}%, W2^2 {:.5} (exact {exact:.5}, {:+.2}%), stationarity {:.1e}, ratio vs PPO Octave 528 s (quoted) {:.0}x",
            b.iterations,
            100.0 * gaussian_error(&b, n, m0, m1, s0, s1),
            b.w2_squared,
            100.0 * (b.w2_squared - exact) / exact,
            b.stationarity,
            PPO_OCTAVE_SECONDS / med
        );
    }

    // 3 (first, it is small). The evacuation example of Section 4.2 / Figure 4: uniform density on a disk (radius
    // 0.4), a hole (radius 0.1) imposed at t = 1/2 at the centre, then near the boundary. Peak density rise at
    // t = 1/2 in the paper's units (uniform density 3.0; the paper reports 2.3 centred, 3.0 near the boundary, for
    // a hole whose size it does not give). The exact optimum puts the hole's mass on its circle (a singular measure,
    // `transport/tests/spacetime_constraints.rs`), so this figure grows under refinement and has no limit to compare with.
    let (n, nt) = (48, 17);
    let rho = Density::ball(&[n, n], &[0.5, 0.5], 0.4).unwrap();
    let inside = |x: &[f64], c: [f64; 2], r: f64| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) < r * r;
    let allowed: Vec<bool> = (0..n * n).map(|i| inside(&rho.centre(i), [0.5, 0.5], 0.4)).collect();
    let u = rho.values.iter().cloned().fold(0.0, f64::max);
    for (name, hc) in [("centre", [0.5, 0.5]), ("near boundary", [0.5, 0.76])] {
        let fin: Vec<bool> = (0..n * n).map(|i| allowed[i] && !inside(&rho.centre(i), hc, 0.1)).collect();
        let p = reflected_problem(&rho, nt, &allowed, &fin).unwrap();
        for its in [50usize, 200] {
            let t = Instant::now();
            let b = solve_fixed_support(&p, &DescentOptions { max_iter: its, tol: 0.0, ..Default::default() }).unwrap();
            let mid = b.density_at(0.5);
            let (k, peak) =
                mid.iter().enumerate().fold((0, 0.0), |(k, m), (i, &v)| if v > m { (i, v) } else { (k, m) });
            println!(
                "evacuation {name} ({n}^2 x {nt}, {its} its): {:.2} s, peak rise {:.2} at {:?} (paper units), W2^2(rho0, rho(1/2)) {:.3e}, stationarity {:.1e}",
                t.elapsed().as_secs_f64(),
                3.0 * (peak - u) / u,
                rho.centre(k),
                b.w2_squared / 4.0,
                b.stationarity
            );
        }
    }

    // 2. The paper's resolution: 64 x 128 x 128.
    let (n, nt, r) = (128, 64, 0.2);
    let c = |j: usize| [0.5, 0.3 + 0.25 * j as f64 / nt as f64]; // 32 cells in 64 steps
    let r0 = Density::ball(&[n, n], &c(0), r).unwrap();
    let r1 = Density::ball(&[n, n], &c(nt), r).unwrap();
    let grid = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let cyl = Support::swept(&grid, |j, x| (x[0] - c(j)[0]).powi(2) + (x[1] - c(j)[1]).powi(2) < r * r);
    let p = Problem::new(&r0, &r1, nt, Some(cyl)).unwrap();
    let t = Instant::now();
    let b = solve_fixed_support(&p, &DescentOptions { max_iter: 20, ..Default::default() }).unwrap();
    println!(
        "disk translation 64x128x128 on its cylinder, solver B: {:.2} s, {} its, W2^2 {:.6} (exact 0.0625), continuity {:.1e}",
        t.elapsed().as_secs_f64(),
        b.iterations,
        b.w2_squared,
        b.continuity_residual
    );
    let g0 = Density::gaussian(&[n, n], &[0.35, 0.4], &[0.08, 0.06]).unwrap();
    let g1 = Density::gaussian(&[n, n], &[0.65, 0.6], &[0.06, 0.09]).unwrap();
    let p = Problem::new(&g0, &g1, nt, None).unwrap();
    let its = if quick { 3 } else { 10 };
    let t = Instant::now();
    let b = solve_fixed_support(&p, &DescentOptions { max_iter: its, tol: 0.0, ..Default::default() }).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "gaussians 64x128x128 box, solver B: {s:.2} s for Laplace init + {} descent its ({:.2} s/it), W2^2 {:.5} (exact {exact:.5}), poisson CG its {}",
        b.iterations,
        s / b.iterations.max(1) as f64,
        b.w2_squared,
        b.poisson_iterations
    );
}
