//! BVH queries against brute force: same element (ties to the smallest id), bit-identical figures.

mod common;

use common::{data_dir, grid_cube};
use monge_geometry::bvh::{PointIndex, TetBvh, TriangleBvh};
use monge_geometry::io::read_mesh;
use monge_geometry::mesh::{Mesh, TetMesh, TriMesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn surface() -> TriMesh {
    match read_mesh(&data_dir().join("surfaces/spot.obj")).unwrap() {
        Mesh::Surface(m) => m,
        _ => unreachable!(),
    }
}

fn tets() -> TetMesh {
    match read_mesh(&data_dir().join("tets/spot_18k.ele")).unwrap() {
        Mesh::Volume(m) => m,
        _ => unreachable!(),
    }
}

fn random_point(rng: &mut ChaCha8Rng, lo: [f64; 3], hi: [f64; 3], margin: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| rng.gen_range(lo[k] - margin..hi[k] + margin))
}

#[test]
fn closest_point_matches_brute_force() {
    let m = surface();
    let bvh = TriangleBvh::new(&m);
    let (lo, hi) = m.bounding_box().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut queries: Vec<[f64; 3]> = (0..400).map(|_| random_point(&mut rng, lo, hi, 0.5)).collect();
    queries.extend(m.vertices.iter().step_by(97).copied()); // ties between the triangles of a vertex
    queries.push([1e3, -2e3, 5e2]);
    for q in queries {
        let a = bvh.closest_point(q).unwrap();
        let b = bvh.closest_point_brute(q).unwrap();
        assert_eq!(a, b, "query {q:?}");
        assert!((a.barycentric.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
    // At a vertex the distance is exactly zero.
    let v = m.vertices[5];
    assert_eq!(bvh.closest_point(v).unwrap().dist2, 0.0);
    assert!(TriangleBvh::new(&TriMesh::default()).closest_point([0.0; 3]).is_none());
}

#[test]
fn point_location_matches_brute_force_and_is_exact_on_shared_faces() {
    let m = tets();
    let bvh = TetBvh::new(&m);
    let (lo, hi) = m.bounding_box().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut inside = 0;
    for _ in 0..300 {
        let q = random_point(&mut rng, lo, hi, 0.1);
        let a = bvh.locate(q);
        assert_eq!(a, bvh.locate_brute(q), "query {q:?}");
        inside += a.is_some() as usize;
    }
    assert!(inside > 30, "{inside}");
    // Vertices lie in many closed tets: the smallest id wins, as in the scan.
    for v in m.vertices.iter().step_by(211) {
        let a = bvh.locate(*v).unwrap();
        assert_eq!(Some(a), bvh.locate_brute(*v));
        assert!(a.barycentric.contains(&1.0));
    }
    // On a grid cube with integer coordinates, a point on a shared face is in both tets, exactly.
    let mut g = grid_cube(2);
    g.repair_orientation();
    let gb = TetBvh::new(&g);
    for q in [[0.5, 0.5, 0.5], [1.0, 1.0, 1.0], [1.0, 0.25, 0.75], [2.0, 2.0, 2.0], [0.0, 0.0, 0.0]] {
        let a = gb.locate(q).unwrap();
        assert_eq!(Some(a), gb.locate_brute(q));
        let all: Vec<u32> = (0..g.tets.len() as u32).filter(|&t| gb.contains(t, q)).collect();
        assert_eq!(a.tet, all[0]);
    }
    assert!(gb.locate([2.0, 2.0, 2.0 + 1e-300]).is_none() || gb.locate([2.0, 2.0, 2.0 + f64::EPSILON * 2.0]).is_none());
    assert!(gb.locate([2.0, 2.0, 2.0000000000000004]).is_none());
}

#[test]
fn ray_casts_match_brute_force() {
    let t = tets();
    let m = t.boundary().mesh;
    let bvh = TriangleBvh::new(&m);
    let inside = TetBvh::new(&t);
    let (lo, hi) = m.bounding_box().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut hits, mut origins_inside) = (0, 0);
    for _ in 0..300 {
        let o = random_point(&mut rng, lo, hi, 0.0);
        let d = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
        let a = bvh.ray_cast(o, d, f64::INFINITY);
        assert_eq!(a, bvh.ray_cast_brute(o, d, f64::INFINITY), "ray {o:?} {d:?}");
        hits += a.is_some() as usize;
        // Independent oracle: a ray from inside a closed surface must leave through it.
        if inside.locate(o).is_some() {
            origins_inside += 1;
            assert!(a.is_some(), "ray from inside {o:?} missed");
        }
    }
    assert!(origins_inside > 30 && hits >= origins_inside, "{origins_inside} {hits}");
    // Axis-aligned rays (zero direction components) too.
    for d in [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]] {
        let a = bvh.ray_cast([0.0; 3], d, f64::INFINITY);
        assert!(a.is_some());
        assert_eq!(a, bvh.ray_cast_brute([0.0; 3], d, f64::INFINITY));
    }
    assert!(bvh.ray_cast([0.0; 3], [1.0, 0.0, 0.0], 1e-6).is_none());
}

#[test]
fn nearest_neighbours_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let pts: Vec<[f64; 3]> = (0..2000).map(|_| random_point(&mut rng, [0.0; 3], [1.0; 3], 0.0)).collect();
    let idx = PointIndex::new(&pts);
    let d2 = |a: [f64; 3], b: [f64; 3]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
    for _ in 0..200 {
        let q = random_point(&mut rng, [0.0; 3], [1.0; 3], 0.2);
        let mut all: Vec<(u32, f64)> = pts.iter().enumerate().map(|(i, p)| (i as u32, d2(q, *p))).collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        assert_eq!(idx.nearest(q), Some(all[0]));
        assert_eq!(idx.k_nearest(q, 5), all[..5].to_vec());
        let r = 0.1;
        let mut w = idx.within(q, r);
        w.sort_by_key(|x| x.0);
        let mut want: Vec<(u32, f64)> = all.iter().copied().filter(|x| x.1 <= r * r).collect();
        want.sort_by_key(|x| x.0);
        assert_eq!(w, want);
    }
}
