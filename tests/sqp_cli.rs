//! `monge sqp`, run as a user would: .npy and PNG input, the JSON report, output files, typed failures.

use std::path::{Path, PathBuf};
use std::process::Command;

fn monge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_monge")).args(args).output().expect("run monge")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("monge-sqp-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A float64 C-order .npy file written independently of the CLI's writer.
fn write_npy(path: &Path, shape: &[usize], values: &[f64]) {
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}), }}", dims.join(", "));
    while (10 + header.len() + 1) % 16 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, out).unwrap();
}

fn read_npy_f64(path: &Path) -> (String, Vec<f64>) {
    let b = std::fs::read(path).unwrap();
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    let header = String::from_utf8(b[10..10 + hlen].to_vec()).unwrap();
    let vals = b[10 + hlen..].chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    (header, vals)
}

fn gaussian(n: usize, cx: f64, cy: f64, s: f64) -> Vec<f64> {
    (0..n * n)
        .map(|k| {
            let (x, y) = (((k % n) as f64 + 0.5) / n as f64, ((k / n) as f64 + 0.5) / n as f64);
            0.05 + (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * s * s)).exp()
        })
        .collect()
}

#[test]
fn npy_pair_json_report_and_outputs() {
    let dir = tmp("npy");
    let n = 24;
    let (a, b) = (dir.join("a.npy"), dir.join("b.npy"));
    write_npy(&a, &[n, n], &gaussian(n, 0.45, 0.5, 0.15));
    write_npy(&b, &[n, n], &gaussian(n, 0.55, 0.5, 0.15));
    let out_dir = dir.join("out");
    let args = [
        "sqp",
        "--from",
        a.to_str().unwrap(),
        "--to",
        b.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ];
    let out = monge(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.trim().lines().count(), 1, "exactly one JSON object: {stdout}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for f in ["sqp_iterations", "gmres_iterations", "w2_squared", "curl_reduction", "min_jacobian", "seconds", "grid"] {
        assert!(v.get(f).is_some(), "missing field {f} in {stdout}");
    }
    assert_eq!(v["grid"], serde_json::json!([n, n]));
    assert_eq!(v["converged"], serde_json::json!(true));
    assert_eq!((v["quadrature"].as_str(), v["linear_solver"].as_str()), (Some("gauss"), Some("direct")));
    // a translation by 0.1 of nearly the whole mass: W2^2 a little below 0.01 (the floor of 0.05 moves less)
    let w2 = v["w2_squared"].as_f64().unwrap();
    assert!(w2 > 0.003 && w2 < 0.01, "w2^2 = {w2}");
    for f in ["map.npy", "jacobian.npy", "warped.npy", "jacobian.png", "warped.png", "grid.svg"] {
        assert!(out_dir.join(f).is_file(), "{f} not written");
    }
    let (header, map) = read_npy_f64(&out_dir.join("map.npy"));
    assert!(header.contains(&format!("(2, {}, {})", n + 1, n + 1)), "{header}");
    assert_eq!(map.len(), 2 * (n + 1) * (n + 1));
    // the warped target matches the source up to the stabilisation term S p of (4.1) (O(h^2))
    let (_, warped) = read_npy_f64(&out_dir.join("warped.npy"));
    let src = gaussian(n, 0.45, 0.5, 0.15);
    let err = warped.iter().zip(&src).fold(0.0f64, |m, (w, s)| m.max((w - s).abs()));
    let mean_err = warped.iter().zip(&src).map(|(w, s)| (w - s).abs()).sum::<f64>() / src.len() as f64;
    eprintln!("warped vs source: max {err:.3e}, mean {mean_err:.3e}");
    assert!(err < 0.03 && mean_err < 0.005, "warped target differs from the source by {err} (mean {mean_err})");
    // a second run refuses to overwrite
    let again = monge(&args);
    assert!(!again.status.success());
    let msg = String::from_utf8_lossy(&again.stderr);
    assert!(msg.contains("exists") && msg.trim().lines().count() == 1, "{msg}");
    let mut forced: Vec<&str> = args.to_vec();
    forced.push("--force");
    assert!(monge(&forced).status.success());
    assert_eq!(v["hourglass"].as_f64(), Some(0.0));
    // the GMRES step reports the hourglass control it adds, and reaches nearly the same W2^2 (an O(h^2) change)
    let gm = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--solver", "gmres", "--json"]);
    assert!(gm.status.success(), "{}", String::from_utf8_lossy(&gm.stderr));
    let g: serde_json::Value = serde_json::from_str(String::from_utf8(gm.stdout).unwrap().trim()).unwrap();
    assert_eq!((g["linear_solver"].as_str(), g["hourglass"].as_f64()), (Some("gmres"), Some(0.3)));
    assert_eq!(g["converged"], serde_json::json!(true));
    let gw2 = g["w2_squared"].as_f64().unwrap();
    assert!((gw2 - w2).abs() < 1e-2 * w2, "W2^2: direct {w2}, gmres {gw2}");
}

#[test]
fn png_input_with_floor() {
    let dir = tmp("png");
    let n = 16usize;
    let write = |path: &Path, vals: &[f64]| {
        let f = std::fs::File::create(path).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), n as u32, n as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        let m = vals.iter().cloned().fold(0.0, f64::max);
        let data: Vec<u8> = vals.iter().map(|v| (v / m * 255.0).round() as u8).collect();
        w.write_image_data(&data).unwrap();
    };
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    // zero-valued pixels: refused without a floor, accepted with one
    let ga: Vec<f64> = gaussian(n, 0.4, 0.4, 0.1).iter().map(|v| v - 0.05).collect();
    let gb: Vec<f64> = gaussian(n, 0.6, 0.6, 0.1).iter().map(|v| v - 0.05).collect();
    write(&a, &ga);
    write(&b, &gb);
    let out = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("zero"), "{}", String::from_utf8_lossy(&out.stderr));
    let out = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--floor", "0.5", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert!(v["min_jacobian"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_inputs_fail_with_one_line() {
    let dir = tmp("bad");
    let (a, b, c) = (dir.join("a.npy"), dir.join("b.npy"), dir.join("c.npy"));
    write_npy(&a, &[8, 8], &vec![1.0; 64]);
    write_npy(&b, &[8, 9], &vec![1.0; 72]);
    let mut neg = vec![1.0; 64];
    neg[10] = -1.0;
    write_npy(&c, &[8, 8], &neg);
    for (to, needle) in [(&b, "cells"), (&c, "negative")] {
        let out = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", to.to_str().unwrap()]);
        assert!(!out.status.success());
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(msg.contains(needle) && msg.trim().lines().count() == 1, "{msg}");
    }
    std::fs::write(dir.join("d.npy"), b"not numpy").unwrap();
    let out = monge(&["sqp", "--from", dir.join("d.npy").to_str().unwrap(), "--to", a.to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("not a .npy"));
    let out = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", a.to_str().unwrap(), "--quadrature", "simpson"]);
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && msg.contains("--quadrature simpson") && msg.trim().lines().count() == 1, "{msg}");
}

/// A NIfTI-1 `.nii` of float32 voxels (x fastest), written independently of the CLI's reader.
fn write_nii_f32(path: &Path, dims: &[usize], values: &[f64]) {
    let mut h = vec![0u8; 352];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    h[40..42].copy_from_slice(&(dims.len() as i16).to_le_bytes());
    for (k, &n) in dims.iter().enumerate() {
        h[42 + 2 * k..44 + 2 * k].copy_from_slice(&(n as i16).to_le_bytes());
    }
    h[70..72].copy_from_slice(&16i16.to_le_bytes());
    h[72..74].copy_from_slice(&32i16.to_le_bytes());
    h[108..112].copy_from_slice(&352f32.to_le_bytes());
    h[344..348].copy_from_slice(b"n+1\0");
    for v in values {
        h.extend_from_slice(&(*v as f32).to_le_bytes());
    }
    std::fs::write(path, h).unwrap();
}

#[test]
fn nifti_volumes_in() {
    let dir = tmp("nii");
    let n = 6;
    let blob = |c: f64| -> Vec<f64> {
        (0..n * n * n)
            .map(|k| {
                let p = [k % n, k / n % n, k / (n * n)].map(|i| (i as f64 + 0.5) / n as f64);
                0.2 + (-((p[0] - c).powi(2) + (p[1] - 0.5).powi(2) + (p[2] - 0.5).powi(2)) / 0.05).exp()
            })
            .collect()
    };
    let (a, b) = (dir.join("a.nii"), dir.join("b.nii"));
    write_nii_f32(&a, &[n, n, n, 1], &blob(0.45));
    write_nii_f32(&b, &[n, n, n, 1], &blob(0.55));
    let out = monge(&["sqp", "--from", a.to_str().unwrap(), "--to", b.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["grid"], serde_json::json!([n, n, n]));
    assert!(report["w2_squared"].as_f64().unwrap() > 0.0);
    // A gzipped file is refused with a message naming the file and what to do.
    let gz = dir.join("c.nii.gz");
    std::fs::write(&gz, [0x1f, 0x8b, 8, 0, 0, 0]).unwrap();
    let out = monge(&["sqp", "--from", gz.to_str().unwrap(), "--to", b.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("c.nii.gz") && err.contains("gunzip"), "{err}");
}
