//! The check the restricted-cells fuzz target runs, shared with its corpus-replay test.
//!
//! Bytes decode into a small soup (triangles in space, tetrahedra, or planar triangles) and sites, all snapped to
//! a coarse lattice so that bisectors pass through soup vertices, along edges and faces, and sites sit on the soup;
//! weights are lattice values too. Duplicated sites must give the typed error; otherwise the cells must partition
//! every simplex (masses sum to the soup's mass), be non-negative, and nothing may panic. In a volume soup, the
//! cells taken whole from the triangulation must integrate as clipping them does.

use super::{LaguerreDiagram, RestrictedError, SimplexSoup, SoupKind};
use crate::mesh::{TetMesh, TriMesh};

/// Decode `data` into a soup and sites with weights (at most 12 simplices and 24 sites).
pub fn decode(data: &[u8]) -> Option<(SimplexSoup, Vec<[f64; 3]>, Vec<f64>)> {
    let (&mode, rest) = data.split_first()?;
    let (&counts, rest) = rest.split_first()?;
    let simplices = 1 + (counts % 12) as usize;
    let corners = if mode % 3 == 1 { 4 } else { 3 };
    let lattice = |b: u8| f64::from(b % 5) / 2.0;
    let mut bytes = rest.iter().copied();
    let mut vertices = Vec::new();
    let mut cells = Vec::new();
    for _ in 0..simplices {
        let mut cell = [0u32; 4];
        for c in cell.iter_mut().take(corners) {
            let p = [
                lattice(bytes.next()?),
                lattice(bytes.next()?),
                if mode % 3 == 2 { 0.0 } else { lattice(bytes.next()?) },
            ];
            *c = vertices.len() as u32;
            vertices.push(p);
        }
        cells.push(cell);
    }
    let soup = match mode % 3 {
        0 => SimplexSoup::from_tri_mesh(
            &TriMesh::new(vertices, cells.iter().map(|c| [c[0], c[1], c[2]]).collect()).ok()?,
        ),
        1 => SimplexSoup::from_tet_mesh(&TetMesh::new(vertices, cells).ok()?),
        _ => SimplexSoup::planar(
            vertices.iter().map(|p| [p[0], p[1]]).collect(),
            cells.iter().map(|c| [c[0], c[1], c[2]]).collect(),
        ),
    }
    .ok()?;
    let mut sites = Vec::new();
    let mut psi = Vec::new();
    while sites.len() < 24 {
        let (Some(a), Some(b), Some(c), Some(w)) = (bytes.next(), bytes.next(), bytes.next(), bytes.next()) else {
            break;
        };
        sites.push([lattice(a) - 0.25, lattice(b), if mode % 3 == 2 { 0.0 } else { lattice(c) }]);
        psi.push(f64::from(w % 7) / 8.0 - 0.25);
    }
    (!sites.is_empty()).then_some((soup, sites, psi))
}

/// Runs the restricted cells on the decoded input and checks the partition.
pub fn check(data: &[u8]) {
    let Some((soup, sites, psi)) = decode(data) else {
        return;
    };
    match LaguerreDiagram::new(&soup, &sites, &psi).map(|d| {
        let cells = d.integrate();
        // Volume and planar soups take cells whole from the triangulation: clipping is their oracle.
        if soup.kind() != SoupKind::Surface {
            let clipped = d.integrate_by_clipping();
            let scale = soup.total_mass().max(1.0);
            for i in 0..sites.len() {
                assert!((cells.mass[i] - clipped.mass[i]).abs() <= 1e-12 * scale, "whole cell {i}: mass");
                assert!((cells.cost[i] - clipped.cost[i]).abs() <= 1e-12 * scale * 16.0, "whole cell {i}: cost");
            }
        }
        cells
    }) {
        Ok(cells) => {
            let total: f64 = cells.mass.iter().sum();
            let expected = soup.total_mass();
            assert!(cells.mass.iter().all(|&m| m >= 0.0), "negative mass");
            assert!((total - expected).abs() <= 1e-12 * expected.max(1.0), "partition: {total} vs {expected}");
            assert!(cells.hessian.iter().all(|e| e.coefficient >= 0.0 && e.i < e.j), "bad Hessian entry");
        }
        Err(RestrictedError::DuplicateSite { first, second, .. }) => {
            assert_eq!(sites[first], sites[second])
        }
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// The far-sites check: the soup and sites of [`decode`] (after two leading bytes), the sites translated by
/// `10^k` (`k` up to 12) along a lattice direction and, in one mode, given weights of the order of the squared
/// offset (as the OT solver's initial weights `-d(y, K)^2` are); the cells must still partition the soup to a relative
/// `10^-12` (module `monge_predicates::PointFilter`: the bisectors in the frame of each simplex).
pub fn check_far(data: &[u8]) {
    let [offset, mode, rest @ ..] = data else {
        return;
    };
    let Some((soup, mut sites, mut psi)) = decode(rest) else {
        return;
    };
    if soup.kind() == SoupKind::Planar {
        return; // planar sites must stay in the plane; the planar case is covered by `check`
    }
    let distance = 10f64.powi(i32::from(offset % 13));
    let direction = [f64::from(mode % 3) - 1.0, f64::from((mode / 3) % 3) - 1.0, 1.0];
    for (y, w) in sites.iter_mut().zip(psi.iter_mut()) {
        let moved: [f64; 3] = std::array::from_fn(|a| y[a] + distance * direction[a]);
        if mode & 0x80 != 0 {
            // -|y - y_0|^2 about the untranslated lattice: weights of order 1e24 whose differences matter.
            let d2: f64 = (0..3).map(|a| (moved[a] - y[a]) * (moved[a] - y[a])).sum();
            *w = *w * distance - d2;
        }
        *y = moved;
    }
    match LaguerreDiagram::new(&soup, &sites, &psi) {
        Ok(d) => {
            let cells = d.integrate();
            let total: f64 = cells.mass.iter().sum();
            let expected = soup.total_mass();
            assert!(cells.mass.iter().all(|&m| m >= 0.0), "negative mass");
            assert!(
                (total - expected).abs() <= 1e-12 * expected,
                "partition at 1e{}: {total} vs {expected}",
                offset % 13
            );
        }
        Err(RestrictedError::DuplicateSite { first, second, .. }) => {
            assert_eq!(sites[first], sites[second])
        }
        Err(e) => panic!("unexpected error {e}"),
    }
}
