//! `monge sdot`, `quantize` and `remesh`, run as a user would: one JSON object with the stable fields, files
//! written into --out (never overwritten without --force), one-line errors with a non-zero exit (`register`:
//! tests/register_cli.rs).

use std::path::PathBuf;
use std::process::Command;

fn monge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_monge")).args(args).output().expect("run monge")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("monge-ot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const FIELDS: [&str; 8] =
    ["newton_iterations", "residual_max", "residual_l2", "min_cell_mass", "transport_cost", "seconds", "n_sites", "n_simplices"];

fn json(out: &std::process::Output) -> serde_json::Map<String, serde_json::Value> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 1, "exactly one JSON line: {stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    v.as_object().unwrap().clone()
}

#[test]
fn sdot_on_the_square_reports_the_stable_fields_and_writes_files() {
    let dir = tmp("sdot");
    let pts = dir.join("points.txt");
    // A 6 x 6 grid in 2D (`x y` lines): the solution has equal weights.
    let text: String = (0..36).map(|i| format!("{} {}\n", (i % 6) as f64 / 6.0 + 1.0 / 12.0, (i / 6) as f64 / 6.0 + 1.0 / 12.0)).collect();
    std::fs::write(&pts, text).unwrap();
    let out_dir = dir.join("out");
    let args = ["sdot", "--source", "builtin:square", "--target", pts.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--json"];
    let r = json(&monge(&args));
    for f in FIELDS {
        assert!(r.contains_key(f), "missing field {f}");
    }
    assert_eq!(r["n_sites"], 36);
    assert_eq!(r["n_simplices"], 2);
    assert!(r["residual_l2"].as_f64().unwrap() <= 1e-6);
    let h2 = 1.0 / 36.0;
    assert!((r["transport_cost"].as_f64().unwrap() - h2 / 6.0).abs() < 1e-12);
    for f in ["weights.txt", "masses.txt", "centroids.txt", "cells.ply", "points.ply", "convergence.svg", "cells.svg"] {
        assert!(out_dir.join(f).metadata().unwrap().len() > 0, "{f}");
    }
    let svg = std::fs::read_to_string(out_dir.join("convergence.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("polyline"));
    // A second run refuses to overwrite, with a one-line cause.
    let again = monge(&args);
    assert!(!again.status.success());
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("--force") && err.trim().lines().count() == 1, "{err}");
    let mut forced = args.to_vec();
    forced.push("--force");
    assert!(monge(&forced).status.success());
}

#[test]
fn sdot_errors_are_one_line() {
    let dir = tmp("errors");
    let pts = dir.join("dup.txt");
    std::fs::write(&pts, "0.1 0.2\n0.5 0.5\n0.1 0.2\n").unwrap();
    let out = monge(&["sdot", "--source", "builtin:square", "--target", pts.to_str().unwrap(), "--no-merge"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("target points 0 and 2 coincide") && err.trim().lines().count() == 1, "{err}");
    // By default they are merged, their masses summed, and the run says so.
    let out = monge(&["sdot", "--source", "builtin:square", "--target", pts.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["merged_targets"], 1);
    assert_eq!(report["stages"][0]["kind"], "direct");
    let masses = dir.join("m.txt");
    std::fs::write(&pts, "0.1 0.2\n0.5 0.5\n").unwrap();
    std::fs::write(&masses, "1\n0\n").unwrap();
    let out = monge(&["sdot", "--source", "builtin:square", "--target", pts.to_str().unwrap(), "--masses", masses.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not positive"));
    let out = monge(&["sdot", "--source", "/nonexistent.obj", "--target", pts.to_str().unwrap()]);
    assert!(!out.status.success());
}

#[test]
fn quantize_on_the_torus_lowers_the_transport_cost() {
    let dir = tmp("quantize");
    let out_dir = dir.join("q");
    let r = json(&monge(&["quantize", "-n", "300", "--iters", "2", "--out", out_dir.to_str().unwrap(), "--json"]));
    for f in FIELDS {
        assert!(r.contains_key(f), "missing field {f}");
    }
    assert_eq!(r["n_sites"], 300);
    let steps = r["lloyd"].as_array().unwrap();
    assert_eq!(steps.len(), 2);
    let costs: Vec<f64> = steps.iter().map(|s| s["transport_cost"].as_f64().unwrap()).collect();
    println!("Lloyd W2^2: {costs:?}, final {}", r["transport_cost"]);
    // Lloyd's iteration decreases the quantization energy (up to the projection onto the surface).
    assert!(r["transport_cost"].as_f64().unwrap() < costs[0]);
    assert!(out_dir.join("quantized_points.txt").exists() && out_dir.join("cells.svg").exists());
}

#[test]
fn remesh_of_the_torus_is_a_closed_manifold_near_the_input() {
    let dir = tmp("remesh");
    let out_dir = dir.join("r");
    let r = json(&monge(&["remesh", "--mesh", "builtin:torus", "-n", "500", "--out", out_dir.to_str().unwrap(), "--json"]));
    let q = r["quality"].as_object().unwrap();
    println!("{q:?}");
    assert_eq!(q["vertices"], 500);
    assert!(q["manifold"].as_bool().unwrap());
    assert!(q["closed"].as_bool().unwrap());
    assert_eq!(q["genus"], 1);
    assert!(q["hausdorff_relative"].as_f64().unwrap() < 0.05);
    assert!(out_dir.join("remeshed.obj").exists());
}

