//! Writes the seed corpora of the predicate fuzz targets: every degenerate input family of
//! `monge_predicates::families` under every decoding mode of `monge_predicates::fuzzing`.
//!
//! `cargo run -p monge-predicates --features oracle --example gen_predicate_corpus -- fuzz/corpus`
use monge_predicates::families::{tuple, Family, SplitMix64};
use monge_predicates::fuzzing::encode;
use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let root = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "fuzz/corpus".into()));
    // (target, tuple shapes it decodes: points, dim, weighted)
    type Shapes = &'static [(usize, usize, bool)];
    let targets: [(&str, Shapes); 4] = [
        ("predicates_orient", &[(3, 2, false), (4, 3, false)]),
        ("predicates_sphere", &[(4, 2, false), (5, 3, false)]),
        ("predicates_power", &[(4, 2, true), (5, 3, true)]),
        ("predicates_sos", &[(4, 3, false), (5, 3, false), (5, 3, true)]),
    ];
    let mut written = 0;
    for (target, shapes) in targets {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir)?;
        let mut rng = SplitMix64::new(2026);
        for (s, &(n, dim, weighted)) in shapes.iter().enumerate() {
            for family in Family::ALL {
                for copy in 0..3 {
                    let values = tuple(&mut rng, family, n, dim, weighted);
                    let mode = (copy * 2 + s) as u8 % 6;
                    let name = format!("{}_{}d_{}_{copy}", family.name(), dim, if weighted { "w" } else { "u" });
                    std::fs::write(dir.join(name), encode(if family == Family::Uniform { mode } else { 0 }, &values))?;
                    written += 1;
                }
            }
            for mode in 1..6u8 {
                let values = tuple(&mut rng, Family::Uniform, n, dim, weighted);
                std::fs::write(dir.join(format!("mode{mode}_{dim}d_{}", if weighted { "w" } else { "u" })), encode(mode, &values))?;
                written += 1;
            }
        }
    }
    eprintln!("wrote {written} seed inputs under {}", root.display());
    Ok(())
}
