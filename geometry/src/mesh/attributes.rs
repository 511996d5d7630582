//! Per-vertex and per-element data carried along by meshes (PLY properties, TetGen attributes, VTK fields).

/// A named scalar field, one value per vertex or per element.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarField {
    /// Field name as found in (or written to) the file.
    pub name: String,
    /// One value per vertex or per element.
    pub values: Vec<f64>,
}

/// Optional data attached to the vertices or to the elements of a mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Attributes {
    /// Scalar fields, in file order.
    pub scalars: Vec<ScalarField>,
    /// RGBA colours (alpha 255 when the file has none).
    pub colors: Option<Vec<[u8; 4]>>,
}

impl Attributes {
    /// True when there is no field and no colour.
    pub fn is_empty(&self) -> bool {
        self.scalars.is_empty() && self.colors.is_none()
    }

    /// Checks that every field has exactly `n` values; returns the first offending field name.
    pub(crate) fn check_len(&self, n: usize) -> Result<(), String> {
        for s in &self.scalars {
            if s.values.len() != n {
                return Err(s.name.clone());
            }
        }
        match &self.colors {
            Some(c) if c.len() != n => Err("colors".to_string()),
            _ => Ok(()),
        }
    }

    /// Keeps the entries whose `keep` flag is set (used when elements are removed).
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        for s in &mut self.scalars {
            let mut i = 0;
            s.values.retain(|_| {
                i += 1;
                keep[i - 1]
            });
        }
        if let Some(c) = &mut self.colors {
            let mut i = 0;
            c.retain(|_| {
                i += 1;
                keep[i - 1]
            });
        }
    }
}
