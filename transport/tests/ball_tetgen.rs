//! A stress mesh for the ball map's unfolding (issue 37): a star-shaped surface with six deep lobes, meshed by
//! TetGen in the test (Debian's `tetgen`, installed by `.ci/setup`), mapped by VSEM and VOMT with the default
//! unfolding: no folded tet may remain.

mod ball_common;

use monge_geometry::{io::read_mesh, mesh::Mesh};
use monge_transport::volume::*;
use std::collections::HashMap;
use std::process::Command;

/// The icosahedron subdivided `levels` times, its vertices on the unit sphere.
fn icosphere(levels: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .to_vec();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let unit = |p: [f64; 3]| {
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    v.iter_mut().for_each(|p| *p = unit(*p));
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(4 * f.len());
        for tri in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (pa, pb) = (v[a as usize], v[b as usize]);
                    v.push(unit([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                    (v.len() - 1) as u32
                });
            }
            next.extend([[tri[0], m[0], m[2]], [tri[1], m[1], m[0]], [tri[2], m[2], m[1]], m]);
        }
        f = next;
    }
    (v, f)
}

#[test]
fn a_tetgen_mesh_of_a_six_lobed_star_maps_without_folds() {
    assert!(
        Command::new("tetgen").arg("-h").output().is_ok(),
        "this test needs TetGen on the PATH (Debian's tetgen package; `bash .ci/setup` installs it)"
    );
    let (sphere, tris) = icosphere(4);
    // r(x) = 0.3 + 1.2 sum_i max(0, x . d_i)^10 over the six axis directions: six fingers five times as long as the
    // core's radius, joined by narrow necks (a radial graph, so the surface stays star-shaped and closed).
    let lobes =
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let surface: Vec<[f64; 3]> = sphere
        .iter()
        .map(|x| {
            let r = 0.3
                + 1.2 * lobes.iter().map(|d| (x[0] * d[0] + x[1] * d[1] + x[2] * d[2]).max(0.0).powi(10)).sum::<f64>();
            x.map(|c| r * c)
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("monge_tetgen_star_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let off = dir.join("star.off");
    let mut text = format!("OFF\n{} {} 0\n", surface.len(), tris.len());
    surface.iter().for_each(|p| text += &format!("{} {} {}\n", p[0], p[1], p[2]));
    tris.iter().for_each(|t| text += &format!("3 {} {} {}\n", t[0], t[1], t[2]));
    std::fs::write(&off, text).unwrap();
    // Quality 1.4, volume bound 1e-3: about 110k tets (measured raw folds: VSEM 77, VOMT 95; none after, 1.4 s of
    // unfolding each).
    let out = Command::new("tetgen").arg("-pq1.4a1e-3Q").arg(&off).output().unwrap();
    assert!(out.status.success(), "tetgen failed: {}", String::from_utf8_lossy(&out.stderr));
    let Mesh::Volume(m) = read_mesh(&dir.join("star.1.node")).unwrap() else { panic!("not a tet mesh") };
    for method in [BallMethod::Vsem, BallMethod::Vomt] {
        let r = map_to_ball(&m, &BallOptions { method, ..Default::default() }).unwrap();
        let u = r.unfold.as_ref().expect("unfolding is on by default");
        eprintln!(
            "{method:?} on {} tets: {} folded raw, {} after ({} vertices moved in {:.2} s); stretch std {:.4} -> {:.4}, \
             E_V {:.4}",
            m.tets.len(),
            r.folded_tets_raw,
            r.folded_tets,
            u.moved_vertices,
            u.seconds,
            r.stretch_raw.1,
            r.stretch_std,
            r.energy
        );
        let recount = ball_common::exact_folds(&r.mesh.tets, &r.positions);
        assert!(r.folded_tets_raw >= 20, "{method:?}: only {} raw folds, no stress", r.folded_tets_raw);
        assert_eq!((r.folded_tets, recount), (0, 0), "{method:?}");
        assert!(r.positions.iter().all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= 1.0 + 1e-9));
    }
    std::fs::remove_dir_all(&dir).ok();
}
