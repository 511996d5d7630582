//! NIfTI-1 single-file volumes (`.nii`, <https://nifti.nimh.nih.gov/nifti-1/>), read in either byte order.
//!
//! The 348-byte header: `sizeof_hdr = 348` at byte 0 (read in either byte order, which fixes the file's),
//! `dim[0..8]` (i16) at 40, `datatype` (i16) at 70, `bitpix` at 72, `vox_offset` (f32) at 108, `scl_slope` and
//! `scl_inter` (f32) at 112 and 116, the magic `n+1\0` at 344. Voxels follow at `vox_offset`, x fastest, so the
//! grid's shape is the dims reversed: `(nz, ny, nx)` (C order, like every grid). Data types: u8, i8, i16, u16,
//! i32, u32, f32, f64. A non-zero finite `scl_slope` scales the stored values (`slope * v + inter`). Trailing
//! axes of length 1 beyond the second (a 3D volume stored with nt = 1) are dropped. Gzipped files
//! (`.nii.gz`), the two-file `.hdr`/`.img` form and NIfTI-2 are refused with a message saying so. Written
//! volumes are little-endian f64 with `vox_offset` 352 and unit voxel sizes.

use super::error::{escape_bytes, shape_text, GridError, GridFormat};
use super::Grid;
use crate::limits;
use std::path::Path;

const HEADER: usize = 348;
/// Where the written voxels start: the header and the 4-byte (empty) extension flag.
const WRITE_OFFSET: usize = 352;

/// Parse the bytes of a `.nii` file against the process-wide memory budget; `name` names it in errors.
pub fn parse_nifti(bytes: &[u8], name: &str) -> Result<Grid, GridError> {
    parse_nifti_with_budget(bytes, name, limits::budget())
}

/// [`parse_nifti`] against an explicit memory budget in bytes.
pub fn parse_nifti_with_budget(bytes: &[u8], name: &str, budget: u64) -> Result<Grid, GridError> {
    let header = |field: &'static str, problem: String| GridError::Header {
        path: name.to_string(),
        format: GridFormat::Nifti,
        field,
        problem,
    };
    let unsupported = |field: &'static str, value: String, accepted: &'static str| GridError::Unsupported {
        path: name.to_string(),
        format: GridFormat::Nifti,
        field,
        value,
        accepted,
    };
    if bytes.starts_with(&[0x1f, 0x8b]) {
        return Err(unsupported("compression", "gzip".into(), "decompress it first (gunzip)"));
    }
    if bytes.len() < HEADER {
        return Err(header("header", format!("{} bytes: shorter than the 348-byte NIfTI-1 header", bytes.len())));
    }
    let word = |at: usize| [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]];
    let little = match (i32::from_le_bytes(word(0)), i32::from_be_bytes(word(0))) {
        (348, _) => true,
        (_, 348) => false,
        (540, _) | (_, 540) => return Err(unsupported("sizeof_hdr", "540".into(), "NIfTI-2 is not supported")),
        (n, _) => return Err(header("sizeof_hdr", format!("{n}: not a NIfTI-1 file (need 348)"))),
    };
    match &bytes[344..348] {
        b"n+1\0" => {}
        b"ni1\0" => {
            return Err(unsupported("magic", "ni1".into(), "a two-file .hdr/.img pair: give a single-file .nii"))
        }
        m => return Err(header("magic", format!("\"{}\": need \"n+1\"", escape_bytes(m, 4)))),
    }
    let i16_at = |at: usize| {
        let b = [bytes[at], bytes[at + 1]];
        if little {
            i16::from_le_bytes(b)
        } else {
            i16::from_be_bytes(b)
        }
    };
    let f32_at = |at: usize| if little { f32::from_le_bytes(word(at)) } else { f32::from_be_bytes(word(at)) };
    let rank = i16_at(40);
    if !(1..=7).contains(&rank) {
        return Err(header("dim[0]", format!("{rank}: the number of dimensions is 1 to 7")));
    }
    let mut dims: Vec<usize> = Vec::new();
    for k in 1..=rank as usize {
        let n = i16_at(40 + 2 * k);
        if n < 1 {
            return Err(header("dim", format!("dim[{k}] = {n}: dimensions must be positive")));
        }
        dims.push(n as usize);
    }
    while dims.len() > 2 && dims.last() == Some(&1) {
        dims.pop();
    }
    let (datatype, bitpix) = (i16_at(70), i16_at(72));
    let width = match datatype {
        2 | 256 => 1,
        4 | 512 => 2,
        8 | 768 | 16 => 4,
        64 => 8,
        _ => {
            return Err(unsupported(
                "datatype",
                datatype.to_string(),
                "only real scalar voxels: u8, i8, i16, u16, i32, u32, f32, f64",
            ))
        }
    };
    if bitpix as usize != 8 * width {
        return Err(header("bitpix", format!("{bitpix} does not match datatype {datatype} ({} bits)", 8 * width)));
    }
    let shape: Vec<usize> = dims.iter().rev().copied().collect();
    let offset = f32_at(108);
    if !(offset.is_finite() && offset >= HEADER as f32 && offset.fract() == 0.0) {
        return Err(header("vox_offset", format!("{offset}: must be a whole byte offset of at least 348")));
    }
    // Compared as f64 so that an offset beyond usize (1e30) is an error about the offset, not a size.
    if f64::from(offset) > bytes.len() as f64 {
        return Err(header("vox_offset", format!("{offset} is past the end of the file ({} bytes)", bytes.len())));
    }
    let offset = offset as usize;
    // Seven i16 dims can hold 32767^7 voxels: the count is checked, and the byte count taken in u128.
    let count = Grid::count(&shape)
        .ok_or_else(|| header("dim", format!("{}: the number of voxels overflows", shape_text(&shape))))?;
    let expected = count as u128 * width as u128;
    let found = (bytes.len() - offset) as u64;
    if u128::from(found) < expected {
        return Err(GridError::DataLength { path: name.into(), format: GridFormat::Nifti, expected, found });
    }
    limits::check_with_budget(&format!("NIfTI volume {}", shape_text(&shape)), count as u128, "voxels", 8, budget)
        .map_err(|source| GridError::TooLarge { path: name.into(), source })?;
    let (slope, inter) = (f32_at(112), f32_at(116));
    let (slope, inter) =
        if slope != 0.0 && slope.is_finite() { (f64::from(slope), f64::from(inter)) } else { (1.0, 0.0) };
    let values = bytes[offset..offset + count * width]
        .chunks_exact(width)
        .map(|b| {
            let mut raw = [0u8; 8];
            raw[..width].copy_from_slice(b);
            if !little {
                raw[..width].reverse();
            }
            let [a, b, c, d, ..] = raw;
            let v = match datatype {
                2 => f64::from(a),
                256 => f64::from(a as i8),
                4 => f64::from(i16::from_le_bytes([a, b])),
                512 => f64::from(u16::from_le_bytes([a, b])),
                8 => f64::from(i32::from_le_bytes([a, b, c, d])),
                768 => f64::from(u32::from_le_bytes([a, b, c, d])),
                16 => f64::from(f32::from_le_bytes([a, b, c, d])),
                _ => f64::from_le_bytes(raw),
            };
            // The identity scaling (what the writer stores) leaves the value as stored: `1 * -0.0 + 0` would
            // turn a negative zero positive (found by the `read_grid` fuzz target).
            if (slope, inter) == (1.0, 0.0) {
                v
            } else {
                slope * v + inter
            }
        })
        .collect();
    Ok(Grid { shape, values })
}

/// The bytes of a single-file NIfTI-1 volume holding `grid` (shape `(.., ny, nx)`, 1 to 7 axes of at most 32767)
/// as little-endian f64; `name` names it in errors.
pub fn nifti_bytes(grid: &Grid, name: &str) -> Result<Vec<u8>, GridError> {
    grid.check(name, GridFormat::Nifti)?;
    let too_big = grid.shape.iter().any(|&n| n > i16::MAX as usize);
    if grid.shape.is_empty() || grid.shape.len() > 7 || too_big {
        return Err(GridError::Shape {
            path: name.into(),
            format: GridFormat::Nifti,
            shape: grid.shape.clone(),
            values: grid.values.len(),
            problem: "NIfTI-1 holds 1 to 7 axes of at most 32767".into(),
        });
    }
    let mut h = vec![0u8; WRITE_OFFSET];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    h[40..42].copy_from_slice(&(grid.shape.len() as i16).to_le_bytes());
    for (k, &n) in grid.shape.iter().rev().enumerate() {
        h[42 + 2 * k..44 + 2 * k].copy_from_slice(&(n as i16).to_le_bytes());
    }
    for k in grid.shape.len() + 1..8 {
        h[40 + 2 * k..42 + 2 * k].copy_from_slice(&1i16.to_le_bytes());
    }
    h[70..72].copy_from_slice(&64i16.to_le_bytes());
    h[72..74].copy_from_slice(&64i16.to_le_bytes());
    // pixdim: qfac 1 and unit voxel sizes.
    for k in 0..8 {
        h[76 + 4 * k..80 + 4 * k].copy_from_slice(&1f32.to_le_bytes());
    }
    h[108..112].copy_from_slice(&(WRITE_OFFSET as f32).to_le_bytes());
    h[112..116].copy_from_slice(&1f32.to_le_bytes());
    h[344..348].copy_from_slice(b"n+1\0");
    h.reserve(8 * grid.values.len());
    for v in &grid.values {
        h.extend_from_slice(&v.to_le_bytes());
    }
    Ok(h)
}

/// Write `grid` to `path` as a `.nii` file (see [`nifti_bytes`]), replacing any file there.
pub fn write_nifti(path: &Path, grid: &Grid) -> Result<(), GridError> {
    super::write_encoded(path, grid, nifti_bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(b: &[u8]) -> String {
        parse_nifti(b, "v.nii").unwrap_err().to_string()
    }

    #[test]
    fn float64_volume_round_trips_in_c_order() {
        let g = Grid::new(vec![4, 3, 2], (0..24).map(|k| k as f64 * 0.5).collect()).unwrap();
        let bytes = nifti_bytes(&g, "v").unwrap();
        // dim[1] is x, the fastest axis: the last entry of the shape.
        assert_eq!(i16::from_le_bytes([bytes[42], bytes[43]]), 2);
        assert_eq!(parse_nifti(&bytes, "v").unwrap(), g);
        let flat = Grid::new(vec![3, 5], vec![1.0; 15]).unwrap();
        assert_eq!(parse_nifti(&nifti_bytes(&flat, "v").unwrap(), "v").unwrap(), flat);
        assert!(nifti_bytes(&Grid::new(vec![40000, 1], vec![0.0; 40000]).unwrap(), "v").is_err());
    }

    #[test]
    fn big_endian_int16_with_scaling() {
        let mut h = vec![0u8; 348 + 4 + 8];
        h[0..4].copy_from_slice(&348i32.to_be_bytes());
        h[40..42].copy_from_slice(&2i16.to_be_bytes());
        h[42..44].copy_from_slice(&2i16.to_be_bytes());
        h[44..46].copy_from_slice(&2i16.to_be_bytes());
        h[70..72].copy_from_slice(&4i16.to_be_bytes());
        h[72..74].copy_from_slice(&16i16.to_be_bytes());
        h[108..112].copy_from_slice(&352f32.to_be_bytes());
        h[112..116].copy_from_slice(&2f32.to_be_bytes());
        h[116..120].copy_from_slice(&1f32.to_be_bytes());
        h[344..348].copy_from_slice(b"n+1\0");
        for (k, v) in [1i16, -2, 300, 0].iter().enumerate() {
            h[352 + 2 * k..354 + 2 * k].copy_from_slice(&v.to_be_bytes());
        }
        let d = parse_nifti(&h, "v").unwrap();
        assert_eq!(d.shape, vec![2, 2]);
        assert_eq!(d.values, vec![3.0, -3.0, 601.0, 1.0]);
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let good = nifti_bytes(&Grid::new(vec![2, 2, 2], vec![1.0; 8]).unwrap(), "v").unwrap();
        assert!(err(&good[..100]).contains("shorter than the 348-byte"));
        assert!(matches!(parse_nifti(&good[..good.len() - 1], "v"), Err(GridError::DataLength { .. })));
        assert!(err(&[0x1f, 0x8b, 8, 0]).contains("gunzip"));
        let mut b = good.clone();
        b[344..348].copy_from_slice(b"ni1\0");
        assert!(err(&b).contains(".hdr/.img"));
        let mut b = good.clone();
        b[70..72].copy_from_slice(&32i16.to_le_bytes());
        assert!(err(&b).contains("datatype 32"));
        let mut b = good.clone();
        b[0..4].copy_from_slice(&540i32.to_le_bytes());
        assert!(err(&b).contains("NIfTI-2"));
        let mut b = good.clone();
        b[44..46].copy_from_slice(&0i16.to_le_bytes());
        assert!(err(&b).contains("dim[2] = 0"));
        let mut b = good.clone();
        b[344..348].copy_from_slice(b"\x1b[0m");
        assert!(!err(&b).contains('\x1b'));
    }

    /// The tester's `vox_offset` 1e30 (once "volume too large"): the message names the field.
    #[test]
    fn a_huge_vox_offset_names_vox_offset() {
        let mut b = nifti_bytes(&Grid::new(vec![2, 2], vec![1.0; 4]).unwrap(), "v").unwrap();
        b[108..112].copy_from_slice(&1e30f32.to_le_bytes());
        let e = parse_nifti(&b, "v.nii").unwrap_err();
        assert!(matches!(e, GridError::Header { field: "vox_offset", .. }), "{e}");
        assert!(e.to_string().contains("vox_offset"), "{e}");
        b[108..112].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(err(&b).contains("vox_offset"));
    }

    #[test]
    fn declared_sizes_are_checked_without_overflow_or_allocation() {
        let mut b = nifti_bytes(&Grid::new(vec![2, 2], vec![1.0; 4]).unwrap(), "v").unwrap();
        b[40..42].copy_from_slice(&7i16.to_le_bytes());
        for k in 1..=7 {
            b[40 + 2 * k..42 + 2 * k].copy_from_slice(&32767i16.to_le_bytes());
        }
        let e = parse_nifti(&b, "v").unwrap_err();
        assert!(matches!(e, GridError::Header { field: "dim", .. }), "{e}");
        let g = Grid::new(vec![10, 10], vec![1.0; 100]).unwrap();
        let e = parse_nifti_with_budget(&nifti_bytes(&g, "v").unwrap(), "v", 500).unwrap_err();
        assert!(matches!(e, GridError::TooLarge { .. }), "{e}");
    }
}
