//! Compressed sparse rows: the vertex -> simplices incidence of a mesh.

/// A compressed-sparse-row incidence: row `i` is `items[offsets[i]..offsets[i + 1]]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Csr {
    /// Row starts, `n_rows + 1` entries.
    pub offsets: Vec<usize>,
    /// Concatenated rows.
    pub items: Vec<u32>,
}

impl Csr {
    /// Builds the incidence `vertex -> elements` from elements given as vertex lists; rows list element ids
    /// in increasing order. Indices must be `< n_rows` (meshes are validated on construction).
    pub fn from_elements<const K: usize>(n_rows: usize, elements: &[[u32; K]]) -> Csr {
        let mut offsets = vec![0usize; n_rows + 1];
        for e in elements {
            for &v in e {
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n_rows {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut items = vec![0u32; offsets[n_rows]];
        for (id, e) in elements.iter().enumerate() {
            for &v in e {
                items[fill[v as usize]] = id as u32;
                fill[v as usize] += 1;
            }
        }
        Csr { offsets, items }
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Row `i` (empty when out of range).
    pub fn row(&self, i: usize) -> &[u32] {
        if i + 1 >= self.offsets.len() {
            return &[];
        }
        &self.items[self.offsets[i]..self.offsets[i + 1]]
    }
}
