//! Random samples on triangle meshes (area-weighted), with optional Gaussian noise: test and demo target clouds.

use monge_geometry::mesh::TriMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` points drawn uniformly (by area) on `mesh`, each moved by a Gaussian vector of standard deviation `noise`
/// per coordinate; deterministic for a given `seed`. Empty when the mesh has no area.
pub fn sample_surface(mesh: &TriMesh, n: usize, noise: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cumulative = Vec::with_capacity(mesh.triangles.len());
    let mut total = 0.0;
    for t in 0..mesh.triangles.len() {
        total += mesh.triangle_area(t);
        cumulative.push(total);
    }
    if !(total > 0.0) {
        return Vec::new();
    }
    (0..n)
        .map(|_| {
            let r = rng.gen_range(0.0..total);
            let t = cumulative.partition_point(|&c| c <= r).min(cumulative.len() - 1);
            let [a, b, c] = mesh.corners(t);
            let (mut u, mut v): (f64, f64) = (rng.gen(), rng.gen());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            let mut p = [0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]));
            if noise > 0.0 {
                for x in &mut p {
                    *x += noise * gaussian(&mut rng);
                }
            }
            p
        })
        .collect()
}

/// A standard normal deviate (Box–Muller).
pub fn gaussian(rng: &mut impl Rng) -> f64 {
    let u: f64 = 1.0 - rng.gen::<f64>();
    let v: f64 = rng.gen();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}
