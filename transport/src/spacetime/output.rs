//! Outputs a person looks at: density frames as PNG, an animated GIF, and the swept hypersurface `Gamma`
//! (the lateral boundary of a space-time cell set, or the zero level set of `Psi`, paper Section 4.1 / Figure 2)
//! as a triangle surface.

use super::grid::SpaceTimeGrid;
use super::SpacetimeError;
use monge_geometry::mesh::TriMesh;
use std::collections::HashMap;
use std::io::BufWriter;
use std::path::Path;

fn io_err(path: &Path, source: std::io::Error) -> SpacetimeError {
    SpacetimeError::Io { path: path.display().to_string(), source }
}

/// Grey levels 0..=255 of `values` scaled so that `vmax` is white.
pub fn to_grey(values: &[f64], vmax: f64) -> Vec<u8> {
    let s = if vmax > 0.0 { 255.0 / vmax } else { 0.0 };
    values.iter().map(|v| (v * s).round().clamp(0.0, 255.0) as u8).collect()
}

/// Write an 8-bit grey PNG of `rows x cols` samples (row-major), `vmax` mapped to white.
pub fn write_png(path: &Path, rows: usize, cols: usize, values: &[f64], vmax: f64) -> Result<(), SpacetimeError> {
    if values.len() != rows * cols {
        return Err(SpacetimeError::SizeMismatch { what: "frame".into(), a: vec![values.len()], b: vec![rows, cols] });
    }
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), cols as u32, rows as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    let bad =
        |e: png::EncodingError| SpacetimeError::BadFile { path: path.display().to_string(), reason: e.to_string() };
    let mut w = enc.write_header().map_err(bad)?;
    w.write_image_data(&to_grey(values, vmax)).map_err(bad)?;
    w.finish().map_err(bad)
}

/// Write an animated grey GIF (looping) of equally sized frames, `vmax` mapped to white.
pub fn write_gif(
    path: &Path,
    rows: usize,
    cols: usize,
    frames: &[Vec<f64>],
    vmax: f64,
    delay_cs: u16,
) -> Result<(), SpacetimeError> {
    if rows > u16::MAX as usize || cols > u16::MAX as usize {
        return Err(SpacetimeError::BadParameter("frame too large for GIF".into()));
    }
    let palette: Vec<u8> = (0..=255u8).flat_map(|v| [v, v, v]).collect();
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let bad =
        |e: gif::EncodingError| SpacetimeError::BadFile { path: path.display().to_string(), reason: e.to_string() };
    let mut enc = gif::Encoder::new(BufWriter::new(file), cols as u16, rows as u16, &palette).map_err(bad)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(bad)?;
    for f in frames {
        if f.len() != rows * cols {
            return Err(SpacetimeError::SizeMismatch { what: "frame".into(), a: vec![f.len()], b: vec![rows, cols] });
        }
        let mut frame = gif::Frame::from_indexed_pixels(cols as u16, rows as u16, to_grey(f, vmax), None);
        frame.delay = delay_cs;
        enc.write_frame(&frame).map_err(bad)?;
    }
    Ok(())
}

/// Surfaces are written for 2 space dimensions, from one value per cell.
fn check_surface_input(grid: &SpaceTimeGrid, len: usize, what: &str) -> Result<(), SpacetimeError> {
    if grid.space_dims() != 2 {
        return Err(SpacetimeError::BadParameter(format!("the surface of a {what} is written for 2 space dimensions")));
    }
    if len != grid.n_cells() {
        return Err(SpacetimeError::SizeMismatch { what: what.into(), a: vec![len], b: grid.shape().to_vec() });
    }
    Ok(())
}

/// The lateral boundary `Gamma` of a set of space-time cells (n = 2: time x rows x cols) as a triangle mesh with
/// coordinates `(x = col, y = row, z = t)` on the unit cube: every face between a cell of the set and a cell
/// outside it (or the box side), except the temporal faces at `t = 0` and `t = 1`. Two triangles per face,
/// consistently oriented outward.
pub fn swept_surface(grid: &SpaceTimeGrid, inside: &[bool]) -> Result<TriMesh, SpacetimeError> {
    check_surface_input(grid, inside.len(), "cell set")?;
    let sh = grid.shape();
    let mut verts: Vec<[f64; 3]> = Vec::new();
    let mut index: HashMap<[usize; 3], u32> = HashMap::new();
    let mut tris: Vec<[u32; 3]> = Vec::new();
    let mut vid = |p: [usize; 3], verts: &mut Vec<[f64; 3]>| -> u32 {
        *index.entry(p).or_insert_with(|| {
            verts.push([p[2] as f64 / sh[2] as f64, p[1] as f64 / sh[1] as f64, p[0] as f64 / sh[0] as f64]);
            (verts.len() - 1) as u32
        })
    };
    for c in 0..grid.n_cells() {
        if !inside[c] {
            continue;
        }
        let i = [grid.coord(c, 0), grid.coord(c, 1), grid.coord(c, 2)];
        for a in 0..3 {
            for up in [false, true] {
                if a == 0 && ((up && i[0] + 1 == sh[0]) || (!up && i[0] == 0)) {
                    continue; // temporal faces Gamma_0, Gamma_1
                }
                let st = grid.strides()[a];
                let outside = if up { i[a] + 1 == sh[a] || !inside[c + st] } else { i[a] == 0 || !inside[c - st] };
                if !outside {
                    continue;
                }
                let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
                let mut base = i;
                if up {
                    base[a] += 1;
                }
                let corner = |d1: usize, d2: usize| {
                    let mut p = base;
                    p[b1] += d1;
                    p[b2] += d2;
                    p
                };
                let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                let ids: Vec<u32> = q.iter().map(|&p| vid(p, &mut verts)).collect();
                // (t, row, col) -> (col, row, t) is an odd permutation: flip so the normal points outward.
                if up {
                    tris.push([ids[0], ids[2], ids[1]]);
                    tris.push([ids[0], ids[3], ids[2]]);
                } else {
                    tris.push([ids[0], ids[1], ids[2]]);
                    tris.push([ids[0], ids[2], ids[3]]);
                }
            }
        }
    }
    TriMesh::new(verts, tris).map_err(|e| SpacetimeError::BadParameter(e.to_string()))
}

/// The zero level set of a cell-centred `psi` on a grid of 2 space dimensions (the swept hypersurface as the
/// paper renders it, Section 4.1 / Figure 2): marching tetrahedra over the lattice of cell centres, each cube of
/// 8 neighbouring centres split into the 6 tetrahedra around its main diagonal (no ambiguous cases), the crossing
/// on each edge placed by linear interpolation and shared by the triangles that meet there. Coordinates are
/// `(x = col, y = row, z = t)` on the unit cube like [`swept_surface`]; triangles face towards `psi > 0`. The
/// surface spans the first to the last time row's centres.
pub fn level_set_surface(grid: &SpaceTimeGrid, psi: &[f64]) -> Result<TriMesh, SpacetimeError> {
    check_surface_input(grid, psi.len(), "level set")?;
    let sh = grid.shape();
    let st = grid.strides();
    let centre = |c: usize| -> [f64; 3] {
        let (k, i, j) = (grid.coord(c, 0), grid.coord(c, 1), grid.coord(c, 2));
        [(j as f64 + 0.5) / sh[2] as f64, (i as f64 + 0.5) / sh[1] as f64, (k as f64 + 0.5) / sh[0] as f64]
    };
    let mut verts: Vec<[f64; 3]> = Vec::new();
    let mut on_edge: HashMap<(usize, usize), u32> = HashMap::new();
    let mut crossing = |a: usize, b: usize, verts: &mut Vec<[f64; 3]>| -> u32 {
        let key = (a.min(b), a.max(b));
        *on_edge.entry(key).or_insert_with(|| {
            let (pa, pb) = (centre(a), centre(b));
            let t = psi[a] / (psi[a] - psi[b]);
            verts.push([0, 1, 2].map(|d| pa[d] + t * (pb[d] - pa[d])));
            (verts.len() - 1) as u32
        })
    };
    let mut tris: Vec<[u32; 3]> = Vec::new();
    const PERMS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    for k in 0..sh[0].saturating_sub(1) {
        for i in 0..sh[1].saturating_sub(1) {
            for j in 0..sh[2].saturating_sub(1) {
                let base = k * st[0] + i * st[1] + j * st[2];
                for perm in PERMS {
                    // The path from the cube's first corner to its opposite one, one axis at a time.
                    let mut tet = [base; 4];
                    for (step, &axis) in perm.iter().enumerate() {
                        tet[step + 1] = tet[step] + st[axis];
                    }
                    let (inn, out): (Vec<usize>, Vec<usize>) = tet.iter().partition(|&&c| psi[c] < 0.0);
                    let faces: Vec<[(usize, usize); 3]> = match (inn.len(), out.len()) {
                        (1, 3) => vec![[(inn[0], out[0]), (inn[0], out[1]), (inn[0], out[2])]],
                        (3, 1) => vec![[(inn[0], out[0]), (inn[1], out[0]), (inn[2], out[0])]],
                        (2, 2) => vec![
                            [(inn[0], out[0]), (inn[0], out[1]), (inn[1], out[1])],
                            [(inn[0], out[0]), (inn[1], out[1]), (inn[1], out[0])],
                        ],
                        _ => continue,
                    };
                    let mean = |cells: &[usize]| -> [f64; 3] {
                        let mut m = [0.0; 3];
                        for &c in cells {
                            let p = centre(c);
                            (0..3).for_each(|d| m[d] += p[d] / cells.len() as f64);
                        }
                        m
                    };
                    let towards_out = {
                        let (a, b) = (mean(&inn), mean(&out));
                        [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
                    };
                    for f in faces {
                        let mut t = f.map(|(a, b)| crossing(a, b, &mut verts));
                        let [p, q, r] = t.map(|v| verts[v as usize]);
                        let (u, v) = ([0, 1, 2].map(|d| q[d] - p[d]), [0, 1, 2].map(|d| r[d] - p[d]));
                        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
                        if n[0] * towards_out[0] + n[1] * towards_out[1] + n[2] * towards_out[2] < 0.0 {
                            t.swap(1, 2);
                        }
                        tris.push(t);
                    }
                }
            }
        }
    }
    TriMesh::new(verts, tris).map_err(|e| SpacetimeError::BadParameter(e.to_string()))
}

/// Write a triangle mesh by extension (`.vtk`, `.vtu`, `.ply`, ...); refuses to overwrite unless `overwrite`.
pub fn write_surface(path: &Path, mesh: TriMesh, overwrite: bool) -> Result<(), SpacetimeError> {
    use monge_geometry::io::{write_mesh, WriteOptions};
    use monge_geometry::mesh::Mesh;
    write_mesh(path, &Mesh::Surface(mesh), WriteOptions { overwrite, ..Default::default() })
        .map_err(|e| SpacetimeError::BadFile { path: path.display().to_string(), reason: e.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_set_surface_of_a_cylinder_lies_on_it_and_faces_out() {
        let (nt, n, r) = (8, 32, 0.3);
        let g = SpaceTimeGrid::new(nt, &[n, n]).unwrap();
        let psi: Vec<f64> = (0..g.n_cells())
            .map(|c| {
                let x = g.centre(c);
                ((x[1] - 0.5).powi(2) + (x[2] - 0.5).powi(2)).sqrt() - r
            })
            .collect();
        let m = level_set_surface(&g, &psi).unwrap();
        // Every vertex on the circle (linear interpolation of the exact distance is exact along radial lines and
        // off by O(h^2 / r) along others).
        let worst = m.vertices.iter().map(|p| (((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2)).sqrt() - r).abs());
        let worst = worst.fold(0.0, f64::max);
        assert!(worst < 0.1 / n as f64, "vertex {worst} off the cylinder");
        // Area of the lateral surface between the first and last time rows' centres.
        let exact = std::f64::consts::TAU * r * (1.0 - 1.0 / nt as f64);
        assert!((m.area() - exact).abs() < 0.01 * exact, "area {} against {exact}", m.area());
        // Outward: every normal points away from the axis.
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.corners(t);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            let uz = (b[2] - a[2], c[2] - a[2]);
            let nrm = [u[1] * uz.1 - uz.0 * v[1], uz.0 * v[0] - u[0] * uz.1];
            let out = [(a[0] + b[0] + c[0]) / 3.0 - 0.5, (a[1] + b[1] + c[1]) / 3.0 - 0.5];
            assert!(nrm[0] * out[0] + nrm[1] * out[1] >= -1e-15, "triangle {t} faces inwards");
        }
    }
}
