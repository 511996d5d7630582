//! Algorithm 1 on simplex soups (restricted Laguerre cells): exact cases, symmetry, the torus with noisy samples.

use monge_geometry::mesh::TriMesh;
use monge_geometry::restricted::SimplexSoup;
use monge_transport::applications::sampling::sample_surface;
use monge_transport::semi_discrete::{solve_with_progress, SolveOptions, SoupSource};

#[test]
fn torus_with_10k_noisy_samples_converges_in_at_most_16_iterations() {
    let mesh = TriMesh::torus(120, 48);
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let source = SoupSource::new(&soup);
    let sites = sample_surface(&mesh, 10_000, 0.005, 1);
    let t = std::time::Instant::now();
    let sol = solve_with_progress(&source, &sites, None, &SolveOptions::default(), &mut |l| {
        println!(
            "it {:2} l2 {:.3e} max {:.3e} step {} min mass {:.3e} cells {:.3}s linear {:.3}s",
            l.iteration, l.residual_l2, l.residual_max, l.step, l.min_cell_mass, l.seconds_cells, l.seconds_linear
        )
    })
    .unwrap();
    println!("torus 10k: {} iterations, {:.2}s, perturbed {}", sol.newton_iterations(), t.elapsed().as_secs_f64(), sol.perturbed_sites);
    assert!(sol.newton_iterations() <= 16);
    assert!(sol.last().residual_l2 <= 1e-6);
    assert!(sol.partition_error < 1e-9);
}
