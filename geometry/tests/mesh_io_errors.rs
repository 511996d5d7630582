//! Broken inputs: every reader returns a typed error naming the place, the element and the problem.

use monge_geometry::io::{read_bytes, ErrorKind, Format, Location, ParseError};

fn err(f: Format, bytes: &[u8]) -> ParseError {
    match read_bytes(f, bytes, "input") {
        Ok(_) => panic!("{f:?} accepted {:?}", String::from_utf8_lossy(bytes)),
        Err(e) => e.as_parse().cloned().unwrap_or_else(|| panic!("not a parse error: {e}")),
    }
}

fn check(e: &ParseError, at: Location, element: Option<(&str, u64)>, kind: fn(&ErrorKind) -> bool) {
    assert_eq!(e.at, at, "{e}");
    assert_eq!(e.element.as_ref().map(|x| (x.kind, x.index)), element, "{e}");
    assert!(kind(&e.kind), "{e}");
    assert!(e.to_string().starts_with("input: "), "{e}");
}

const TRI_OFF: &str = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

#[test]
fn off_errors() {
    let e = err(Format::Off, b"OFF\n3 1 0\n0 0 0\n1 0 0\n");
    check(&e, Location::Line(4), Some(("vertex", 2)), |k| matches!(k, ErrorKind::Truncated(_)));
    let e = err(Format::Off, TRI_OFF.replace("1 0 0", "1 NaN 0").as_bytes());
    check(&e, Location::Line(4), Some(("vertex", 1)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::Off, TRI_OFF.replace("1e0", "").replace("0 1 0\n3", "0 1 inf\n3").as_bytes());
    check(&e, Location::Line(5), Some(("vertex", 2)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::Off, TRI_OFF.replace("3 0 1 2", "3 0 1 3").as_bytes());
    check(&e, Location::Line(6), Some(("face", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: 3, n: 3, base: 0 }));
    let e = err(Format::Off, TRI_OFF.replace("3 0 1 2", "3 0 -1 2").as_bytes());
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: -1, .. }), "{e}");
    let e = err(Format::Off, format!("{TRI_OFF}3 0 1 2\n").as_bytes());
    check(&e, Location::Line(7), None, |k| matches!(k, ErrorKind::CountMismatch { .. }));
    let e = err(Format::Off, b"OFF\n3 1 0\n0 0 0\n1 \xff 0\n");
    check(&e, Location::Line(4), None, |k| *k == ErrorKind::NotUtf8);
    // An absurd declared count is not allocated: it is met by the end of the file.
    let e = err(Format::Off, b"OFF\n18446744073709551615 1 0\n0 0 0\n");
    assert!(matches!(e.kind, ErrorKind::Unsupported(_)), "{e}");
    let e = err(Format::Off, b"OFF\n4000000000 1 0\n0 0 0\n");
    check(&e, Location::Line(3), Some(("vertex", 1)), |k| matches!(k, ErrorKind::Truncated(_)));
    let e = err(Format::Off, b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
    check(&e, Location::Line(6), Some(("face", 0)), |k| matches!(k, ErrorKind::Invalid(_)));
    let e = err(Format::Off, b"4OFF\n");
    assert!(matches!(e.kind, ErrorKind::Unsupported(_)), "{e}");
}

fn ply_header(format: &str, nv: u64, nf: u64) -> Vec<u8> {
    format!("ply\nformat {format} 1.0\nelement vertex {nv}\nproperty double x\nproperty double y\nproperty double z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n").into_bytes()
}

#[test]
fn ply_errors() {
    let h = ply_header("binary_little_endian", 3, 1);
    let hl = h.len() as u64;
    // Absurd count: 10^15 vertices in a few bytes, refused before any allocation.
    let huge = ply_header("binary_little_endian", 1_000_000_000_000_000, 0);
    let e = err(Format::Ply, &huge);
    check(&e, Location::Byte(huge.len() as u64), None, |k| matches!(k, ErrorKind::AbsurdCount { .. }));
    // Truncated body.
    let mut b = h.clone();
    b.extend(1.0f64.to_le_bytes());
    let e = err(Format::Ply, &b);
    assert!(matches!(e.kind, ErrorKind::AbsurdCount { .. } | ErrorKind::Truncated(_)), "{e}");
    // NaN coordinate in vertex 1.
    let mut b = h.clone();
    for i in 0..9 {
        b.extend((if i == 4 { f64::NAN } else { i as f64 }).to_le_bytes());
    }
    b.push(3);
    for v in [0i32, 1, 2] {
        b.extend(v.to_le_bytes());
    }
    let e = err(Format::Ply, &b);
    check(&e, Location::Byte(hl + 40), Some(("vertex", 1)), |k| matches!(k, ErrorKind::NonFinite(_)));
    // Index out of range in face 0.
    let mut b = h.clone();
    for i in 0..9 {
        b.extend((i as f64).to_le_bytes());
    }
    b.push(3);
    for v in [0i32, 1, 7] {
        b.extend(v.to_le_bytes());
    }
    let e = err(Format::Ply, &b);
    check(&e, Location::Byte(hl + 72 + 13), Some(("face", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: 7, .. }));
    // ASCII: bad token, line numbers continue after the header.
    let mut a = ply_header("ascii", 3, 1);
    a.extend(b"0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n");
    let e = err(Format::Ply, &a);
    check(&e, Location::Line(11), Some(("vertex", 1)), |k| matches!(k, ErrorKind::BadToken { .. }));
    let e = err(Format::Ply, b"ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\n");
    assert!(matches!(e.kind, ErrorKind::Truncated(_)), "{e}");
    let e = err(Format::Ply, b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n");
    check(&e, Location::Line(4), None, |k| matches!(k, ErrorKind::BadHeader(_)));
    let e = err(Format::Ply, b"plx\n");
    check(&e, Location::Line(1), None, |k| matches!(k, ErrorKind::BadHeader(_)));
    // A list length larger than the file.
    let mut b = h.clone();
    for i in 0..9 {
        b.extend((i as f64).to_le_bytes());
    }
    b.push(255);
    let e = err(Format::Ply, &b);
    assert!(matches!(e.kind, ErrorKind::AbsurdCount { .. }), "{e}");
}

#[test]
fn obj_errors() {
    let e = err(Format::Obj, b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
    check(&e, Location::Line(2), Some(("vertex", 1)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::Obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# c\nf 1 2 4\n");
    check(&e, Location::Line(5), Some(("face", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: 4, n: 3, base: 1 }));
    let e = err(Format::Obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n");
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: 0, .. }), "{e}");
    let e = err(Format::Obj, b"v 0 0 0\nv 1 0 0\nf 1 2\n");
    check(&e, Location::Line(3), Some(("face", 0)), |k| matches!(k, ErrorKind::Invalid(_)));
    let e = err(Format::Obj, b"v 0 0\n");
    check(&e, Location::Line(1), Some(("vertex", 0)), |k| matches!(k, ErrorKind::Truncated(_)));
    let e = err(Format::Obj, b"v 0 0 0\n\xc3\x28\n");
    check(&e, Location::Line(2), None, |k| *k == ErrorKind::NotUtf8);
    // Found by fuzzing: a relative texture index before the start made tobj overflow; now refused first.
    let e = err(Format::Obj, b"v 1 0 0\nv 0 2 0\nvt 0 0\nf 1/1 2 1 2/-11\n");
    check(&e, Location::Line(4), Some(("face", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: -11, n: 1, base: 1 }));
    // Relative indices are fine.
    assert!(read_bytes(Format::Obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n", "rel").is_ok());
}

#[test]
fn medit_errors() {
    let good = "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\nTetrahedra\n1\n1 2 3 4 0\nEnd\n";
    assert!(read_bytes(Format::Medit, good.as_bytes(), "ok").is_ok());
    let e = err(Format::Medit, good.replace("1 2 3 4 0", "1 2 3 0 0").as_bytes());
    check(&e, Location::Line(11), Some(("tet", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: 0, base: 1, .. }));
    let e = err(Format::Medit, good.replace("1 2 3 4 0\n", "1 2 3").as_bytes());
    assert!(matches!(e.kind, ErrorKind::Truncated(_) | ErrorKind::BadToken { .. }), "{e}");
    let e = err(Format::Medit, good.replace("0 0 1 0", "0 0 1e999 0").as_bytes());
    check(&e, Location::Line(8), Some(("vertex", 3)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::Medit, good.replace("Dimension 3", "Dimension 2").as_bytes());
    check(&e, Location::Line(2), None, |k| matches!(k, ErrorKind::Unsupported(_)));
    let e = err(Format::Medit, good.replace("Tetrahedra", "Pyramids").as_bytes());
    check(&e, Location::Line(9), None, |k| matches!(k, ErrorKind::Unsupported(_)));
}

#[test]
fn tetgen_errors() {
    let node = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
    let ele = "1 4 0\n0 0 1 2 3\n";
    let tg = |n: &str, e: &str| format!("{n}\n%%ele\n{e}").into_bytes();
    assert!(read_bytes(Format::TetGen, &tg(node, ele), "ok").is_ok());
    let e = err(Format::TetGen, &tg(node, "1 4 0\n0 0 1 2 4\n"));
    check(&e, Location::Line(2), Some(("tet", 0)), |k| matches!(k, ErrorKind::IndexOutOfRange { index: 4, n: 4, base: 0 }));
    let e = err(Format::TetGen, &tg(&node.replace("2 0 1 0", "2 0 -inf 0"), ele));
    check(&e, Location::Line(4), Some(("vertex", 2)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::TetGen, &tg(&node.replace("3 0 0 1", "5 0 0 1"), ele));
    check(&e, Location::Line(5), Some(("vertex", 3)), |k| matches!(k, ErrorKind::Invalid(_)));
    let e = err(Format::TetGen, &tg("4 2 0 0\n", ele));
    check(&e, Location::Line(1), None, |k| matches!(k, ErrorKind::Unsupported(_)));
    let e = err(Format::TetGen, &tg(node, "2 4 0\n0 0 1 2 3\n"));
    check(&e, Location::Line(2), Some(("tet", 1)), |k| matches!(k, ErrorKind::Truncated(_)));
    // 1-based: index 0 is now out of range.
    let one = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
    assert!(read_bytes(Format::TetGen, &tg(one, "1 4 0\n1 1 2 3 4\n"), "ok").is_ok());
    let e = err(Format::TetGen, &tg(one, "1 4 0\n1 0 1 2 3\n"));
    assert!(matches!(e.kind, ErrorKind::IndexOutOfRange { index: 0, base: 1, .. }), "{e}");
}

#[test]
fn gmsh_errors() {
    let good = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n";
    assert!(read_bytes(Format::Gmsh, good.as_bytes(), "ok").is_ok());
    let e = err(Format::Gmsh, good.replace("1 1 2 3", "1 1 2 9").as_bytes());
    check(&e, Location::Line(17), Some(("element", 0)), |k| matches!(k, ErrorKind::Invalid(_)));
    let e = err(Format::Gmsh, good.replace("4.1 0 8", "4.1 1 8").as_bytes());
    check(&e, Location::Line(2), None, |k| matches!(k, ErrorKind::Unsupported(_)));
    let e = err(Format::Gmsh, good.replace("4.1 0 8", "2.2 0 8").as_bytes());
    assert!(matches!(e.kind, ErrorKind::Unsupported(_)), "{e}");
    let e = err(Format::Gmsh, good.replace("1 1 1 1\n2 1 2 1", "1 2 1 2\n2 1 2 1").as_bytes());
    assert!(matches!(e.kind, ErrorKind::CountMismatch { .. }), "{e}");
    let e = err(Format::Gmsh, good.replace("0 1 0\n", "0 nan 0\n").as_bytes());
    check(&e, Location::Line(12), Some(("node", 2)), |k| matches!(k, ErrorKind::NonFinite(_)));
    let e = err(Format::Gmsh, &good.as_bytes()[..good.len() - 20]);
    assert!(matches!(e.kind, ErrorKind::Truncated(_)), "{e}");
    let e = err(Format::Gmsh, b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 99999999999 1 3\n");
    assert!(matches!(e.kind, ErrorKind::Unsupported(_) | ErrorKind::Truncated(_)), "{e}");
}
