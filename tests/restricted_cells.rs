//! Restricted Laguerre cells on triangle soups against independent oracles: a brute-force clipping of every
//! triangle by every other site's half-space (no triangulation, no symbolic vertices), finite differences of the
//! masses for the Hessian, closed forms on grids, and degenerate configurations.

use monge_geometry::mesh::TriMesh;
use monge_geometry::restricted::{
    integrate, pieces, LaguerreDiagram, RestrictedError, SimplexSoup,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type P = [f64; 3];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P, b: P) -> P {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn area(a: P, b: P, c: P) -> f64 {
    dot(cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(c, a))).sqrt() / 2.0
}

/// Brute force, uniform density: per site, clip every triangle by the half-spaces of all other sites in plain
/// floating point and integrate; returns masses and first moments.
fn brute_force(soup: &TriMesh, sites: &[P], psi: &[f64]) -> (Vec<f64>, Vec<P>) {
    let n = sites.len();
    let mut mass = vec![0.0; n];
    let mut moment = vec![[0.0; 3]; n];
    for t in &soup.triangles {
        let tri: Vec<P> = t.iter().map(|&v| soup.vertices[v as usize]).collect();
        for i in 0..n {
            let mut poly = tri.clone();
            for m in 0..n {
                if m == i || poly.is_empty() {
                    continue;
                }
                // s(x) = pi_i(x) - pi_m(x) <= 0 keeps x.
                let s = |x: P| {
                    let (a, b) = (sub(x, sites[i]), sub(x, sites[m]));
                    dot(a, a) + psi[i] - dot(b, b) - psi[m]
                };
                let mut out = Vec::new();
                for k in 0..poly.len() {
                    let (u, v) = (poly[k], poly[(k + 1) % poly.len()]);
                    let (su, sv) = (s(u), s(v));
                    if su <= 0.0 {
                        out.push(u);
                    }
                    if (su <= 0.0) != (sv <= 0.0) {
                        let w = su / (su - sv);
                        out.push([
                            u[0] + w * (v[0] - u[0]),
                            u[1] + w * (v[1] - u[1]),
                            u[2] + w * (v[2] - u[2]),
                        ]);
                    }
                }
                poly = out;
            }
            for k in 1..poly.len().saturating_sub(1) {
                let a = area(poly[0], poly[k], poly[k + 1]);
                mass[i] += a;
                for c in 0..3 {
                    moment[i][c] += a * (poly[0][c] + poly[k][c] + poly[k + 1][c]) / 3.0;
                }
            }
        }
    }
    (mass, moment)
}

fn random_sites(rng: &mut ChaCha8Rng, n: usize, lo: P, hi: P) -> Vec<P> {
    (0..n)
        .map(|_| std::array::from_fn(|a| rng.gen_range(lo[a]..hi[a])))
        .collect()
}

#[test]
fn torus_masses_and_centroids_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let torus = TriMesh::torus(24, 12);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    for round in 0..3 {
        let sites = random_sites(&mut rng, 40, [-1.6, -1.6, -0.6], [1.6, 1.6, 0.6]);
        let psi: Vec<f64> = (0..40)
            .map(|_| {
                if round == 0 {
                    0.0
                } else {
                    rng.gen_range(-0.05..0.05)
                }
            })
            .collect();
        let cells = integrate(&soup, &sites, &psi).unwrap();
        let (mass, moment) = brute_force(&torus, &sites, &psi);
        let total: f64 = cells.mass.iter().sum();
        assert!(
            (total - soup.total_mass()).abs() <= 1e-12 * total,
            "partition: {total} vs {}",
            soup.total_mass()
        );
        for i in 0..40 {
            assert!(
                (cells.mass[i] - mass[i]).abs() <= 1e-12 * total,
                "site {i}: {} vs {}",
                cells.mass[i],
                mass[i]
            );
            for c in 0..3 {
                assert!(
                    (cells.moment[i][c] - moment[i][c]).abs() <= 1e-12 * total,
                    "site {i} moment"
                );
            }
        }
    }
}

#[test]
fn every_simplex_is_partitioned_by_its_pieces() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let torus = TriMesh::torus(30, 15);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    let sites = random_sites(&mut rng, 200, [-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]);
    let psi: Vec<f64> = (0..200).map(|_| rng.gen_range(-0.02..0.02)).collect();
    let p = pieces(&soup, &sites, &psi).unwrap();
    let mut per_simplex = vec![0.0; soup.len()];
    for piece in &p.pieces {
        let v = &piece.polygon;
        for k in 1..v.len() - 1 {
            per_simplex[piece.simplex as usize] += area(v[0], v[k], v[k + 1]);
        }
    }
    for s in 0..soup.len() {
        let m = soup.measure(s);
        assert!(
            (per_simplex[s] - m).abs() <= 1e-12 * m,
            "simplex {s}: {} vs {m}",
            per_simplex[s]
        );
    }
    // The three sides of every dual triangle are interfaces of the Hessian. (A triple may meet at several points:
    // a power edge is a line, which can cross a torus up to four times.)
    let cells = integrate(&soup, &sites, &psi).unwrap();
    let interfaces: std::collections::HashSet<(u32, u32)> =
        cells.hessian.iter().map(|e| (e.i, e.j)).collect();
    for t in &p.dual_triangles {
        let mut key = *t;
        key.sort_unstable();
        for (a, b) in [(key[0], key[1]), (key[1], key[2]), (key[0], key[2])] {
            assert!(
                interfaces.contains(&(a, b)),
                "dual edge ({a}, {b}) is not an interface"
            );
        }
    }
    assert!(p.dual_triangles.len() > 200, "{}", p.dual_triangles.len());
}

#[test]
fn hessian_matches_finite_differences_of_the_masses() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let torus = TriMesh::torus(40, 20);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    let n = 30;
    let sites = random_sites(&mut rng, n, [-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]);
    let psi: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.02..0.02)).collect();
    let diagram = LaguerreDiagram::new(&soup, &sites, &psi).unwrap();
    let cells = diagram.integrate();
    let h = 1e-6;
    let mut dense = vec![vec![0.0; n]; n];
    for e in &cells.hessian {
        dense[e.i as usize][e.j as usize] = e.coefficient;
        dense[e.j as usize][e.i as usize] = e.coefficient;
    }
    let scale = cells
        .hessian
        .iter()
        .map(|e| e.coefficient)
        .fold(0.0, f64::max);
    for j in 0..n {
        let (mut plus, mut minus) = (psi.clone(), psi.clone());
        plus[j] += h;
        minus[j] -= h;
        let gp = integrate(&soup, &sites, &plus).unwrap().mass;
        let gm = integrate(&soup, &sites, &minus).unwrap().mass;
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            let expected = if i == j {
                -dense[i].iter().sum::<f64>()
            } else {
                dense[i][j]
            };
            assert!(
                (fd - expected).abs() <= 1e-5 * scale.max(1.0),
                "d G_{i} / d psi_{j}: fd {fd} vs {expected}"
            );
        }
    }
}

/// A 2^k grid of the unit square into right triangles (vertices on the lattice of step 2^-k).
fn square_grid(k: u32) -> SimplexSoup {
    let m = 1usize << k;
    let h = 1.0 / m as f64;
    let mut v = Vec::new();
    for j in 0..=m {
        for i in 0..=m {
            v.push([i as f64 * h, j as f64 * h]);
        }
    }
    let id = |i: usize, j: usize| (j * (m + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..m {
        for i in 0..m {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    SimplexSoup::planar(v, t).unwrap()
}

#[test]
fn grid_sites_on_a_grid_mesh_give_square_cells_exactly() {
    // Bisectors of the 8x8 cell-centre sites run exactly along the mesh's edges and through its vertices: every
    // decision is an exact tie resolved by the perturbation, and the cells are still the 64 squares.
    let soup = square_grid(4);
    let n = 8;
    let sites: Vec<P> = (0..n * n)
        .map(|k| {
            [
                ((k % n) as f64 + 0.5) / n as f64,
                ((k / n) as f64 + 0.5) / n as f64,
                0.0,
            ]
        })
        .collect();
    let cells = integrate(&soup, &sites, &vec![0.0; n * n]).unwrap();
    for i in 0..n * n {
        assert!(
            (cells.mass[i] - 1.0 / 64.0).abs() < 1e-15,
            "cell {i}: {}",
            cells.mass[i]
        );
        let c = cells.centroid(i).unwrap();
        assert!((c[0] - sites[i][0]).abs() < 1e-15 && (c[1] - sites[i][1]).abs() < 1e-15);
    }
    // Interior interfaces: side 1/8 at distance 1/8, coefficient 1/2; 2 * 8 * 7 of them.
    assert_eq!(cells.hessian.len(), 112);
    for e in &cells.hessian {
        assert!((e.coefficient - 0.5).abs() < 1e-14, "{e:?}");
    }
}

#[test]
fn degenerate_inputs_are_handled() {
    let soup = SimplexSoup::unit_square();
    // Duplicate sites: a typed error naming both.
    let err = integrate(
        &soup,
        &[[0.5, 0.5, 0.0], [0.2, 0.2, 0.0], [0.5, 0.5, 0.0]],
        &[0.0; 3],
    )
    .unwrap_err();
    assert_eq!(
        err,
        RestrictedError::DuplicateSite {
            first: 0,
            second: 2,
            position: [0.5, 0.5, 0.0]
        }
    );
    // Off-plane site for a planar soup.
    assert!(matches!(
        integrate(&soup, &[[0.5, 0.5, 1.0]], &[0.0]),
        Err(RestrictedError::SiteOffPlane { site: 0, .. })
    ));
    // An empty cell (large weight) and a site far away.
    let sites = [
        [0.25, 0.5, 0.0],
        [0.75, 0.5, 0.0],
        [0.5, 0.5, 0.0],
        [50.0, 50.0, 0.0],
    ];
    let cells = integrate(&soup, &sites, &[0.0, 0.0, 10.0, 0.0]).unwrap();
    assert_eq!(cells.mass[2], 0.0);
    assert_eq!(cells.mass[3], 0.0);
    assert!((cells.mass[0] - 0.5).abs() < 1e-15 && (cells.mass[1] - 0.5).abs() < 1e-15);
    // One site takes everything.
    let cells = integrate(&soup, &[[3.0, -2.0, 0.0]], &[0.0]).unwrap();
    assert!((cells.mass[0] - 1.0).abs() < 1e-15);
    // Zero-area triangles carry no mass and do not disturb the others.
    let mesh = TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 1, 3], [1, 1, 2]],
    )
    .unwrap();
    let soup = SimplexSoup::from_tri_mesh(&mesh).unwrap();
    let cells = integrate(&soup, &[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]], &[0.0, 0.0]).unwrap();
    assert!((cells.mass.iter().sum::<f64>() - 0.5).abs() < 1e-15);
    // Sites on the surface's own vertices, bisectors through mesh vertices: partition still exact.
    let torus = TriMesh::torus(16, 8);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    let sites: Vec<P> = torus.vertices.iter().step_by(3).copied().collect();
    let cells = integrate(&soup, &sites, &vec![0.0; sites.len()]).unwrap();
    let total: f64 = cells.mass.iter().sum();
    assert!((total - soup.total_mass()).abs() <= 1e-12 * total);
    assert!(cells.mass.iter().all(|&m| m > 0.0));
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let torus = TriMesh::torus(60, 30);
    let soup = SimplexSoup::from_tri_mesh(&torus).unwrap();
    let sites = random_sites(&mut rng, 300, [-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]);
    let psi = vec![0.0; 300];
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| integrate(&soup, &sites, &psi).unwrap())
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn affine_density_masses_sum_to_the_soup_mass() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let torus = TriMesh::torus(30, 15);
    let density: Vec<f64> = torus
        .vertices
        .iter()
        .map(|p| (-3.0 * dot(*p, *p).sqrt()).exp())
        .collect();
    let soup = SimplexSoup::from_tri_mesh(&torus)
        .unwrap()
        .with_density(density)
        .unwrap();
    let sites = random_sites(&mut rng, 100, [-1.5, -1.5, -0.5], [1.5, 1.5, 0.5]);
    let cells = integrate(&soup, &sites, &vec![0.0; 100]).unwrap();
    let total: f64 = cells.mass.iter().sum();
    assert!((total - soup.total_mass()).abs() <= 1e-12 * total);
}
