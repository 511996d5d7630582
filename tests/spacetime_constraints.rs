//! Support constraints (paper, Section 4.2): the evacuation example by the t = 1/2 reflection.

use monge_transport::spacetime::descent::{reflected_problem, solve_fixed_support, DescentOptions};
use monge_transport::spacetime::{Density, SpacetimeError};

mod spacetime_common;
use spacetime_common::in_disk;

#[test]
fn evacuating_a_hole_keeps_mass_inside_the_disk_and_empties_the_hole() {
    let (n, nt) = (24, 9);
    let rho = Density::ball(&[n, n], &[0.5, 0.5], 0.4).unwrap();
    let allowed: Vec<bool> = (0..n * n).map(|i| in_disk(&rho.centre(i), [0.5, 0.5], 0.4)).collect();
    let hole = |i: usize| in_disk(&rho.centre(i), [0.5, 0.5], 0.12);
    let fin: Vec<bool> = (0..n * n).map(|i| allowed[i] && !hole(i)).collect();
    let p = reflected_problem(&rho, nt, &allowed, &fin).unwrap();
    let b = solve_fixed_support(&p, &DescentOptions { max_iter: 30, ..Default::default() }).unwrap();
    let mid = b.density_at(0.5);
    let dv = 1.0 / (n * n) as f64;
    // Unit mass at t = 1/2, none in the hole nor outside the disk.
    assert!((mid.iter().sum::<f64>() * dv - 1.0).abs() < 1e-6);
    for i in 0..n * n {
        if !fin[i] {
            assert_eq!(mid[i], 0.0);
        }
    }
    // The evacuated mass piles up around the hole: the density rises above the uniform value there.
    let u = rho.values.iter().cloned().fold(0.0, f64::max);
    let peak = mid.iter().cloned().fold(0.0, f64::max);
    let rise = 3.0 * (peak - u) / u; // in the paper's units (uniform density 3.0)
    eprintln!("evacuation (hole r 0.12 at the centre, disk r 0.4, {n}^2 x {nt}): peak rise {rise:.2} (paper: 2.3 for its hole), action {:.3e}, {} its", b.action, b.iterations);
    assert!(rise > 0.5);
    assert!(b.action < b.log[0].action);
    assert!(b.continuity_residual < 1e-6);
}

#[test]
fn the_reflection_needs_an_even_number_of_time_cells() {
    let rho = Density::ball(&[8, 8], &[0.5, 0.5], 0.3).unwrap();
    let all = vec![true; 64];
    assert!(matches!(reflected_problem(&rho, 4, &all, &all), Err(SpacetimeError::BadParameter(_))));
    assert!(matches!(reflected_problem(&rho, 5, &all[..10], &all), Err(SpacetimeError::SizeMismatch { .. })));
}
