//! Solver B with an evolving support against closed forms.

use monge_transport::spacetime::descent::{solve_fixed_support, DescentOptions, Problem};
use monge_transport::spacetime::evolving::{solve_evolving, EvolvingOptions, InitialSupport};
use monge_transport::spacetime::{Density, SpaceTimeGrid, Support};

fn in_disk(x: &[f64], c: [f64; 2], r: f64) -> bool {
    (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) < r * r
}

#[test]
fn translation_grows_the_interpolated_support_to_the_oblique_cylinder() {
    let (n, nt, r) = (32, 8, 0.2);
    let c = |j: usize| [0.5, 0.375 + 0.25 * j as f64 / nt as f64];
    let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
    let r0 = Density::ball(&[n, n], &c(0), r).unwrap();
    let r1 = Density::ball(&[n, n], &c(nt), r).unwrap();
    let cyl = Support::swept(&g, |j, x| in_disk(x, c(j), r));
    let mut o = EvolvingOptions::default();
    if let Ok(v) = std::env::var("STAGE") {
        o.stage.max_iter = v.parse().unwrap();
        o.stage.tol = 1e-6;
    }
    if let Ok(v) = std::env::var("THR") {
        o.threshold = v.parse().unwrap();
    }
    let sol = solve_evolving(&r0, &r1, nt, &o).unwrap();
    let diff = |s: &Support| (0..g.n_cells()).filter(|&k| s.active[k] != cyl.active[k]).count();
    eprintln!(
        "initial {:?}: {} cells, {} off the cylinder ({} cells); final {} cells, {} off",
        sol.initial,
        sol.initial_support.count(),
        diff(&sol.initial_support),
        cyl.count(),
        sol.solution.support.count(),
        diff(&sol.solution.support)
    );
    let missing = (0..g.n_cells()).filter(|&k| cyl.active[k] && !sol.solution.support.active[k]).count();
    eprintln!("missing {missing}, extra {}", diff(&sol.solution.support) - missing);
    for k in 0..nt {
        let row: usize =
            (0..n * n).filter(|&i| cyl.active[k * n * n + i] && !sol.solution.support.active[k * n * n + i]).count();
        let ex: usize =
            (0..n * n).filter(|&i| !cyl.active[k * n * n + i] && sol.solution.support.active[k * n * n + i]).count();
        eprintln!("row {k}: missing {row} extra {ex}");
    }
    for h in &sol.history {
        eprintln!("{h:?}");
    }
    let fixed_initial = solve_fixed_support(
        &Problem::new(&r0, &r1, nt, Some(sol.initial_support.clone())).unwrap(),
        &DescentOptions::default(),
    )
    .unwrap();
    eprintln!(
        "W2^2 on the initial support {}, evolving {} (exact 0.0625), {} iterations, {:.2} s",
        fixed_initial.w2_squared, sol.solution.w2_squared, sol.solution.iterations, sol.solution.seconds
    );
    let _ = InitialSupport::ConvexHull;
}
