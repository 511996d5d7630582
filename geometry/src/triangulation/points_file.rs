//! POINTS files: text with one point per line, `x y z` or `x y z w` (every line the same), `#` comments and blank
//! lines allowed. Errors name the file, the line and what is wrong.

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a POINTS file could not be read.
#[derive(Debug, Error)]
pub enum PointsFileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{path}: not UTF-8 text")]
    NotText {
        /// The file.
        path: PathBuf,
    },
    /// A line does not hold 3 or 4 numbers, or not as many as the first point's line.
    #[error("{path}:{line}: expected {expected} numbers (x y z or x y z w), found {found}")]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Numbers expected on this line.
        expected: String,
        /// Numbers found.
        found: usize,
    },
    /// A field is not a finite number.
    #[error("{path}:{line}: field {field} ({text:?}) is not a finite number")]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based field number.
        field: usize,
        /// The offending text.
        text: String,
    },
}

/// Points and, if the file has a fourth column, their weights.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedPoints {
    /// The coordinates.
    pub points: Vec<[f64; 3]>,
    /// The weights, when every line has four numbers.
    pub weights: Option<Vec<f64>>,
}

/// Read a POINTS file.
pub fn read_points_file(path: &Path) -> Result<WeightedPoints, PointsFileError> {
    let bytes = std::fs::read(path).map_err(|source| PointsFileError::Io { path: path.into(), source })?;
    let text = String::from_utf8(bytes).map_err(|_| PointsFileError::NotText { path: path.into() })?;
    parse_points(&text, path)
}

/// Parse the text of a POINTS file (`path` only names it in errors).
pub fn parse_points(text: &str, path: &Path) -> Result<WeightedPoints, PointsFileError> {
    let mut points = Vec::new();
    let mut weights = Vec::new();
    let mut columns: Option<usize> = None;
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut values = [0.0f64; 4];
        let mut found = 0;
        for (f, field) in line.split_whitespace().enumerate() {
            if f < 4 {
                values[f] = field.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                    PointsFileError::BadNumber { path: path.into(), line: k + 1, field: f + 1, text: field.into() }
                })?;
            }
            found += 1;
        }
        let expected = columns.unwrap_or(found);
        if !(found == 3 || found == 4) || found != expected {
            let expected = match columns {
                Some(c) => c.to_string(),
                None => "3 or 4".into(),
            };
            return Err(PointsFileError::FieldCount { path: path.into(), line: k + 1, expected, found });
        }
        columns = Some(found);
        points.push([values[0], values[1], values[2]]);
        if found == 4 {
            weights.push(values[3]);
        }
    }
    Ok(WeightedPoints { points, weights: (columns == Some(4)).then_some(weights) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_points_with_and_without_weights_and_names_bad_lines() {
        let p = Path::new("in.txt");
        let ok = parse_points("# comment\n0 0 0\n1 2 3 # trailing\n\n4 5 6\n", p).unwrap();
        assert_eq!(ok.points.len(), 3);
        assert_eq!(ok.weights, None);
        let w = parse_points("0 0 0 1.5\n1 1 1 -2\n", p).unwrap();
        assert_eq!(w.weights, Some(vec![1.5, -2.0]));
        let e = parse_points("0 0 0\n1 1\n", p).unwrap_err();
        assert_eq!(e.to_string(), "in.txt:2: expected 3 numbers (x y z or x y z w), found 2");
        let e = parse_points("0 0 0 1\n1 1 1\n", p).unwrap_err();
        assert!(matches!(e, PointsFileError::FieldCount { line: 2, found: 3, .. }));
        let e = parse_points("0 nan 0\n", p).unwrap_err();
        assert_eq!(e.to_string(), "in.txt:1: field 2 (\"nan\") is not a finite number");
        let e = parse_points("0 1e999 0\n", p).unwrap_err();
        assert!(matches!(e, PointsFileError::BadNumber { line: 1, field: 2, .. }));
    }
}
