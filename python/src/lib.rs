//! `monge._monge`: the compiled half of the `monge` Python package (PyO3).
//!
//! Every function here validates its arrays (dtype float64 or an unsigned/signed integer type for indices, C order,
//! shape, finite values) and raises `monge.InputError` naming the array and row; it copies the input into the
//! library's own types, releases the GIL for the computation (in a local rayon pool when `threads` is given) and
//! returns numpy arrays plus the JSON report as a string (the Python layer in `monge/__init__.py` turns it into a
//! dict and a small result class). A panic inside the library is caught and raised as `monge.MongeError`.

use monge_geometry::io::{read_mesh as lib_read_mesh, write_mesh as lib_write_mesh, MeshIoError, WriteOptions};
use monge_geometry::mesh::{Mesh as LibMesh, TetMesh, TriMesh};
use monge_geometry::restricted::{LaguerreDiagram, SimplexSoup, SoupKind};
use monge_geometry::sources::SourceError;
use monge_geometry::triangulation::RegularTriangulation;
use monge_predicates as pred;
use monge_transport::applications::quantize::{quantize as lib_quantize, QuantizeOptions};
use monge_transport::applications::sampling::sample_surface;
use monge_transport::semi_discrete::{
    solve_soup, LinearSolver, ResidualNorm, Solution, SolveError, SolveOptions, SoupSource,
};
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use serde_json::json;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

// ---------------------------------------------------------------------------------------------------------------
// Errors

/// Which Python exception class (defined in `monge/_errors.py`) an error maps to.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Monge,
    Input,
    Convergence,
}

/// An error of this module, raised as the Python class of its kind with its one-line message.
#[derive(Debug)]
struct Error {
    kind: Kind,
    message: String,
}

impl Error {
    fn input(message: impl Into<String>) -> Error {
        Error { kind: Kind::Input, message: message.into() }
    }
    fn failed(message: impl Into<String>) -> Error {
        Error { kind: Kind::Monge, message: message.into() }
    }
}

/// The Python exception of `e`: an instance of `monge.MongeError`, `InputError` or `ConvergenceError`.
fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let name = match e.kind {
        Kind::Monge => "MongeError",
        Kind::Input => "InputError",
        Kind::Convergence => "ConvergenceError",
    };
    let class = py.import("monge._errors").and_then(|m| m.getattr(name));
    match class.and_then(|c| c.call1((e.message.clone(),))) {
        Ok(value) => PyErr::from_value(value),
        Err(err) => err,
    }
}

type R<T> = Result<T, Error>;

/// Run `f` without the GIL, in a pool of `threads` threads when given, catching any panic as a `MongeError`.
fn compute<T: Send>(py: Python<'_>, threads: Option<usize>, f: impl FnOnce() -> R<T> + Send) -> PyResult<T> {
    let result = py.allow_threads(move || {
        let run = AssertUnwindSafe(f);
        let outcome = match threads {
            None => catch_unwind(run),
            Some(0) => return Err(Error::input("threads: expected a positive number of threads")),
            Some(n) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::failed(format!("cannot start {n} threads: {e}")))?;
                pool.install(|| catch_unwind(run))
            }
        };
        match outcome {
            Ok(r) => r,
            Err(payload) => {
                let what = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                Err(Error::failed(format!("internal error (a bug in monge, please report it): {what}")))
            }
        }
    });
    result.map_err(|e| to_py(py, e))
}

/// Whether `e` is (or, through the continuation, was caused by) the iteration cap.
fn unconverged(e: &SolveError) -> bool {
    match e {
        SolveError::NotConverged { .. } => true,
        SolveError::ContinuationFailed { cause, .. } => unconverged(cause),
        _ => false,
    }
}

fn solve_error(e: SolveError, raise_on_unconverged: bool) -> Error {
    if unconverged(&e) {
        return Error {
            kind: if raise_on_unconverged { Kind::Convergence } else { Kind::Monge },
            message: format!("not converged: {e}"),
        };
    }
    match e {
        e if e.is_in_the_input() => Error::input(e.to_string()),
        SolveError::InvalidOption(_) => Error::input(e.to_string()),
        e => Error::failed(e.to_string()),
    }
}

fn mesh_error(e: MeshIoError) -> Error {
    Error::input(e.to_string())
}

// ---------------------------------------------------------------------------------------------------------------
// Arrays in

fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

/// A C-contiguous 2-D float64 array `name` with `width` columns (any of `widths`), all finite, as rows.
fn rows_f64<const W: usize>(obj: &Bound<'_, PyAny>, name: &str) -> R<Vec<[f64; W]>> {
    let flat = matrix_f64(obj, name, &[W])?.1;
    Ok(flat.chunks_exact(W).map(|c| std::array::from_fn(|k| c[k])).collect())
}

/// A 2-D float64 array with one of `widths` columns: (columns, flat data in C order).
fn matrix_f64(obj: &Bound<'_, PyAny>, name: &str, widths: &[usize]) -> R<(usize, Vec<f64>)> {
    let py = obj.py();
    let a = obj
        .downcast::<PyUntypedArray>()
        .map_err(|_| Error::input(format!("{name}: expected a numpy array, got {}", type_name(obj))))?;
    let want = widths.iter().map(|w| w.to_string()).collect::<Vec<_>>().join(" or ");
    if a.ndim() != 2 || !widths.contains(&a.shape()[1]) {
        return Err(Error::input(format!("{name}: expected shape (n, {want}), got {:?}", a.shape())));
    }
    if !a.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(Error::input(format!(
            "{name}: expected dtype float64, got {} (convert with np.asarray({name}, dtype=np.float64))",
            dtype_name(a)
        )));
    }
    if !a.is_c_contiguous() {
        return Err(Error::input(format!(
            "{name}: expected a C-contiguous array (row-major), got a {} one (use np.ascontiguousarray({name}))",
            if a.is_fortran_contiguous() { "Fortran-ordered" } else { "strided" }
        )));
    }
    let w = a.shape()[1];
    let arr = obj.downcast::<PyArray2<f64>>().map_err(|e| Error::input(format!("{name}: {e}")))?;
    let ro = arr.readonly();
    let data = ro.as_slice().map_err(|e| Error::input(format!("{name}: {e}")))?;
    if let Some(k) = data.iter().position(|x| !x.is_finite()) {
        return Err(Error::input(format!(
            "{name}: row {} column {} is {} (every value must be finite)",
            k / w,
            k % w,
            data[k]
        )));
    }
    Ok((w, data.to_vec()))
}

/// A 1-D float64 array `name` of `len` finite values (any length when `len` is None).
fn vector_f64(obj: &Bound<'_, PyAny>, name: &str, len: Option<usize>) -> R<Vec<f64>> {
    let py = obj.py();
    let a = obj
        .downcast::<PyUntypedArray>()
        .map_err(|_| Error::input(format!("{name}: expected a numpy array, got {}", type_name(obj))))?;
    if a.ndim() != 1 {
        return Err(Error::input(format!("{name}: expected a 1-D array, got shape {:?}", a.shape())));
    }
    if let Some(n) = len {
        if a.shape()[0] != n {
            return Err(Error::input(format!("{name}: expected {n} values, got {}", a.shape()[0])));
        }
    }
    if !a.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(Error::input(format!(
            "{name}: expected dtype float64, got {} (convert with np.asarray({name}, dtype=np.float64))",
            dtype_name(a)
        )));
    }
    let arr = obj.downcast::<PyArray1<f64>>().map_err(|e| Error::input(format!("{name}: {e}")))?;
    let ro = arr.readonly();
    let data = ro
        .as_slice()
        .map_err(|_| Error::input(format!("{name}: expected a contiguous array (use np.ascontiguousarray({name}))")))?;
    if let Some(k) = data.iter().position(|x| !x.is_finite()) {
        return Err(Error::input(format!("{name}: value {k} is {} (every value must be finite)", data[k])));
    }
    Ok(data.to_vec())
}

/// The values of the C-contiguous 2-D array `obj` of element type `T`, widened to `i128`.
fn ints<T: numpy::Element + Copy + Into<i128>>(obj: &Bound<'_, PyAny>, name: &str) -> R<Vec<i128>> {
    let arr = obj.downcast::<PyArray2<T>>().map_err(|e| Error::input(format!("{name}: {e}")))?;
    let ro = arr.readonly();
    Ok(ro.as_slice().map_err(|e| Error::input(format!("{name}: {e}")))?.iter().map(|&x| x.into()).collect())
}

/// A C-contiguous 2-D integer array of `W` columns (uint32, or any integer dtype with values in `0..bound`).
fn rows_index<const W: usize>(obj: &Bound<'_, PyAny>, name: &str, bound: Option<usize>) -> R<Vec<[u32; W]>> {
    let py = obj.py();
    let a = obj
        .downcast::<PyUntypedArray>()
        .map_err(|_| Error::input(format!("{name}: expected a numpy array, got {}", type_name(obj))))?;
    if a.ndim() != 2 || a.shape()[1] != W {
        return Err(Error::input(format!("{name}: expected shape (n, {W}), got {:?}", a.shape())));
    }
    if !a.is_c_contiguous() {
        return Err(Error::input(format!(
            "{name}: expected a C-contiguous array (row-major) (use np.ascontiguousarray({name}))"
        )));
    }
    let dt = a.dtype();
    let values: Vec<i128> = if dt.is_equiv_to(&numpy::dtype::<u32>(py)) {
        ints::<u32>(obj, name)?
    } else if dt.is_equiv_to(&numpy::dtype::<i64>(py)) {
        ints::<i64>(obj, name)?
    } else if dt.is_equiv_to(&numpy::dtype::<i32>(py)) {
        ints::<i32>(obj, name)?
    } else if dt.is_equiv_to(&numpy::dtype::<u64>(py)) {
        ints::<u64>(obj, name)?
    } else {
        return Err(Error::input(format!(
            "{name}: expected an integer dtype (uint32, int32, int64, uint64), got {}",
            dtype_name(a)
        )));
    };
    let limit = bound.map_or(u32::MAX as i128 + 1, |b| b as i128);
    if let Some(k) = values.iter().position(|&x| x < 0 || x >= limit) {
        return Err(Error::input(match bound {
            Some(b) => format!("{name}: row {} refers to vertex {}, expected 0..{b}", k / W, values[k]),
            None => format!("{name}: row {} holds {}, expected 0..2^32", k / W, values[k]),
        }));
    }
    Ok(values.chunks_exact(W).map(|c| std::array::from_fn(|k| c[k] as u32)).collect())
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

// ---------------------------------------------------------------------------------------------------------------
// Arrays out

fn points_out<'py, const W: usize>(py: Python<'py>, v: &[[f64; W]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat).reshape([v.len(), W])?.into_any())
}

fn index_out<'py, const W: usize>(py: Python<'py>, v: &[[u32; W]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<u32> = v.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat).reshape([v.len(), W])?.into_any())
}

fn vec_out<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}

/// A report as JSON text, its fields in the order of its type (the CLI's `--json` order).
fn report_string(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| "{}".into())
}

// ---------------------------------------------------------------------------------------------------------------
// Meshes

/// The library mesh of the Python `Mesh` parts.
fn lib_mesh(
    vertices: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    tets: Option<&Bound<'_, PyAny>>,
) -> R<LibMesh> {
    let v = rows_f64::<3>(vertices, "vertices")?;
    let n = v.len();
    match (triangles, tets) {
        (Some(_), Some(_)) => Err(Error::input("a mesh holds triangles or tets, not both")),
        (Some(t), None) => {
            let triangles = rows_index::<3>(t, "triangles", Some(n))?;
            Ok(LibMesh::Surface(TriMesh { vertices: v, triangles, ..Default::default() }))
        }
        (None, Some(t)) => {
            let tets = rows_index::<4>(t, "tets", Some(n))?;
            Ok(LibMesh::Volume(TetMesh { vertices: v, tets, ..Default::default() }))
        }
        (None, None) => Err(Error::input("a mesh needs triangles or tets")),
    }
}

/// `read_mesh(path) -> (vertices, triangles or None, tets or None)`.
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyTuple>> {
    let mesh = compute(py, None, move || lib_read_mesh(&path).map_err(mesh_error))?;
    let v = points_out(py, mesh.vertices())?;
    let (t, k) = match &mesh {
        LibMesh::Surface(m) => (index_out(py, &m.triangles)?, py.None().into_bound(py)),
        LibMesh::Volume(m) => (py.None().into_bound(py), index_out(py, &m.tets)?),
    };
    PyTuple::new(py, [v, t, k])
}

/// `write_mesh(path, vertices, triangles, tets, overwrite)`.
#[pyfunction]
#[pyo3(signature = (path, vertices, triangles=None, tets=None, overwrite=true))]
fn write_mesh(
    py: Python<'_>,
    path: std::path::PathBuf,
    vertices: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    tets: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
) -> PyResult<()> {
    let mesh = lib_mesh(vertices, triangles, tets).map_err(|e| to_py(py, e))?;
    compute(py, None, move || {
        lib_write_mesh(&path, &mesh, WriteOptions { overwrite, ..Default::default() }).map_err(mesh_error)
    })
}

/// Check a mesh's arrays (dtypes, shapes, indices, finiteness, the library's own validation).
#[pyfunction]
#[pyo3(signature = (vertices, triangles=None, tets=None))]
fn check_mesh(
    py: Python<'_>,
    vertices: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    tets: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let mesh = lib_mesh(vertices, triangles, tets).map_err(|e| to_py(py, e))?;
    let valid = match &mesh {
        LibMesh::Surface(m) => m.validate(),
        LibMesh::Volume(m) => m.validate(),
    };
    valid.map_err(|e| to_py(py, Error::input(e.to_string())))
}

// ---------------------------------------------------------------------------------------------------------------
// Predicates

/// Evaluate predicate `name` on the rows of `args` (each an (n, d) float64 array); with `sos`, on the rows of
/// `indices` (n, k) too. Returns an int8 array of -1/0/1.
#[pyfunction]
#[pyo3(signature = (name, args, sos=false, indices=None, threads=None))]
fn predicate<'py>(
    py: Python<'py>,
    name: &str,
    args: Vec<Bound<'py, PyAny>>,
    sos: bool,
    indices: Option<Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let (k, d) = match name {
        "orient2d" => (3, 2),
        "orient3d" => (4, 3),
        "incircle" => (4, 2),
        "insphere" => (5, 3),
        "power_incircle" => (4, 3),
        "power_insphere" => (5, 4),
        _ => return Err(to_py(py, Error::input(format!("unknown predicate {name}")))),
    };
    let letters = ["a", "b", "c", "d", "e"];
    if args.len() != k {
        return Err(to_py(py, Error::input(format!("{name} takes {k} arrays, got {}", args.len()))));
    }
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(k);
    let mut n = None;
    for (j, a) in args.iter().enumerate() {
        let (_, data) = matrix_f64(a, letters[j], &[d]).map_err(|e| to_py(py, e))?;
        let rows = data.len() / d;
        match n {
            None => n = Some(rows),
            Some(m) if m != rows => {
                return Err(to_py(py, Error::input(format!("{}: {rows} rows, but {} has {m}", letters[j], letters[0]))))
            }
            _ => {}
        }
        cols.push(data);
    }
    let n = n.unwrap_or(0);
    let ids: Option<Vec<u32>> = match (&indices, sos) {
        (Some(_), false) => {
            return Err(to_py(py, Error::input("indices: only used with sos=True")));
        }
        (Some(ix), true) => {
            let rows: Vec<u32> = match k {
                3 => rows_index::<3>(ix, "indices", None).map(|v| v.into_iter().flatten().collect()),
                4 => rows_index::<4>(ix, "indices", None).map(|v| v.into_iter().flatten().collect()),
                _ => rows_index::<5>(ix, "indices", None).map(|v| v.into_iter().flatten().collect()),
            }
            .map_err(|e| to_py(py, e))?;
            if rows.len() != n * k {
                return Err(to_py(py, Error::input(format!("indices: {} rows for {n} tuples", rows.len() / k))));
            }
            for r in 0..n {
                let row = &rows[r * k..(r + 1) * k];
                for x in 0..k {
                    for y in x + 1..k {
                        if row[x] == row[y] {
                            return Err(to_py(
                                py,
                                Error::input(format!(
                                    "indices: row {r} repeats index {} (symbolic perturbation needs distinct indices)",
                                    row[x]
                                )),
                            ));
                        }
                    }
                }
            }
            Some(rows)
        }
        (None, true) => Some((0..n).flat_map(|_| 0..k as u32).collect()),
        (None, false) => None,
    };
    let name = name.to_string();
    let out = compute(py, threads, move || {
        use rayon::prelude::*;
        let p = |j: usize, r: usize| &cols[j][r * d..(r + 1) * d];
        let f = |r: usize| -> i8 {
            let s = match (name.as_str(), &ids) {
                ("orient2d", None) => pred::orient2d(a2(p(0, r)), a2(p(1, r)), a2(p(2, r))),
                ("orient2d", Some(i)) => pred::orient2d_sos(a2(p(0, r)), a2(p(1, r)), a2(p(2, r)), ix(i, r)),
                ("orient3d", None) => pred::orient3d(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r))),
                ("orient3d", Some(i)) => {
                    pred::orient3d_sos(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r)), ix(i, r))
                }
                ("incircle", None) => pred::incircle(a2(p(0, r)), a2(p(1, r)), a2(p(2, r)), a2(p(3, r))),
                ("incircle", Some(i)) => {
                    pred::incircle_sos(a2(p(0, r)), a2(p(1, r)), a2(p(2, r)), a2(p(3, r)), ix(i, r))
                }
                ("insphere", None) => pred::insphere(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r)), a3(p(4, r))),
                ("insphere", Some(i)) => {
                    pred::insphere_sos(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r)), a3(p(4, r)), ix(i, r))
                }
                ("power_incircle", None) => pred::power_incircle(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r))),
                ("power_incircle", Some(i)) => {
                    pred::power_incircle_sos(a3(p(0, r)), a3(p(1, r)), a3(p(2, r)), a3(p(3, r)), ix(i, r))
                }
                ("power_insphere", None) => {
                    pred::power_insphere(a4(p(0, r)), a4(p(1, r)), a4(p(2, r)), a4(p(3, r)), a4(p(4, r)))
                }
                ("power_insphere", Some(i)) => {
                    pred::power_insphere_sos(a4(p(0, r)), a4(p(1, r)), a4(p(2, r)), a4(p(3, r)), a4(p(4, r)), ix(i, r))
                }
                _ => unreachable!("checked above"),
            };
            s.to_i32() as i8
        };
        Ok((0..n).into_par_iter().with_min_len(4096).map(f).collect::<Vec<i8>>())
    })?;
    Ok(PyArray1::from_vec(py, out))
}

fn a2(s: &[f64]) -> [f64; 2] {
    [s[0], s[1]]
}
fn a3(s: &[f64]) -> [f64; 3] {
    [s[0], s[1], s[2]]
}
fn a4(s: &[f64]) -> [f64; 4] {
    [s[0], s[1], s[2], s[3]]
}
fn ix<const K: usize>(ids: &[u32], r: usize) -> [u32; K] {
    std::array::from_fn(|j| ids[r * K + j])
}

// ---------------------------------------------------------------------------------------------------------------
// Triangulation

/// `triangulate(points, weights, threads) -> (tets (k, 4) uint32, hidden (h,) uint32, report json)`.
#[pyfunction]
#[pyo3(signature = (points, weights=None, threads=None))]
fn triangulate<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let pts = rows_f64::<3>(points, "points").map_err(|e| to_py(py, e))?;
    let w = weights.map(|w| vector_f64(w, "weights", Some(pts.len()))).transpose().map_err(|e| to_py(py, e))?;
    let (tets, hidden, report) = compute(py, threads, move || {
        let start = Instant::now();
        let t = RegularTriangulation::new(&pts, w.as_deref()).map_err(|e| Error::input(format!("points: {e}")))?;
        let seconds = start.elapsed().as_secs_f64();
        let tets = t.finite_tets();
        let hidden = t.hidden();
        let stats = t.build_stats();
        let report = json!({
            "n_points": pts.len(),
            "vertices": t.vertex_count(),
            "hidden": hidden.len(),
            "tets": tets.len(),
            "seconds": seconds,
            "threads": rayon::current_num_threads(),
            "in_parallel": stats.in_parallel,
            "deferred": stats.deferred,
            "check_seconds": null,
            "valid": null,
        });
        Ok((tets, hidden, report))
    })?;
    let h = PyArray1::from_vec(py, hidden).into_any();
    PyTuple::new(py, [index_out(py, &tets)?, h, report_string(&report).into_pyobject(py)?.into_any()])
}

// ---------------------------------------------------------------------------------------------------------------
// Sources

/// A source soup from a builtin name or mesh arrays (the CLI's `load_source`): (soup, surface mesh when a surface).
fn source_soup(
    builtin: Option<&str>,
    vertices: Option<&Bound<'_, PyAny>>,
    triangles: Option<&Bound<'_, PyAny>>,
    tets: Option<&Bound<'_, PyAny>>,
) -> R<(SimplexSoup, Option<TriMesh>, String)> {
    if let Some(spec) = builtin {
        // The builtins of the library (`monge_geometry::sources`), named here without the CLI's `builtin:` prefix.
        let src = monge_geometry::sources::load_source(&format!("builtin:{spec}")).map_err(|e| match e {
            SourceError::Builtin { problem, .. } => Error::input(format!("source {spec:?}: {problem}")),
            e => Error::input(format!("source: {e}")),
        })?;
        let mesh = (src.soup.kind() != SoupKind::Volume).then_some(src.mesh);
        return Ok((src.soup, mesh, src.name));
    }
    let vertices = vertices.ok_or_else(|| Error::input("source: a Mesh or a builtin name"))?;
    match lib_mesh(vertices, triangles, tets)? {
        LibMesh::Surface(m) => {
            let soup = SimplexSoup::from_tri_mesh(&m).map_err(|e| Error::input(format!("source: {e}")))?;
            Ok((soup, Some(m), "mesh".into()))
        }
        LibMesh::Volume(m) => {
            let soup = SimplexSoup::from_tet_mesh(&m).map_err(|e| Error::input(format!("source: {e}")))?;
            Ok((soup, None, "mesh".into()))
        }
    }
}

/// The CLI's `--density` specs (`uniform`, `exp-y`, `exp-y:K`, `linear-x`) or per-vertex values.
fn apply_density(soup: SimplexSoup, density: Option<&Bound<'_, PyAny>>) -> R<SimplexSoup> {
    let Some(d) = density else { return Ok(soup) };
    if let Ok(spec) = d.extract::<String>() {
        // The specifications of the library (`monge_geometry::sources`); file paths are Python's business.
        if spec.starts_with("file:") {
            return Err(Error::input(format!("density {spec}: pass the per-vertex values as an array")));
        }
        return monge_geometry::sources::with_density_spec(soup, &spec).map_err(|e| Error::input(e.to_string()));
    }
    let values = vector_f64(d, "density", Some(soup.vertices().len()))?;
    soup.with_density(values).map_err(|e| Error::input(format!("density: {e}")))
}

fn parse_norm(s: &str) -> R<ResidualNorm> {
    match s {
        "l2" => Ok(ResidualNorm::L2),
        "max" => Ok(ResidualNorm::Max),
        "max-relative" | "max_relative" => Ok(ResidualNorm::MaxRelative),
        _ => Err(Error::input(format!("norm: {s:?}, expected \"l2\", \"max\" or \"max-relative\""))),
    }
}

fn parse_solver(s: &str) -> R<LinearSolver> {
    match s {
        "auto" => Ok(LinearSolver::Auto),
        "cholesky" => Ok(LinearSolver::Cholesky),
        "cg" => Ok(LinearSolver::Cg),
        "amg" => Ok(LinearSolver::Amg),
        _ => Err(Error::input(format!("solver: {s:?}, expected \"auto\", \"cholesky\", \"cg\" or \"amg\""))),
    }
}

/// A progress callable as a closure the solver can call without the GIL (it takes the GIL for each call); the
/// first exception it raises is kept, and raised after the solve.
struct Progress {
    callable: Option<Py<PyAny>>,
    error: Option<PyErr>,
}

impl Progress {
    /// Call the callable (if any, and if it has not raised yet) with `value` as a dict, taking the GIL.
    fn call(&mut self, value: &impl serde::Serialize) {
        let Some(c) = &self.callable else { return };
        if self.error.is_some() {
            return;
        }
        let text = report_string(value);
        Python::with_gil(|py| {
            let arg = py.import("json").and_then(|j| j.call_method1("loads", (text,))).and_then(|d| c.call1(py, (d,)));
            if let Err(e) = arg {
                self.error = Some(e);
            }
        });
    }
}

fn solution_tuple<'py>(
    py: Python<'py>,
    sol: &Solution,
    report: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(
        py,
        [
            vec_out(py, sol.psi.clone()),
            vec_out(py, sol.masses.clone()),
            points_out(py, &sol.centroids)?,
            vec_out(py, sol.target_masses.clone()),
            report_string(report).into_pyobject(py)?.into_any(),
        ],
    )
}

/// `sdot(...) -> (weights, masses, centroids, target_masses, report json)`.
#[pyfunction]
#[pyo3(signature = (builtin, vertices, triangles, tets, targets, masses=None, tol=1e-6, norm="l2", density=None,
    solver="auto", max_iterations=200, merge_duplicates=true, raise_on_unconverged=false, threads=None,
    progress=None))]
#[allow(clippy::too_many_arguments)]
fn sdot<'py>(
    py: Python<'py>,
    builtin: Option<&str>,
    vertices: Option<&Bound<'py, PyAny>>,
    triangles: Option<&Bound<'py, PyAny>>,
    tets: Option<&Bound<'py, PyAny>>,
    targets: &Bound<'py, PyAny>,
    masses: Option<&Bound<'py, PyAny>>,
    tol: f64,
    norm: &str,
    density: Option<&Bound<'py, PyAny>>,
    solver: &str,
    max_iterations: usize,
    merge_duplicates: bool,
    raise_on_unconverged: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let prepared = (|| -> R<_> {
        let (soup, _, _) = source_soup(builtin, vertices, triangles, tets)?;
        let soup = apply_density(soup, density)?;
        let sites = targets_rows(targets)?;
        let masses = masses.map(|m| vector_f64(m, "masses", Some(sites.len()))).transpose()?;
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(Error::input(format!("tol: {tol}, expected a positive finite number")));
        }
        let options = SolveOptions {
            tol,
            norm: parse_norm(norm)?,
            linear_solver: parse_solver(solver)?,
            max_iterations,
            merge_duplicates,
            ..Default::default()
        };
        Ok((soup, sites, masses, options))
    })()
    .map_err(|e| to_py(py, e))?;
    let (soup, sites, masses, options) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (sol, n) = compute(py, threads, || {
        let sol = solve_soup(&soup, &sites, masses.as_deref(), &options, &mut |l| prog.call(l))
            .map_err(|e| solve_error(e, raise_on_unconverged))?;
        Ok((sol, soup.len()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    solution_tuple(py, &sol, &sol.report(n))
}

/// Targets as (n, 3) rows, or (n, 2) rows in the plane z = 0 (the CLI's POINTS files allow both).
fn targets_rows(targets: &Bound<'_, PyAny>) -> R<Vec<[f64; 3]>> {
    let (w, flat) = matrix_f64(targets, "targets", &[2, 3])?;
    Ok(flat.chunks_exact(w).map(|c| [c[0], c[1], if w == 3 { c[2] } else { 0.0 }]).collect())
}

// ---------------------------------------------------------------------------------------------------------------
// Laguerre cells

/// `laguerre(...) -> (masses, centroids (nan rows for empty cells), rows, cols, values, report json)`.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, tets, sites, psi=None, threads=None))]
fn laguerre<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: Option<&Bound<'py, PyAny>>,
    tets: Option<&Bound<'py, PyAny>>,
    sites: &Bound<'py, PyAny>,
    psi: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let prepared = (|| -> R<_> {
        let (soup, _, _) = source_soup(None, Some(vertices), triangles, tets)?;
        let sites = rows_f64::<3>(sites, "sites")?;
        let psi = match psi {
            Some(p) => vector_f64(p, "psi", Some(sites.len()))?,
            None => vec![0.0; sites.len()],
        };
        Ok((soup, sites, psi))
    })()
    .map_err(|e| to_py(py, e))?;
    let (soup, sites, psi) = prepared;
    let (cells, n_pieces, seconds) = compute(py, threads, || {
        let start = Instant::now();
        let diagram = LaguerreDiagram::new(&soup, &sites, &psi).map_err(|e| Error::input(format!("sites: {e}")))?;
        let cells = diagram.integrate();
        let seconds = start.elapsed().as_secs_f64();
        let n_pieces = diagram.pieces().pieces.len();
        Ok((cells, n_pieces, seconds))
    })?;
    let n = sites.len();
    let centroids: Vec<Option<[f64; 3]>> = (0..n).map(|i| cells.centroid(i)).collect();
    let report = json!({
        "n_sites": n,
        "n_pieces": n_pieces,
        "total_mass": cells.mass.iter().sum::<f64>(),
        "masses": cells.mass,
        "centroids": centroids,
        "seconds": seconds,
    });
    // The full symmetric Hessian DG(psi): off-diagonal coefficients both ways, minus their row sums on the diagonal.
    let mut rows = Vec::with_capacity(2 * cells.hessian.len() + n);
    let mut cols = Vec::with_capacity(rows.capacity());
    let mut values = Vec::with_capacity(rows.capacity());
    let mut diagonal = vec![0.0f64; n];
    for h in &cells.hessian {
        rows.extend([h.i, h.j]);
        cols.extend([h.j, h.i]);
        values.extend([h.coefficient, h.coefficient]);
        diagonal[h.i as usize] -= h.coefficient;
        diagonal[h.j as usize] -= h.coefficient;
    }
    for (i, d) in diagonal.into_iter().enumerate() {
        rows.push(i as u32);
        cols.push(i as u32);
        values.push(d);
    }
    let cent: Vec<[f64; 3]> = centroids.iter().map(|c| c.unwrap_or([f64::NAN; 3])).collect();
    PyTuple::new(
        py,
        [
            vec_out(py, cells.mass.clone()),
            points_out(py, &cent)?,
            vec_out(py, cells.cost.clone()),
            PyArray1::from_vec(py, rows).into_any(),
            PyArray1::from_vec(py, cols).into_any(),
            vec_out(py, values),
            report_string(&report).into_pyobject(py)?.into_any(),
        ],
    )
}

// ---------------------------------------------------------------------------------------------------------------
// Quantization

/// `quantize(...) -> (points, weights, masses, centroids, target_masses, report json)`.
#[pyfunction]
#[pyo3(signature = (builtin, vertices, triangles, n=10_000, density=None, iterations=5, project=true, tol=1e-6,
    seed=1, noise=0.0, solver="auto", initial=None, raise_on_unconverged=false, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn quantize<'py>(
    py: Python<'py>,
    builtin: Option<&str>,
    vertices: Option<&Bound<'py, PyAny>>,
    triangles: Option<&Bound<'py, PyAny>>,
    n: usize,
    density: Option<&Bound<'py, PyAny>>,
    iterations: usize,
    project: bool,
    tol: f64,
    seed: u64,
    noise: f64,
    solver: &str,
    initial: Option<&Bound<'py, PyAny>>,
    raise_on_unconverged: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let start = Instant::now();
    let prepared = (|| -> R<_> {
        let (soup, mesh, name) = source_soup(builtin, vertices, triangles, None)?;
        let Some(mesh) = mesh.filter(|_| soup.kind() != monge_geometry::restricted::SoupKind::Volume) else {
            return Err(Error::input(format!("quantize needs a surface, {name} is a tetrahedral mesh")));
        };
        let soup = apply_density(soup, density)?;
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(Error::input(format!("tol: {tol}, expected a positive finite number")));
        }
        if !(noise >= 0.0 && noise.is_finite()) {
            return Err(Error::input(format!("noise: {noise}, expected a non-negative finite number")));
        }
        let initial = match initial {
            Some(p) => Some(rows_f64::<3>(p, "initial")?),
            None if n == 0 => return Err(Error::input("n: must be positive")),
            None => None,
        };
        let options = QuantizeOptions {
            iterations,
            project,
            solve: SolveOptions { tol, linear_solver: parse_solver(solver)?, ..Default::default() },
        };
        Ok((soup, mesh, initial, options, name))
    })()
    .map_err(|e| to_py(py, e))?;
    let (soup, mesh, initial, options, name) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (q, n_simplices) = compute(py, threads, || {
        let initial = match initial {
            Some(p) => p,
            None => sample_surface(&mesh, n, noise, seed),
        };
        if initial.is_empty() {
            return Err(Error::input(format!("{name}: the surface has no area")));
        }
        let source = SoupSource::new(&soup);
        let q = lib_quantize(&source, initial, &options, &mut |s| prog.call(s))
            .map_err(|e| solve_error(e, raise_on_unconverged))?;
        Ok((q, soup.len()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = q.report(n_simplices, start.elapsed().as_secs_f64());
    let sol = solution_tuple(py, &q.solution, &report)?;
    let mut items: Vec<Bound<'py, PyAny>> = vec![points_out(py, &q.points)?];
    items.extend(sol.iter());
    PyTuple::new(py, items)
}

// ---------------------------------------------------------------------------------------------------------------
// Remeshing

/// `remesh(...) -> (vertices, triangles, sites, weights, masses, centroids, target_masses, report json)`;
/// `progress` is called after each Lloyd step with its `QuantizeStep` as a dict.
#[pyfunction]
#[pyo3(signature = (builtin, vertices, triangles, n, density=None, lloyd=2, tol=1e-6, seed=1,
    raise_on_unconverged=false, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn remesh<'py>(
    py: Python<'py>,
    builtin: Option<&str>,
    vertices: Option<&Bound<'py, PyAny>>,
    triangles: Option<&Bound<'py, PyAny>>,
    n: usize,
    density: Option<&Bound<'py, PyAny>>,
    lloyd: usize,
    tol: f64,
    seed: u64,
    raise_on_unconverged: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::applications::remesh::{remesh_with_progress, RemeshOptions};
    let start = Instant::now();
    let prepared = (|| -> R<_> {
        if n < 4 {
            return Err(Error::input(format!("n: {n}, expected at least 4")));
        }
        let (soup, mesh, name) = source_soup(builtin, vertices, triangles, None)?;
        let Some(mesh) = mesh.filter(|_| soup.kind() != monge_geometry::restricted::SoupKind::Volume) else {
            return Err(Error::input(format!("remesh needs a surface, {name} is a tetrahedral mesh")));
        };
        let soup = apply_density(soup, density)?;
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(Error::input(format!("tol: {tol}, expected a positive finite number")));
        }
        let options = RemeshOptions {
            lloyd_iterations: lloyd,
            seed,
            solve: SolveOptions { tol, ..Default::default() },
            ..Default::default()
        };
        Ok((soup, mesh, options))
    })()
    .map_err(|e| to_py(py, e))?;
    let (soup, mesh, options) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (r, n_simplices) = compute(py, threads, || {
        let source = SoupSource::new(&soup);
        let r = remesh_with_progress(&source, &mesh, n, &options, &mut |s| prog.call(s))
            .map_err(|e| solve_error(e, raise_on_unconverged))?;
        Ok((r, soup.len()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = r.report(n_simplices, start.elapsed().as_secs_f64());
    let sol = solution_tuple(py, &r.solution, &report)?;
    let mut items: Vec<Bound<'py, PyAny>> =
        vec![points_out(py, &r.mesh.vertices)?, index_out(py, &r.mesh.triangles)?, points_out(py, &r.sites)?];
    items.extend(sol.iter());
    PyTuple::new(py, items)
}

// ---------------------------------------------------------------------------------------------------------------
// Maps onto the ball and the sphere

/// `ball_map(...) -> (vertices (of the mesh after boundary-tet removal), tets, positions (its image), stretch,
/// report json)`: the CLI's `ball`.
#[pyfunction]
#[pyo3(signature = (vertices, tets, method="vsem", iterations=5, outer=2, fista=true, step_cap=None,
    remove_boundary_tets=true, threads=None, progress=None, unfold=true))]
#[allow(clippy::too_many_arguments)]
fn ball_map<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    tets: &Bound<'py, PyAny>,
    method: &str,
    iterations: usize,
    outer: usize,
    fista: bool,
    step_cap: Option<f64>,
    remove_boundary_tets: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    unfold: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::volume::{map_to_ball_with_progress, BallMethod, BallOptions};
    use monge_transport::volume::{BallHistoryEntry, BallReport};
    let prepared = (|| -> R<_> {
        let LibMesh::Volume(mesh) = lib_mesh(vertices, None, Some(tets))? else { unreachable!("tets given") };
        let m = match method {
            "vsem" => BallMethod::Vsem,
            "vomt" => BallMethod::Vomt,
            _ => return Err(Error::input(format!("method: {method:?}, expected \"vsem\" or \"vomt\""))),
        };
        if let Some(c) = step_cap {
            if !(c > 0.0 && c.is_finite()) {
                return Err(Error::input(format!("step_cap: {c}, expected a positive finite number")));
            }
        }
        let opts = BallOptions {
            method: m,
            vsem_iterations: iterations,
            vomt_iterations: outer,
            fista,
            step_cap,
            remove_boundary_tets,
            unfold: if unfold { BallOptions::default().unfold } else { None },
            ..Default::default()
        };
        Ok((mesh, opts))
    })()
    .map_err(|e| to_py(py, e))?;
    let (mesh, opts) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (r, seconds) = compute(py, threads, || {
        let start = Instant::now();
        let r = map_to_ball_with_progress(&mesh, &opts, &mut |h| prog.call(&BallHistoryEntry::from(h)))
            .map_err(|e| Error::input(format!("mesh: {e}")))?;
        Ok((r, start.elapsed().as_secs_f64()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = BallReport::new(&r, opts.method, seconds);
    PyTuple::new(
        py,
        [
            points_out(py, &r.mesh.vertices)?,
            index_out(py, &r.mesh.tets)?,
            points_out(py, &r.positions)?,
            vec_out(py, r.stretch.clone()),
            report_string(&report).into_pyobject(py)?.into_any(),
        ],
    )
}

/// `sphere_map(...) -> (positions, report json)`: the CLI's `sphere` (a tet mesh maps its boundary surface; then
/// the surface's vertices and triangles come first).
#[pyfunction]
#[pyo3(signature = (vertices, triangles, tets, method="sem", iterations=None, fista=true, threads=None,
    progress=None, unfold=true))]
#[allow(clippy::too_many_arguments)]
fn sphere_map<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: Option<&Bound<'py, PyAny>>,
    tets: Option<&Bound<'py, PyAny>>,
    method: &str,
    iterations: Option<usize>,
    fista: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    unfold: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::sphere::{map_to_sphere_with_progress, SphereMethod, SphereOptions};
    use monge_transport::sphere::{SphereHistoryEntry, SphereReport};
    let prepared = (|| -> R<_> {
        let mesh = match lib_mesh(vertices, triangles, tets)? {
            LibMesh::Surface(m) => m,
            LibMesh::Volume(m) => m.boundary().mesh,
        };
        let mut opts = SphereOptions { fista, ..Default::default() };
        if !unfold {
            opts.unfold = None;
        }
        opts.method = match method {
            "sem" => SphereMethod::Sem,
            "aomt" => SphereMethod::Aomt,
            _ => return Err(Error::input(format!("method: {method:?}, expected \"sem\" or \"aomt\""))),
        };
        if let Some(k) = iterations {
            match opts.method {
                SphereMethod::Sem => opts.sem_iterations = k,
                _ => opts.aomt_iterations = k,
            }
        }
        Ok((mesh, opts))
    })()
    .map_err(|e| to_py(py, e))?;
    let (mesh, opts) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (r, seconds) = compute(py, threads, || {
        let start = Instant::now();
        let r = map_to_sphere_with_progress(&mesh, &opts, &mut |h| prog.call(&SphereHistoryEntry::from(h)))
            .map_err(|e| Error::input(format!("mesh: {e}")))?;
        Ok((r, start.elapsed().as_secs_f64()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = SphereReport::new(&r, &mesh, opts.method, seconds);
    PyTuple::new(
        py,
        [
            points_out(py, &mesh.vertices)?,
            index_out(py, &mesh.triangles)?,
            points_out(py, &r.positions)?,
            report_string(&report).into_pyobject(py)?.into_any(),
        ],
    )
}

// ---------------------------------------------------------------------------------------------------------------
// Grid OT by SQP

/// A C-contiguous float64 grid of 2 or 3 axes (C order: `(ny, nx)` or `(nz, ny, nx)`), finite: (shape, values).
fn sqp_grid_f64(obj: &Bound<'_, PyAny>, name: &str) -> R<(Vec<usize>, Vec<f64>)> {
    finite_f64(obj, name, |shape| {
        ((shape.len() == 2 || shape.len() == 3) && shape.iter().all(|&n| n >= 2))
            .then_some(())
            .ok_or_else(|| "expected a 2D (ny, nx) or 3D (nz, ny, nx) grid with at least 2 cells per axis".to_string())
    })
}

/// A C-contiguous float64 array whose shape `shape_ok` accepts (else its message), every value finite: (shape,
/// values).
fn finite_f64(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape_ok: impl Fn(&[usize]) -> Result<(), String>,
) -> R<(Vec<usize>, Vec<f64>)> {
    let py = obj.py();
    let a = obj
        .downcast::<PyUntypedArray>()
        .map_err(|_| Error::input(format!("{name}: expected a numpy array, got {}", type_name(obj))))?;
    let shape = a.shape().to_vec();
    shape_ok(&shape).map_err(|why| Error::input(format!("{name}: shape {shape:?}: {why}")))?;
    if !a.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(Error::input(format!("{name}: expected dtype float64, got {}", dtype_name(a))));
    }
    if !a.is_c_contiguous() {
        return Err(Error::input(format!("{name}: expected a C-contiguous array (use np.ascontiguousarray({name}))")));
    }
    let arr = obj.downcast::<numpy::PyArrayDyn<f64>>().map_err(|e| Error::input(format!("{name}: {e}")))?;
    let ro = arr.readonly();
    let data = ro.as_slice().map_err(|e| Error::input(format!("{name}: {e}")))?;
    if let Some(k) = data.iter().position(|x| !x.is_finite()) {
        return Err(Error::input(format!("{name}: flat index {k} is {} (every value must be finite)", data[k])));
    }
    Ok((shape, data.to_vec()))
}

/// `sqp(...) -> (map (d, ..nodes in C order), jacobian (shape), report json)`: the CLI's `sqp`.
#[pyfunction]
#[pyo3(signature = (mu0, mu1, beta=100.0, floor=0.0, interpolation="cubic", quadrature="gauss", multilevel=false,
    min_multilevel_cells=8, solver="direct", max_iterations=100, raise_on_unconverged=false, threads=None,
    progress=None))]
#[allow(clippy::too_many_arguments)]
fn sqp<'py>(
    py: Python<'py>,
    mu0: &Bound<'py, PyAny>,
    mu1: &Bound<'py, PyAny>,
    beta: f64,
    floor: f64,
    interpolation: &str,
    quadrature: &str,
    multilevel: bool,
    min_multilevel_cells: usize,
    solver: &str,
    max_iterations: usize,
    raise_on_unconverged: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::sqp::SqpReport;
    use monge_transport::sqp::{solve_with_progress, Interpolation, LinearSolver as SqpSolver, Quadrature, SqpOptions};
    let prepared = (|| -> R<_> {
        let interpolation = match interpolation {
            "cubic" => Interpolation::Cubic,
            "linear" => Interpolation::Linear,
            o => return Err(Error::input(format!("interpolation: {o:?}, expected \"cubic\" or \"linear\""))),
        };
        let quadrature = match quadrature {
            "gauss" => Quadrature::Gauss,
            "midpoint" => Quadrature::Midpoint,
            o => return Err(Error::input(format!("quadrature: {o:?}, expected \"gauss\" or \"midpoint\""))),
        };
        let linear_solver = match solver {
            "direct" => SqpSolver::Direct,
            "gmres" => SqpSolver::Gmres,
            o => return Err(Error::input(format!("solver: {o:?}, expected \"direct\" or \"gmres\""))),
        };
        if !(beta > 0.0 && beta.is_finite()) {
            return Err(Error::input(format!("beta: {beta}, expected a positive finite number")));
        }
        if !(floor >= 0.0 && floor.is_finite()) {
            return Err(Error::input(format!("floor: {floor}, expected a non-negative finite number")));
        }
        if max_iterations == 0 {
            return Err(Error::input("max_iterations: must be positive"));
        }
        let (shape, mut a) = sqp_grid_f64(mu0, "mu0")?;
        let (shape1, mut b) = sqp_grid_f64(mu1, "mu1")?;
        if shape != shape1 {
            return Err(Error::input(format!("mu0 is {shape:?} cells but mu1 is {shape1:?}")));
        }
        for d in [&mut a, &mut b] {
            if floor > 0.0 {
                let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
                d.iter_mut().for_each(|v| *v += floor * mean);
            }
        }
        let opts = SqpOptions {
            beta,
            interpolation,
            quadrature,
            multilevel,
            min_multilevel_cells,
            linear_solver,
            max_iterations,
            ..SqpOptions::default()
        };
        Ok((shape, a, b, opts))
    })()
    .map_err(|e| to_py(py, e))?;
    let (shape, a, b, opts) = prepared;
    let dims: Vec<usize> = shape.iter().rev().copied().collect();
    let mut prog = Progress { callable: progress, error: None };
    let (r, seconds) = compute(py, threads, || {
        let start = Instant::now();
        let r = solve_with_progress(&a, &b, &dims, &opts, &mut |l| prog.call(l))
            .map_err(|e| Error::input(format!("mu0 -> mu1: {e}")))?;
        Ok((r, start.elapsed().as_secs_f64()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = SqpReport::new(&r, opts.quadrature, shape.clone(), seconds);
    if !r.converged && raise_on_unconverged {
        return Err(to_py(
            py,
            Error {
                kind: Kind::Convergence,
                message: format!(
                    "sqp stopped after {} SQP iterations without meeting its tolerance (W2^2 {:.6e})",
                    r.sqp_iterations, r.w2_squared
                ),
            },
        ));
    }
    let g = &r.grid;
    let d = g.d;
    let mut map_shape = vec![d];
    map_shape.extend(g.node_dims()[..d].iter().rev());
    let nn = g.nodes();
    let mut map = Vec::with_capacity(d * nn);
    for k in 0..d {
        for node in 0..nn {
            map.push(r.map_at_node(node)[k]);
        }
    }
    let map = PyArray1::from_vec(py, map).reshape(map_shape)?.into_any();
    let jac = PyArray1::from_vec(py, r.jacobian.clone()).reshape(shape)?.into_any();
    PyTuple::new(py, [map, jac, report_string(&report).into_pyobject(py)?.into_any()])
}

// ---------------------------------------------------------------------------------------------------------------
// Space-time OT

/// A C-contiguous float64 density of 1 to 3 axes: (shape, values).
fn density_f64(obj: &Bound<'_, PyAny>, name: &str) -> R<(Vec<usize>, Vec<f64>)> {
    grid_f64(obj, name, 3)
}

/// A C-contiguous float64 array of 1 to `max_axes` non-empty axes, finite: its shape and values.
fn grid_f64(obj: &Bound<'_, PyAny>, name: &str, max_axes: usize) -> R<(Vec<usize>, Vec<f64>)> {
    finite_f64(obj, name, |shape| {
        (!shape.is_empty() && shape.len() <= max_axes && shape.iter().all(|&n| n > 0))
            .then_some(())
            .ok_or_else(|| format!("expected a non-empty grid of 1 to {max_axes} axes"))
    })
}

/// `spacetime(...) -> (frames (frames + 1, *shape), report json)`: the CLI's `spacetime` (`allowed`, `required`:
/// float64 masks of the space or space-time grid, as `--support-constraint`, `--required`);
/// `progress` is called with each `SpacetimeProgress` as a dict.
#[pyfunction]
#[pyo3(signature = (rho0, rho1, frames=64, method="bb", iterations=None, multilevel=false,
    raise_on_unconverged=false, threads=None, progress=None, allowed=None, required=None))]
#[allow(clippy::too_many_arguments)]
fn spacetime<'py>(
    py: Python<'py>,
    rho0: &Bound<'py, PyAny>,
    rho1: &Bound<'py, PyAny>,
    frames: usize,
    method: &str,
    iterations: Option<usize>,
    multilevel: bool,
    raise_on_unconverged: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    allowed: Option<&Bound<'py, PyAny>>,
    required: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::spacetime::active::{solve_active, ActiveOptions};
    use monge_transport::spacetime::bb::{default_iterations, grid_levels, solve_bb_with_progress, BbOptions};
    use monge_transport::spacetime::descent::{solve_fixed_support_with_progress, DescentOptions, Problem};
    use monge_transport::spacetime::evolving::{solve_evolving_with_progress, EvolvingOptions};
    use monge_transport::spacetime::mask::space_time_mask;
    use monge_transport::spacetime::{Density, SpacetimeReport, Support};
    let prepared = (|| -> R<_> {
        let (sa, va) = density_f64(rho0, "rho0")?;
        let (sb, vb) = density_f64(rho1, "rho1")?;
        if sa != sb {
            return Err(Error::input(format!(
                "rho0 is {sa:?} but rho1 is {sb:?}: the densities must have the same size"
            )));
        }
        if frames == 0 {
            return Err(Error::input("frames: must be at least 1"));
        }
        if !matches!(method, "bb" | "fixed" | "evolving" | "evolving-descent") {
            return Err(Error::input(format!(
                "method: {method:?}, expected \"bb\", \"fixed\", \"evolving\" or \"evolving-descent\""
            )));
        }
        if multilevel && method == "fixed" {
            return Err(Error::input(
                "multilevel: applies to method \"evolving\", \"evolving-descent\" and \"bb\" only",
            ));
        }
        if required.is_some() && !method.starts_with("evolving") {
            return Err(Error::input(
                "required: applies to method \"evolving\" and \"evolving-descent\" only (the other methods keep \
                 the allowed support fixed)",
            ));
        }
        let mask = |m: Option<&Bound<'py, PyAny>>, name: &str| -> R<Option<Vec<bool>>> {
            m.map(|m| {
                let (shape, values) = grid_f64(m, name, sa.len() + 1)?;
                space_time_mask(name, &shape, &values, &sa, frames).map_err(|e| Error::input(e.to_string()))
            })
            .transpose()
        };
        let (allowed, required) = (mask(allowed, "allowed")?, mask(required, "required")?);
        let a = Density::from_values(sa.clone(), va).map_err(|e| Error::input(format!("rho0: {e}")))?;
        let b = Density::from_values(sb, vb).map_err(|e| Error::input(format!("rho1: {e}")))?;
        Ok((a, b, sa, allowed, required))
    })()
    .map_err(|e| to_py(py, e))?;
    let (a, b, shape, allowed, required) = prepared;
    let method = method.to_string();
    let mut prog = Progress { callable: progress, error: None };
    let (sol, evolved, levels, seconds) = compute(py, threads, || {
        let mut progress = |p: &monge_transport::spacetime::SpacetimeProgress| prog.call(p);
        let start = Instant::now();
        let support = allowed.as_ref().map(|active| Support { active: active.clone() });
        let problem = Problem::new(&a, &b, frames, support).map_err(|e| Error::input(e.to_string()))?;
        let mut evolved = None;
        let mut levels = None;
        let sol = match method.as_str() {
            "bb" => {
                let mut opts = BbOptions { multilevel, ..Default::default() };
                let grids = grid_levels(&problem, &opts);
                opts.iterations = iterations.unwrap_or(default_iterations(grids));
                levels = Some(grids);
                solve_bb_with_progress(&problem, &opts, &mut progress)
            }
            "fixed" => {
                let opts = DescentOptions { max_iter: iterations.unwrap_or(400), ..Default::default() };
                solve_fixed_support_with_progress(&problem, &opts, &mut progress)
            }
            "evolving" => {
                let opts = ActiveOptions {
                    forbidden: allowed.as_ref().map(|a| a.iter().map(|&x| !x).collect()),
                    required: required.clone(),
                    iterations,
                    update_iterations: iterations.unwrap_or(ActiveOptions::default().update_iterations),
                    ..Default::default()
                };
                solve_active(&a, &b, frames, &opts, &mut progress).map(|e| {
                    let sol = e.solution.clone();
                    evolved = Some(e);
                    sol
                })
            }
            _ => {
                let mut opts = EvolvingOptions {
                    forbidden: allowed.as_ref().map(|a| a.iter().map(|&x| !x).collect()),
                    required: required.clone(),
                    multilevel,
                    ..Default::default()
                };
                if let Some(k) = iterations {
                    opts.max_updates = k;
                }
                solve_evolving_with_progress(&a, &b, frames, &opts, &mut progress).map(|e| {
                    let sol = e.solution.clone();
                    evolved = Some(e);
                    sol
                })
            }
        }
        .map_err(|e| Error::failed(e.to_string()))?;
        Ok((sol, evolved, levels, start.elapsed().as_secs_f64()))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let report = SpacetimeReport::new(&sol, &method, seconds, evolved.as_ref(), levels);
    if !sol.converged && raise_on_unconverged {
        return Err(to_py(
            py,
            Error {
                kind: Kind::Convergence,
                message: format!("spacetime ({method}) stopped at {} iterations unconverged", sol.iterations),
            },
        ));
    }
    let nt = sol.grid.nt();
    let flat: Vec<f64> = (0..=nt).flat_map(|j| sol.density_at(j as f64 / nt as f64)).collect();
    let mut fshape = vec![nt + 1];
    fshape.extend(&shape);
    let out = PyArray1::from_vec(py, flat).reshape(fshape)?.into_any();
    PyTuple::new(py, [out, report_string(&report).into_pyobject(py)?.into_any()])
}

// ---------------------------------------------------------------------------------------------------------------
// Rigid registration

/// `register(...) -> (list of (tag, rotation (3, 3), translation (3,)), report json)`: the CLI's `register` on a
/// given cloud.
#[pyfunction]
#[pyo3(signature = (builtin, vertices, triangles, points, method="both", tol=1e-4, max_iterations=100,
    global_search=false, global_points=250, cold=false, anderson=2, coarse=250, coarse_tol=1e-2, center=true,
    refine=true, refine_tol=3e-2, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn register<'py>(
    py: Python<'py>,
    builtin: Option<&str>,
    vertices: Option<&Bound<'py, PyAny>>,
    triangles: Option<&Bound<'py, PyAny>>,
    points: &Bound<'py, PyAny>,
    method: &str,
    tol: f64,
    max_iterations: usize,
    global_search: bool,
    global_points: usize,
    cold: bool,
    anderson: usize,
    coarse: usize,
    coarse_tol: f64,
    center: bool,
    refine: bool,
    refine_tol: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    use monge_transport::applications::register::{
        register as lib_register, Matching, RegisterError, RegisterOptions, RegisterReport, WarmStart,
    };
    use monge_transport::semi_discrete::CellOracle;
    let prepared = (|| -> R<_> {
        let methods: Vec<Matching> = match method {
            "both" => vec![Matching::OptimalTransport, Matching::ClosestPoint],
            "ot" => vec![Matching::OptimalTransport],
            "icp" => vec![Matching::ClosestPoint],
            m => return Err(Error::input(format!("method: {m:?}, expected \"both\", \"ot\" or \"icp\""))),
        };
        let (soup, mesh, name) = source_soup(builtin, vertices, triangles, None)?;
        if mesh.is_none() || soup.kind() == monge_geometry::restricted::SoupKind::Volume {
            return Err(Error::input(format!("register needs a surface, {name} is a tetrahedral mesh")));
        }
        for (what, v) in [("tol", tol), ("coarse_tol", coarse_tol)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::input(format!("{what}: {v}, expected a positive finite number")));
            }
        }
        if !(refine_tol >= 0.0 && refine_tol.is_finite()) {
            return Err(Error::input(format!("refine_tol: {refine_tol}, expected a non-negative finite number")));
        }
        let cloud = targets_rows(points).map_err(|e| Error::input(e.message.replacen("targets", "points", 1)))?;
        let options = RegisterOptions {
            tol,
            max_iterations,
            solve: SolveOptions::default(),
            warm_start: if cold { WarmStart::Cold } else { WarmStart::Previous },
            anderson,
            global: global_search,
            global_points,
            coarse_points: coarse,
            coarse_tol,
            center,
            refine,
            refine_tol,
            ..RegisterOptions::default()
        };
        Ok((soup, cloud, methods, options))
    })()
    .map_err(|e| to_py(py, e))?;
    let (soup, cloud, methods, options) = prepared;
    let mut prog = Progress { callable: progress, error: None };
    let (motions, report) = compute(py, threads, || {
        let start = Instant::now();
        let source = SoupSource::new(&soup);
        let diag = source.diameter();
        let mut reports = Vec::new();
        let mut motions = Vec::new();
        for &m in &methods {
            let t = Instant::now();
            let matching = format!("{m:?}");
            let mut step = |st: &monge_transport::applications::register::RegisterStep| {
                let mut value = serde_json::to_value(st).unwrap_or_default();
                if let Some(fields) = value.as_object_mut() {
                    fields.insert("matching".into(), matching.clone().into());
                }
                prog.call(&value)
            };
            let reg = lib_register(&source, &cloud, m, &options, &mut step).map_err(|e| match e {
                RegisterError::Solve { iteration, source } => Error::failed(format!(
                    "registration step {iteration}: {} (OT-ICP's OT solve fails more often far from the alignment: \
                     global_search=True starts from the principal axes)",
                    solve_error(source, false).message
                )),
                e => Error::input(e.to_string()),
            })?;
            let tag = if m == Matching::OptimalTransport { "ot-icp" } else { "icp" };
            motions.push((tag, reg.motion.rotation, reg.motion.translation));
            reports.push(reg.report(t.elapsed().as_secs_f64()));
        }
        let report = RegisterReport {
            n_sites: cloud.len(),
            n_simplices: soup.len(),
            diagonal: diag,
            methods: reports,
            seconds: start.elapsed().as_secs_f64(),
            files: Vec::new(),
        };
        Ok((motions, report))
    })?;
    if let Some(e) = prog.error.take() {
        return Err(e);
    }
    let list = pyo3::types::PyList::empty(py);
    for (tag, rot, tr) in motions {
        let r = points_out(py, &rot)?;
        let t = vec_out(py, tr.to_vec());
        list.append((tag, r, t))?;
    }
    PyTuple::new(py, [list.into_any(), report_string(&report).into_pyobject(py)?.into_any()])
}

// ---------------------------------------------------------------------------------------------------------------
// For the tests

/// Panic inside a computation (on `threads` threads when given), to check that the panic comes back as a
/// `MongeError` and not as a crash or a `PanicException`.
#[pyfunction]
#[pyo3(signature = (threads=None))]
fn _panic_for_tests(py: Python<'_>, threads: Option<usize>) -> PyResult<()> {
    compute(py, threads, || -> R<()> {
        use rayon::prelude::*;
        (0..4).into_par_iter().for_each(|i| {
            if i == 3 {
                panic!("deliberate panic for the tests")
            }
        });
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------------------------

#[pymodule]
fn _monge(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(check_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(predicate, m)?)?;
    m.add_function(wrap_pyfunction!(triangulate, m)?)?;
    m.add_function(wrap_pyfunction!(sdot, m)?)?;
    m.add_function(wrap_pyfunction!(laguerre, m)?)?;
    m.add_function(wrap_pyfunction!(quantize, m)?)?;
    m.add_function(wrap_pyfunction!(remesh, m)?)?;
    m.add_function(wrap_pyfunction!(ball_map, m)?)?;
    m.add_function(wrap_pyfunction!(sphere_map, m)?)?;
    m.add_function(wrap_pyfunction!(sqp, m)?)?;
    m.add_function(wrap_pyfunction!(spacetime, m)?)?;
    m.add_function(wrap_pyfunction!(register, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
