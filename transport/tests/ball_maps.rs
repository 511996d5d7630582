//! Checks of the VSEM/VOMT ball maps (`monge_transport::volume`) against independent oracles: Theorem 3.1 with
//! the paper's own (2.5b) weights, Theorem 3.4 against finite differences, affine images of balls, VOMT cost
//! monotonicity and the FISTA-vs-projected-gradient comparison (Figures 6.4-6.5), typed errors on bad input,
//! `f`/`f^-1` evaluation, and thread-count independence.

use monge_geometry::{io::read_mesh, mesh::Mesh, mesh::TetMesh};
use monge_transport::volume::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

fn tets(name: &str) -> TetMesh {
    match read_mesh(std::path::Path::new(&format!("{}/../data/tets/{name}.node", env!("CARGO_MANIFEST_DIR")))).unwrap()
    {
        Mesh::Volume(m) => m,
        _ => panic!("{name} is not a tet mesh"),
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn vol(p: [[f64; 3]; 4]) -> f64 {
    dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The paper's (2.5) as all entries (diagonal included) of `L_V(f)`: `L_ij = w_ij`, `L_ii = -sum w_ij`, with
/// `w_ij` from the first (dihedral-angle) line of (2.5b): `w_ij = -(1/9) sum |f(ikl)| |f(jlk)| cos theta / mu`,
/// `theta` the interior dihedral angle at the edge `kl`, computed here by projecting `i` and `j` onto the plane
/// normal to `kl`. With `cross_line`, the third (cross-product) line as printed instead:
/// `w_ij = -(1/36) sum [(f_k - f_i) x (f_l - f_i)] . [(f_l - f_j) x (f_k - f_j)] / mu`.
fn paper_laplacian(tets: &[[u32; 4]], mu: &[f64], f: &[[f64; 3]], cross_line: bool) -> HashMap<(u32, u32), f64> {
    let mut l: HashMap<(u32, u32), f64> = HashMap::new();
    for (t, tet) in tets.iter().enumerate() {
        for a in 0..4 {
            for b in 0..4 {
                if a == b {
                    continue;
                }
                let rest: Vec<usize> = (0..4).filter(|&x| x != a && x != b).collect();
                let (i, j, k, ll) = (tet[a], tet[b], tet[rest[0]], tet[rest[1]]);
                let (fi, fj, fk, fl) = (f[i as usize], f[j as usize], f[k as usize], f[ll as usize]);
                let w = if cross_line {
                    -dot(cross(sub(fk, fi), sub(fl, fi)), cross(sub(fl, fj), sub(fk, fj))) / (36.0 * mu[t])
                } else {
                    let e = sub(fl, fk);
                    let perp = |p: [f64; 3]| {
                        let d = sub(p, fk);
                        let s = dot(d, e) / dot(e, e);
                        [d[0] - s * e[0], d[1] - s * e[1], d[2] - s * e[2]]
                    };
                    let (u, v) = (perp(fi), perp(fj));
                    let cos = dot(u, v) / (norm(u) * norm(v));
                    let (ai, aj) =
                        (0.5 * norm(cross(sub(fk, fi), sub(fl, fi))), 0.5 * norm(cross(sub(fk, fj), sub(fl, fj))));
                    -ai * aj * cos / (9.0 * mu[t])
                };
                *l.entry((i, j)).or_default() += w;
                *l.entry((i, i)).or_default() -= w;
            }
        }
    }
    l
}

#[test]
fn theorem_3_1_laplacian_form_equals_volume_form_on_random_maps() {
    let m = tets("icosphere_ball");
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mu: Vec<f64> = (0..m.tets.len()).map(|_| rng.gen_range(0.5..2.0) * 1e-2).collect();
    let te = TetEdges::new(&m.tets);
    for trial in 0..5 {
        let f: Vec<[f64; 3]> = if trial == 0 {
            m.vertices.clone()
        } else {
            (0..m.vertices.len())
                .map(|_| [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)])
                .collect()
        };
        // (2.4) with the paper's weights, dense quadratic form.
        let l = paper_laplacian(&m.tets, &mu, &f, false);
        let quad: f64 = l.iter().map(|(&(i, j), &w)| w * dot(f[i as usize], f[j as usize])).sum::<f64>() / 2.0;
        // The cross-product line of (2.5b) as printed has the opposite sign: it gives exactly -E_V.
        let lx = paper_laplacian(&m.tets, &mu, &f, true);
        let quad_x: f64 = lx.iter().map(|(&(i, j), &w)| w * dot(f[i as usize], f[j as usize])).sum::<f64>() / 2.0;
        // (3.4).
        let vform: f64 = m
            .tets
            .iter()
            .zip(&mu)
            .map(|(t, &u)| {
                let v = vol(t.map(|k| f[k as usize]));
                3.0 * v * v / (2.0 * u)
            })
            .sum();
        assert!((quad - vform).abs() <= 1e-9 * vform, "trial {trial}: (2.4) {quad} vs (3.4) {vform}");
        assert!((quad_x + vform).abs() <= 1e-9 * vform, "trial {trial}: printed cross line {quad_x} vs -(3.4) {vform}");
        // The library's energy and its assembled weights agree with both.
        let e = stretch_energy(&m.tets, &mu, &f);
        assert!((e - vform).abs() <= 1e-12 * vform);
        let c = stretch_weights(&m.tets, &te, &mu, &f);
        let el = laplacian_energy(&te.edges, &c, &f);
        assert!((el - vform).abs() <= 1e-10 * vform, "assembled {el} vs {vform}");
        for (e, &[a, b]) in te.edges.iter().enumerate() {
            let w = l[&(a, b)];
            assert!((c[e] + w).abs() <= 1e-8 * w.abs().max(1.0), "edge ({a}, {b}): c {} vs -w {}", c[e], -w);
        }
    }
}

#[test]
fn theorem_3_4_gradient_matches_finite_differences() {
    let m = tets("icosphere_ball");
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let mu: Vec<f64> = (0..m.tets.len()).map(|t| m.tet_volume(t) * rng.gen_range(0.7..1.3)).collect();
    let f: Vec<[f64; 3]> =
        m.vertices.iter().map(|p| [p[0] + 0.1 * rng.gen_range(-1.0..1.0), p[1] * 1.3, p[2] + 0.05 * p[0]]).collect();
    let g = stretch_gradient(&m.tets, &mu, &f);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for v in (0..m.vertices.len()).step_by(7) {
        for s in 0..3 {
            let (mut fp, mut fm) = (f.clone(), f.clone());
            fp[v][s] += h;
            fm[v][s] -= h;
            let fd = (stretch_energy(&m.tets, &mu, &fp) - stretch_energy(&m.tets, &mu, &fm)) / (2.0 * h);
            let scale = g[v][s].abs().max(1e-2);
            worst = worst.max((fd - g[v][s]).abs() / scale);
        }
    }
    assert!(worst < 1e-6, "worst relative gradient error {worst}");
}

fn affine(m: &TetMesh, a: [[f64; 3]; 3]) -> TetMesh {
    let mut out = m.clone();
    for p in out.vertices.iter_mut() {
        *p = [dot(a[0], *p), dot(a[1], *p), dot(a[2], *p)];
    }
    out
}

#[test]
fn affine_images_of_balls_map_back_with_small_stretch_std() {
    let long = BallOptions { vsem_iterations: 40, tolerance: 1e-9, ..Default::default() };
    // The icosphere ball itself, an affine image of it (det > 0), and the ellipsoid ball of `data/tets`.
    let ico = tets("icosphere_ball");
    // Bounds are the measured figures rounded up (std / E_V over its optimum): icosphere_ball 0.0036 / 1.00001,
    // ellipsoid_ball 0.045 / 1.0016, the affine image of icosphere_ball 0.174 / 1.027 -- it has only 20
    // interior vertices, so nearly every tet touches the boundary, whose area-preserving (SEM) map is not the
    // restriction of a volume-preserving map of an ellipsoid: not "near 0" on this mesh. Refined, it tends to 0
    // (`affine_images_of_refined_balls_tend_to_volume_preserving_maps`).
    let cases = [
        ("icosphere_ball", ico.clone(), 0.005, 1.0001),
        ("ellipsoid_ball", tets("ellipsoid_ball"), 0.05, 1.002),
        ("icosphere_ball affine", affine(&ico, [[1.6, 0.3, 0.0], [0.0, 1.0, 0.2], [0.1, 0.0, 0.5]]), 0.18, 1.03),
    ];
    for (name, m, bound, e_bound) in cases {
        let r = map_to_ball(&m, &long).unwrap();
        eprintln!(
            "{name}: std {:.5} mean {:.5} E {:.5} opt {:.5} folded {} iterations {} bnd std {:.4} interior {}",
            r.stretch_std,
            r.stretch_mean,
            r.energy,
            r.energy_optimum,
            r.folded_tets,
            r.history.len(),
            r.boundary.stretch_std,
            r.mesh.vertices.len() - r.boundary.positions.len()
        );
        assert!(r.stretch_std <= bound, "{name}: stretch std {} > {bound}", r.stretch_std);
        assert_eq!(r.folded_tets, 0, "{name}");
        // E_V is above the minimum for its image volume (Theorem 3.2), and close to it.
        assert!(
            r.energy >= r.energy_optimum && r.energy <= e_bound * r.energy_optimum,
            "{name}: E_V {} vs optimum {}",
            r.energy,
            r.energy_optimum
        );
        // The image is in the closed unit ball and the boundary on the unit sphere.
        assert!(r.positions.iter().all(|p| dot(*p, *p).sqrt() <= 1.0 + 1e-12));
    }
}

/// Figures 6.4-6.5 ask for FISTA to reach, within 35 iterations, the cost of 200 plain projected-gradient steps.
/// Here the plain method stops by Algorithm 5.1's own rule (the cost rose) after 2 accepted steps on this mesh
/// (2-4 on spot_18k and david_head_80k, 30 on spot_18k with 40 VSEM iterations per projection), so this is a weak
/// form of that check: FISTA's final cost is at most the plain method's final cost. Without the rule
/// (`stop_on_rise: false`, the `vomt_curves` example), neither curve keeps falling: the VSEM projection pulls every
/// iterate back towards its own fixed point, and on spot_18k FISTA's best cost in 200 iterations (0.9180) stays
/// above the plain method's 200th (0.9119); see `vomt_without_the_stopping_rule_runs_every_step_and_keeps_the_best`.
/// The exact line search (5.2b) steps beyond Theorem 5.1's `2/L` there; with the step capped at `1/L` the figures'
/// claim holds on the David model: `capped_fista_reaches_200_projected_gradient_steps_within_35_on_david`.
#[test]
fn vomt_cost_decreases_and_fista_beats_200_projected_gradient_steps() {
    let m = tets("ellipsoid_ball");
    let practical = map_to_ball(&m, &BallOptions { method: BallMethod::Vomt, ..Default::default() }).unwrap();
    let vomt: Vec<f64> = practical.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect();
    eprintln!(
        "practical VOMT costs {vomt:?}, VSEM start {:?}",
        practical.history.iter().filter(|h| h.stage == "vsem").last().map(|h| h.transport_cost)
    );
    assert!(vomt.len() >= 2);
    assert!(vomt.windows(2).all(|w| w[1] < w[0]), "not monotone: {vomt:?}");
    let pg = map_to_ball(
        &m,
        &BallOptions { method: BallMethod::Vomt, fista: false, vomt_iterations: 200, ..Default::default() },
    )
    .unwrap();
    let pg_costs: Vec<f64> = pg.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect();
    assert!(pg_costs.windows(2).all(|w| w[1] < w[0]));
    let fista = map_to_ball(
        &m,
        &BallOptions { method: BallMethod::Vomt, fista: true, vomt_iterations: 35, ..Default::default() },
    )
    .unwrap();
    let f_costs: Vec<f64> = fista.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect();
    eprintln!(
        "PG: {} accepted steps, cost {:.6}; FISTA: {} accepted steps, cost {:.6}",
        pg_costs.len() - 1,
        pg.transport_cost,
        f_costs.len() - 1,
        fista.transport_cost
    );
    assert!(
        fista.transport_cost <= pg.transport_cost * (1.0 + 1e-9),
        "FISTA {} vs PG {}",
        fista.transport_cost,
        pg.transport_cost
    );
}

/// Figures 6.4-6.5 on the paper's David model (david_head_80k here) with the step capped at `1/L`, inside the
/// bound `2/L` that Theorem 5.1 assumes (`BallOptions::step_cap`; the exact line search (5.2b) takes 1.6-3.1 times
/// `2/L` on this mesh). From the 5-step VSEM start the plain projected gradient's first step rises (by 1e-3), then
/// the cost falls monotonically to 0.163362 at the 200th iteration; from a converged start (60 VSEM steps) it
/// falls from the first step on. FISTA reaches the 200th cost at iteration 13 (12 from the converged start) and
/// goes below it (0.163315 at 16). The paper reports 0.16478 and 0.16465 for its David model.
#[test]
fn capped_fista_reaches_200_projected_gradient_steps_within_35_on_david() {
    let m = tets("david_head_80k");
    let run = |fista: bool, iterations: usize, start: Option<usize>| {
        let opts = BallOptions {
            method: BallMethod::Vomt,
            fista,
            vomt_iterations: iterations,
            start_vsem_iterations: start,
            stop_on_rise: false,
            step_cap: Some(1.0),
            ..Default::default()
        };
        let r = map_to_ball(&m, &opts).unwrap();
        r.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect::<Vec<f64>>()
    };
    for (start, falls_from) in [(None, 1), (Some(60), 0)] {
        let pg = run(false, 200, start);
        assert_eq!(pg.len(), 201);
        let last = pg[200];
        assert!(pg[falls_from..].windows(2).all(|w| w[1] <= w[0]), "start {start:?}: plain method not monotone");
        let fista = run(true, 35, start);
        let reach = fista.iter().position(|&c| c <= last * (1.0 + 1e-6));
        let best = fista.iter().cloned().fold(f64::INFINITY, f64::min);
        let pg_reach = pg.iter().position(|&c| c <= last * (1.0 + 1e-6));
        eprintln!(
            "david, step 1/L, start {start:?}: PG {:.6} -> {last:.6} at 200 (within 1e-6 of it from {pg_reach:?}); \
             FISTA reaches it at {reach:?}, best {best:.6}",
            pg[0]
        );
        assert!(reach.is_some_and(|k| k <= 35), "start {start:?}: FISTA never reached {last}: {fista:?}");
        assert!(best < last, "start {start:?}: FISTA {best} not below PG's 200th {last}");
        assert!(pg_reach.is_some_and(|k| k > 100), "start {start:?}: PG reached its 200th cost at {pg_reach:?}");
    }
}

/// The curve mode of Figures 6.4-6.5: every outer iteration runs and is logged, and the map returned is the
/// cheapest one met. On this mesh the plain projected gradient's cost first falls (0.1147 -> 0.1098 in 2 steps),
/// then rises to the fixed point of the projection (0.11365), so the cheapest map is not the last one.
#[test]
fn vomt_without_the_stopping_rule_runs_every_step_and_keeps_the_best() {
    let m = tets("ellipsoid_ball");
    for fista in [false, true] {
        let opts = BallOptions {
            method: BallMethod::Vomt,
            fista,
            vomt_iterations: 30,
            stop_on_rise: false,
            ..Default::default()
        };
        let r = map_to_ball(&m, &opts).unwrap();
        let costs: Vec<f64> = r.history.iter().filter(|h| h.stage == "vomt").map(|h| h.transport_cost).collect();
        assert_eq!(costs.len(), 31, "fista {fista}: {costs:?}");
        let best = costs.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((r.transport_cost - best).abs() <= 1e-12 * best, "fista {fista}: {} vs {best}", r.transport_cost);
        // The cheapest map is not the last: the curve rises after its first steps.
        assert!(costs[30] > best * 1.01, "fista {fista}: {costs:?}");
        let ruled = map_to_ball(&m, &BallOptions { stop_on_rise: true, ..opts.clone() }).unwrap();
        assert!(r.transport_cost <= ruled.transport_cost * (1.0 + 1e-12), "fista {fista}");
    }
}

/// `n^3` unit cubes at the integer points `cells`, each split into the 6 Kuhn tets, positively oriented.
fn cubes(cells: &[[i32; 3]]) -> TetMesh {
    let mut index: HashMap<[i32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let mut tets = Vec::new();
    let mut id = |p: [i32; 3], vertices: &mut Vec<[f64; 3]>| {
        *index.entry(p).or_insert_with(|| {
            vertices.push([p[0] as f64, p[1] as f64, p[2] as f64]);
            (vertices.len() - 1) as u32
        })
    };
    for c in cells {
        for perm in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
            let mut p = *c;
            let mut t = [id(p, &mut vertices), 0, 0, 0];
            for (k, &axis) in perm.iter().enumerate() {
                p[axis] += 1;
                t[k + 1] = id(p, &mut vertices);
            }
            tets.push(t);
        }
    }
    let mut m = TetMesh::new(vertices, tets).unwrap();
    m.repair_orientation();
    m
}

fn block(n: i32) -> Vec<[i32; 3]> {
    let mut c = Vec::new();
    for x in 0..n {
        for y in 0..n {
            for z in 0..n {
                c.push([x, y, z]);
            }
        }
    }
    c
}

#[test]
fn bad_input_gives_typed_errors_naming_elements() {
    let opts = BallOptions::default();
    // A 3x3x3 block of cubes is fine (8 interior vertices).
    let ok = cubes(&block(3));
    let r = map_to_ball(&ok, &opts).unwrap();
    assert_eq!(r.folded_tets, 0);
    // A step cap that is not a positive number.
    for cap in [0.0, -1.0, f64::INFINITY] {
        let bad = BallOptions { method: BallMethod::Vomt, step_cap: Some(cap), ..Default::default() };
        assert_eq!(map_to_ball(&ok, &bad).unwrap_err(), BallError::StepCap(cap));
    }
    // Inverted tet.
    let mut inv = ok.clone();
    inv.tets[5].swap(0, 1);
    assert_eq!(map_to_ball(&inv, &opts).unwrap_err(), BallError::Inverted { count: 1, first: 5 });
    // Degenerate tet (appended, sharing no face properly) is reported before anything else geometric.
    let mut deg = ok.clone();
    deg.tets.push([0, 1, 2, 3]);
    deg.vertices[3] = deg.vertices[3];
    let e = map_to_ball(&deg, &opts).unwrap_err();
    assert!(
        matches!(e, BallError::Degenerate { .. } | BallError::Inverted { .. } | BallError::NonManifoldFaces { .. }),
        "{e}"
    );
    // Two blocks apart: several components.
    let mut two = block(3);
    two.extend(block(3).iter().map(|c| [c[0] + 10, c[1], c[2]]));
    let e = map_to_ball(&cubes(&two), &opts).unwrap_err();
    assert!(matches!(e, BallError::Components { count: 2, .. }), "{e}");
    // A ring of cubes: solid torus, genus-1 boundary.
    let ring: Vec<[i32; 3]> = block(3).into_iter().filter(|c| c[2] == 0 && !(c[0] == 1 && c[1] == 1)).collect();
    let e = map_to_ball(&cubes(&ring), &opts).unwrap_err();
    assert_eq!(e, BallError::Boundary(monge_transport::sphere::SphereError::Genus { genus: 1, euler: 0 }), "{e}");
    // Two blocks sharing one edge: non-manifold boundary edge with 4 triangles, named by tet-mesh vertices.
    let mut edge = block(2);
    edge.extend(block(2).iter().map(|c| [c[0] + 2, c[1] + 2, c[2]]));
    let m = cubes(&edge);
    match map_to_ball(&m, &opts).unwrap_err() {
        BallError::Boundary(monge_transport::sphere::SphereError::NotClosedManifold { first, first_count, .. }) => {
            assert_eq!(first_count, 4);
            let (a, b) = (m.vertices[first[0] as usize], m.vertices[first[1] as usize]);
            assert_eq!((a[0], a[1], b[0], b[1]), (2.0, 2.0, 2.0, 2.0), "the shared edge is x = y = 2");
        }
        e => panic!("unexpected {e}"),
    }
    // Three tets on one face.
    let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.2, 1.0], [0.2, 0.2, -1.0], [0.3, 0.3, 2.0]];
    let m = TetMesh::new(v, vec![[0, 1, 2, 3], [0, 2, 1, 4], [0, 1, 2, 5]]).unwrap();
    let e = map_to_ball(&m, &opts).unwrap_err();
    assert_eq!(e, BallError::NonManifoldFaces { count: 1, first: [0, 1, 2] }, "{e}");
    // A single cube: no interior vertex.
    assert_eq!(map_to_ball(&cubes(&block(1)), &opts).unwrap_err(), BallError::NoInterior);
    // Wrong mass count.
    let e = map_to_ball(&ok, &BallOptions { masses: Some(vec![1.0; 3]), ..Default::default() }).unwrap_err();
    assert!(matches!(e, BallError::Masses(_)), "{e}");
    assert_eq!(map_to_ball(&TetMesh::default(), &opts).unwrap_err(), BallError::Empty);
}

#[test]
fn mass_preserving_variant_preserves_the_given_masses() {
    let m = tets("ellipsoid_ball");
    // Density growing with x.
    let masses: Vec<f64> = (0..m.tets.len())
        .map(|t| {
            let c = m.corners(t);
            m.tet_volume(t) * (1.5 + 0.5 * (c[0][0] + c[1][0] + c[2][0] + c[3][0]) / 4.0)
        })
        .collect();
    let r = map_to_ball(
        &m,
        &BallOptions { masses: Some(masses), vsem_iterations: 20, tolerance: 1e-9, ..Default::default() },
    )
    .unwrap();
    eprintln!("mass-preserving: std {:.4} E {:.5} opt {:.5}", r.stretch_std, r.energy, r.energy_optimum);
    assert!(r.stretch_std < 0.1, "std {}", r.stretch_std);
    assert!(r.energy <= 1.01 * r.energy_optimum);
    assert_eq!(r.folded_tets, 0);
}

#[test]
fn forward_and_inverse_evaluation_round_trip() {
    let m = tets("ellipsoid_ball");
    let r = map_to_ball(&m, &BallOptions::default()).unwrap();
    assert_eq!(r.folded_tets, 0);
    let map = BallMap::new(r.mesh.clone(), r.positions.clone()).unwrap();
    // Vertices map to their images exactly.
    for v in (0..r.mesh.vertices.len()).step_by(37) {
        let q = map.forward(r.mesh.vertices[v]).unwrap();
        assert!(norm(sub(q, r.positions[v])) < 1e-12);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    let pts: Vec<[f64; 3]> =
        (0..400).map(|_| [rng.gen_range(-1.2..1.2), rng.gen_range(-1.2..1.2), rng.gen_range(-1.2..1.2)]).collect();
    let fw = map.forward_many(&pts);
    for (p, q) in pts.iter().zip(&fw) {
        if let Some(q) = q {
            assert!(norm(*q) <= 1.0 + 1e-12);
            let back = map.inverse(*q).expect("image point is in the image");
            assert!(norm(sub(back, *p)) < 1e-9, "{p:?} -> {q:?} -> {back:?}");
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} points inside");
    // Outside the unit ball there is no preimage.
    assert!(map.inverse([1.01, 0.0, 0.0]).is_none());
}

/// After the unfolding stage the map is a bijection onto its image (issue 37): spot_18k's raw VSEM map folds about
/// 90 tets, the default one none, and random points carried into the ball come back to 1e-10 through the inverse.
#[test]
fn unfolded_map_round_trips_random_points() {
    let m = tets("spot_18k");
    let r = map_to_ball(&m, &BallOptions::default()).unwrap();
    assert!(r.folded_tets_raw > 50, "{} raw folds", r.folded_tets_raw);
    assert_eq!(r.folded_tets, 0);
    let map = BallMap::new(r.mesh.clone(), r.positions.clone()).unwrap();
    let lo = (0..3).map(|a| r.mesh.vertices.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min)).collect::<Vec<_>>();
    let hi = (0..3).map(|a| r.mesh.vertices.iter().map(|p| p[a]).fold(f64::NEG_INFINITY, f64::max)).collect::<Vec<_>>();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let pts: Vec<[f64; 3]> = (0..2000).map(|_| [0, 1, 2].map(|a| rng.gen_range(lo[a]..hi[a]))).collect();
    let mut checked = 0;
    for (p, q) in pts.iter().zip(map.forward_many(&pts)) {
        if let Some(q) = q {
            let back = map.inverse(q).expect("an image point has a preimage");
            assert!(norm(sub(back, *p)) < 1e-10, "{p:?} -> {q:?} -> {back:?}");
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} points inside the mesh");
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let m = tets("spot_18k");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| map_to_ball(&m, &BallOptions::default()).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.energy.to_bits(), b.energy.to_bits());
}

#[test]
fn factor_reuse_with_preconditioned_cg_matches_direct_solves() {
    let m = tets("ellipsoid_ball");
    for method in [BallMethod::Vsem, BallMethod::Vomt] {
        let direct = map_to_ball(&m, &BallOptions { method, ..Default::default() }).unwrap();
        let reuse = map_to_ball(&m, &BallOptions { method, factor_reuse_threshold: 0, ..Default::default() }).unwrap();
        assert_eq!(direct.pcg_solves, 0);
        assert!(reuse.pcg_solves > 0, "{method:?}: the CG path was not taken");
        let worst = direct.positions.iter().zip(&reuse.positions).map(|(a, b)| norm(sub(*a, *b))).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{method:?}: positions differ by {worst}");
        assert!((direct.energy - reuse.energy).abs() < 1e-10 * direct.energy);
        assert_eq!(direct.folded_tets, reuse.folded_tets);
    }
}

/// The same on a mesh large enough for the nested-dissection ordering and the split numeric factorization (the
/// meshes of `data/` use AMD and sequential factorizations). Needs a big mesh and about two minutes, so it is
/// ignored by default: `benches/ball_big_mesh.sh DIR`, then
/// `BALL_BIG=DIR/maxplanck.1.node cargo test --release -p monge-transport --test ball_maps -- --ignored big_mesh`.
#[test]
#[ignore]
fn big_mesh_vomt_does_not_depend_on_the_thread_count() {
    let Ok(path) = std::env::var("BALL_BIG") else { return };
    let m = match read_mesh(std::path::Path::new(&path)).unwrap() {
        Mesh::Volume(m) => m,
        _ => panic!("{path} is not a tet mesh"),
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| map_to_ball(&m, &BallOptions { method: BallMethod::Vomt, ..Default::default() }).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.energy.to_bits(), b.energy.to_bits());
}

/// Bey's red refinement: every tet split into 8 by its edge midpoints (the inner octahedron along one diagonal),
/// positively oriented like its parent.
fn refine(m: &TetMesh) -> TetMesh {
    let mut vertices = m.vertices.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<[f64; 3]>| -> u32 {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (p, q) = (vertices[a as usize], vertices[b as usize]);
            vertices.push([(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0]);
            vertices.len() as u32 - 1
        })
    };
    let mut out = Vec::new();
    for &[a, b, c, d] in &m.tets {
        let [ab, ac, ad, bc, bd, cd] =
            [(a, b), (a, c), (a, d), (b, c), (b, d), (c, d)].map(|(x, y)| midpoint(x, y, &mut vertices));
        for mut t in [
            [a, ab, ac, ad],
            [ab, b, bc, bd],
            [ac, bc, c, cd],
            [ad, bd, cd, d],
            [ac, bd, ab, bc],
            [ac, bd, bc, cd],
            [ac, bd, cd, ad],
            [ac, bd, ad, ab],
        ] {
            if vol(t.map(|v| vertices[v as usize])) < 0.0 {
                t.swap(0, 1);
            }
            out.push(t);
        }
    }
    TetMesh::new(vertices, out).unwrap()
}

/// The affine image of `icosphere_ball` keeps a stretch std of 0.174 (above), because its SEM boundary map is not the
/// restriction of a volume-preserving map of the ellipsoid and its 20 interior vertices cannot make up for it. As
/// the same ball is refined (Bey's 1:8 split), the affine image's map gets closer to volume-preserving: measured std
/// 0.174, 0.097, 0.054 for 0, 1, 2 refinements (0.033 for 3, 264k tets, about a minute: not run here), `E_V` over
/// its optimum 1.027, 1.0082, 1.0024.
#[test]
fn affine_images_of_refined_balls_tend_to_volume_preserving_maps() {
    let long = BallOptions { vsem_iterations: 40, tolerance: 1e-9, ..Default::default() };
    let a = [[1.6, 0.3, 0.0], [0.0, 1.0, 0.2], [0.1, 0.0, 0.5]];
    let mut m = tets("icosphere_ball");
    let mut stds = Vec::new();
    for level in 0..3 {
        let r = map_to_ball(&affine(&m, a), &long).unwrap();
        let ratio = r.energy / r.energy_optimum;
        eprintln!("refinement {level}: {} tets, std {:.5}, E_V / optimum {ratio:.6}", m.tets.len(), r.stretch_std);
        assert_eq!(r.folded_tets, 0, "refinement {level}");
        assert!(ratio >= 1.0 && ratio <= [1.03, 1.009, 1.003][level], "refinement {level}: E_V / optimum {ratio}");
        stds.push(r.stretch_std);
        m = refine(&m);
    }
    assert!(stds.windows(2).all(|w| w[1] * 1.6 < w[0]), "std does not fall with refinement: {stds:?}");
    assert!(stds[2] < 0.06, "{stds:?}");
}
