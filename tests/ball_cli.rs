//! `monge ball` and `monge sphere`, run as a user would: one JSON object with the stable fields, the
//! files in `--out`, refusal to overwrite without `--force`, one-line errors with a non-zero exit code.

use monge_geometry::io::read_mesh;
use monge_geometry::mesh::Mesh;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

fn monge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_monge")).args(args).output().expect("run monge")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("monge-ball-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn json(out: &std::process::Output) -> serde_json::Map<String, serde_json::Value> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 1, "exactly one JSON line: {stdout}");
    serde_json::from_str::<serde_json::Value>(&stdout).unwrap().as_object().unwrap().clone()
}

const BALL_FIELDS: [&str; 11] = [
    "method",
    "iterations",
    "stretch_mean",
    "stretch_std",
    "energy",
    "folded_tets",
    "transport_cost",
    "seconds",
    "n_tets",
    "n_vertices",
    "history",
];

/// The unfolding stage (issue 37): spot_18k's raw VSEM map folds about 90 tets; by default none is left, the raw
/// figures are reported beside the final ones, and `--no-unfold` gives the raw map back.
#[test]
fn ball_unfolds_by_default_and_not_with_no_unfold() {
    let mesh = data().join("tets/spot_18k.node");
    let v = json(&monge(&["ball", "--mesh", mesh.to_str().unwrap(), "--json"]));
    let raw = v["folded_tets_raw"].as_u64().unwrap();
    assert!(raw > 50, "{raw} raw folds");
    assert_eq!(v["folded_tets"], 0);
    assert_eq!(v["unfold"]["folded_before"].as_u64(), Some(raw));
    assert_eq!(v["unfold"]["folded_after"], 0);
    assert!(v["unfold"]["moved_vertices"].as_u64().unwrap() > 0);
    let (std, std_raw) = (v["stretch_std"].as_f64().unwrap(), v["stretch_std_raw"].as_f64().unwrap());
    assert!(std <= 1.1 * std_raw, "stretch std {std} against the raw {std_raw}");
    let w = json(&monge(&["ball", "--mesh", mesh.to_str().unwrap(), "--json", "--no-unfold"]));
    assert_eq!(w["folded_tets"].as_u64(), Some(raw));
    assert_eq!(w["folded_tets_raw"].as_u64(), Some(raw));
    assert!(w["unfold"].is_null());
    assert_eq!(w["stretch_std"], v["stretch_std_raw"]);
}

#[test]
fn ball_vsem_and_vomt_report_and_files() {
    let mesh = data().join("tets/ellipsoid_ball.node");
    let dir = tmp("vsem");
    let out = monge(&["ball", "--mesh", mesh.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--json"]);
    let v = json(&out);
    for f in BALL_FIELDS {
        assert!(v.contains_key(f), "missing field {f}");
    }
    assert_eq!(v["method"], "vsem");
    assert_eq!(v["iterations"], 5);
    assert_eq!(v["n_tets"], 2916);
    assert_eq!(v["folded_tets"], 0);
    assert!((v["energy"].as_f64().unwrap() - 6.18403).abs() < 1e-3);
    assert_eq!(v["history"].as_array().unwrap().len(), 6);
    for f in ["ball.vtu", "ball.mesh", "report.json", "ball.svg"] {
        assert!(dir.join(f).exists(), "{f} not written");
    }
    // The MEDIT file reads back as the image mesh: inside the unit ball.
    let Mesh::Volume(img) = read_mesh(&dir.join("ball.mesh")).unwrap() else { panic!() };
    assert_eq!(img.tets.len(), 2916);
    assert!(img.vertices.iter().all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= 1.0 + 1e-9));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E_V"), "human summary on stderr");
    // No overwrite without --force.
    let again = monge(&["ball", "--mesh", mesh.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(!again.status.success());
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("exists"), "{err}");
    let forced = monge(&[
        "ball",
        "--mesh",
        mesh.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--force",
        "--method",
        "vomt",
        "--json",
    ]);
    let v = json(&forced);
    assert_eq!(v["method"], "vomt");
    assert!(v["transport_cost"].as_f64().unwrap() < 0.1247);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ball_errors_are_one_line() {
    let surf = data().join("surfaces/spot.obj");
    let out = monge(&["ball", "--mesh", surf.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("not a tet mesh"), "{err}");
    let out = monge(&["ball", "--mesh", "/nonexistent.node"]);
    assert!(!out.status.success());
}

#[test]
fn sphere_sem_and_aomt_report_and_files() {
    let mesh = data().join("surfaces/ellipsoid_642.obj");
    let dir = tmp("sphere");
    let v = json(&monge(&["sphere", "--mesh", mesh.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--json"]));
    for f in [
        "method",
        "iterations",
        "stretch_mean",
        "stretch_std",
        "energy",
        "folded_triangles",
        "folded_triangles_raw",
        "stretch_mean_raw",
        "stretch_std_raw",
        "transport_cost",
        "seconds",
        "n_triangles",
        "n_vertices",
        "history",
    ] {
        assert!(v.contains_key(f), "missing field {f}");
    }
    assert_eq!(v["method"], "sem");
    assert_eq!(v["folded_triangles"], 0);
    assert!(v["stretch_std"].as_f64().unwrap() < 0.01);
    for f in ["sphere.ply", "report.json", "sphere.svg"] {
        assert!(dir.join(f).exists(), "{f} not written");
    }
    let a = json(&monge(&["sphere", "--mesh", mesh.to_str().unwrap(), "--method", "aomt", "--json"]));
    assert_eq!(a["method"], "aomt");
    assert!(a["transport_cost"].as_f64().unwrap() <= v["transport_cost"].as_f64().unwrap());
    // AOMT flips triangles on spot: unfolded by default, kept with --no-unfold.
    let spot = data().join("surfaces/spot.obj");
    let run = |extra: &[&str]| {
        json(&monge(&[&["sphere", "--mesh", spot.to_str().unwrap(), "--method", "aomt", "--json"][..], extra].concat()))
    };
    let (unfolded, raw) = (run(&[]), run(&["--no-unfold"]));
    assert!(raw["folded_triangles"].as_u64().unwrap() > 0 && raw["unfold"].is_null(), "{raw:?}");
    assert_eq!(raw["folded_triangles"], raw["folded_triangles_raw"]);
    assert_eq!(
        (&unfolded["folded_triangles"], &unfolded["folded_triangles_raw"]),
        (&0.into(), &raw["folded_triangles"])
    );
    assert!(unfolded["unfold"]["moved_vertices"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).ok();
}
