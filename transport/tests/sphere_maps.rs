//! Checks of the spherical maps (`monge_transport::sphere`): SEM figures on the surfaces of `data/`, monotone
//! energy/cost logs, the optimal rotation against a known rotation, stereographic round trips, typed errors.

use monge_geometry::{io::read_mesh, mesh::Mesh, mesh::TriMesh};
use monge_transport::sphere::*;

fn surface(name: &str) -> TriMesh {
    match read_mesh(std::path::Path::new(&format!("{}/../data/surfaces/{name}.obj", env!("CARGO_MANIFEST_DIR"))))
        .unwrap()
    {
        Mesh::Surface(m) => m,
        _ => panic!(),
    }
}

#[test]
fn sem_is_nearly_area_preserving_on_the_data_surfaces() {
    // name, bound on the area-ratio std, bound on the energy excess (measured 0.0050/3.1e-4, 0.0055/3.7e-4,
    // 0.0175/2.8e-3, 0.0114/1.6e-3).
    for (name, std_bound, excess_bound) in [
        ("icosphere_162", 0.006, 5e-4),
        ("ellipsoid_642", 0.007, 5e-4),
        ("maxplanck_9k", 0.02, 4e-3),
        ("david_head_10k", 0.013, 2e-3),
    ] {
        let m = surface(name);
        let r = map_to_sphere(&m, &SphereOptions::default()).unwrap();
        eprintln!("{name}: std {:.4} excess {:.2e} folded {}", r.stretch_std, r.energy_excess, r.folded_triangles);
        assert_eq!(r.folded_triangles, 0, "{name}");
        assert!(r.stretch_std <= std_bound, "{name}: std {}", r.stretch_std);
        assert!(r.energy_excess >= 0.0 && r.energy_excess <= excess_bound, "{name}: excess {}", r.energy_excess);
        assert!(r.positions.iter().all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-12));
        // Each stage's energy log never rises.
        for stage in ["cem", "sem"] {
            let e: Vec<f64> = r.history.iter().filter(|h| h.stage == stage).map(|h| h.energy).collect();
            assert!(e.windows(2).all(|w| w[1] <= w[0]), "{name} {stage}: {e:?}");
        }
    }
}

#[test]
fn aomt_lowers_the_transport_cost_monotonically() {
    let m = surface("ellipsoid_642");
    let sem = map_to_sphere(&m, &SphereOptions::default()).unwrap();
    let aomt = map_to_sphere(&m, &SphereOptions { method: SphereMethod::Aomt, ..Default::default() }).unwrap();
    let c: Vec<f64> = aomt.history.iter().filter(|h| h.stage == "aomt").map(|h| h.cost).collect();
    eprintln!("SEM cost {:.5}, AOMT costs {c:?}", sem.transport_cost);
    assert!(c.len() >= 2, "AOMT made no step");
    assert!(c.windows(2).all(|w| w[1] < w[0]));
    assert!(aomt.transport_cost < sem.transport_cost);
    assert!(aomt.stretch_std < 0.02, "AOMT stays area-preserving: std {}", aomt.stretch_std);
    assert_eq!(aomt.folded_triangles, 0);
}

/// AOMT flips triangles on spot, blub and david_head_10k (measured raw: 17, 14, 5); the default unfolding leaves
/// none, recounted here by the exact orientation seen from the centre, with few vertices moved (measured 124, 134,
/// 55), all still on the sphere, and the area-ratio std within 5% of the raw map's (measured 0.1979 -> 0.1922,
/// 0.1529 -> 0.1544, 0.0856 -> 0.0841). Without unfolding the raw map is returned unchanged.
#[test]
fn unfolding_removes_the_flipped_triangles_of_aomt() {
    for (name, raw) in [("spot", 17), ("blub", 14), ("david_head_10k", 5)] {
        let m = surface(name);
        let opts = SphereOptions { method: SphereMethod::Aomt, ..Default::default() };
        let r = map_to_sphere(&m, &opts).unwrap();
        let u = r.unfold.as_ref().expect("unfolding is on by default");
        eprintln!(
            "{name}: {} -> {} flipped, std {:.4} -> {:.4}, {} vertices moved (at most {:.3}) in {:.2} s",
            r.folded_triangles_raw,
            r.folded_triangles,
            r.stretch_raw.1,
            r.stretch_std,
            u.moved_vertices,
            u.max_displacement,
            u.seconds
        );
        assert!(r.folded_triangles_raw.abs_diff(raw) <= 2 + raw / 5, "{name}: raw {}", r.folded_triangles_raw);
        assert_eq!((r.folded_triangles, u.folded_before, u.folded_after), (0, r.folded_triangles_raw, 0), "{name}");
        let flipped = m
            .triangles
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|v| r.positions[v as usize]);
                monge_predicates::orient3d([0.0; 3], a, b, c) != monge_predicates::Sign::Negative
            })
            .count();
        assert_eq!(flipped, 0, "{name}");
        assert!(u.moved_vertices > 0 && u.moved_vertices < m.vertices.len() / 10, "{name}: {} moved", u.moved_vertices);
        assert!(r.positions.iter().all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs() < 1e-12));
        assert!(r.stretch_std <= 1.05 * r.stretch_raw.1, "{name}: std {} against {}", r.stretch_std, r.stretch_raw.1);
        let raw_map = map_to_sphere(&m, &SphereOptions { unfold: None, ..opts }).unwrap();
        assert!(raw_map.unfold.is_none());
        assert_eq!(raw_map.folded_triangles, r.folded_triangles_raw);
        assert_eq!((raw_map.stretch_mean, raw_map.stretch_std), r.stretch_raw);
    }
}

#[test]
fn optimal_rotation_recovers_a_known_rotation() {
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let rz = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let (c2, s2) = (1.1f64.cos(), 1.1f64.sin());
    let rx = [[1.0, 0.0, 0.0], [0.0, c2, -s2], [0.0, s2, c2]];
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        r
    };
    let r = mul(rz, rx);
    let pts: Vec<[f64; 3]> = (0..50)
        .map(|i| {
            let t = i as f64;
            [t.sin(), (1.3 * t).cos(), (0.7 * t).sin() * 0.5]
        })
        .collect();
    let img: Vec<[f64; 3]> = pts.iter().map(|p| [0, 1, 2].map(|i| (0..3).map(|k| r[i][k] * p[k]).sum())).collect();
    let m: Vec<f64> = (0..50).map(|i| 1.0 + (i % 3) as f64).collect();
    let got = optimal_rotation(&pts, &img, &m);
    for i in 0..3 {
        for j in 0..3 {
            assert!((got[i][j] - r[i][j]).abs() < 1e-12, "{got:?} vs {r:?}");
        }
    }
    // A reflection is never returned: mirrored targets give det +1.
    let mirrored: Vec<[f64; 3]> = img.iter().map(|p| [p[0], p[1], -p[2]]).collect();
    let q = optimal_rotation(&pts, &mirrored, &m);
    let det = q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0])
        + q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
    assert!((det - 1.0).abs() < 1e-12);
}

#[test]
fn stereographic_round_trip() {
    for &p in &[[0.6, 0.0, 0.8], [0.0, -0.6, -0.8], [0.48, 0.64, 0.6]] {
        for north in [true, false] {
            let q = inverse_stereographic(stereographic(p, north), north);
            assert!((0..3).all(|k| (q[k] - p[k]).abs() < 1e-15), "{p:?} {north}");
        }
    }
    // Switching hemispheres is the inversion z -> z / |z|^2.
    let p = [0.48, 0.64, 0.6];
    let (n, s) = (stereographic(p, true), stereographic(p, false));
    let r2 = n[0] * n[0] + n[1] * n[1];
    assert!((s[0] - n[0] / r2).abs() < 1e-15 && (s[1] - n[1] / r2).abs() < 1e-15);
}

#[test]
fn bad_surfaces_give_typed_errors() {
    let o = SphereOptions::default();
    let torus = TriMesh::torus(12, 8);
    assert_eq!(map_to_sphere(&torus, &o).unwrap_err(), SphereError::Genus { genus: 1, euler: 0 });
    let ico = surface("icosphere_162");
    // Two copies: two components.
    let mut two = ico.clone();
    let n = ico.vertices.len() as u32;
    two.vertices.extend(ico.vertices.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    two.triangles.extend(ico.triangles.iter().map(|t| t.map(|v| v + n)));
    assert!(matches!(map_to_sphere(&two, &o).unwrap_err(), SphereError::Components { count: 2, .. }));
    // A hole: an open surface.
    let mut open = ico.clone();
    open.triangles.pop();
    assert!(matches!(
        map_to_sphere(&open, &o).unwrap_err(),
        SphereError::NotClosedManifold { count: 3, first_count: 1, .. }
    ));
    // One flipped triangle.
    let mut flip = ico.clone();
    flip.triangles[0].swap(1, 2);
    assert!(matches!(map_to_sphere(&flip, &o).unwrap_err(), SphereError::Orientation { .. }));
    // Two spheres glued at one vertex: a non-manifold vertex (vertex 0).
    let mut pinch = two.clone();
    for t in pinch.triangles.iter_mut().skip(ico.triangles.len()) {
        for v in t.iter_mut() {
            if *v == n {
                *v = 0;
            }
        }
    }
    pinch.vertices[n as usize] = [9.0, 9.0, 9.0];
    let mut pinch =
        TriMesh { vertices: pinch.vertices.clone(), triangles: pinch.triangles.clone(), ..Default::default() };
    // Drop the orphaned copy of vertex 0 by moving the last vertex into its slot.
    let last = pinch.vertices.len() as u32 - 1;
    pinch.vertices[n as usize] = pinch.vertices[last as usize];
    pinch.vertices.pop();
    for t in pinch.triangles.iter_mut() {
        for v in t.iter_mut() {
            if *v == last {
                *v = n;
            }
        }
    }
    assert_eq!(map_to_sphere(&pinch, &o).unwrap_err(), SphereError::NonManifoldVertex { vertex: 0 });
    assert_eq!(map_to_sphere(&TriMesh::default(), &o).unwrap_err(), SphereError::Empty);
}
