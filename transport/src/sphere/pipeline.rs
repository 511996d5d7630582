//! The whole map: check, linear map, CEM, SEM and optionally AOMT, then the figures.

use super::aomt::{aomt_from, rotate_onto};
use super::linear_map::linear_map;
use super::refine::{refine, sem_from, Refine};
use super::stats::{area_ratio_stats, folded_on_sphere};
use super::surface::SurfaceData;
use super::{check_sphere_topology, SphereError, SphereMethod, SphereOptions, SphereRecord, SphereResult};
use crate::history::History;
use crate::map_geometry::{norm, scale, P3};
use crate::unfold::{edges, folded, unfold, UnfoldMesh, UnfoldOptions, UnfoldReport};
use monge_geometry::mesh::TriMesh;
use monge_geometry::vec3::{cross, dot, normalize, sub};

/// Maps a closed genus-0 surface onto the unit sphere by SEM or AOMT (see the module docs).
pub fn map_to_sphere(mesh: &TriMesh, opts: &SphereOptions) -> Result<SphereResult, SphereError> {
    map_to_sphere_with(mesh, opts, None, &mut |_| {})
}

/// [`map_to_sphere`], showing `progress` each record of [`SphereResult::history`] as it is made (the linear map,
/// then every CEM, SEM and AOMT iteration).
///
/// ```
/// use monge_geometry::mesh::TriMesh;
/// use monge_transport::sphere::{map_to_sphere_with_progress, SphereOptions};
/// // An octahedron stretched along z.
/// let v = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 2.0], [0.0, 0.0, -2.0]];
/// let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
/// let mesh = TriMesh::new(v, t).unwrap();
/// let mut stages = Vec::new();
/// let r = map_to_sphere_with_progress(&mesh, &SphereOptions::default(), &mut |rec| stages.push(rec.stage)).unwrap();
/// assert_eq!(stages.len(), r.history.len());
/// assert_eq!(stages[0], "linear");
/// ```
pub fn map_to_sphere_with_progress(
    mesh: &TriMesh,
    opts: &SphereOptions,
    progress: &mut dyn FnMut(&SphereRecord),
) -> Result<SphereResult, SphereError> {
    map_to_sphere_with(mesh, opts, None, progress)
}

/// [`map_to_sphere_with_progress`] with the AOMT target (and final rotation target) replaced by `target`.
pub(crate) fn map_to_sphere_with(
    mesh: &TriMesh,
    opts: &SphereOptions,
    target: Option<Vec<P3>>,
    progress: &mut dyn FnMut(&SphereRecord),
) -> Result<SphereResult, SphereError> {
    check_sphere_topology(mesh)?;
    let mut data = SurfaceData::new(mesh);
    if let Some(t) = target {
        data = data.with_target(t);
    }
    let mut history = History::new(progress);
    let mut s = linear_map(mesh, &data)?;
    history.push(SphereRecord { stage: "linear", iteration: 0, energy: data.conformal_excess(&s), cost: f64::NAN });
    let mut lu =
        refine(&data, &mut s, Refine::Conformal, opts.cem_iterations, opts.cem_radius, opts.tolerance, &mut history)?;
    lu += sem_from(&data, &mut s, opts, opts.sem_iterations, &mut history)?;
    if opts.method == SphereMethod::Aomt {
        lu += aomt_from(&data, &mut s, opts, &mut history)?;
    } else {
        rotate_onto(&mut s, &data.normalised, &data.vertex_mass);
    }
    for p in s.iter_mut() {
        let l = norm(*p);
        *p = scale(*p, 1.0 / l);
    }
    let stretch_raw = area_ratio_stats(&data, &s);
    let folded_triangles_raw = folded_on_sphere(&s, &data.tris);
    let unfold = opts.unfold.as_ref().map(|o| unfold_on_sphere(&data, mesh, &mut s, folded_triangles_raw, o));
    let moved = unfold.as_ref().is_some_and(|u| u.moved_vertices > 0);
    let (stretch_mean, stretch_std) = if moved { area_ratio_stats(&data, &s) } else { stretch_raw };
    Ok(SphereResult {
        energy_excess: data.stretch_excess(&s),
        stretch_mean,
        stretch_std,
        folded_triangles: if moved { folded_on_sphere(&s, &data.tris) } else { folded_triangles_raw },
        folded_triangles_raw,
        stretch_raw,
        unfold,
        transport_cost: data.cost(&s),
        positions: s,
        history: history.into_records(),
        lu_fallbacks: lu,
    })
}

/// Unfolds the sphere map `s` of `mesh` ([`crate::unfold`]): the cones `(o, a, b, c)` over the triangles from the
/// centre `o`, which is held. A cone's reference is its source triangle, scaled to its share of the sphere's area,
/// at height 1 above the apex; its target volume is that share.
fn unfold_on_sphere(
    data: &SurfaceData,
    mesh: &TriMesh,
    s: &mut Vec<P3>,
    folded_before: usize,
    opts: &UnfoldOptions,
) -> UnfoldReport {
    let n = s.len();
    let tets: Vec<[u32; 4]> = data.tris.iter().map(|t| [n as u32, t[0], t[1], t[2]]).collect();
    let x = &mesh.vertices;
    let source = |t: usize| {
        let [a, b, c] = data.tris[t].map(|v| x[v as usize]);
        let (ab, ac) = (sub(b, a), sub(c, a));
        let normal = cross(ab, ac);
        let area = 0.5 * dot(normal, normal).sqrt();
        let k = (4.0 * std::f64::consts::PI * data.area_frac[t] / area).sqrt();
        let (e1, e2) = (normalize(ab), normalize(cross(normal, ab)));
        let lift = |q: P3| [k * dot(q, e1), k * dot(q, e2), 1.0];
        let mut corners = [[0.0; 3], [0.0, 0.0, 1.0], lift(ab), lift(ac)];
        // Mirrored when that lift is not positively oriented in the fold test's convention.
        if folded(&[0, 1, 2, 3], &corners) {
            corners.iter_mut().for_each(|p| p[1] = -p[1]);
        }
        edges(corners)
    };
    let mut f = s.clone();
    f.push([0.0; 3]);
    let on_sphere: Vec<bool> = (0..=n).map(|v| v < n).collect();
    let pinned: Vec<bool> = (0..=n).map(|v| v == n).collect();
    let m = UnfoldMesh { tets: &tets, source: &source, mu: &data.area_frac, on_sphere: &on_sphere, pinned: &pinned };
    let report = unfold(&m, &mut f, folded_before, opts);
    f.pop();
    *s = f;
    report
}
