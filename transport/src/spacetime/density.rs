//! Densities on the unit square (cube): cell-centred samples, read from PNG or `.npy`, normalised to unit mass.

use super::SpacetimeError;
use std::io::{Read, Write};
use std::path::Path;

/// A density sampled at the cell centres of a regular grid on `[0, 1]^n` (row-major, first axis slowest).
/// After [`Density::normalised`] the values are mass per unit volume with `sum(values) * cell_volume = 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Density {
    /// Cells per axis (for an image: rows, then columns).
    pub shape: Vec<usize>,
    /// Row-major samples.
    pub values: Vec<f64>,
}

impl Density {
    /// Wrap raw samples (not yet validated or normalised).
    pub fn from_values(shape: Vec<usize>, values: Vec<f64>) -> Result<Self, SpacetimeError> {
        let n: usize = shape.iter().product();
        if shape.is_empty() || shape.len() > 3 || n == 0 || n != values.len() {
            return Err(SpacetimeError::SizeMismatch {
                what: "density samples".into(),
                a: vec![values.len()],
                b: shape,
            });
        }
        Ok(Density { shape, values })
    }

    /// Cell volume `prod 1 / shape[a]`.
    pub fn cell_volume(&self) -> f64 {
        self.shape.iter().map(|&n| 1.0 / n as f64).product()
    }

    /// Total mass `sum(values) * cell_volume`.
    pub fn mass(&self) -> f64 {
        self.values.iter().sum::<f64>() * self.cell_volume()
    }

    /// Check every sample is finite and non-negative and the mass positive; `which` names the density in errors.
    pub fn validate(&self, which: &str) -> Result<(), SpacetimeError> {
        for (i, &v) in self.values.iter().enumerate() {
            if !v.is_finite() {
                return Err(SpacetimeError::NonFinite { which: which.into(), index: i });
            }
            if v < 0.0 {
                return Err(SpacetimeError::Negative { which: which.into(), index: i, value: v });
            }
        }
        if !(self.mass() > 0.0) {
            return Err(SpacetimeError::ZeroMass { which: which.into() });
        }
        Ok(())
    }

    /// The validated density scaled to unit mass.
    pub fn normalised(&self, which: &str) -> Result<Self, SpacetimeError> {
        self.validate(which)?;
        let s = 1.0 / self.mass();
        Ok(Density { shape: self.shape.clone(), values: self.values.iter().map(|v| v * s).collect() })
    }

    /// The density on the grid coarsened by 2 along every axis (every shape entry must be even): each coarse
    /// sample sums its `2^n` children, so the coarse samples are `2^n` times the mean (normalise before use).
    pub(crate) fn halved(&self) -> Result<Density, SpacetimeError> {
        let shape: Vec<usize> = self.shape.iter().map(|&k| k / 2).collect();
        let fine_strides = super::grid::strides_of(&self.shape);
        let coarse_strides = super::grid::strides_of(&shape);
        let mut values = vec![0.0; shape.iter().product()];
        for (i, &v) in self.values.iter().enumerate() {
            let ci: usize =
                (0..shape.len()).map(|a| ((i / fine_strides[a]) % self.shape[a]) / 2 * coarse_strides[a]).sum();
            values[ci] += v;
        }
        Density::from_values(shape, values)
    }

    /// Cell-centre coordinates of sample `i`.
    pub fn centre(&self, i: usize) -> Vec<f64> {
        let mut rem = i;
        let mut x = vec![0.0; self.shape.len()];
        for a in (0..self.shape.len()).rev() {
            x[a] = ((rem % self.shape[a]) as f64 + 0.5) / self.shape[a] as f64;
            rem /= self.shape[a];
        }
        x
    }

    fn from_fn<F: Fn(&[f64]) -> f64>(shape: &[usize], f: F) -> Result<Self, SpacetimeError> {
        let n: usize = shape.iter().product();
        let mut d = Density::from_values(shape.to_vec(), vec![0.0; n])?;
        for i in 0..n {
            let x = d.centre(i);
            d.values[i] = f(&x);
        }
        d.normalised("generated")
    }

    /// An axis-aligned Gaussian `N(mean, diag(sigma^2))` sampled at cell centres, normalised to unit mass.
    pub fn gaussian(shape: &[usize], mean: &[f64], sigma: &[f64]) -> Result<Self, SpacetimeError> {
        if mean.len() != shape.len() || sigma.len() != shape.len() || sigma.iter().any(|&s| !(s > 0.0)) {
            return Err(SpacetimeError::BadParameter("gaussian: mean/sigma do not match the shape".into()));
        }
        Self::from_fn(shape, |x| {
            (-0.5 * x.iter().zip(mean).zip(sigma).map(|((x, m), s)| ((x - m) / s).powi(2)).sum::<f64>()).exp()
        })
    }

    /// The indicator of the ball `|x - centre| < radius` sampled at cell centres, normalised to unit mass.
    pub fn ball(shape: &[usize], centre: &[f64], radius: f64) -> Result<Self, SpacetimeError> {
        if centre.len() != shape.len() {
            return Err(SpacetimeError::BadParameter("ball: centre does not match the shape".into()));
        }
        Self::from_fn(shape, |x| if dist2(x, centre) < radius * radius { 1.0 } else { 0.0 })
    }

    /// The smooth compactly supported bump `(1 - |x - centre|^2 / radius^2)^2` on the ball, normalised.
    pub fn bump(shape: &[usize], centre: &[f64], radius: f64) -> Result<Self, SpacetimeError> {
        if centre.len() != shape.len() {
            return Err(SpacetimeError::BadParameter("bump: centre does not match the shape".into()));
        }
        Self::from_fn(shape, |x| {
            let r2 = dist2(x, centre) / (radius * radius);
            if r2 < 1.0 {
                (1.0 - r2).powi(2)
            } else {
                0.0
            }
        })
    }

    /// Read a density: `.png` (8- or 16-bit grey, grey+alpha uses the grey channel) or `.npy` (float64,
    /// C order, 1 to 3 axes). The samples are returned as read (see [`Density::normalised`]).
    pub fn read(path: &Path) -> Result<Self, SpacetimeError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => read_png(path),
            Some("npy") => read_npy(path),
            _ => Err(SpacetimeError::BadFile {
                path: path.display().to_string(),
                reason: "unknown density format (expected .png or .npy)".into(),
            }),
        }
    }
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn io_err(path: &Path, source: std::io::Error) -> SpacetimeError {
    SpacetimeError::Io { path: path.display().to_string(), source }
}

fn bad(path: &Path, reason: impl Into<String>) -> SpacetimeError {
    SpacetimeError::BadFile { path: path.display().to_string(), reason: reason.into() }
}

fn read_png(path: &Path) -> Result<Density, SpacetimeError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(|e| io_err(path, e))?;
    parse_png(&bytes).map_err(|r| bad(path, r))
}

/// Decode the bytes of a grey PNG (8- or 16-bit, grey or grey+alpha; lower bit depths are expanded) into samples
/// in `[0, 1]`, rows first.
pub fn parse_png(bytes: &[u8]) -> Result<Density, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader.output_buffer_size().ok_or("image too large")?;
    if size > 1 << 30 {
        return Err("image too large".into());
    }
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        other => return Err(format!("colour type {other:?}: a grey image is expected")),
    };
    let (w, h) = (info.width as usize, info.height as usize);
    let mut values = Vec::with_capacity(w * h);
    for row in 0..h {
        let line = buf.get(row * info.line_size..(row + 1) * info.line_size).ok_or("short image data")?;
        for col in 0..w {
            let v = match info.bit_depth {
                png::BitDepth::Sixteen => {
                    let k = 2 * channels * col;
                    u16::from_be_bytes([line[k], line[k + 1]]) as f64 / 65535.0
                }
                png::BitDepth::Eight => line[channels * col] as f64 / 255.0,
                other => return Err(format!("bit depth {other:?} after expansion")),
            };
            values.push(v);
        }
    }
    Density::from_values(vec![h, w], values).map_err(|e| e.to_string())
}

/// Parse a `.npy` file of float64 samples.
pub fn read_npy(path: &Path) -> Result<Density, SpacetimeError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(|e| io_err(path, e))?;
    parse_npy(&bytes).map_err(|r| bad(path, r))
}

/// Parse the bytes of a `.npy` file (format 1.0, 2.0 or 3.0; dtype `<f8`, C order).
pub fn parse_npy(bytes: &[u8]) -> Result<Density, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not a .npy file (bad magic)".into());
    }
    let (hlen, start): (usize, usize) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = bytes.get(start..start.saturating_add(hlen)).ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(header).map_err(|_| "header is not text")?;
    let descr = dict_value(header, "descr").ok_or("no descr in header")?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != "<f8" && descr != "f8" {
        return Err(format!("dtype {descr}: float64 ('<f8') is expected"));
    }
    let fortran = dict_value(header, "fortran_order").ok_or("no fortran_order in header")?;
    if fortran.trim() != "False" {
        return Err("Fortran-ordered arrays are not supported".into());
    }
    let shape_s = dict_value(header, "shape").ok_or("no shape in header")?;
    let shape: Vec<usize> = shape_s
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| format!("bad shape {shape_s}")))
        .collect::<Result<_, _>>()?;
    if shape.is_empty() || shape.len() > 3 {
        return Err(format!("shape {shape:?}: 1 to 3 axes are expected"));
    }
    let n = shape.iter().try_fold(1usize, |a, &b| a.checked_mul(b)).ok_or("shape overflows")?;
    let data = &bytes[start + hlen..];
    if data.len() != n.checked_mul(8).ok_or("shape overflows")? {
        return Err(format!("{} data bytes for shape {shape:?} (expected {})", data.len(), n * 8));
    }
    let values = data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
    Density::from_values(shape, values).map_err(|e| e.to_string())
}

fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let k1 = format!("'{key}'");
    let at = header.find(&k1)? + k1.len();
    let rest = header[at..].trim_start().strip_prefix(':')?.trim_start();
    if rest.starts_with('(') {
        let end = rest.find(')')?;
        Some(&rest[..=end])
    } else {
        let end = rest.find(',').or_else(|| rest.find('}'))?;
        Some(rest[..end].trim())
    }
}

/// Write samples as a `.npy` float64 file (format 1.0, C order).
pub fn write_npy(path: &Path, shape: &[usize], values: &[f64]) -> Result<(), SpacetimeError> {
    let shape_s = if shape.len() == 1 {
        format!("({},)", shape[0])
    } else {
        format!("({})", shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "))
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape_s}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * values.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::File::create(path).and_then(|mut f| f.write_all(&out)).map_err(|e| io_err(path, e))
}
