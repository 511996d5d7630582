//! The property every reader's fuzz target checks, shared with the regression test that replays the
//! committed corpora (`fuzz/corpus/read_*`): parsing never panics, and whatever parses is a valid mesh that
//! survives being written in the same format and read back, exactly.
//!
//! This is a test oracle: it panics when the property fails, which is what a fuzzer needs.

use super::{read_bytes, tetgen, write_to, Format, PlyEncoding};
use crate::mesh::Mesh;

/// Parses `data` as `format`; on success writes the mesh back (every PLY encoding for PLY) and asserts
/// that it reads back identical. Panics on any violation.
pub fn check(format: Format, data: &[u8]) {
    let Ok(mesh) = read_bytes(format, data, "fuzz") else { return };
    let encodings: &[PlyEncoding] = if format == Format::Ply {
        &[PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian]
    } else {
        &[PlyEncoding::BinaryLittleEndian]
    };
    for &e in encodings {
        let mut buf = Vec::new();
        match (&mesh, format) {
            (Mesh::Volume(m), Format::TetGen) => {
                tetgen::write_node(m, &mut buf).expect("write .node");
                buf.extend_from_slice(b"\n%%ele\n");
                tetgen::write_ele(m, &mut buf).expect("write .ele");
            }
            _ => write_to(format, &mesh, e, &mut buf).expect("a mesh read from a format can be written to it"),
        }
        let again = read_bytes(format, &buf, "rewritten").unwrap_or_else(|err| panic!("rewritten mesh unreadable: {err}"));
        assert!(again == mesh, "{format:?}/{e:?}: the rewritten mesh reads back different");
    }
}
