//! Algorithm 1 on simplex soups (the restricted Laguerre cells of `monge_geometry::restricted`): the exact cases
//! of the issue (regular grid on the square, 1 and 2 points, a symmetric surface), the torus with 10k noisy
//! samples (at most 16 Newton iterations, the paper's figure), larger noise, far samples, and typed errors.

use monge_geometry::mesh::TriMesh;
use monge_geometry::restricted::{CellIntegrals, RestrictedError, SimplexSoup};
use monge_transport::applications::sampling::sample_surface;
use monge_transport::semi_discrete::{
    solve, solve_with_progress, CellOracle, LinearSolver, Solution, SolveError, SolveOptions, SoupSource,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The checks every solve must pass: masses match the targets to the tolerance, the cells partition the soup.
fn check_solution(sol: &Solution, tol: f64) {
    let last = sol.last();
    assert!(last.residual_l2 <= tol, "residual {}", last.residual_l2);
    let l2: f64 = sol.masses.iter().zip(&sol.target_masses).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    assert!(l2 <= tol);
    assert!(sol.partition_error < 1e-10, "partition error {}", sol.partition_error);
}

fn print_log(name: &str, sol: &Solution) {
    println!(
        "{name}: {} Newton iterations, {:.2} s, {} perturbed",
        sol.newton_iterations(),
        sol.seconds,
        sol.perturbed_sites
    );
    for l in &sol.log {
        println!(
            "  it {:2} l2 {:.3e} max {:.3e} step {:<9} min mass {:.3e} cells {:.3}s linear {:.3}s",
            l.iteration, l.residual_l2, l.residual_max, l.step, l.min_cell_mass, l.seconds_cells, l.seconds_linear
        );
    }
}

#[test]
fn unit_square_regular_grid_has_equal_weights_and_square_cells() {
    let soup = SimplexSoup::unit_square();
    let source = SoupSource::new(&soup);
    let k = 10;
    let h = 1.0 / k as f64;
    let sites: Vec<[f64; 3]> =
        (0..k * k).map(|i| [((i % k) as f64 + 0.5) * h, ((i / k) as f64 + 0.5) * h, 0.0]).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let init: Vec<f64> = (0..k * k).map(|_| rng.gen_range(-0.3 * h * h..0.3 * h * h)).collect();
    for solver in [LinearSolver::Cholesky, LinearSolver::Cg, LinearSolver::Amg] {
        let opts = SolveOptions {
            tol: 1e-12,
            initial_weights: Some(init.clone()),
            linear_solver: solver,
            ..Default::default()
        };
        let sol = solve(&source, &sites, None, &opts).unwrap();
        print_log(&format!("square grid {solver:?}"), &sol);
        check_solution(&sol, 1e-12);
        for (i, s) in sites.iter().enumerate() {
            assert!(sol.psi[i].abs() < 1e-10, "psi {i} = {}", sol.psi[i]);
            assert!((sol.centroids[i][0] - s[0]).abs() < 1e-9 && (sol.centroids[i][1] - s[1]).abs() < 1e-9);
            assert!((sol.masses[i] - h * h).abs() < 1e-12);
        }
        assert!((sol.transport_cost - h * h / 6.0).abs() < 1e-12);
    }
}

#[test]
fn one_and_two_points_on_the_square() {
    let soup = SimplexSoup::unit_square();
    let source = SoupSource::new(&soup);
    let sol = solve(&source, &[[0.3, 0.9, 0.0]], None, &SolveOptions::default()).unwrap();
    let expect = (0.5f64 - 0.3).powi(2) + (0.5f64 - 0.9).powi(2) + 1.0 / 6.0;
    assert!((sol.transport_cost - expect).abs() < 1e-12);
    assert!((sol.centroids[0][0] - 0.5).abs() < 1e-12 && (sol.centroids[0][1] - 0.5).abs() < 1e-12);
    let sites = [[0.25, 0.5, 0.0], [0.75, 0.5, 0.0]];
    let sol = solve(&source, &sites, Some(&[0.3, 0.7]), &SolveOptions { tol: 1e-13, ..Default::default() }).unwrap();
    check_solution(&sol, 1e-13);
    assert!((sol.psi[0] - sol.psi[1] - 0.2).abs() < 1e-10, "{:?}", sol.psi);
    let var = |lo: f64, hi: f64, c: f64| ((hi - c).powi(3) - (lo - c).powi(3)) / 3.0;
    let cost = var(0.0, 0.3, 0.25) + 0.3 / 12.0 + var(0.3, 1.0, 0.75) + 0.7 / 12.0;
    assert!((sol.transport_cost - cost).abs() < 1e-10);
    assert!((sol.centroids[0][0] - 0.15).abs() < 1e-10 && (sol.centroids[1][0] - 0.65).abs() < 1e-10);
}

#[test]
fn symmetric_targets_on_a_torus_get_symmetric_weights() {
    // The mesh is invariant under the rotation by 2 pi / 24 about z; so are the targets (24 x 6 points on the
    // smooth torus), hence the weights of each ring of targets must be equal.
    let mesh = TriMesh::torus(48, 24);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let source = SoupSource::new(&soup);
    let (nu, nv) = (24, 6);
    let mut sites = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let a = (i as f64 + 0.25) / nu as f64 * std::f64::consts::TAU;
            let b = (j as f64 + 0.4) / nv as f64 * std::f64::consts::TAU;
            sites.push([(2.0 + b.cos()) * a.cos(), (2.0 + b.cos()) * a.sin(), b.sin()]);
        }
    }
    let sol = solve(&source, &sites, None, &SolveOptions { tol: 1e-10, ..Default::default() }).unwrap();
    print_log("symmetric torus", &sol);
    check_solution(&sol, 1e-10);
    for j in 0..nv {
        for i in 1..nu {
            assert!(
                (sol.psi[i * nv + j] - sol.psi[j]).abs() < 1e-8,
                "ring {j}: {} vs {}",
                sol.psi[i * nv + j],
                sol.psi[j]
            );
        }
    }
    // The centroids inherit the symmetry: same distance to the z axis and same height within each ring.
    for j in 0..nv {
        let r0 = sol.centroids[j][0].hypot(sol.centroids[j][1]);
        for i in 1..nu {
            let c = sol.centroids[i * nv + j];
            assert!((c[0].hypot(c[1]) - r0).abs() < 1e-8 && (c[2] - sol.centroids[j][2]).abs() < 1e-8);
        }
    }
}

#[test]
fn torus_with_10k_noisy_samples_converges_in_at_most_16_iterations() {
    let mesh = TriMesh::torus(120, 48);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let source = SoupSource::new(&soup);
    let sites = sample_surface(&mesh, 10_000, 0.005, 1);
    let sol = solve_with_progress(&source, &sites, None, &SolveOptions::default(), &mut |_| {}).unwrap();
    print_log("torus 10k, noise 0.005", &sol);
    assert!(sol.newton_iterations() <= 16);
    check_solution(&sol, 1e-6);
}

#[test]
fn torus_with_large_noise_and_far_samples_converges() {
    let mesh = TriMesh::torus(40, 16);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let source = SoupSource::new(&soup);
    // Noise 0.1 (a tenth of the tube radius).
    let noisy = sample_surface(&mesh, 600, 0.1, 2);
    let sol = solve(&source, &noisy, None, &SolveOptions::default()).unwrap();
    print_log("torus 600, noise 0.1", &sol);
    check_solution(&sol, 1e-6);
    // Far samples: points of the torus pushed 3 units out from the tube's core circle, and a cloud above it.
    let mut far: Vec<[f64; 3]> = sample_surface(&mesh, 250, 0.0, 3)
        .into_iter()
        .map(|p| {
            let r = p[0].hypot(p[1]);
            let core = [2.0 * p[0] / r, 2.0 * p[1] / r, 0.0];
            let d = [p[0] - core[0], p[1] - core[1], p[2]];
            [core[0] + 4.0 * d[0], core[1] + 4.0 * d[1], 4.0 * d[2]]
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    far.extend((0..50).map(|_| [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0), rng.gen_range(5.0..8.0)]));
    let sol = solve(&source, &far, None, &SolveOptions::default()).unwrap();
    print_log("torus, 300 far samples", &sol);
    check_solution(&sol, 1e-6);
}

#[test]
fn disconnected_support_is_a_typed_error_naming_the_components() {
    // Two triangles sharing only a vertex: removing that point disconnects the support (Definition 5).
    let mesh = TriMesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.2], [0.0, -1.0, 0.2]],
        vec![[0, 1, 2], [0, 3, 4]],
    )
    .unwrap();
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let source = SoupSource::new(&soup);
    let err = solve(&source, &[[0.2, 0.2, 0.0], [-0.2, -0.2, 0.2]], None, &SolveOptions::default()).unwrap_err();
    match &err {
        SolveError::DisconnectedSupport { components } => {
            assert_eq!(components.len(), 2);
            assert_eq!(components.iter().map(|c| c.simplices).sum::<usize>(), 2);
        }
        e => panic!("expected DisconnectedSupport, got {e}"),
    }
    println!("{err}");
}

#[test]
fn soup_solve_does_not_depend_on_the_thread_count() {
    let mesh = TriMesh::torus(30, 12);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let sites = sample_surface(&mesh, 300, 0.02, 5);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let source = SoupSource::new(&soup);
            let sol = solve(&source, &sites, None, &SolveOptions::default()).unwrap();
            (sol.newton_iterations(), sol.psi, sol.masses)
        })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn unit_cube_octants_from_random_weights() {
    // Tetrahedral source: 8 sites at the centres of the octants of the unit cube; the solution has equal weights
    // and cubic cells of side 1/2, W2^2 = 3 (1/2)^2 / 12 = 1/16.
    let soup = SimplexSoup::unit_cube_grid(2);
    let source = SoupSource::new(&soup);
    let sites: Vec<[f64; 3]> = (0..8)
        .map(|i| [0.25 + 0.5 * (i & 1) as f64, 0.25 + 0.5 * ((i >> 1) & 1) as f64, 0.25 + 0.5 * (i >> 2) as f64])
        .collect();
    let init = vec![0.01, -0.02, 0.015, 0.0, -0.01, 0.02, 0.005, -0.015];
    let sol =
        solve(&source, &sites, None, &SolveOptions { tol: 1e-12, initial_weights: Some(init), ..Default::default() })
            .unwrap();
    print_log("cube octants", &sol);
    check_solution(&sol, 1e-12);
    for i in 0..8 {
        assert!(sol.psi[i].abs() < 1e-10);
        for k in 0..3 {
            assert!((sol.centroids[i][k] - sites[i][k]).abs() < 1e-10);
        }
    }
    assert!((sol.transport_cost - 1.0 / 16.0).abs() < 1e-12);
}

#[test]
fn the_default_solver_is_cg_for_volumes_and_cholesky_otherwise() {
    // LinearSolver::Auto: the Newton log reports CG iterations exactly when the solve went by CG.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let sites: Vec<[f64; 3]> = (0..200).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
    let cube = SimplexSoup::unit_cube_grid(1);
    let sol = solve(&SoupSource::new(&cube), &sites, None, &SolveOptions::default()).unwrap();
    check_solution(&sol, 1e-6);
    assert!(sol.newton_iterations() > 0 && sol.log[1..].iter().all(|l| l.cg_iterations.is_some()));
    let flat: Vec<[f64; 3]> = sites.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let square = SimplexSoup::unit_square();
    let sol = solve(&SoupSource::new(&square), &flat, None, &SolveOptions::default()).unwrap();
    check_solution(&sol, 1e-6);
    assert!(sol.newton_iterations() > 0 && sol.log[1..].iter().all(|l| l.cg_iterations.is_none()));
}

#[test]
fn inexact_newton_reaches_the_exact_newton_solution_with_fewer_cg_iterations() {
    // The default CG forcing (`cg_forcing` 0.01) against every system solved to `cg_tol` (forcing 0): the same
    // weights to the tolerance's order, no more Newton iterations, fewer CG iterations in all.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let sites: Vec<[f64; 3]> = (0..2000).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
    let cube = SimplexSoup::unit_cube_grid(1);
    let source = SoupSource::new(&cube);
    let run = |forcing: f64| {
        let options = SolveOptions { tol: 1e-9, cg_forcing: forcing, ..Default::default() };
        let sol = solve(&source, &sites, None, &options).unwrap();
        check_solution(&sol, 1e-9);
        let cg: usize = sol.log.iter().filter_map(|l| l.cg_iterations).sum();
        println!("forcing {forcing}: {} Newton iterations, {cg} CG iterations", sol.newton_iterations());
        (sol, cg)
    };
    let (exact, exact_cg) = run(0.0);
    let (inexact, inexact_cg) = run(0.01);
    assert!(inexact.newton_iterations() <= exact.newton_iterations());
    assert!(inexact_cg * 3 < exact_cg * 2, "CG iterations {inexact_cg} vs {exact_cg}");
    let worst = exact.psi.iter().zip(&inexact.psi).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let scale = exact.psi.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-6 * scale, "weights differ by {worst} (scale {scale})");
}

#[test]
fn the_solution_comes_back_in_the_callers_order() {
    // The solver hands the oracle its sites in Hilbert order; everything it returns must be in the caller's order:
    // the integrals at the returned weights, recomputed here with the caller's numbering, match it entry by entry
    // (masses, moments, costs, and the Hessian's pairs and coefficients).
    use monge_transport::semi_discrete::CellOracle;
    let soup = SimplexSoup::unit_square();
    let source = SoupSource::new(&soup);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let sites: Vec<[f64; 3]> = (0..400).map(|_| [rng.gen(), rng.gen(), 0.0]).collect();
    let masses: Vec<f64> = (0..400).map(|i| 1.0 + (i % 7) as f64).collect();
    let sol = solve(&source, &sites, Some(&masses), &SolveOptions { tol: 1e-12, ..Default::default() }).unwrap();
    check_solution(&sol, 1e-12);
    let total: f64 = masses.iter().sum();
    for i in 0..400 {
        assert!((sol.target_masses[i] - masses[i] / total).abs() < 1e-15);
        assert!((sol.masses[i] - masses[i] / total).abs() < 1e-12, "site {i}");
    }
    let again = source.integrate(&sites, &sol.psi).unwrap();
    assert_eq!(again.hessian.len(), sol.integrals.hessian.len());
    // The returned weights are shifted to zero mean after the solve, so the recomputed cells round differently:
    // compare on the scale of the largest coefficient.
    let largest = again.hessian.iter().fold(0.0f64, |m, e| m.max(e.coefficient));
    for (a, b) in again.hessian.iter().zip(&sol.integrals.hessian) {
        assert_eq!((a.i, a.j), (b.i, b.j));
        assert!((a.coefficient - b.coefficient).abs() <= 1e-9 * largest, "{a:?} against {b:?}");
    }
    for i in 0..400 {
        assert!((again.mass[i] - sol.integrals.mass[i]).abs() < 1e-15);
        assert!((again.cost[i] - sol.integrals.cost[i]).abs() < 1e-15);
        let centroid = again.centroid(i).unwrap();
        assert!((0..3).all(|a| (centroid[a] - sol.centroids[i][a]).abs() < 1e-12));
    }
}

/// A soup source that refuses trials with a hidden site (`shortcut`, counting them), or integrates every trial as
/// the trait's default `integrate_unless_empty` does; it counts the calls of `integrate` too (the solver's start,
/// and a Newton step's second solve).
struct Trials<'s> {
    source: SoupSource<'s>,
    shortcut: bool,
    refused: AtomicUsize,
    integrations: AtomicUsize,
}

impl<'s> Trials<'s> {
    fn new(soup: &'s SimplexSoup, shortcut: bool) -> Trials<'s> {
        Trials {
            source: SoupSource::new(soup),
            shortcut,
            refused: AtomicUsize::new(0),
            integrations: AtomicUsize::new(0),
        }
    }
}

impl CellOracle for Trials<'_> {
    type Error = RestrictedError;
    fn integrate(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, RestrictedError> {
        self.integrations.fetch_add(1, Ordering::Relaxed);
        self.source.integrate(sites, psi)
    }
    fn integrate_unless_empty(
        &self,
        sites: &[[f64; 3]],
        psi: &[f64],
    ) -> Result<Option<CellIntegrals>, RestrictedError> {
        if !self.shortcut {
            return self.integrate(sites, psi).map(Some);
        }
        let out = self.source.integrate_unless_empty(sites, psi)?;
        if out.is_none() {
            self.refused.fetch_add(1, Ordering::Relaxed);
        }
        Ok(out)
    }
    fn total_mass(&self) -> f64 {
        self.source.total_mass()
    }
    fn squared_distance_to_support(&self, p: [f64; 3]) -> f64 {
        self.source.squared_distance_to_support(p)
    }
    fn diameter(&self) -> f64 {
        self.source.diameter()
    }
    fn volumetric(&self) -> bool {
        self.source.volumetric()
    }
}

#[test]
fn trials_with_hidden_sites_are_refused_without_changing_the_solution() {
    // From psi0 = 0 (every point inside), the first full Newton step hides sites on the square and the cube alike.
    let cases = [("square", SimplexSoup::unit_square(), 2, 3000, 5), ("cube", SimplexSoup::unit_cube(), 3, 2000, 6)];
    for (name, soup, dim, n, seed) in cases {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sites: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                let mut p = [0.0; 3];
                p[..dim].iter_mut().for_each(|x| *x = rng.gen::<f64>());
                p
            })
            .collect();
        let options = SolveOptions { tol: 1e-9, ..Default::default() };
        let trials = |shortcut| Trials::new(&soup, shortcut);
        let counted = trials(true);
        let fast = solve(&counted, &sites, None, &options).unwrap();
        let plain = solve(&trials(false), &sites, None, &options).unwrap();
        let refused = counted.refused.load(Ordering::Relaxed);
        println!("{name}: {refused} trials refused for a hidden site");
        assert!(refused > 0, "{name}: the case should hide a site in some trial");
        // The same decisions, so the same steps; the cells are the same, summed in another order at most.
        let steps = |s: &Solution| s.log.iter().map(|l| l.step).collect::<Vec<_>>();
        assert_eq!(steps(&fast), steps(&plain), "{name}");
        for (a, b) in fast.psi.iter().zip(&plain.psi) {
            assert!((a - b).abs() < 1e-12, "{name}: {a} vs {b}");
        }
        check_solution(&fast, 1e-9);
    }
}

/// A direction that no damping accepts is solved again to `cg_tol` from the Laplacian at `psi`, which the step freed
/// for its line search and now integrates again. Very inexact first solves (`cg_forcing` 0.9) are refused by every
/// damping (to first order a step `t` lowers the residual by at most `0.1 t`, the rule asks `0.5 t`) while the
/// forcing term is the cap, which targets of masses 1 to 10 make it at the start; the solve ends at the weights of
/// the default one.
#[test]
fn a_refused_inexact_direction_is_solved_again_from_the_cells_at_psi() {
    let soup = SimplexSoup::unit_cube();
    let mut rng = ChaCha8Rng::seed_from_u64(38);
    let sites: Vec<[f64; 3]> = (0..1500).map(|_| [rng.gen(), rng.gen(), rng.gen()]).collect();
    let masses: Vec<f64> = sites.iter().map(|y| (8.0 * y[0]).exp()).collect();
    let tight = SolveOptions { tol: 1e-10, ..Default::default() };
    let reference = solve(&SoupSource::new(&soup), &sites, Some(&masses), &tight).unwrap();
    let options = SolveOptions { linear_solver: LinearSolver::Cg, cg_forcing: 0.9, continuation: false, ..tight };
    let counted = Trials::new(&soup, true);
    let sol = solve(&counted, &sites, Some(&masses), &options).unwrap();
    print_log("second solves", &sol);
    let integrations = counted.integrations.load(Ordering::Relaxed);
    assert!(integrations > 1, "{integrations}: no second solve taken");
    check_solution(&sol, 1e-10);
    for (a, b) in sol.psi.iter().zip(&reference.psi) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}
