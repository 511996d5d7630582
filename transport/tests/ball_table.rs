//! The test-checked table of the issue: 5 VSEM iterations (Algorithm 4.1, the paper's practical K = 5) on the
//! tet meshes of `data/tets`, with E_V, the stretch (local volume ratio) mean and std, and folded tets, plus the
//! targets on the ball-like meshes (maxplanck_92k, david_head_80k): E_V within 1% of 2 pi, stretch std <= 0.12, at
//! most 0.02% folded tets. brain_104k and blub_48k (deep folds) are recorded as they come out, not special-cased.
//! That table is of the raw map (`unfold: None`); the second one is of the default pipeline, which unfolds it
//! (issue 37): no folded tet on any of them, and on the ball-like meshes E_V and the stretch std kept near the raw
//! map's.

mod ball_common;

use monge_geometry::{io::read_mesh, mesh::Mesh};
use monge_transport::volume::{map_to_ball, BallOptions};

/// name, tets, E_V, stretch mean, stretch std, folded tets (measured with this code, 5 VSEM iterations).
const TABLE: [(&str, usize, f64, f64, f64, usize); 8] = [
    ("icosphere_ball", 515, 5.86518, 0.99997, 0.00365, 0),
    ("ellipsoid_ball", 2916, 6.18403, 0.99718, 0.05185, 0),
    ("spot_18k", 18339, 6.69348, 1.03387, 0.35910, 90),
    ("spot_45k", 45412, 6.46352, 1.00355, 0.23701, 115),
    ("maxplanck_92k", 91545, 6.29669, 0.99677, 0.11681, 8),
    ("david_head_80k", 80099, 6.31505, 0.99361, 0.11562, 5),
    ("blub_48k", 46756, 7.94063, 1.47331, 2.01686, 1407),
    ("brain_104k", 103003, 7.50391, 0.97600, 0.51505, 1046),
];

#[test]
fn vsem_table_on_the_data_meshes() {
    let mut failures = Vec::new();
    for (name, n_tets, e, mean, std, folded) in TABLE {
        let Mesh::Volume(m) =
            read_mesh(std::path::Path::new(&format!("{}/../data/tets/{name}.node", env!("CARGO_MANIFEST_DIR"))))
                .unwrap()
        else {
            panic!("{name}: not a tet mesh")
        };
        let r = map_to_ball(&m, &BallOptions { unfold: None, ..Default::default() }).unwrap();
        println!(
            "    (\"{name}\", {}, {:.5}, {:.5}, {:.5}, {}),",
            r.mesh.tets.len(),
            r.energy,
            r.stretch_mean,
            r.stretch_std,
            r.folded_tets
        );
        let ok = r.mesh.tets.len() == n_tets
            && (r.energy - e).abs() <= 1e-4 * e
            && (r.stretch_mean - mean).abs() <= 1e-3
            && (r.stretch_std - std).abs() <= 2e-3
            && r.folded_tets.abs_diff(folded) <= 2 + folded / 10;
        if !ok {
            failures.push(name);
        }
        if name == "maxplanck_92k" || name == "david_head_80k" {
            let two_pi = 2.0 * std::f64::consts::PI;
            assert!((r.energy - two_pi).abs() <= 0.01 * two_pi, "{name}: E_V {} not within 1% of 2 pi", r.energy);
            assert!(r.stretch_std <= 0.12, "{name}: stretch std {}", r.stretch_std);
            assert!(r.folded_tets as f64 <= 2e-4 * r.mesh.tets.len() as f64, "{name}: {} folded tets", r.folded_tets);
        }
    }
    assert!(failures.is_empty(), "figures differ from the table for {failures:?}");
}

/// name, folded tets after unfolding, stretch std after unfolding (measured with this code, 5 VSEM iterations,
/// the default unfolding). On blub_48k and brain_104k (over a thousand raw folds) the unfolded stretch depends on
/// the path the barrier descent takes through many moved vertices, and so on rounding in the linear solves: the
/// move from faer 0.22 to 0.24 changed blub's from 1.976 to 1.944. Those two rows are checked to 3%, the
/// ball-like meshes to 2e-3.
const UNFOLDED: [(&str, usize, f64); 8] = [
    ("icosphere_ball", 0, 0.00365),
    ("ellipsoid_ball", 0, 0.05185),
    ("spot_18k", 0, 0.38660),
    ("spot_45k", 0, 0.24450),
    ("maxplanck_92k", 0, 0.11950),
    ("david_head_80k", 0, 0.11660),
    ("blub_48k", 0, 1.94401),
    ("brain_104k", 0, 0.56164),
];

#[test]
fn unfolded_table_on_the_data_meshes() {
    let mut failures = Vec::new();
    for ((name, folded, std), (raw_name, _, raw_e, _, raw_std, raw_folded)) in UNFOLDED.into_iter().zip(TABLE) {
        assert_eq!(name, raw_name);
        let Mesh::Volume(m) =
            read_mesh(std::path::Path::new(&format!("{}/../data/tets/{name}.node", env!("CARGO_MANIFEST_DIR"))))
                .unwrap()
        else {
            panic!("{name}: not a tet mesh")
        };
        let r = map_to_ball(&m, &BallOptions::default()).unwrap();
        let u = r.unfold.as_ref().expect("unfolding is on by default");
        println!(
            "    (\"{name}\", {}, {:.5}),  // raw {} folded, std {:.5}; E_V {:.5} (raw {:.5}); {} vertices moved in {:.2} s",
            r.folded_tets, r.stretch_std, r.folded_tets_raw, r.stretch_raw.1, r.energy, raw_e, u.moved_vertices, u.seconds
        );
        // The raw figures are the first table's; the exact fold count is recounted from the positions.
        assert_eq!(r.folded_tets_raw, u.folded_before);
        assert_eq!(r.folded_tets, u.folded_after);
        let recount = ball_common::exact_folds(&r.mesh.tets, &r.positions);
        assert_eq!(recount, r.folded_tets, "{name}");
        let chaotic = name == "brain_104k" || name == "blub_48k";
        let std_tolerance = if chaotic { 0.03 * std } else { 2e-3 };
        let ok = r.folded_tets == folded
            && (r.stretch_std - std).abs() <= std_tolerance
            && r.folded_tets_raw.abs_diff(raw_folded) <= 2 + raw_folded / 10;
        if !ok {
            failures.push(name);
        }
        if raw_folded == 0 {
            assert_eq!(u.moved_vertices, 0, "{name}: a map without folds is left alone");
        }
        assert_eq!(r.folded_tets, 0, "{name}");
        if !chaotic {
            assert!(r.stretch_std <= 1.1 * raw_std, "{name}: stretch std {} against the raw {raw_std}", r.stretch_std);
            assert!(r.energy <= 1.01 * raw_e, "{name}: E_V {} against the raw {raw_e}", r.energy);
        }
        if name == "maxplanck_92k" || name == "david_head_80k" {
            let two_pi = 2.0 * std::f64::consts::PI;
            assert!((r.energy - two_pi).abs() <= 0.01 * two_pi, "{name}: E_V {} not within 1% of 2 pi", r.energy);
        }
    }
    assert!(failures.is_empty(), "figures differ from the table for {failures:?}");
}
