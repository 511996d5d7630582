//! Wavefront OBJ reader (through `tobj`) and writer, positions and faces only.
//!
//! A validating pre-pass names the line of non-finite coordinates, malformed faces and out-of-range
//! indices (tobj's own errors carry no position); `tobj` then builds the mesh with polygons
//! fan-triangulated, points and lines ignored, materials not loaded. Objects and groups are concatenated.
//! Like tobj, the reader numbers vertices in order of first use by a face and drops unreferenced ones, so
//! an OBJ written from a mesh read from OBJ reads back identically.

use super::error::{ErrorKind, Location, ParseError};
use super::text::{as_text, clip, Cursor};
use super::fmt_f64;
use crate::mesh::TriMesh;
use std::io::Write;

/// Parses an OBJ file held in memory.
pub fn read_obj(bytes: &[u8], file: &str) -> Result<TriMesh, ParseError> {
    let text = as_text(bytes, file)?;
    prescan(text, file)?;
    let opts = tobj::LoadOptions { triangulate: true, ignore_points: true, ignore_lines: true, ..Default::default() };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| ParseError {
            file: file.to_string(),
            at: Location::Unknown,
            element: None,
            kind: ErrorKind::Invalid(format!("tobj: {e}")),
        })?;
    let mut mesh = TriMesh::default();
    for m in models {
        let off = mesh.vertices.len() as u64;
        let pos = &m.mesh.positions;
        for p in pos.chunks_exact(3) {
            mesh.vertices.push([p[0], p[1], p[2]]);
        }
        for t in m.mesh.indices.chunks_exact(3) {
            let tri = [t[0] as u64 + off, t[1] as u64 + off, t[2] as u64 + off];
            if tri.iter().any(|&v| v >= mesh.vertices.len() as u64 || v > u32::MAX as u64) {
                return Err(ParseError {
                    file: file.to_string(),
                    at: Location::Unknown,
                    element: Some(super::error::Element { kind: "triangle", index: mesh.triangles.len() as u64 }),
                    kind: ErrorKind::Invalid("tobj returned an index out of range".into()),
                });
            }
            mesh.triangles.push(tri.map(|v| v as u32));
        }
    }
    Ok(mesh)
}

/// Checks `v` and `f` lines, naming the line of the first problem.
fn prescan(text: &str, file: &str) -> Result<(), ParseError> {
    let mut c = Cursor::new(text, file, Some('#'));
    let mut nv: u64 = 0;
    let mut nf: u64 = 0;
    while c.next_line() {
        let kw = c.maybe_line_token().unwrap_or("");
        match kw {
            "v" => {
                c.element("vertex", nv);
                for _ in 0..3 {
                    let t = c.line_token("a coordinate")?;
                    c.parse_f64(t)?;
                }
                while let Some(t) = c.maybe_line_token() {
                    c.parse_f64(t)?;
                }
                nv += 1;
            }
            "f" => {
                c.element("face", nf);
                let mut k = 0;
                while let Some(t) = c.maybe_line_token() {
                    let first = t.split('/').next().unwrap_or("");
                    let i = c.parse_int(first)?;
                    let ok = if i > 0 { (i as u64) <= nv } else { i < 0 && i.unsigned_abs() <= nv };
                    if !ok {
                        return Err(c.err(ErrorKind::IndexOutOfRange { index: i, n: nv, base: 1 }));
                    }
                    for part in t.split('/').skip(1) {
                        if !part.is_empty() {
                            c.parse_int(part)?;
                        }
                    }
                    k += 1;
                }
                if k < 3 {
                    return Err(c.err(ErrorKind::Invalid(format!("face with {k} vertices"))));
                }
                nf += 1;
            }
            "vt" | "vn" | "vp" => {
                c.element(if kw == "vt" { "texture coordinate" } else { "normal" }, 0);
                while let Some(t) = c.maybe_line_token() {
                    c.parse_f64(t)?;
                }
            }
            "o" | "g" | "s" | "usemtl" | "mtllib" | "l" | "p" => {}
            _ => {
                c.no_element();
                return Err(c.err(ErrorKind::Unsupported(format!("OBJ statement `{}`", clip(kw)))));
            }
        }
    }
    Ok(())
}

/// Writes `mesh` as OBJ (`v` and `f` lines, round-trip floats).
pub fn write_obj<W: Write>(mesh: &TriMesh, w: &mut W) -> std::io::Result<()> {
    for p in &mesh.vertices {
        writeln!(w, "v {} {} {}", fmt_f64(p[0]), fmt_f64(p[1]), fmt_f64(p[2]))?;
    }
    for t in &mesh.triangles {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}
