//! The masked-grid Poisson solvers (multigrid-preconditioned CG) against faer's sparse Cholesky.

use monge_transport::spacetime::grid::{SpaceTimeGrid, Support};
use monge_transport::spacetime::poisson::{dirichlet_rhs, Lateral, PoissonSolver};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A space-time support shaped like a translated disk with a hole (non-convex, several boundary types).
fn masked(nt: usize, n: usize) -> (SpaceTimeGrid, Support) {
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let active = (0..g.n_cells())
        .map(|c| {
            let x = g.centre(c);
            let (t, y, z) = (x[0], x[1], x[2]);
            let cx = 0.35 + 0.3 * t;
            let r2 = (y - 0.5).powi(2) + (z - cx).powi(2);
            r2 < 0.3 * 0.3 && !((t - 0.5).abs() < 0.15 && r2 < 0.08 * 0.08)
        })
        .collect();
    (g, Support { active })
}

fn residual(ps: &PoissonSolver, x: &[f64], b: &[f64]) -> f64 {
    let mut ax = vec![0.0; x.len()];
    ps.apply(x, &mut ax);
    let mut bb = b.to_vec();
    ps.project_range(&mut bb);
    let r: f64 = ax.iter().zip(&bb).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    r / bb.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[test]
fn multigrid_cg_matches_faer_neumann_and_dirichlet() {
    let (g, s) = masked(12, 20);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for lateral in [Lateral::Neumann, Lateral::Dirichlet] {
        let ps = PoissonSolver::new(&g, &s, lateral).unwrap();
        assert!(ps.n_levels() >= 2);
        assert_eq!(ps.is_singular(), lateral == Lateral::Neumann);
        let mut b: Vec<f64> = (0..g.n_cells()).map(|c| if s.active[c] { rng.gen_range(-1.0..1.0) } else { 0.0 }).collect();
        if lateral == Lateral::Dirichlet {
            let gdata: Vec<f64> = (0..g.n_cells()).map(|c| g.centre(c)[1]).collect();
            dirichlet_rhs(&g, &s, &gdata, &mut b);
        }
        let mut x = vec![0.0; g.n_cells()];
        let st = ps.solve(&b, &mut x, 1e-11, 300).unwrap();
        let direct = ps.direct_solve(&b).unwrap();
        let err = x.iter().zip(&direct).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let scale = direct.iter().map(|v| v.abs()).fold(0.0, f64::max);
        eprintln!("{lateral:?}: {} CG iterations, {} levels, max diff {err:e} (scale {scale:e})", st.iterations, ps.n_levels());
        assert!(err <= 1e-8 * scale, "{lateral:?}: MG-PCG differs from faer by {err}");
        assert!(residual(&ps, &x, &b) < 1e-10);
        // The preconditioner earns its keep: far fewer iterations than unknowns.
        assert!(st.iterations < 60, "{} iterations", st.iterations);
    }
}

#[test]
fn multigrid_cg_on_the_full_box_with_anisotropic_spacing() {
    // 8 time cells x 32 x 32: dt = 4 dx.
    let g = SpaceTimeGrid::new(8, &[32, 32]).unwrap();
    let s = Support::full(&g);
    let ps = PoissonSolver::new(&g, &s, Lateral::Neumann).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let b: Vec<f64> = (0..g.n_cells()).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut x = vec![0.0; g.n_cells()];
    let st = ps.solve(&b, &mut x, 1e-10, 300).unwrap();
    let direct = ps.direct_solve(&b).unwrap();
    let err = x.iter().zip(&direct).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let scale = direct.iter().map(|v| v.abs()).fold(0.0, f64::max);
    eprintln!("box: {} iterations, diff {err:e}", st.iterations);
    assert!(err <= 1e-7 * scale);
}

#[test]
fn poisson_solution_is_the_same_for_any_thread_count() {
    let (g, s) = masked(16, 48);
    let ps = PoissonSolver::new(&g, &s, Lateral::Neumann).unwrap();
    let b: Vec<f64> = (0..g.n_cells()).map(|c| if s.active[c] { (c as f64 * 0.37).sin() } else { 0.0 }).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut x = vec![0.0; g.n_cells()];
            ps.solve(&b, &mut x, 1e-10, 300).unwrap();
            x
        })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn empty_support_is_a_typed_error() {
    let g = SpaceTimeGrid::new(4, &[4, 4]).unwrap();
    let s = Support { active: vec![false; g.n_cells()] };
    assert!(matches!(
        PoissonSolver::new(&g, &s, Lateral::Neumann),
        Err(monge_transport::spacetime::SpacetimeError::EmptySupport)
    ));
}
