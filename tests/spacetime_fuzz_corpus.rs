//! Replays the committed `spacetime_density` fuzz corpus through the fuzz target's check.

use std::path::Path;

#[test]
fn spacetime_density_corpus() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/spacetime_density");
    let mut count = 0;
    for entry in std::fs::read_dir(&path).unwrap() {
        let file = entry.unwrap().path();
        let data = std::fs::read(&file).unwrap();
        let outcome = std::panic::catch_unwind(|| monge_transport::spacetime::fuzzing::check(&data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        count += 1;
    }
    assert!(count >= 20, "only {count} corpus files");
}

#[test]
fn corpus_files_decode_as_expected() {
    use monge_transport::spacetime::density::{parse_npy, parse_png};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/spacetime_density");
    let read = |n: &str| std::fs::read(dir.join(n)).unwrap();
    let d = parse_npy(&read("npy_4x4")).unwrap();
    assert_eq!(d.shape, vec![4, 4]);
    assert_eq!(d.values[4], 1.0);
    assert_eq!(parse_npy(&read("npy_v2")).unwrap().shape, vec![3, 3]);
    assert!(parse_npy(&read("npy_f4")).unwrap_err().contains("float64"));
    assert!(parse_npy(&read("npy_fortran")).unwrap_err().contains("Fortran"));
    assert!(parse_npy(&read("npy_truncated")).is_err());
    let g = parse_png(&read("png_grey8")).unwrap();
    assert_eq!(g.shape, vec![4, 4]);
    assert_eq!(g.values[..4], [0.0, 64.0 / 255.0, 128.0 / 255.0, 1.0]);
    let g = parse_png(&read("png_grey16")).unwrap();
    assert_eq!(g.values, vec![0.0, 1.0, 0.0, 1.0]);
    assert!(parse_png(&read("png_rgb")).unwrap_err().contains("grey"));
    assert_eq!(parse_png(&read("png_grey1")).unwrap().values.len(), 8);
}
