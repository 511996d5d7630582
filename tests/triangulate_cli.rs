//! `monge triangulate` end to end: the JSON report, TETS on 1 and 2 threads (the same tetrahedra), and typed
//! refusals of bad input.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn monge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_monge"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monge-triangulate-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn triangulate(points: &Path, extra: &[&str]) -> Output {
    monge().arg("triangulate").arg(points).args(extra).output().unwrap()
}

fn tets(path: &Path) -> BTreeSet<[u32; 4]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<u32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

#[test]
fn the_same_tetrahedra_on_one_and_two_threads() {
    let dir = scratch("threads");
    let points = dir.join("points.txt");
    // 40,000 points of a scrambled grid with weights: the last round (35,000 points) is cut into slabs on 2 threads.
    let text: String = (0..40_000u64)
        .map(|i| {
            let f = |k: u64| ((i * k) % 40_009) as f64 / 40_009.0;
            format!("{} {} {} {}\n", f(7_919), f(104_729), f(1_299_709), 1e-4 * f(15_485_863))
        })
        .collect();
    std::fs::write(&points, text).unwrap();
    let mut sets = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("tets{threads}.txt"));
        let o =
            triangulate(&points, &["--threads", threads, "--check", "--json", "--force", "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(report["n_points"], 40_000);
        assert_eq!(report["threads"], threads.parse::<u64>().unwrap());
        assert_eq!(report["valid"], true);
        let n = report["tets"].as_u64().unwrap();
        assert_eq!(
            report["vertices"].as_u64().unwrap() + report["hidden"].as_u64().unwrap(),
            40_000,
            "every point is a vertex or hidden"
        );
        if threads == "2" {
            assert!(report["in_parallel"].as_u64().unwrap() > 30_000, "{report}");
        } else {
            assert_eq!(report["in_parallel"], 0);
        }
        let set = tets(&out);
        assert_eq!(set.len() as u64, n);
        sets.push(set);
    }
    assert_eq!(sets[0], sets[1]);
}

#[test]
fn bad_input_is_refused_with_a_cause() {
    let dir = scratch("errors");
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "0 0 0\n1 0 0\n0 one 0\n").unwrap();
    let o = triangulate(&bad, &["--json"]);
    assert!(!o.status.success());
    assert!(o.stdout.is_empty());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.txt") && err.contains('3'), "names the file and the line: {err}");

    let flat = dir.join("flat.txt");
    std::fs::write(&flat, "0 0 0\n1 0 0\n0 1 0\n1 1 0\n").unwrap();
    let o = triangulate(&flat, &[]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("flat.txt"));

    let good = dir.join("good.txt");
    std::fs::write(&good, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n").unwrap();
    let out = dir.join("kept.txt");
    std::fs::write(&out, "the user's file\n").unwrap();
    let o = triangulate(&good, &["-o", out.to_str().unwrap()]);
    assert!(!o.status.success(), "an existing output is not overwritten without --force");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the user's file\n");
    let o = triangulate(&good, &["--threads", "0"]);
    assert!(!o.status.success(), "zero threads is refused");
}
