//! Replays the committed fuzz corpora of the mesh readers (`fuzz/corpus/read_*`: seeds, broken variants and
//! every crash found) through the fuzz targets' property, so CI catches regressions without a fuzzer; and
//! checks that the real seeds parse and the hand-broken files are refused.

use monge_geometry::io::{fuzzing::check, read_bytes, Format};
use std::path::Path;

fn replay(dir: &str, format: Format) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus").join(dir);
    let mut count = 0;
    for entry in std::fs::read_dir(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
        let file = entry.expect("corpus entry").path();
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        let data = std::fs::read(&file).expect("corpus file");
        let outcome = std::panic::catch_unwind(|| check(format, &data));
        assert!(outcome.is_ok(), "fuzz regression on {}", file.display());
        let parsed = read_bytes(format, &data, &name);
        let seed = ["icosphere", "tetrahedron", "ball", "one_tet_1based", "groups_polygons_relative", "sparse_tags_mixed"]
            .iter()
            .any(|s| name == *s || (name.starts_with(s) && ["_ascii", "_le", "_be"].iter().any(|e| name.ends_with(e))));
        if seed {
            assert!(parsed.is_ok(), "{dir}/{name}: {}", parsed.unwrap_err());
        }
        let text_format = format != Format::Ply;
        // (An empty OBJ is a valid, empty mesh; the other formats need a header.)
        let broken = ["index_out_of_range", "index_zero", "unknown_tag", "no_ele", "list_len_255"].contains(&name.as_str())
            || (name == "empty" && format != Format::Obj)
            || (text_format && name.ends_with("_non_utf8"))
            || name.ends_with("e_absurd_count") && format == Format::Ply;
        if broken {
            assert!(parsed.is_err(), "{dir}/{name} was accepted");
        }
        count += 1;
    }
    assert!(count >= 10, "{}: only {count} corpus files", path.display());
}

#[test]
fn obj_corpus() {
    replay("read_obj", Format::Obj);
}

#[test]
fn off_corpus() {
    replay("read_off", Format::Off);
}

#[test]
fn ply_corpus() {
    replay("read_ply", Format::Ply);
}

#[test]
fn medit_corpus() {
    replay("read_medit", Format::Medit);
}

#[test]
fn tetgen_corpus() {
    replay("read_tetgen", Format::TetGen);
}

#[test]
fn gmsh_corpus() {
    replay("read_gmsh", Format::Gmsh);
}
