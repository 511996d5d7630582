//! The exact validity checker: every invariant of a regular triangulation, decided by exact predicates.
//!
//! Checked: mutual adjacency across identical faces; every finite tetrahedron positively oriented; every facet
//! between finite cells locally regular (the opposite vertex not in conflict with the power sphere, exactly and
//! under the perturbation); the hull locally convex at every hull edge (with a closed hull, that is convexity);
//! every hidden point not in conflict with the cell that contains it; every point a vertex or hidden, and every
//! duplicate hidden by a point at least as heavy. Together these characterise the regular triangulation (for
//! generic input it is unique), so a passing check is an oracle independent of how the triangulation was built.

use super::error::ValidityError;
use super::regular::{Location, PointStatus, RegularTriangulation};
use super::tds::{face_key, INFINITE, NO_CELL};
use monge_predicates::{power_insphere, power_insphere_laguerre_sos, Sign};

impl RegularTriangulation {
    /// Check every invariant exactly; the first violation found is returned.
    ///
    /// ```
    /// use monge_geometry::triangulation::RegularTriangulation;
    /// let cube: Vec<[f64; 3]> = (0..8).map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64]).collect();
    /// // Eight cospherical points: degenerate, resolved by symbolic perturbation into a valid triangulation.
    /// let t = RegularTriangulation::new(&cube, None).unwrap();
    /// t.check().unwrap();
    /// assert!(t.hidden().is_empty());
    /// ```
    pub fn check(&self) -> Result<(), ValidityError> {
        let tds = &self.tds;
        for c in tds.cells() {
            let v = tds.cells[c as usize].v;
            for i in 0..4 {
                let n = tds.cells[c as usize].n[i];
                let adjacency = ValidityError::Adjacency { cell: c, neighbour: n };
                if n as usize >= tds.capacity() || !tds.alive[n as usize] {
                    return Err(adjacency);
                }
                let j = tds.index_of_neighbor(n, c).ok_or(adjacency.clone())?;
                if face_key(v, i) != face_key(tds.cells[n as usize].v, j) {
                    return Err(adjacency);
                }
            }
            for &x in &v {
                if x != INFINITE && self.status[self.input(x) as usize] != PointStatus::Vertex {
                    return Err(ValidityError::Missing { point: self.input(x) });
                }
            }
            match v.iter().position(|&x| x == INFINITE) {
                None => self.check_finite_cell(c)?,
                Some(k) => self.check_hull_cell(c, k)?,
            }
        }
        self.check_points()
    }

    fn check_finite_cell(&self, c: u32) -> Result<(), ValidityError> {
        let tds = &self.tds;
        let v = tds.cells[c as usize].v;
        if super::regular::orientation(self.p(v[0]), self.p(v[1]), self.p(v[2]), self.p(v[3])) != Sign::Positive {
            return Err(ValidityError::Orientation { tet: self.input_cell(v) });
        }
        for i in 0..4 {
            let n = tds.cells[c as usize].n[i];
            if tds.is_infinite(n) {
                continue;
            }
            let j = tds.index_of_neighbor(n, c).expect("checked adjacency");
            let o = tds.cells[n as usize].v[j];
            let w = |k: usize| self.wp(v[k]);
            let exact = power_insphere(w(0), w(1), w(2), w(3), self.wp(o));
            let ids = [v[0], v[1], v[2], v[3], o].map(|x| self.input(x));
            let perturbed = power_insphere_laguerre_sos(w(0), w(1), w(2), w(3), self.wp(o), ids);
            if exact == Sign::Negative || perturbed == Sign::Negative {
                return Err(ValidityError::NotLocallyRegular { tet: self.input_cell(v), opposite: self.input(o) });
            }
        }
        Ok(())
    }

    fn check_hull_cell(&self, c: u32, k: usize) -> Result<(), ValidityError> {
        let tds = &self.tds;
        let v = tds.cells[c as usize].v;
        let facet = face_key(self.input_cell(v), k);
        // The finite neighbour's opposite vertex lies inside; every neighbouring hull facet's far vertex must not
        // be strictly outside this facet.
        for j in 0..4 {
            let n = tds.cells[c as usize].n[j];
            let far = tds.cells[n as usize].v[tds.index_of_neighbor(n, c).expect("checked adjacency")];
            if far == INFINITE {
                continue;
            }
            let side = self.orientation_replacing(c, k, self.p(far));
            let bad = if j == k { side != Sign::Negative } else { side == Sign::Positive };
            if bad {
                return Err(ValidityError::NotConvex { facet, vertex: self.input(far) });
            }
        }
        Ok(())
    }

    fn check_points(&self) -> Result<(), ValidityError> {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let start = self.any_cell();
        let mut handle = vec![INFINITE; self.points.len()];
        for (v, &i) in self.order.iter().enumerate() {
            handle[i as usize] = v as u32;
        }
        for (i, status) in self.status.iter().enumerate() {
            let point = i as u32;
            let v = handle[i];
            match *status {
                PointStatus::Vertex => {
                    let c = if v == INFINITE { NO_CELL } else { self.vertex_cell[v as usize] };
                    if c as usize >= self.tds.capacity()
                        || !self.tds.alive[c as usize]
                        || !self.tds.cells[c as usize].v.contains(&v)
                    {
                        return Err(ValidityError::Missing { point });
                    }
                }
                PointStatus::Duplicate(winner) => {
                    let ok = v == INFINITE
                        && self.points[winner as usize] == self.points[i]
                        && self.weights[winner as usize] >= self.weights[i];
                    if !ok {
                        return Err(ValidityError::NotHidden { point, tet: [winner, INFINITE, INFINITE, INFINITE] });
                    }
                }
                PointStatus::Hidden => match self.locate(self.points[i], start, &mut rng) {
                    Location::Outside(c) => {
                        return Err(ValidityError::NotHidden {
                            point,
                            tet: self.input_cell(self.tds.cells[c as usize].v),
                        })
                    }
                    Location::Inside(c) => {
                        let cell = self.tds.cells[c as usize].v;
                        let w = |k: usize| self.wp(cell[k]);
                        let q = self.points[i];
                        if power_insphere(w(0), w(1), w(2), w(3), [q[0], q[1], q[2], self.weights[i]]) == Sign::Negative
                        {
                            return Err(ValidityError::NotHidden { point, tet: self.input_cell(cell) });
                        }
                    }
                },
            }
        }
        Ok(())
    }
}
