//! The restricted Laguerre cells of a [`SimplexSoup`] as a [`CellOracle`] (simplex-soup paper, Section 6.1).
//!
//! Cells come from [`monge_geometry::restricted::LaguerreDiagram`] (exact combinatorics); the squared distance
//! of Proposition 25 from a BVH over the soup's triangles (for tetrahedra: their faces, and zero inside a tet);
//! the components of Definition 5 by joining simplices that share a facet (an edge of a triangle, a face of a
//! tet), with vertices identified by their coordinates, so that a soup with duplicated vertices is judged by
//! its geometry. The last diagram is kept, so that a new weight vector for the same sites reuses its
//! triangulation's insertion order ([`LaguerreDiagram::with_weights`]).

use super::error::SupportComponent;
use super::oracle::CellOracle;
use monge_geometry::bvh::{TetBvh, TriangleBvh};
use monge_geometry::mesh::{TetMesh, TriMesh};
use monge_geometry::restricted::{CellIntegrals, LaguerreDiagram, Pieces, RestrictedError, SimplexSoup, SoupKind};
use std::collections::HashMap;
use std::sync::Mutex;

/// A simplex soup with its BVH, ready for [`super::solve`].
pub struct SoupSource<'s> {
    soup: &'s SimplexSoup,
    triangles: TriangleBvh,
    tets: Option<TetBvh>,
    diameter: f64,
    cache: Mutex<Option<(Vec<[f64; 3]>, LaguerreDiagram<'s>)>>,
}

impl<'s> SoupSource<'s> {
    /// Wrap `soup` (builds the BVH).
    pub fn new(soup: &'s SimplexSoup) -> SoupSource<'s> {
        let vertices = soup.vertices().to_vec();
        let (triangles, tets) = match soup.kind() {
            SoupKind::Volume => {
                let tets: Vec<[u32; 4]> =
                    (0..soup.len()).map(|s| { let t = soup.simplex(s); [t[0], t[1], t[2], t[3]] }).collect();
                let faces: Vec<[u32; 3]> = tets
                    .iter()
                    .flat_map(|t| [[t[1], t[2], t[3]], [t[0], t[3], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[1]]])
                    .collect();
                let tm = TetMesh { vertices: vertices.clone(), tets, ..Default::default() };
                (TriMesh { vertices, triangles: faces, ..Default::default() }, Some(TetBvh::new(&tm)))
            }
            _ => {
                let tris = (0..soup.len()).map(|s| { let t = soup.simplex(s); [t[0], t[1], t[2]] }).collect();
                (TriMesh { vertices, triangles: tris, ..Default::default() }, None)
            }
        };
        let diameter = match triangles.bounding_box() {
            Some((lo, hi)) => ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt(),
            None => 0.0,
        };
        SoupSource { soup, triangles: TriangleBvh::new(&triangles), tets, diameter, cache: Mutex::new(None) }
    }

    /// The soup.
    pub fn soup(&self) -> &'s SimplexSoup {
        self.soup
    }

    /// The closest point of the support's triangles (or tet faces) to `p`.
    pub fn closest_point(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        self.triangles.closest_point(p).map(|c| c.point)
    }

    /// `f` of the diagram at `psi`, from the cached diagram of the same sites when there is one (then kept for the
    /// next call). With `refuse_hidden`, `None` as soon as some site is known to be hidden, and the cache is left as
    /// it was: the next trial (a shorter step) starts from the last diagram again.
    fn diagram<T>(
        &self,
        sites: &[[f64; 3]],
        psi: &[f64],
        refuse_hidden: bool,
        f: impl FnOnce(&LaguerreDiagram<'s>) -> T,
    ) -> Result<Option<T>, RestrictedError> {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        match cache.as_mut() {
            Some((s, old)) if s.as_slice() == sites => {
                let diagram = if refuse_hidden {
                    match old.with_weights_unless_hidden(psi)? {
                        Some(d) => d,
                        None => return Ok(None),
                    }
                } else {
                    old.with_weights(psi)?
                };
                let out = f(&diagram);
                *old = diagram;
                Ok(Some(out))
            }
            _ => {
                let diagram = LaguerreDiagram::new(self.soup, sites, psi)?;
                let out = (!refuse_hidden || !diagram.has_hidden_sites()).then(|| f(&diagram));
                *cache = Some((sites.to_vec(), diagram));
                Ok(out)
            }
        }
    }

    /// The pieces of the restricted diagram at `psi` (polygons with owners, dual triangles).
    pub fn pieces(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<Pieces, RestrictedError> {
        Ok(self.diagram(sites, psi, false, |d| d.pieces())?.expect("nothing refused"))
    }
}

impl CellOracle for SoupSource<'_> {
    type Error = RestrictedError;

    fn integrate(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<CellIntegrals, RestrictedError> {
        Ok(self.diagram(sites, psi, false, |d| d.integrate())?.expect("nothing refused"))
    }

    fn integrate_unless_empty(&self, sites: &[[f64; 3]], psi: &[f64]) -> Result<Option<CellIntegrals>, RestrictedError> {
        self.diagram(sites, psi, true, |d| d.integrate())
    }

    fn total_mass(&self) -> f64 {
        self.soup.total_mass()
    }

    fn squared_distance_to_support(&self, p: [f64; 3]) -> f64 {
        if let Some(tets) = &self.tets {
            if tets.locate(p).is_some() {
                return 0.0;
            }
        }
        self.triangles.closest_point(p).map(|c| c.dist2).unwrap_or(f64::INFINITY)
    }

    fn support_components(&self) -> Option<Vec<SupportComponent>> {
        Some(facet_components(self.soup))
    }

    fn diameter(&self) -> f64 {
        self.diameter
    }

    fn volumetric(&self) -> bool {
        self.soup.kind() == SoupKind::Volume
    }
}

/// Components of the soup's simplices joined through shared facets (vertices compared by coordinates), largest
/// first. Zero-measure simplices are left out (they carry no mass).
pub fn facet_components(soup: &SimplexSoup) -> Vec<SupportComponent> {
    let n = soup.len();
    let k = soup.corners_per_simplex();
    let verts = soup.vertices();
    // Weld vertices by coordinates.
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let welded: Vec<u32> = verts
        .iter()
        .map(|p| {
            let key = p.map(|x| (x + 0.0).to_bits());
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut facet_owner: HashMap<Vec<u32>, usize> = HashMap::new();
    let live: Vec<bool> = (0..n).map(|s| soup.measure(s) > 0.0).collect();
    for s in 0..n {
        if !live[s] {
            continue;
        }
        let v: Vec<u32> = soup.simplex(s)[..k].iter().map(|&i| welded[i as usize]).collect();
        for skip in 0..k {
            let mut f: Vec<u32> = (0..k).filter(|&c| c != skip).map(|c| v[c]).collect();
            f.sort_unstable();
            match facet_owner.get(&f) {
                Some(&o) => {
                    let (a, b) = (find(&mut parent, o), find(&mut parent, s));
                    if a != b {
                        parent[a.max(b)] = a.min(b);
                    }
                }
                None => {
                    facet_owner.insert(f, s);
                }
            }
        }
    }
    let mut comps: HashMap<usize, SupportComponent> = HashMap::new();
    for s in 0..n {
        if !live[s] {
            continue;
        }
        let r = find(&mut parent, s);
        let c = comps.entry(r).or_insert(SupportComponent { simplices: 0, mass: 0.0, first_simplex: s });
        c.simplices += 1;
        c.mass += soup.simplex_mass(s);
    }
    let mut out: Vec<SupportComponent> = comps.into_values().collect();
    out.sort_by(|a, b| b.simplices.cmp(&a.simplices).then(a.first_simplex.cmp(&b.first_simplex)));
    out
}
