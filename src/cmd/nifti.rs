//! NIfTI-1 single-file volumes (`.nii`) as grid densities for `monge sqp`.
//!
//! The NIfTI-1 header is 348 bytes (<https://nifti.nimh.nih.gov/nifti-1/>): `sizeof_hdr = 348` at byte 0 (read in
//! either byte order, which fixes the file's), `dim[0..8]` (i16) at 40, `datatype` (i16) at 70, `bitpix` at 72,
//! `vox_offset` (f32) at 108, `scl_slope` and `scl_inter` (f32) at 112 and 116, and the magic `n+1\0` at 344.
//! Voxels follow at `vox_offset`, x fastest, which is the grid's cell order (axis 0 fastest). A non-zero
//! `scl_slope` scales the stored values (`slope * v + inter`). Gzipped files (`.nii.gz`) and the two-file
//! `.hdr`/`.img` form are refused with a message saying so.

use super::sqp::Density;

/// Parse a `.nii` file's bytes into a 2D or 3D density; a message naming what is wrong otherwise.
pub fn parse_nifti(bytes: &[u8]) -> Result<Density, String> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        return Err("gzip-compressed NIfTI: decompress it first (gunzip)".into());
    }
    if bytes.len() < 348 {
        return Err(format!("{} bytes: shorter than the 348-byte NIfTI-1 header", bytes.len()));
    }
    let little = match (i32::from_le_bytes(word(bytes, 0)), i32::from_be_bytes(word(bytes, 0))) {
        (348, _) => true,
        (_, 348) => false,
        _ => return Err("not a NIfTI-1 file (sizeof_hdr is not 348; NIfTI-2 is not supported)".into()),
    };
    if &bytes[344..348] != b"n+1\0" {
        return Err(if &bytes[344..348] == b"ni1\0" {
            "a two-file NIfTI header (.hdr/.img): give a single-file .nii".into()
        } else {
            "no NIfTI-1 magic \"n+1\" at byte 344".into()
        });
    }
    let i16_at = |at: usize| {
        let b = [bytes[at], bytes[at + 1]];
        if little {
            i16::from_le_bytes(b)
        } else {
            i16::from_be_bytes(b)
        }
    };
    let f32_at =
        |at: usize| if little { f32::from_le_bytes(word(bytes, at)) } else { f32::from_be_bytes(word(bytes, at)) };
    let rank = i16_at(40);
    if !(1..=7).contains(&rank) {
        return Err(format!("dim[0] = {rank}: not a valid number of dimensions"));
    }
    let mut dims: Vec<usize> = Vec::new();
    for k in 1..=rank as usize {
        let n = i16_at(40 + 2 * k);
        if n < 1 {
            return Err(format!("dim[{k}] = {n}: dimensions must be positive"));
        }
        dims.push(n as usize);
    }
    // Trailing axes of length 1 (a 3D volume stored with nt = 1) do not count.
    while dims.len() > 2 && dims.last() == Some(&1) {
        dims.pop();
    }
    if !(dims.len() == 2 || dims.len() == 3) {
        return Err(format!("dimensions {dims:?}: need a 2D or 3D volume (one time point)"));
    }
    let (datatype, bitpix) = (i16_at(70), i16_at(72));
    let width = match datatype {
        2 | 256 => 1,
        4 | 512 => 2,
        8 | 768 | 16 => 4,
        64 => 8,
        _ => {
            return Err(format!("datatype {datatype}: only real scalar voxels (u8, i8, i16, u16, i32, u32, f32, f64)"))
        }
    };
    if bitpix as usize != 8 * width {
        return Err(format!("bitpix {bitpix} does not match datatype {datatype}"));
    }
    let offset = f32_at(108);
    if !(offset >= 348.0 && offset.fract() == 0.0) {
        return Err(format!("vox_offset {offset}: must be a whole byte offset of at least 348"));
    }
    let offset = offset as usize;
    let count: usize = dims.iter().product();
    let needed = offset.checked_add(count * width).ok_or("volume too large")?;
    if bytes.len() < needed {
        return Err(format!(
            "{} bytes, but {count} voxels of {width} bytes from offset {offset} need {needed}",
            bytes.len()
        ));
    }
    let (slope, inter) = (f32_at(112), f32_at(116));
    let (slope, inter) =
        if slope != 0.0 && slope.is_finite() { (f64::from(slope), f64::from(inter)) } else { (1.0, 0.0) };
    let voxel = |k: usize| -> f64 {
        let at = offset + k * width;
        let b = &bytes[at..at + width];
        let mut raw = [0u8; 8];
        raw[..width].copy_from_slice(b);
        if !little {
            raw[..width].reverse();
        }
        match datatype {
            2 => f64::from(raw[0]),
            256 => f64::from(raw[0] as i8),
            4 => f64::from(i16::from_le_bytes([raw[0], raw[1]])),
            512 => f64::from(u16::from_le_bytes([raw[0], raw[1]])),
            8 => f64::from(i32::from_le_bytes(word(&raw, 0))),
            768 => f64::from(u32::from_le_bytes(word(&raw, 0))),
            16 => f64::from(f32::from_le_bytes(word(&raw, 0))),
            _ => f64::from_le_bytes(raw),
        }
    };
    let values = (0..count).map(|k| slope * voxel(k) + inter).collect();
    Ok(Density { dims, values })
}

fn word(bytes: &[u8], at: usize) -> [u8; 4] {
    [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]
}

/// A `.nii` file's bytes (little-endian float64 voxels, x fastest), for the tests.
#[cfg(test)]
fn write_nifti(dims: &[usize], values: &[f64]) -> Vec<u8> {
    let mut h = vec![0u8; 352];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    h[40..42].copy_from_slice(&(dims.len() as i16).to_le_bytes());
    for (k, &n) in dims.iter().enumerate() {
        h[42 + 2 * k..44 + 2 * k].copy_from_slice(&(n as i16).to_le_bytes());
    }
    h[70..72].copy_from_slice(&64i16.to_le_bytes());
    h[72..74].copy_from_slice(&64i16.to_le_bytes());
    h[108..112].copy_from_slice(&352f32.to_le_bytes());
    h[112..116].copy_from_slice(&1f32.to_le_bytes());
    h[344..348].copy_from_slice(b"n+1\0");
    for v in values {
        h.extend_from_slice(&v.to_le_bytes());
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float64_volume_round_trips() {
        let values: Vec<f64> = (0..24).map(|k| k as f64 * 0.5).collect();
        let d = parse_nifti(&write_nifti(&[2, 3, 4], &values)).unwrap();
        assert_eq!(d.dims, vec![2, 3, 4]);
        assert_eq!(d.values, values);
        // A fourth axis of length 1 is dropped.
        let d = parse_nifti(&write_nifti(&[2, 3, 4, 1], &values)).unwrap();
        assert_eq!(d.dims, vec![2, 3, 4]);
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
        let d = parse_nifti(&h).unwrap();
        assert_eq!(d.dims, vec![2, 2]);
        assert_eq!(d.values, vec![3.0, -3.0, 601.0, 1.0]);
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let good = write_nifti(&[2, 2, 2], &[1.0; 8]);
        let err = |b: &[u8]| parse_nifti(b).unwrap_err();
        assert!(err(&good[..100]).contains("shorter than the 348-byte"));
        assert!(err(&good[..good.len() - 1]).contains("need"));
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
        let four = write_nifti(&[2, 2, 2, 3], &[1.0; 24]);
        assert!(err(&four).contains("one time point"));
    }
}
