//! Unfolding a map onto the ball or the sphere: vertices moved until every image tet is positively oriented, the
//! vertices on the unit sphere kept on it.
//!
//! A ball map ([`crate::volume`]) unfolds its own tets, the interior first, then the boundary sliding on the sphere.
//! A sphere map ([`crate::sphere`]) unfolds the cones over its triangles from the centre, which stays put: a cone
//! `(o, a, b, c)` is positively oriented exactly when the triangle `(a, b, c)` is seen counter-clockwise from the
//! centre, the sphere's own fold test, and its volume is a third of the triangle's area (at distance about 1), so
//! the volume term keeps the sphere map area-preserving.
//!
//! V. Garanzha, I. Kaporin, L. Kudryavtseva, F. Protais, N. Ray, D. Sokolov, *Foldover-free maps in 50 lines of
//! code*, ACM Trans. Graph. 40(4), 102 (2021), arXiv:2102.03069. Each tet `t` has a reference shape, its source shape
//! scaled to its target volume (its share `mu_t` of the image's volume: for a ball map the volume VSEM gives it,
//! for a sphere map's cone its triangle's share of the area), and the map's Jacobian `J_t` against it. The energy is
//!
//! `F_eps = sum_t |ref_t| ( (1 - theta) tr(J^T J) / (3 chi(det J, eps)^(2/3)) + theta (det^2 J + 1) / (2 chi(det J, eps)) )`
//!
//! with the regularised determinant `chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2` (paper, equations (2)–(4): the
//! shape term is the 3D conformal distortion, the volume term is minimal at `det J = 1`). `chi > 0` for every `D`,
//! so `F_eps` is finite on folded maps too, and it tends to a barrier at `det J = 0` as `eps -> 0`. The paper's
//! Algorithm 1 lowers `eps` after each minimisation by the rule
//!
//! `sigma = max(1 - F / F_prev, 1/10)`, `mu = (1 - sigma) chi(D_min, eps)`,
//! `eps = 2 sqrt(mu (mu - D_min))` while `D_min < mu`,
//!
//! `D_min` the smallest determinant: `eps` shrinks as fast as the minimiser can follow, and the paper proves that the
//! minimisers of `F_eps` converge to a foldover-free map when one exists with the given boundary (its Section 4; the
//! guarantee is for the continuous problem, and for meshes it is observed on every case of their benchmark).
//!
//! Here the map is changed as little as possible: only the vertices within `rings` edges of a folded tet move
//! (counted through vertices that may move; the ring doubles, up to every such vertex, when the folds survive a
//! full schedule), those off the sphere first where there are any, and the unfolding
//! stops as soon as the exact orientation of every tet is positive and the barrier no longer acts (`D_min >= mu`).
//! Folds are decided by the exact `orient3d`, never by the sign of the floating-point determinant. Minimisation is
//! L-BFGS (10 pairs) with an Armijo backtracking line search, sequential and in tet order, so the result is the
//! same for every thread count.

use crate::map_geometry::{tet_volume, P3};
use monge_geometry::vec3::{dot, norm, normalize, sub};
use monge_predicates::{orient3d, Sign};
use std::collections::VecDeque;
use std::time::Instant;

/// Options of the unfolding stage ([`BallOptions::unfold`](crate::volume::BallOptions::unfold),
/// [`SphereOptions::unfold`](crate::sphere::SphereOptions::unfold)).
#[derive(Clone, Debug, PartialEq)]
pub struct UnfoldOptions {
    /// Vertices within this many edges of a folded tet move at first (doubled while folds remain).
    pub rings: usize,
    /// Weight `theta` of the volume term against the shape term. The paper untangles towards a shape; here the
    /// map should stay volume-preserving, so the volume term dominates (on spot_45k 0.95 raised the stretch std
    /// from the raw map's 0.237 to 0.245 where 1/2 gave 0.269; BENCHMARKS.md).
    pub theta: f64,
    /// `eps` updates per neighbourhood at most.
    pub max_rounds: usize,
    /// L-BFGS iterations per `eps` (a minimiser that is not followed closely leaves folds: with 40, brain_104k kept
    /// 20; BENCHMARKS.md).
    pub lbfgs_iterations: usize,
}

impl Default for UnfoldOptions {
    fn default() -> Self {
        UnfoldOptions { rings: 1, theta: 0.95, max_rounds: 30, lbfgs_iterations: 100 }
    }
}

/// What the unfolding stage did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct UnfoldReport {
    /// Folded tets (a sphere map's: triangles) before it (exact orientation).
    pub folded_before: usize,
    /// Folded tets (triangles) after it.
    pub folded_after: usize,
    /// Vertices that were free to move in the last neighbourhood tried.
    pub free_vertices: usize,
    /// Neighbourhoods tried (the ring doubles each time).
    pub neighbourhoods: usize,
    /// `eps` updates, over all neighbourhoods.
    pub rounds: usize,
    /// Vertices that moved, and the largest distance one moved.
    pub moved_vertices: usize,
    /// The largest distance a vertex moved.
    pub max_displacement: f64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// `eps` falls at least by this factor per round. The paper's rule alone (`sigma` from the relative decrease of the
/// whole energy) barely moves here: the folds are a handful of tets among tens of thousands near the optimum, so the
/// total hardly changes and `sigma` sits at its floor of 1/10.
const EPS_DECREASE: f64 = 0.5;

/// Rounds without a rise of the smallest determinant after which a neighbourhood is given up.
const STALL_ROUNDS: usize = 4;

/// A positive raw image tet of at least this fraction of its target volume is its own reference shape.
const KEEP_SHAPE: f64 = 0.25;

/// Whether the image of `tet` under `f` is folded (not positively oriented), decided exactly.
pub(crate) fn folded(tet: &[u32; 4], f: &[P3]) -> bool {
    let [a, b, c, d] = tet.map(|v| f[v as usize]);
    orient3d(a, b, c, d) != Sign::Negative
}

/// What the unfolding works on.
pub(crate) struct UnfoldMesh<'a> {
    /// The tets.
    pub tets: &'a [[u32; 4]],
    /// Tet `t`'s source shape: the edge matrix ([`edges`]) of a positively oriented tet, scaled here to the
    /// tet's target volume to make its reference shape.
    pub source: &'a dyn Fn(usize) -> [[f64; 3]; 3],
    /// The tets' target shares of the image's volume (any positive scale).
    pub mu: &'a [f64],
    /// Vertices on the unit sphere (they move as `q / |q|`).
    pub on_sphere: &'a [bool],
    /// Vertices that never move.
    pub pinned: &'a [bool],
}

/// One tet of the energy: its vertices, the inverse of its reference edge matrix and its reference volume.
struct Element {
    v: [u32; 4],
    inv: [[f64; 3]; 3],
    weight: f64,
}

/// The edge matrix of a tet: its edges from the first corner as the columns, `m[row][col]`.
pub(crate) fn edges(x: [P3; 4]) -> [[f64; 3]; 3] {
    let e = [sub(x[1], x[0]), sub(x[2], x[0]), sub(x[3], x[0])];
    let mut m = [[0.0; 3]; 3];
    for (c, col) in e.iter().enumerate() {
        for r in 0..3 {
            m[r][c] = col[r];
        }
    }
    m
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The cofactor matrix (`d det / d m`).
fn cofactor(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let (i1, i2, j1, j2) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
            c[i][j] = m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1];
        }
    }
    c
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn inverse(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let (c, d) = (cofactor(m), det3(m));
    let mut inv = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            inv[i][j] = c[j][i] / d;
        }
    }
    inv
}

/// `chi(D, eps)`, the regularised determinant, and its derivative in `D`.
fn chi(d: f64, eps: f64) -> (f64, f64) {
    let r = (eps * eps + d * d).sqrt();
    // For D < 0 the sum cancels: eps^2 / (2 (sqrt(eps^2 + D^2) - D)) is the same number, computed stably.
    // Likewise 1 + D / r = eps^2 / (r (r - D)) for the derivative.
    if d >= 0.0 {
        (0.5 * (d + r), 0.5 * (1.0 + d / r))
    } else {
        (0.5 * eps * eps / (r - d), 0.5 * eps * eps / (r * (r - d)))
    }
}

/// The energy of the elements at the positions `f`, and its gradient per vertex when `grad` is given.
fn energy(elements: &[Element], f: &[P3], eps: f64, theta: f64, mut grad: Option<&mut [P3]>) -> f64 {
    if let Some(g) = grad.as_deref_mut() {
        g.iter_mut().for_each(|x| *x = [0.0; 3]);
    }
    let mut total = 0.0;
    for e in elements {
        let x = e.v.map(|v| f[v as usize]);
        let dm = edges(x);
        let j = mul(&dm, &e.inv);
        let det = det3(&j);
        let tr: f64 = j.iter().flatten().map(|a| a * a).sum();
        let (c, dc) = chi(det, eps);
        let c23 = c.powf(2.0 / 3.0);
        let shape = tr / (3.0 * c23);
        let volume = (det * det + 1.0) / (2.0 * c);
        total += e.weight * ((1.0 - theta) * shape + theta * volume);
        if let Some(g) = grad.as_deref_mut() {
            // d/dJ: shape: 2J / (3 c^(2/3)) - (2/3) shape / c * dc * cof; volume: (det / c - volume / c * dc) * cof.
            let cof = cofactor(&j);
            let a = (1.0 - theta) * 2.0 / (3.0 * c23);
            let b = (1.0 - theta) * (-2.0 / 3.0) * shape / c * dc + theta * (det / c - volume / c * dc);
            let mut dj = [[0.0; 3]; 3];
            for r in 0..3 {
                for s in 0..3 {
                    dj[r][s] = e.weight * (a * j[r][s] + b * cof[r][s]);
                }
            }
            // J = D S^-1, so dE/dD = dE/dJ S^-T: column k of it is the gradient at vertex k + 1.
            let mut gsum = [0.0; 3];
            for k in 0..3 {
                let mut gk = [0.0; 3];
                for r in 0..3 {
                    gk[r] = (0..3).map(|s| dj[r][s] * e.inv[k][s]).sum();
                }
                let v = e.v[k + 1] as usize;
                for r in 0..3 {
                    g[v][r] += gk[r];
                    gsum[r] += gk[r];
                }
            }
            let v0 = e.v[0] as usize;
            for r in 0..3 {
                g[v0][r] -= gsum[r];
            }
        }
    }
    total
}

/// The smallest `det J` over the elements.
fn min_det(elements: &[Element], f: &[P3]) -> f64 {
    elements
        .iter()
        .map(|e| {
            let x = e.v.map(|v| f[v as usize]);
            det3(&mul(&edges(x), &e.inv))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The free vertices and how their coordinates are the unknowns: an interior vertex is its own position, a vertex
/// of the boundary is `q / |q|` for an unknown `q` (it stays on the unit sphere; `q` starts at the vertex itself).
struct Unknowns<'a> {
    free: &'a [u32],
    on_sphere: &'a [bool],
}

impl Unknowns<'_> {
    fn gather(&self, f: &[P3]) -> Vec<f64> {
        self.free.iter().flat_map(|&v| f[v as usize]).collect()
    }

    /// The positions for the unknowns `x`.
    fn place(&self, f: &mut [P3], x: &[f64]) {
        for (i, &v) in self.free.iter().enumerate() {
            let q = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            f[v as usize] = if self.on_sphere[i] { normalize(q) } else { q };
        }
    }

    /// The gradient in the unknowns `x` from the gradient in the positions: `(I - n n^T) g / |q|` on the sphere.
    fn pull(&self, g: &[P3], x: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(3 * self.free.len());
        for (i, &v) in self.free.iter().enumerate() {
            let gv = g[v as usize];
            if self.on_sphere[i] {
                let q = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let (r, n) = (norm(q), normalize(q));
                let gn = dot(gv, n);
                out.extend((0..3).map(|k| (gv[k] - gn * n[k]) / r));
            } else {
                out.extend(gv);
            }
        }
        out
    }
}

/// L-BFGS on the unknowns of the free vertices of `f`, at most `iterations` steps.
fn lbfgs(elements: &[Element], f: &mut [P3], unknowns: &Unknowns, eps: f64, theta: f64, iterations: usize) {
    const PAIRS: usize = 10;
    let dotv = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut x = unknowns.gather(f);
    let mut g_full = vec![[0.0; 3]; f.len()];
    let mut e = energy(elements, f, eps, theta, Some(&mut g_full));
    let mut g = unknowns.pull(&g_full, &x);
    let (mut ss, mut ys): (VecDeque<Vec<f64>>, VecDeque<Vec<f64>>) = (VecDeque::new(), VecDeque::new());
    for _ in 0..iterations {
        // Two-loop recursion: d = -H g.
        let mut q = g.clone();
        let mut alphas = Vec::with_capacity(ss.len());
        for (s, y) in ss.iter().zip(&ys).rev() {
            let a = dotv(s, &q) / dotv(y, s);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= a * yi);
            alphas.push(a);
        }
        let gn = dotv(&g, &g).sqrt().max(f64::MIN_POSITIVE);
        if let (Some(s), Some(y)) = (ss.back(), ys.back()) {
            let gamma = dotv(s, y) / dotv(y, y);
            q.iter_mut().for_each(|v| *v *= gamma);
        } else {
            // First step: a hundredth of the ball's radius per unit gradient.
            q.iter_mut().for_each(|v| *v *= 1e-2 / gn);
        }
        for ((s, y), a) in ss.iter().zip(&ys).zip(alphas.iter().rev()) {
            let b = dotv(y, &q) / dotv(y, s);
            q.iter_mut().zip(s).for_each(|(qi, si)| *qi += (a - b) * si);
        }
        let mut d: Vec<f64> = q.iter().map(|v| -v).collect();
        let mut slope = dotv(&g, &d);
        if !(slope < 0.0) {
            // Not a descent direction (stale curvature pairs): steepest descent instead.
            ss.clear();
            ys.clear();
            d = g.iter().map(|v| -v * 1e-2 / gn).collect();
            slope = dotv(&g, &d);
        }
        if !(slope < 0.0) {
            break;
        }
        let mut t = 1.0;
        let mut accepted = None;
        let mut xt = x.clone();
        for _ in 0..40 {
            xt.iter_mut().zip(&x).zip(&d).for_each(|((a, b), c)| *a = b + t * c);
            unknowns.place(f, &xt);
            let et = energy(elements, f, eps, theta, None);
            if et <= e + 1e-4 * t * slope {
                accepted = Some(et);
                break;
            }
            t *= 0.5;
        }
        if accepted.is_none() {
            unknowns.place(f, &x);
            break;
        }
        let e_new = energy(elements, f, eps, theta, Some(&mut g_full));
        let g_new = unknowns.pull(&g_full, &xt);
        let s: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = g_new.iter().zip(&g).map(|(a, b)| a - b).collect();
        if dotv(&s, &y) > 1e-12 * dotv(&s, &s).sqrt() * dotv(&y, &y).sqrt() {
            ss.push_back(s);
            ys.push_back(y);
            if ss.len() > PAIRS {
                ss.pop_front();
                ys.pop_front();
            }
        }
        let done = (e - e_new).abs() <= 1e-12 * e.abs();
        (x, e, g) = (xt, e_new, g_new);
        if done {
            break;
        }
    }
}

/// Move vertices of the map `f` of `m`, which has `folded_before` folded tets, until no tet is folded (module
/// docs). Returns what was done; when the map had no fold it is left untouched.
pub(crate) fn unfold(m: &UnfoldMesh, f: &mut [P3], folded_before: usize, opts: &UnfoldOptions) -> UnfoldReport {
    let start = Instant::now();
    let tets = m.tets;
    let count_folded = |f: &[P3]| tets.iter().filter(|t| folded(t, f)).count();
    let mut report = UnfoldReport { folded_before, folded_after: folded_before, ..Default::default() };
    if folded_before == 0 {
        report.seconds = start.elapsed().as_secs_f64();
        return report;
    }
    let original = f.to_vec();
    let nv = f.len();
    // Each tet's target volume: its share mu_t of the image's volume, the volume VSEM aims at.
    let image: f64 =
        tets.iter().map(|t| tet_volume(f[t[0] as usize], f[t[1] as usize], f[t[2] as usize], f[t[3] as usize])).sum();
    let mu_total: f64 = m.mu.iter().sum();
    // The raw image tet itself where it is positive and not far below its target volume (so that the energy is at
    // its minimum, J = I, on every such tet the map leaves alone), the scaled source tet elsewhere.
    let reference: Vec<([[f64; 3]; 3], f64)> = tets
        .iter()
        .zip(m.mu)
        .enumerate()
        .map(|(i, (t, &mu))| {
            let target = mu / mu_total * image.abs();
            let y = t.map(|v| f[v as usize]);
            let own = edges(y);
            let s = (m.source)(i);
            if !folded(t, f) && det3(&own) / det3(&s) > 0.0 && det3(&own).abs() / 6.0 >= KEEP_SHAPE * target {
                return (inverse(&own), target);
            }
            let scale = (target / (det3(&s).abs() / 6.0)).cbrt();
            let s = s.map(|row| row.map(|a| a * scale));
            (inverse(&s), target)
        })
        .collect();
    // Vertex -> tets, and vertex neighbours for the rings.
    let mut vertex_tets: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for (t, tet) in tets.iter().enumerate() {
        for &v in tet {
            vertex_tets[v as usize].push(t as u32);
        }
    }
    let movable = |v: usize| !m.pinned[v];
    let movable_count = (0..nv).filter(|&v| movable(v)).count();
    // Whether some vertex off the sphere may move (a sphere map's cones have none: only the sphere moves there).
    let has_interior = (0..nv).any(|v| movable(v) && !m.on_sphere[v]);
    let mut rings = opts.rings.max(1);
    loop {
        report.neighbourhoods += 1;
        // Within `rings` edges of a vertex of a folded tet (breadth-first over tets), never through a pinned
        // vertex (a sphere map's centre is a corner of every cone).
        let mut dist = vec![usize::MAX; nv];
        let mut queue = VecDeque::new();
        for tet in tets.iter().filter(|t| folded(t, f)) {
            for &v in tet {
                if dist[v as usize] == usize::MAX && movable(v as usize) {
                    dist[v as usize] = 0;
                    queue.push_back(v);
                }
            }
        }
        while let Some(v) = queue.pop_front() {
            let dv = dist[v as usize];
            if dv == rings {
                continue;
            }
            for &t in &vertex_tets[v as usize] {
                for &w in &tets[t as usize] {
                    if dist[w as usize] == usize::MAX && movable(w as usize) {
                        dist[w as usize] = dv + 1;
                        queue.push_back(w);
                    }
                }
            }
        }
        // The first neighbourhood keeps the boundary where the sphere map put it; later ones let its vertices slide
        // on the sphere (a fold whose boundary face the sphere map flipped cannot be undone from inside).
        let with_boundary = report.neighbourhoods > 1 || !has_interior;
        let free: Vec<u32> = (0..nv as u32)
            .filter(|&v| {
                let v = v as usize;
                dist[v] != usize::MAX && movable(v) && (with_boundary || !m.on_sphere[v])
            })
            .collect();
        let on_sphere: Vec<bool> = free.iter().map(|&v| m.on_sphere[v as usize]).collect();
        let unknowns = Unknowns { free: &free, on_sphere: &on_sphere };
        let all = with_boundary && free.len() == movable_count;
        report.free_vertices = free.len();
        let mut is_free = vec![false; nv];
        free.iter().for_each(|&v| is_free[v as usize] = true);
        let elements: Vec<Element> = tets
            .iter()
            .enumerate()
            .filter(|(_, t)| t.iter().any(|&v| is_free[v as usize]))
            .map(|(i, t)| Element { v: *t, inv: reference[i].0, weight: reference[i].1 })
            .collect();
        // Algorithm 1 of the paper: eps from the smallest determinant, lowered after each minimisation.
        let mut d_min = min_det(&elements, f);
        let mut eps = {
            let mu = 0.9 * chi(d_min, 1.0).0;
            if d_min < mu {
                2.0 * (mu * (mu - d_min)).sqrt()
            } else {
                1e-10
            }
        };
        let mut e_prev = energy(&elements, f, eps, opts.theta, None);
        let (mut best, mut stalled) = (d_min, 0);
        for _ in 0..opts.max_rounds {
            report.rounds += 1;
            lbfgs(&elements, f, &unknowns, eps, opts.theta, opts.lbfgs_iterations);
            let e = energy(&elements, f, eps, opts.theta, None);
            d_min = min_det(&elements, f);
            let sigma = (1.0 - e / e_prev).max(0.1);
            let mu = (1.0 - sigma) * chi(d_min, eps).0;
            let unfolded = !elements.iter().any(|el| folded(&el.v, f));
            if unfolded && d_min >= mu {
                break;
            }
            // A fold these vertices cannot undo (say, a boundary face the sphere map flipped, with the boundary
            // held) shows as a smallest determinant that stops rising while the barrier grows: a larger
            // neighbourhood is then tried.
            if d_min > best + 1e-3 * best.abs() {
                (best, stalled) = (d_min, 0);
            } else {
                stalled += 1;
                if stalled >= STALL_ROUNDS {
                    break;
                }
            }
            eps = if d_min < mu { (2.0 * (mu * (mu - d_min)).sqrt()).min(EPS_DECREASE * eps) } else { 1e-10 };
            // The energies of successive eps are compared at the new eps, as the paper's loop does.
            e_prev = energy(&elements, f, eps, opts.theta, None);
        }
        report.folded_after = count_folded(f);
        if report.folded_after == 0 || all {
            break;
        }
        if with_boundary {
            rings *= 2;
        }
    }
    if report.folded_after > folded_before {
        // Never worse than the raw map: a schedule that ends with more folds than it started with is undone.
        f.copy_from_slice(&original);
        report.folded_after = folded_before;
    }
    let moved: Vec<f64> = f.iter().zip(&original).map(|(a, b)| norm(sub(*a, *b))).collect();
    report.moved_vertices = moved.iter().filter(|&&d| d > 0.0).count();
    report.max_displacement = moved.iter().cloned().fold(0.0, f64::max);
    report.seconds = start.elapsed().as_secs_f64();
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic gradient against central differences on a random folded tet.
    #[test]
    fn energy_gradient_matches_finite_differences() {
        let inv = inverse(&[[1.0, 0.2, 0.1], [0.0, 0.9, 0.3], [0.1, 0.0, 1.1]]);
        let elements = [Element { v: [0, 1, 2, 3], inv, weight: 0.7 }];
        // A folded image: the fourth vertex below the face of the other three.
        let f0: Vec<P3> = vec![[0.0, 0.0, 0.0], [1.0, 0.1, 0.0], [0.2, 1.0, 0.1], [0.3, 0.2, -0.4]];
        for eps in [1.0, 1e-2] {
            let mut g = vec![[0.0; 3]; 4];
            energy(&elements, &f0, eps, 0.5, Some(&mut g));
            for v in 0..4 {
                for r in 0..3 {
                    let h = 1e-6;
                    let (mut a, mut b) = (f0.clone(), f0.clone());
                    a[v][r] += h;
                    b[v][r] -= h;
                    let fd =
                        (energy(&elements, &a, eps, 0.5, None) - energy(&elements, &b, eps, 0.5, None)) / (2.0 * h);
                    assert!(
                        (fd - g[v][r]).abs() <= 1e-5 * fd.abs().max(1.0),
                        "eps {eps} vertex {v} axis {r}: {fd} vs {}",
                        g[v][r]
                    );
                }
            }
        }
    }

    #[test]
    fn chi_is_positive_and_stable_for_negative_determinants() {
        for d in [-1e8, -1.0, -1e-8, 0.0, 1e-8, 1.0] {
            let (c, dc) = chi(d, 1e-3);
            let naive = 0.5 * (d + (1e-6 + d * d).sqrt());
            assert!(c > 0.0 && dc > 0.0 && dc < 1.0, "{d}");
            if d >= -1.0 {
                assert!((c - naive).abs() <= 1e-9 * naive.max(1e-12) + 1e-15, "{d}: {c} {naive}");
            }
        }
    }
}
