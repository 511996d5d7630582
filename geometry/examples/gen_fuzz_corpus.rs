//! Writes the seed corpora of the mesh-reader fuzz targets into `fuzz/corpus/read_*/`: real meshes from
//! `data/` in every format, small hand-made files, and broken variants of each (truncated,
//! non-finite, out-of-range, non-UTF-8, absurd counts). Run once: `cargo run -p monge-geometry --example
//! gen_fuzz_corpus`; the regression test `geometry/tests/mesh_fuzz_corpus.rs` replays the result.

use monge_geometry::io::{read_mesh, tetgen, write_to, Format, PlyEncoding};
use monge_geometry::mesh::{Mesh, TriMesh};
use std::path::{Path, PathBuf};

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let data = root.join("data");
    let surf = read_mesh(&data.join("surfaces/icosphere_162.obj")).expect("icosphere");
    let ball = read_mesh(&data.join("tets/icosphere_ball.ele")).expect("ball");
    let tiny = Mesh::Surface(TriMesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        vec![[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]],
    ).unwrap());
    let mut tiny_col = tiny.clone();
    if let Mesh::Surface(m) = &mut tiny_col {
        m.vertex_data.colors = Some(vec![[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [9, 9, 9, 9]]);
        m.face_data.scalars = vec![monge_geometry::mesh::ScalarField { name: "q".into(), values: vec![0.5, 1.5, 2.5, 3.5] }];
    }
    let enc = |m: &Mesh, f: Format, e: PlyEncoding| {
        let mut b = Vec::new();
        if f == Format::TetGen {
            let Mesh::Volume(t) = m else { unreachable!() };
            tetgen::write_node(t, &mut b).unwrap();
            b.extend_from_slice(b"\n%%ele\n");
            tetgen::write_ele(t, &mut b).unwrap();
        } else {
            write_to(f, m, e, &mut b).unwrap();
        }
        b
    };
    let mut seeds: Vec<(&str, String, Vec<u8>)> = Vec::new();
    let a = PlyEncoding::Ascii;
    for (dir, f) in [("read_obj", Format::Obj), ("read_off", Format::Off), ("read_medit", Format::Medit), ("read_gmsh", Format::Gmsh)] {
        seeds.push((dir, "icosphere".into(), enc(&surf, f, a)));
        seeds.push((dir, "tetrahedron".into(), enc(&tiny, f, a)));
    }
    for (name, e) in [("ascii", PlyEncoding::Ascii), ("le", PlyEncoding::BinaryLittleEndian), ("be", PlyEncoding::BinaryBigEndian)] {
        seeds.push(("read_ply", format!("icosphere_{name}"), enc(&surf, Format::Ply, e)));
        seeds.push(("read_ply", format!("tetrahedron_colours_{name}"), enc(&tiny_col, Format::Ply, e)));
    }
    for (dir, f) in [("read_medit", Format::Medit), ("read_gmsh", Format::Gmsh), ("read_tetgen", Format::TetGen)] {
        seeds.push((dir, "ball".into(), enc(&ball, f, a)));
    }
    seeds.push(("read_tetgen", "one_tet_1based".into(), b"4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n\n%%ele\n1 4 1\n1 1 2 3 4 7\n".to_vec()));
    seeds.push(("read_obj", "groups_polygons_relative".into(), b"# c\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\ng x\nf 1/1/1 2//1 3 4\no b\nv 2 2 2\nf -1 -2 -3\nl 1 2\np 1\n".to_vec()));
    seeds.push(("read_gmsh", "sparse_tags_mixed".into(), b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"s\"\n$EndPhysicalNames\n$Nodes\n2 4 10 40\n0 1 0 1\n10\n0 0 0\n2 1 1 3\n20\n30\n40\n1 0 0 0.5 0.5\n0 1 0 0.5 0.5\n0 0 1 0.5 0.5\n$EndNodes\n$Elements\n2 2 1 2\n1 1 1 1\n1 10 20\n2 1 2 1\n2 10 20 30\n$EndElements\n".to_vec()));
    // Broken variants of every seed so far.
    let mut broken = Vec::new();
    for (dir, name, b) in &seeds {
        for (tag, cut) in [("cut_third", b.len() / 3), ("cut_half", b.len() / 2), ("cut_last", b.len().saturating_sub(2))] {
            broken.push((*dir, format!("{name}_{tag}"), b[..cut].to_vec()));
        }
        let mut bad = b.clone();
        let k = bad.len() / 2;
        bad.insert(k, 0xff);
        broken.push((*dir, format!("{name}_non_utf8"), bad));
        if let Ok(t) = std::str::from_utf8(b) {
            let nan = t.replacen(" 0.", " NaN", 1).replacen(" -0.", " inf", 1);
            broken.push((*dir, format!("{name}_nonfinite"), nan.into_bytes()));
            let big = t.replacen("162", "999999999999", 1).replacen("4 ", "4294967297 ", 1);
            broken.push((*dir, format!("{name}_absurd_count"), big.into_bytes()));
        } else {
            // Binary PLY: flip a byte in the body (indices / coordinates) and declare a huge count.
            let mut flip = b.clone();
            let k = flip.len() - 5;
            flip[k] = 0x7f;
            broken.push((*dir, format!("{name}_bad_index"), flip));
            let s = String::from_utf8_lossy(b).into_owned();
            let body = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
            let head = String::from_utf8_lossy(&b[..body]).replacen("element vertex ", "element vertex 99999999", 1);
            let mut huge = head.into_bytes();
            huge.extend_from_slice(&b[body..]);
            broken.push((*dir, format!("{name}_absurd_count"), huge));
            let _ = s;
        }
    }
    broken.push(("read_off", "index_out_of_range".into(), b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n".to_vec()));
    broken.push(("read_obj", "index_zero".into(), b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n".to_vec()));
    broken.push(("read_medit", "index_zero".into(), b"MeshVersionFormatted 1\nDimension 3\nVertices 3\n0 0 0 0 1 0 0 0 0 1 0 0\nTriangles 1\n0 1 2 0\nEnd\n".to_vec()));
    broken.push(("read_gmsh", "unknown_tag".into(), b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 2 1\n1 1 1 2\n$EndElements\n".to_vec()));
    broken.push(("read_tetgen", "no_ele".into(), b"4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n".to_vec()));
    broken.push(("read_ply", "list_len_255".into(), b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\xff".to_vec()));
    for dir in ["read_obj", "read_off", "read_ply", "read_medit", "read_tetgen", "read_gmsh"] {
        broken.push((dir, "empty".into(), Vec::new()));
    }
    let all: Vec<_> = seeds.into_iter().chain(broken).collect();
    for (dir, name, bytes) in &all {
        let d: PathBuf = root.join("fuzz/corpus").join(dir);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(name), bytes).unwrap();
    }
    println!("{} corpus files written", all.len());
}
