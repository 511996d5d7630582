//! `monge spacetime` end to end: PNG and .npy input, `--json` fields, output files, typed one-line errors.

use monge_geometry::io::grid::{self, Grid, GridError};
use monge_transport::spacetime::output::write_png;
use monge_transport::spacetime::Density;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("monge-spacetime-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A `.npy` of these samples, written by the library's writer.
fn write_npy(path: &Path, shape: &[usize], values: &[f64]) -> Result<(), GridError> {
    grid::write_npy(path, &Grid::new(shape.to_vec(), values.to_vec()).expect("values fill the shape"))
}

fn disk_png(path: &Path, n: usize, c: [f64; 2], r: f64) {
    let d = Density::ball(&[n, n], &c, r).unwrap();
    let vmax = d.values.iter().cloned().fold(0.0, f64::max);
    write_png(path, n, n, &d.values, vmax).unwrap();
}

/// A fresh directory holding `a.png` and `b.png`: a disk of radius 0.2 on an `n x n` image, centred at
/// `(0.5, y0)` and `(0.5, y1)`.
fn moved_disk(name: &str, n: usize, y0: f64, y1: f64) -> (PathBuf, PathBuf, PathBuf) {
    let d = tmp(name);
    let (a, b) = (d.join("a.png"), d.join("b.png"));
    disk_png(&a, n, [0.5, y0], 0.2);
    disk_png(&b, n, [0.5, y1], 0.2);
    (d, a, b)
}

/// A run that solved (exit 0) or stopped at its iteration cap (exit 4, the evolving solver's polish and Solver B
/// at their caps): either way its outputs and report are written, and the report's `converged` says which.
fn finished(o: &std::process::Output) {
    let code = o.status.code();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(matches!(code, Some(0) | Some(4)), "exit {code:?}: {stderr}");
    let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert_eq!(v["converged"].as_bool(), Some(code == Some(0)), "{v}");
    assert_eq!(code == Some(4), stderr.contains("not converged"), "{stderr}");
}

fn monge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_monge")).args(args).output().unwrap()
}

/// `monge spacetime --from A --to B --frames 6` and the rest of `args`.
fn spacetime_6_frames(a: &Path, b: &Path, args: &[&str]) -> std::process::Output {
    let head = ["spacetime", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--frames", "6"];
    monge(&[&head[..], args].concat())
}

#[test]
fn png_disk_translation_json_and_outputs() {
    // A disk moved by 6 cells of a 24 x 24 image: W2^2 = 0.0625.
    let (d, a, b) = moved_disk("png", 24, 0.375, 0.625);
    let out = d.join("out");
    let o = spacetime_6_frames(
        &a,
        &b,
        &["--method", "bb", "--iterations", "300", "--out", out.to_str().unwrap(), "--json"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for k in ["action", "w2_squared", "iterations", "continuity_residual", "seconds", "grid"] {
        assert!(v.get(k).is_some(), "missing {k} in {stdout}");
    }
    let w2 = v["w2_squared"].as_f64().unwrap();
    assert!((w2 - 0.0625).abs() < 0.0625 * 0.06, "W2^2 {w2}");
    assert_eq!(v["grid"], serde_json::json!([6, 24, 24]));
    assert!(out.join("frame_0000.png").exists() && out.join("frame_0006.png").exists());
    assert!(out.join("transport.gif").exists() && out.join("swept_surface.vtk").exists());
    // A second run refuses to overwrite.
    let o = spacetime_6_frames(&a, &b, &["--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    // Solver B with a support constraint (a band of allowed rows, as .npy) runs and keeps the continuity equation.
    let mask = d.join("allowed.npy");
    let allowed: Vec<f64> = (0..24 * 24)
        .map(|i| if ((i / 24) as f64 + 0.5) / 24.0 > 0.25 && ((i / 24) as f64 + 0.5) / 24.0 < 0.75 { 1.0 } else { 0.0 })
        .collect();
    write_npy(&mask, &[24, 24], &allowed).unwrap();
    let o = spacetime_6_frames(&a, &b, &["--support-constraint", mask.to_str().unwrap(), "--json"]);
    finished(&o);
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
    assert!(v["continuity_residual"].as_f64().unwrap() < 1e-6);
    assert!(v["w2_squared"].as_f64().unwrap() >= 0.0625 * 0.98);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_inputs_give_one_line_errors() {
    let d = tmp("bad");
    let (a, b, z) = (d.join("a.png"), d.join("b.png"), d.join("zero.npy"));
    disk_png(&a, 16, [0.5, 0.5], 0.2);
    disk_png(&b, 20, [0.5, 0.5], 0.2);
    write_npy(&z, &[16, 16], &vec![0.0; 256]).unwrap();
    let neg = d.join("neg.npy");
    let mut vals = vec![1.0; 256];
    vals[7] = -0.5;
    write_npy(&neg, &[16, 16], &vals).unwrap();
    for (from, to, needle) in [(&a, &b, "same size"), (&a, &z, "zero total mass"), (&neg, &a, "negative")] {
        let o = monge(&["spacetime", "--from", from.to_str().unwrap(), "--to", to.to_str().unwrap(), "--frames", "4"]);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Both evolving methods report their support and write the swept surface; fixed keeps the box. The paper's
/// descent grows its lens-shaped start; the active set (`evolving`) starts from the convex hull, which holds the
/// optimum's support, and certifies the support it finds inside it.
#[test]
fn evolving_reports_its_support_and_fixed_keeps_the_box() {
    let (d, a, b) = moved_disk("evolving", 20, 0.35, 0.65);
    let args = |method: &str| {
        vec![
            "spacetime".to_string(),
            "--from".into(),
            a.to_str().unwrap().into(),
            "--to".into(),
            b.to_str().unwrap().into(),
            "--frames".into(),
            "6".into(),
            "--method".into(),
            method.into(),
            "--json".into(),
        ]
    };
    for method in ["evolving", "evolving-descent"] {
        let out = d.join(method);
        let mut ev = args(method);
        ev.extend(["--out".to_string(), out.to_str().unwrap().to_string()]);
        let o = Command::new(env!("CARGO_BIN_EXE_monge")).args(&ev).output().unwrap();
        finished(&o);
        let v: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
        assert_eq!(v["method"], method);
        let (cells, initial) = (v["support_cells"].as_u64().unwrap(), v["initial_support_cells"].as_u64().unwrap());
        if method == "evolving-descent" {
            assert!(cells > initial, "the lens-shaped start grows: {initial} -> {cells}");
        } else {
            assert!(v["converged"].as_bool().unwrap() && cells > 0, "{v}");
        }
        assert!(v["support_updates"].as_u64().unwrap() >= 1);
        assert!(v["continuity_residual"].as_f64().unwrap() < 1e-6);
        // A shift of 6 cells of 20: W2^2 = 0.09 (the discrete optimum on the evolved support is within 2%).
        let w2 = v["w2_squared"].as_f64().unwrap();
        assert!((w2 - 0.09).abs() < 0.09 * 0.02, "{method}: W2^2 {w2}");
        assert!(out.join("swept_surface.vtk").exists() && out.join("transport.gif").exists());
        assert!(String::from_utf8_lossy(&o.stderr).contains("support:"));
    }
    let o = Command::new(env!("CARGO_BIN_EXE_monge")).args(args("fixed")).output().unwrap();
    finished(&o);
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
    assert_eq!(v["method"], "fixed");
    assert!(v.get("support_cells").is_none());
    let _ = std::fs::remove_dir_all(&d);
}

/// `--support-constraint` as a space-time `.npy` (frames first), `--required`, and the shape error.
#[test]
fn space_time_masks() {
    let (n, frames) = (16, 4);
    let (d, a, b) = moved_disk("masks", n, 0.35, 0.65);
    let run = |extra: &[&str]| {
        let head = ["spacetime", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--frames", "4"];
        monge(&[&head[..], extra, &["--json"]].concat())
    };
    let json = |o: &std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap()
    };
    // Solver A on a fixed support: the box less a wall across the path at time 2 only (the end disks overlap its
    // columns, so no space mask can express it). The mass goes round the wall, which costs action.
    let wall = |c: usize| c / (n * n) == 2 && (6..10).contains(&(c % n)) && (c % (n * n)) / n < 10;
    let st: Vec<f64> = (0..frames * n * n).map(|c| if wall(c) { 0.0 } else { 1.0 }).collect();
    let st_mask = d.join("allowed_st.npy");
    write_npy(&st_mask, &[frames, n, n], &st).unwrap();
    let w2 = |extra: &[&str]| {
        let v = json(&run(&[&["--method", "bb", "--iterations", "300"][..], extra].concat()));
        assert!(v["continuity_residual"].as_f64().unwrap() < 1e-4, "{extra:?}: {v}");
        v["w2_squared"].as_f64().unwrap()
    };
    let (free, walled) = (w2(&[]), w2(&["--support-constraint", st_mask.to_str().unwrap()]));
    eprintln!("W2^2: box {free}, wall at time 2 {walled}");
    assert!((free - 0.0886).abs() < 0.002 && walled > 1.2 * free, "box {free}, wall at time 2 {walled}");
    // `--required` (evolving): a 3 x 3 block at t = 1/2 cut off from the mass joins the support and costs nothing.
    let req: Vec<f64> = (0..frames * n * n)
        .map(|c| if c / (n * n) == 2 && (c % (n * n)) / n >= 13 && c % n >= 13 { 1.0 } else { 0.0 })
        .collect();
    let req_mask = d.join("required.npy");
    write_npy(&req_mask, &[frames, n, n], &req).unwrap();
    // The default (auto) runs the evolving (active-set) solver when cells are required, and says so. The block
    // joins the support; with the descent it costs nothing, with the active set (whose domain grows round the
    // block, so Solver A's iterates differ) next to nothing.
    let req = req_mask.to_str().unwrap();
    let cells = |v: &serde_json::Value| v["support_cells"].as_u64().unwrap();
    let w2 = |v: &serde_json::Value| v["w2_squared"].as_f64().unwrap();
    let (plain, kept) = (json(&run(&["--method", "evolving"])), json(&run(&["--required", req])));
    assert_eq!((&kept["method"], &kept["requested_method"]), (&"evolving".into(), &"auto".into()), "{kept}");
    assert_eq!(cells(&kept), cells(&plain) + 9, "{plain} {kept}");
    assert!((w2(&kept) - w2(&plain)).abs() < 1e-3 * w2(&plain), "{plain} {kept}");
    let m = ["--method", "evolving-descent"];
    let (plain, kept) = (json(&run(&m)), json(&run(&[&m[..], &["--required", req]].concat())));
    assert_eq!(cells(&kept), cells(&plain) + 9, "{plain} {kept}");
    assert!((w2(&kept) - w2(&plain)).abs() < 1e-12);
    let o = run(&["--method", "bb", "--required", req]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("evolving and evolving-descent only"));
    // A mask of neither shape names both grids, in one line.
    let wrong = d.join("wrong.npy");
    write_npy(&wrong, &[frames + 1, n, n], &vec![1.0; (frames + 1) * n * n]).unwrap();
    let o = run(&["--support-constraint", wrong.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("space-time grid [4, 16, 16]"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `--multilevel` solves the 4 x 16^2 grid first and starts from its solution (evolving-descent and bb; evolving
/// always does); fixed refuses it.
#[test]
fn multilevel_solves_the_coarse_grid_first() {
    let (d, a, b) = moved_disk("multilevel", 32, 0.375, 0.625);
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let run = |extra: &[&str]| {
        monge(&[&["spacetime", "--from", a, "--to", b, "--frames", "8", "--json"][..], extra].concat())
    };
    for extra in [&["--method", "evolving-descent", "--multilevel"][..], &["--method", "evolving"]] {
        let o = run(extra);
        finished(&o);
        let v: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
        assert_eq!(v["levels"], 2, "{v}");
        // A shift of 8 cells of 32: W2^2 = 0.0625.
        let w2 = v["w2_squared"].as_f64().unwrap();
        assert!((w2 - 0.0625).abs() < 0.0625 * 5e-3, "{extra:?}: W2^2 {w2}");
        assert!(v["continuity_residual"].as_f64().unwrap() < 1e-8);
    }
    // Solver A on the box: 100 iterations (the multilevel default) after 200 on the coarse grid.
    let o = run(&["--method", "bb", "--multilevel"]);
    finished(&o);
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
    assert_eq!((v["levels"].as_u64(), v["iterations"].as_u64()), (Some(2), Some(100)), "{v}");
    let w2 = v["w2_squared"].as_f64().unwrap();
    assert!((w2 - 0.0625).abs() < 0.0625 * 5e-3, "W2^2 {w2}");
    // The default (auto) is that same solve, and the report and the summary say which solver ran.
    let o = run(&[]);
    finished(&o);
    let auto: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().trim()).unwrap();
    assert_eq!((&auto["method"], &auto["requested_method"]), (&"bb".into(), &"auto".into()), "{auto}");
    assert_eq!(
        (&auto["levels"], &auto["iterations"], &auto["w2_squared"]),
        (&v["levels"], &v["iterations"], &v["w2_squared"])
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("spacetime (bb, chosen by --method auto)"));
    assert_eq!(v["requested_method"], "bb");
    let o = run(&["--method", "fixed", "--multilevel"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("evolving, evolving-descent and bb only")
            && err.trim().lines().count() == 1,
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A solve stopped at its cap exits 4 with its outputs written; `--force` then replaces the whole earlier output
/// set (the frames of a longer run do not stay beside the new ones) and leaves files monge did not write.
#[test]
fn an_unconverged_run_exits_4_and_force_replaces_the_earlier_outputs() {
    let (d, a, b) = moved_disk("force", 16, 0.4, 0.6);
    let out = d.join("out");
    let run = |frames: &str, extra: &[&str]| {
        let head = ["spacetime", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--frames", frames];
        monge(&[&head[..], &["--method", "bb", "--out", out.to_str().unwrap(), "--json"], extra].concat())
    };
    let o = run("4", &["--iterations", "3"]);
    assert_eq!(o.status.code(), Some(4), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).trim()).unwrap();
    assert_eq!(v["converged"], false);
    assert!(out.join("frame_0004.png").exists() && out.join("transport.gif").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // Without --force nothing is replaced.
    let o = run("2", &["--iterations", "3"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run("2", &["--iterations", "300", "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("frame_0002.png").exists() && !out.join("frame_0003.png").exists());
    assert!(!out.join("frame_0004.png").exists());
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    let _ = std::fs::remove_dir_all(&d);
}
