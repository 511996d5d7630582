"""monge: exact-geometry optimal transport for numpy users.

Arrays in and out: float64 points (C order), uint32 indices. Every solve releases the GIL and takes ``threads=``
(a local thread pool; results are the same for every thread count). Results are small classes with attributes and
a ``.report`` dict holding the same fields as the CLI's ``--json`` output.

>>> import numpy as np, monge
>>> rng = np.random.default_rng(0)
>>> sol = monge.sdot("square", rng.random((100, 2)))
>>> sol.converged, sol.masses.shape, round(float(sol.masses.sum()), 12)
(True, (100,), 1.0)
"""

from __future__ import annotations

import json as _json

import numpy as _np

from . import _monge
from ._errors import ConvergenceError, InputError, MongeError

__all__ = [
    "MongeError",
    "InputError",
    "ConvergenceError",
    "Mesh",
    "read_mesh",
    "write_mesh",
    "orient2d",
    "orient3d",
    "incircle",
    "insphere",
    "power_incircle",
    "power_insphere",
    "Triangulation",
    "triangulate",
    "Cells",
    "laguerre",
    "Solution",
    "sdot",
    "Quantization",
    "quantize",
    "Remeshing",
    "remesh",
    "MeshMap",
    "ball_map",
    "sphere_map",
    "SqpResult",
    "sqp",
    "SpacetimeResult",
    "spacetime",
    "Registration",
    "register",
]

BUILTINS = ("torus", "square", "cube")


# ----------------------------------------------------------------------------------------------------------------
# Meshes


class Mesh:
    """A triangle mesh (``triangles``, (m, 3) uint32) or a tetrahedral mesh (``tets``, (k, 4) uint32) on
    ``vertices`` ((n, 3) float64). The arrays are validated (dtype, shape, C order, finite values, indices in range)
    when the mesh is made; integer index arrays of another integer dtype are converted to uint32.

    >>> import numpy as np, monge
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    >>> m = monge.Mesh(v, tets=np.array([[0, 1, 2, 3]], dtype=np.uint32))
    >>> m
    Mesh(4 vertices, 1 tets)
    """

    __slots__ = ("vertices", "triangles", "tets")

    def __init__(self, vertices, triangles=None, tets=None):
        _monge.check_mesh(vertices, triangles, tets)
        self.vertices = vertices
        self.triangles = None if triangles is None else _np.ascontiguousarray(triangles, dtype=_np.uint32)
        self.tets = None if tets is None else _np.ascontiguousarray(tets, dtype=_np.uint32)

    @property
    def is_volume(self) -> bool:
        """Whether this is a tetrahedral mesh."""
        return self.tets is not None

    def __repr__(self):
        if self.tets is not None:
            return f"Mesh({len(self.vertices)} vertices, {len(self.tets)} tets)"
        return f"Mesh({len(self.vertices)} vertices, {len(self.triangles)} triangles)"

    def __eq__(self, other):
        if not isinstance(other, Mesh):
            return NotImplemented

        def same(a, b):
            return (a is None and b is None) or (a is not None and b is not None and _np.array_equal(a, b))

        return same(self.vertices, other.vertices) and same(self.triangles, other.triangles) and same(
            self.tets, other.tets
        )

    @classmethod
    def from_meshio(cls, m) -> "Mesh":
        """A Mesh from a ``meshio.Mesh`` (its first triangle or tetra cell block; vertices padded to 3D)."""
        pts = _np.ascontiguousarray(m.points, dtype=_np.float64)
        if pts.ndim == 2 and pts.shape[1] == 2:
            pts = _np.ascontiguousarray(_np.column_stack([pts, _np.zeros(len(pts))]))
        for block in m.cells:
            if block.type == "tetra":
                return cls(pts, tets=_np.ascontiguousarray(block.data, dtype=_np.uint32))
        for block in m.cells:
            if block.type == "triangle":
                return cls(pts, triangles=_np.ascontiguousarray(block.data, dtype=_np.uint32))
        raise InputError("meshio mesh: no triangle or tetra cells")


def read_mesh(path) -> Mesh:
    """Read a mesh file (OBJ, OFF, PLY, MEDIT ``.mesh``, Gmsh ``.msh``, TetGen ``.node``/``.ele``): the format is
    taken from the extension, as for the CLI.

    >>> import os, tempfile, numpy as np, monge
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    >>> path = os.path.join(tempfile.mkdtemp(), "tri.off")
    >>> monge.write_mesh(path, monge.Mesh(v, triangles=np.array([[0, 1, 2]], dtype=np.uint32)))
    >>> m = monge.read_mesh(path)
    >>> m.triangles.tolist(), m.vertices.dtype
    ([[0, 1, 2]], dtype('float64'))
    """
    vertices, triangles, tets = _monge.read_mesh(str(path))
    m = Mesh.__new__(Mesh)
    m.vertices, m.triangles, m.tets = vertices, triangles, tets
    return m


def write_mesh(path, mesh: Mesh, overwrite: bool = True) -> None:
    """Write ``mesh`` to ``path`` in the format of its extension (PLY binary, bit-exact; TetGen writes ``.node``
    and ``.ele`` side by side). With ``overwrite=False`` an existing file is an error and is left untouched."""
    if not isinstance(mesh, Mesh):
        raise InputError(f"mesh: expected a monge.Mesh, got {type(mesh).__name__}")
    _monge.write_mesh(str(path), mesh.vertices, mesh.triangles, mesh.tets, overwrite)


# ----------------------------------------------------------------------------------------------------------------
# Predicates


def _predicate(name, args, sos, indices, threads):
    return _monge.predicate(name, list(args), sos, indices, threads)


def orient2d(a, b, c, *, sos=False, indices=None, threads=None):
    """Exact orientation of the rows of (n, 2) float64 arrays a, b, c: int8 array, 1 where a, b, c are
    counter-clockwise, -1 clockwise, 0 collinear. ``sos=True`` applies Simulation of Simplicity keyed by
    ``indices`` ((n, 3) integers, distinct per row; default: the argument positions 0, 1, 2), never 0.

    >>> import numpy as np, monge
    >>> a = np.array([[0.0, 0.0], [0.1, 0.1]]); b = np.array([[1.0, 0.0], [0.2, 0.2]])
    >>> c = np.array([[0.0, 1.0], [0.30000000000000004, 0.30000000000000004]])
    >>> monge.orient2d(a, b, c).tolist()
    [1, 0]
    >>> abs(monge.orient2d(a, b, c, sos=True)).tolist()
    [1, 1]
    """
    return _predicate("orient2d", (a, b, c), sos, indices, threads)


def orient3d(a, b, c, d, *, sos=False, indices=None, threads=None):
    """Exact sign of ``det[a - d; b - d; c - d]`` per row of (n, 3) arrays: 1 when d is below the plane of
    counter-clockwise a, b, c. ``sos``/``indices`` as for :func:`orient2d` ((n, 4) indices).

    >>> import numpy as np, monge
    >>> a, b, c = np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]])
    >>> monge.orient3d(a, b, c, np.array([[0.0, 0, -1]])).tolist(), monge.orient3d(a, b, c, np.array([[1e-300, 1e-300, 0]])).tolist()
    ([1], [0])
    """
    return _predicate("orient3d", (a, b, c, d), sos, indices, threads)


def incircle(a, b, c, d, *, sos=False, indices=None, threads=None):
    """Exact in-circle test per row of (n, 2) arrays: 1 when d is inside the circle of counter-clockwise a, b, c.

    >>> import numpy as np, monge
    >>> a, b, c = np.array([[1.0, 0]]), np.array([[0.0, 1]]), np.array([[-1.0, 0]])
    >>> monge.incircle(a, b, c, np.array([[0.0, 0.5]])).tolist(), monge.incircle(a, b, c, np.array([[0.0, -1]])).tolist()
    ([1], [0])
    """
    return _predicate("incircle", (a, b, c, d), sos, indices, threads)


def insphere(a, b, c, d, e, *, sos=False, indices=None, threads=None):
    """Exact in-sphere test per row of (n, 3) arrays: 1 when e is inside the sphere of a, b, c, d with
    ``orient3d(a, b, c, d) > 0`` (the sign flips with the orientation).

    >>> import numpy as np, monge
    >>> p = [np.array([x], dtype=np.float64) for x in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0])]
    >>> monge.insphere(*p).tolist(), abs(monge.insphere(*p, sos=True)).tolist()
    ([0], [1])
    """
    return _predicate("insphere", (a, b, c, d, e), sos, indices, threads)


def power_incircle(a, b, c, d, *, sos=False, indices=None, threads=None):
    """Exact power test in the plane per row of (n, 3) weighted points ``[x, y, w]``: 1 when d is in conflict with
    the power circle of counter-clockwise a, b, c."""
    return _predicate("power_incircle", (a, b, c, d), sos, indices, threads)


def power_insphere(a, b, c, d, e, *, sos=False, indices=None, threads=None):
    """Exact power test in space per row of (n, 4) weighted points ``[x, y, z, w]`` (power distance
    ``|x - p|^2 - w``): 1 when e is in conflict with the power sphere of a, b, c, d for ``orient3d(a, b, c, d) > 0``.

    >>> import numpy as np, monge
    >>> a, b, c, d = (np.array([p], dtype=np.float64) for p in ([0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]))
    >>> monge.power_insphere(a, b, c, d, np.array([[1.0, 1, 0, 0]])).tolist()
    [0]
    >>> monge.power_insphere(a, b, c, d, np.array([[1.0, 1, 0, 1e-9]])).tolist()
    [-1]
    """
    return _predicate("power_insphere", (a, b, c, d, e), sos, indices, threads)


# ----------------------------------------------------------------------------------------------------------------
# Triangulation


class Triangulation(_np.ndarray):
    """The finite tetrahedra of a regular triangulation: a (k, 4) uint32 array of input indices, each positively
    oriented (``orient3d(p[t0], p[t1], p[t2], p[t3]) < 0`` in Shewchuk's sign convention, that is a positive
    volume ``det[p1 - p0; p2 - p0; p3 - p0] > 0``), each rotated so that its smallest index comes first and the rows
    sorted (the same for every thread count; the CLI writes the same tets in storage order);
    ``.hidden`` holds the indices of the points absent from it (weighted points dominated by others, duplicates),
    ``.report`` the CLI's ``triangulate --json`` fields."""

    hidden: _np.ndarray
    report: dict

    def __array_finalize__(self, obj):
        self.hidden = getattr(obj, "hidden", None)
        self.report = getattr(obj, "report", None)


def triangulate(points, weights=None, threads=None) -> Triangulation:
    """The 3D regular (weighted Delaunay) triangulation of (n, 3) float64 ``points`` with optional (n,) float64
    ``weights`` (power distance ``|x - p|^2 - w``), built with exact predicates and symbolic perturbation.

    >>> import numpy as np, monge
    >>> cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=np.float64)
    >>> t = monge.triangulate(cube)
    >>> t.shape[1], t.dtype, len(t.hidden)
    (4, dtype('uint32'), 0)
    >>> def volume(t): a, b, c, d = cube[t]; return np.linalg.det(np.array([b - a, c - a, d - a])) / 6
    >>> round(float(sum(volume(x) for x in t)), 12)
    1.0
    """
    tets, hidden, report = _monge.triangulate(points, weights, threads)
    t = tets.view(Triangulation)
    t.hidden = hidden
    t.report = _json.loads(report)
    return t


# ----------------------------------------------------------------------------------------------------------------
# Laguerre cells


def _source_args(source):
    if isinstance(source, str):
        name = source[len("builtin:"):] if source.startswith("builtin:") else source
        return name, None, None, None
    if isinstance(source, Mesh):
        return None, source.vertices, source.triangles, source.tets
    raise InputError(
        f"source: expected a monge.Mesh or one of the builtin names {BUILTINS}, got {type(source).__name__}"
    )


def _csr(rows, cols, values, n):
    try:
        import scipy.sparse as sp
    except ImportError:
        return rows, cols, values
    return sp.csr_matrix((values, (rows, cols)), shape=(n, n))


class Cells:
    """Restricted Laguerre cells: ``masses`` (n,), ``centroids`` (n, 3) (NaN rows for empty cells), ``costs``
    (n,) (integral of ``|x - y_i|^2`` over each cell), ``hessian`` (the symmetric ``DG(psi)`` as a
    ``scipy.sparse.csr_matrix`` when scipy is installed, else ``(rows, cols, values)``), ``report`` (the CLI's
    ``laguerre --json`` fields)."""

    __slots__ = ("masses", "centroids", "costs", "hessian", "report")

    def __repr__(self):
        return f"Cells({len(self.masses)} sites, total mass {self.report['total_mass']:.6g})"


def laguerre(mesh: Mesh, sites, psi=None, threads=None) -> Cells:
    """The Laguerre cells of (n, 3) ``sites`` with weights ``psi`` (cell i: ``|x - y_i|^2 + psi_i`` minimal;
    zero by default) restricted to a triangle or tet mesh.

    >>> import numpy as np, monge
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64)
    >>> square = monge.Mesh(v, triangles=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32))
    >>> c = monge.laguerre(square, np.array([[0.25, 0.5, 0], [0.75, 0.5, 0]]))
    >>> c.masses.round(12).tolist(), c.centroids.round(12).tolist()
    ([0.5, 0.5], [[0.25, 0.5, 0.0], [0.75, 0.5, 0.0]])
    """
    if not isinstance(mesh, Mesh):
        raise InputError(f"mesh: expected a monge.Mesh, got {type(mesh).__name__}")
    masses, centroids, costs, rows, cols, values, report = _monge.laguerre(
        mesh.vertices, mesh.triangles, mesh.tets, sites, psi, threads
    )
    c = Cells()
    c.masses, c.centroids, c.costs = masses, centroids, costs
    c.hessian = _csr(rows, cols, values, len(masses))
    c.report = _json.loads(report)
    return c


# ----------------------------------------------------------------------------------------------------------------
# Semi-discrete OT


class Solution:
    """A semi-discrete OT solution: ``weights`` (psi, zero mean), ``masses`` (cell masses, total 1),
    ``target_masses`` (the normalised targets' masses), ``centroids`` (n, 3), ``newton_iterations``,
    ``residual_max``, ``transport_cost`` (W2^2 of the normalised measures), ``converged`` and ``report`` (the
    fields of ``monge sdot --json``)."""

    __slots__ = ("weights", "masses", "centroids", "target_masses", "report", "_tol", "_norm")

    @property
    def newton_iterations(self) -> int:
        return self.report["newton_iterations"]

    @property
    def residual_max(self) -> float:
        return self.report["residual_max"]

    @property
    def residual_l2(self) -> float:
        return self.report["residual_l2"]

    @property
    def transport_cost(self) -> float:
        return self.report["transport_cost"]

    @property
    def converged(self) -> bool:
        r = self.report
        key = {"l2": "residual_l2", "max": "residual_max", "max-relative": "residual_max_relative"}[self._norm]
        return bool(r[key] <= self._tol)

    def __repr__(self):
        return (
            f"Solution({len(self.weights)} sites, {self.newton_iterations} Newton iterations, "
            f"residual_l2 {self.residual_l2:.2e}, W2^2 {self.transport_cost:.6g})"
        )


def _norm_name(norm):
    return "max-relative" if norm == "max_relative" else norm


def _solution(parts, tol, norm):
    weights, masses, centroids, target_masses, report = parts
    s = Solution()
    s.weights, s.masses, s.centroids, s.target_masses = weights, masses, centroids, target_masses
    s.report = _json.loads(report)
    s._tol, s._norm = tol, _norm_name(norm)
    return s


def sdot(
    source,
    targets,
    masses=None,
    tol=1e-6,
    norm="l2",
    density=None,
    *,
    solver="auto",
    max_iterations=200,
    merge_duplicates=True,
    raise_on_unconverged=False,
    threads=None,
    progress=None,
) -> Solution:
    """Semi-discrete optimal transport (damped Newton, Algorithm 1 of the simplex-soup paper) from the uniform
    measure on ``source`` — a :class:`Mesh` (surface or tets) or a builtin name ``"torus"``, ``"square"``
    (``"square:K"``), ``"cube"`` (``"cube:K"``) — to (n, 3) or (n, 2) float64 ``targets`` with (n,) ``masses``
    (uniform by default; normalised to total 1).

    ``density``: ``"uniform"``, ``"exp-y"``, ``"exp-y:K"``, ``"linear-x"`` (as the CLI's ``--density``) or an array
    of per-vertex values. ``tol`` bounds the residual in ``norm`` (``"l2"``, ``"max"``, ``"max-relative"``).
    ``progress``: called with each Newton iteration's log (a dict) during the solve.

    The library returns no solution when the iteration cap is reached: that raises :class:`ConvergenceError` with
    ``raise_on_unconverged=True`` and a plain :class:`MongeError` otherwise.

    >>> import numpy as np, monge
    >>> y = np.array([[0.25, 0.5], [0.75, 0.5]])
    >>> s = monge.sdot("square", y, masses=np.array([1.0, 3.0]))
    >>> s.masses.round(6).tolist(), s.converged
    ([0.25, 0.75], True)
    """
    builtin, v, t, k = _source_args(source)
    parts = _monge.sdot(
        builtin, v, t, k, targets, masses, tol, _norm_name(norm), density, solver, max_iterations,
        merge_duplicates, raise_on_unconverged, threads, progress,
    )
    return _solution(parts, tol, norm)


class Quantization(Solution):
    """The result of :func:`quantize`: the quantized ``points`` (n, 3) and the final OT solve at them (the
    attributes of :class:`Solution`); ``report`` holds the fields of ``monge quantize --json`` (the final solve's,
    ``lloyd_iterations``, ``lloyd``, ``total_seconds``)."""

    __slots__ = ("points",)


def quantize(
    mesh="torus",
    n=10_000,
    *,
    density=None,
    iterations=5,
    project=True,
    tol=1e-6,
    seed=1,
    noise=0.0,
    solver="auto",
    initial=None,
    raise_on_unconverged=False,
    threads=None,
    progress=None,
) -> Quantization:
    """Optimal quantization of a surface measure by the Lloyd-like OT iteration (simplex-soup paper, Section 6.2):
    ``n`` random samples of ``mesh`` (a triangle :class:`Mesh`, or ``"torus"``/``"square"``), or the (n, 3)
    ``initial`` points, moved ``iterations`` times to their cells' centroids (projected onto the surface unless
    ``project=False``), then solved once more. Same seed, same points (the CLI's ``quantize --seed``).

    >>> import monge
    >>> q = monge.quantize("square", 50, iterations=2)
    >>> q.points.shape, q.report["lloyd_iterations"], q.converged
    ((50, 3), 2, True)
    """
    builtin, v, t, k = _source_args(mesh)
    if k is not None:
        raise InputError("mesh: quantize needs a surface, got a tetrahedral mesh")
    parts = _monge.quantize(
        builtin, v, t, n, density, iterations, project, tol, seed, noise, solver, initial,
        raise_on_unconverged, threads, progress,
    )
    q = Quantization()
    q.points = parts[0]
    s = _solution(parts[1:], tol, "l2")
    for name in ("weights", "masses", "centroids", "target_masses", "report", "_tol", "_norm"):
        setattr(q, name, getattr(s, name))
    return q


class Remeshing(Solution):
    """The result of :func:`remesh`: the new triangle ``mesh`` (a :class:`Mesh`), the ``sites`` it was made from
    (its vertices before the dual's construction), the final OT solve's attributes (those of :class:`Solution`)
    and ``report`` (the fields of ``monge remesh --json``: the final solve's, ``quality``, ``total_seconds``)."""

    __slots__ = ("mesh", "sites")

    @property
    def quality(self) -> dict:
        return self.report["quality"]


def remesh(mesh, n, *, density=None, lloyd=2, tol=1e-6, seed=1, raise_on_unconverged=False, threads=None,
           progress=None) -> Remeshing:
    """A new triangle mesh of the surface with ``n`` vertices: the dual of the restricted Laguerre diagram after
    OT to ``n`` points moved by ``lloyd`` Lloyd steps (simplex-soup paper, Section 6.2), with its quality
    (manifoldness, genus, angles, Hausdorff distance) in ``.quality``.

    ``progress``: called after each Lloyd step with its log (a dict: ``iteration`` from 1, ``newton_iterations``,
    ``transport_cost``, ``max_move``, ``mean_move``, ``seconds``), as :func:`quantize`'s; an exception it raises
    is raised after the solve.

    >>> import monge
    >>> r = monge.remesh("torus", 300)
    >>> r.mesh.vertices.shape[1], r.quality["manifold"], r.quality["genus"], r.converged
    (3, True, 1, True)
    """
    builtin, v, t, k = _source_args(mesh)
    if k is not None:
        raise InputError("mesh: remesh needs a surface, got a tetrahedral mesh")
    parts = _monge.remesh(builtin, v, t, n, density, lloyd, tol, seed, raise_on_unconverged, threads, progress)
    r = Remeshing()
    m = Mesh.__new__(Mesh)
    m.vertices, m.triangles, m.tets = parts[0], parts[1], None
    r.mesh, r.sites = m, parts[2]
    s = _solution(parts[3:], tol, "l2")
    for name in ("weights", "masses", "centroids", "target_masses", "report", "_tol", "_norm"):
        setattr(r, name, getattr(s, name))
    return r


# ----------------------------------------------------------------------------------------------------------------
# Maps onto the ball and the sphere


class MeshMap:
    """A map of a mesh onto the unit ball or sphere: ``mesh`` (the mesh mapped: for :func:`ball_map` the input less
    the boundary tets it removed, for :func:`sphere_map` the surface), ``vertices`` ((n, 3), the images of its
    vertices: ``Mesh(m.vertices, tets=m.mesh.tets)`` is the mapped mesh), ``stretch`` (per tet volume ratio, ball
    maps only) and ``report`` (the fields of ``monge ball --json`` / ``monge sphere --json``)."""

    __slots__ = ("mesh", "vertices", "stretch", "report")

    def __repr__(self):
        return f"MeshMap({self.report['method']}, {len(self.vertices)} vertices)"


def ball_map(mesh, method="vsem", iterations=5, *, outer=2, fista=True, step_cap=None, remove_boundary_tets=True,
             unfold=True, threads=None, progress=None) -> MeshMap:
    """A volume-preserving (``"vsem"``) or volume-preserving optimal-transport (``"vomt"``) map of a ball-like tet
    mesh onto the unit ball (``iterations`` VSEM steps, ``outer`` VOMT steps), as ``monge ball``.

    ``unfold``: move the vertices near folded tets until every tet is positively oriented (the default, so the map
    is a bijection); ``False`` gives the raw VSEM/VOMT map, as ``monge ball --no-unfold``. ``report`` has both
    ``folded_tets_raw`` and ``folded_tets``, ``stretch_std_raw`` and ``stretch_std``, and ``unfold`` (what the stage
    did, ``None`` when off).

    ``progress``: called with each entry of ``report["history"]`` (a dict: ``stage``, ``iteration``, ``energy``,
    ``stretch_std``, ``folded_tets``, ``transport_cost``, ``seconds``) as it is made: the harmonic start, then every
    VSEM and VOMT iteration. An exception it raises is raised after the solve.

    >>> import numpy as np, monge
    >>> g = np.linspace(-1, 1, 5)
    >>> pts = np.array([[x, y, z] for x in g for y in g for z in g])
    >>> m = monge.ball_map(monge.Mesh(pts, tets=np.ascontiguousarray(monge.triangulate(pts))))
    >>> bool(np.abs(np.linalg.norm(m.vertices, axis=1)).max() <= 1 + 1e-9), m.report["folded_tets"]
    (True, 0)
    """
    if not isinstance(mesh, Mesh) or mesh.tets is None:
        raise InputError("mesh: ball_map needs a tetrahedral monge.Mesh")
    v, t, pos, stretch, report = _monge.ball_map(mesh.vertices, mesh.tets, method, iterations, outer, fista, step_cap,
                                                 remove_boundary_tets, threads, progress, unfold)
    r = MeshMap()
    m = Mesh.__new__(Mesh)
    m.vertices, m.triangles, m.tets = v, None, t
    r.mesh, r.vertices, r.stretch, r.report = m, pos, stretch, _json.loads(report)
    return r


def sphere_map(mesh, method="sem", iterations=None, *, fista=True, threads=None, progress=None,
               unfold=True) -> MeshMap:
    """An area-preserving (``"sem"``) or area-preserving optimal-transport (``"aomt"``) map of a closed genus-0
    surface (a tet mesh: its boundary) onto the unit sphere, as ``monge sphere``.

    ``unfold``: when a triangle is flipped (seen from the centre, decided exactly), the vertices near it slide on
    the sphere until none is (Garanzha et al.'s foldover-free barrier); ``False`` gives the raw map, as
    ``monge sphere --no-unfold``. ``report`` has both counts (``folded_triangles_raw``, ``folded_triangles``), the
    area-ratio figures before and after, and ``unfold`` (what the stage did).

    ``progress``: called with each entry of ``report["history"]`` (a dict: ``stage``, ``iteration``, ``energy``,
    ``transport_cost``) as it is made: the linear map, then every CEM, SEM and AOMT iteration. An exception it
    raises is raised after the solve.

    >>> import os, numpy as np, monge
    >>> from monge import _example_path
    >>> m = monge.sphere_map(monge.read_mesh(_example_path("icosphere_162.obj")))
    >>> bool(np.allclose(np.linalg.norm(m.vertices, axis=1), 1)), m.report["folded_triangles"]
    (True, 0)
    """
    if not isinstance(mesh, Mesh):
        raise InputError(f"mesh: expected a monge.Mesh, got {type(mesh).__name__}")
    v, t, pos, report = _monge.sphere_map(mesh.vertices, mesh.triangles, mesh.tets, method, iterations, fista, threads,
                                          progress, unfold)
    r = MeshMap()
    m = Mesh.__new__(Mesh)
    m.vertices, m.triangles, m.tets = v, t, None
    r.mesh, r.vertices, r.stretch, r.report = m, pos, None, _json.loads(report)
    return r


def _example_path(name):
    """A mesh of the repository's data/surfaces (for the examples; present in a clone)."""
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    for base in (os.path.join(here, "..", ".."), os.getcwd(), os.path.join(os.getcwd(), "..")):
        p = os.path.join(base, "data", "surfaces", name)
        if os.path.exists(p):
            return p
    raise FileNotFoundError(f"data/surfaces/{name}: run from the repository's clone")


# ----------------------------------------------------------------------------------------------------------------
# Grid OT


class SqpResult:
    """The result of :func:`sqp`: ``map`` (the map u at the grid nodes, shape ``(d, *node_shape)`` in C order:
    ``map[0]`` is x, the last axis), ``jacobian`` (``det grad u`` per cell, the grid's shape), ``w2_squared``,
    ``converged`` and ``report`` (the fields of ``monge sqp --json``)."""

    __slots__ = ("map", "jacobian", "report")

    @property
    def w2_squared(self) -> float:
        return self.report["w2_squared"]

    @property
    def converged(self) -> bool:
        return bool(self.report["converged"])

    def __repr__(self):
        return f"SqpResult(grid {self.report['grid']}, W2^2 {self.w2_squared:.6g}, converged {self.converged})"


def sqp(mu0, mu1, beta=100.0, *, floor=0.0, interpolation="cubic", quadrature="gauss", multilevel=False,
        min_multilevel_cells=8, solver="direct", max_iterations=100, raise_on_unconverged=False,
        threads=None, progress=None) -> SqpResult:
    """The L2 optimal map between two densities on the unit square (cube) by inexact SQP (Haber–Rehman–
    Tannenbaum), as ``monge sqp``: ``mu0``, ``mu1`` are float64 grids ``(ny, nx)`` or ``(nz, ny, nx)`` of
    cell-centred samples (x along the last axis), normalised to mass 1.

    >>> import numpy as np, monge
    >>> y, x = np.mgrid[0:16, 0:16] / 16 + 1 / 32
    >>> mu0 = np.exp(-((x - 0.4) ** 2 + (y - 0.5) ** 2) / 0.02)
    >>> mu1 = np.exp(-((x - 0.6) ** 2 + (y - 0.5) ** 2) / 0.02)
    >>> r = monge.sqp(mu0, mu1, floor=0.1)  # a floor of 0.1 times the mean: no empty regions
    >>> r.map.shape, r.jacobian.shape, r.converged
    ((2, 17, 17), (16, 16), True)

    ``progress``: called with each SQP iteration's log (a dict) during the solve; an exception it raises is raised
    after the solve.
    """
    m, j, report = _monge.sqp(mu0, mu1, beta, floor, interpolation, quadrature, multilevel, min_multilevel_cells,
                              solver, max_iterations, raise_on_unconverged, threads, progress)
    r = SqpResult()
    r.map, r.jacobian, r.report = m, j, _json.loads(report)
    return r


class SpacetimeResult:
    """The result of :func:`spacetime`: ``frames`` (the density at ``t = j / frames``, shape
    ``(frames + 1, *rho0.shape)``), ``w2_squared``, ``converged`` and ``report`` (the fields of
    ``monge spacetime --json``)."""

    __slots__ = ("frames", "report")

    @property
    def w2_squared(self) -> float:
        return self.report["w2_squared"]

    @property
    def converged(self) -> bool:
        return bool(self.report["converged"])

    def __repr__(self):
        return f"SpacetimeResult({self.report['method']}, grid {self.report['grid']}, W2^2 {self.w2_squared:.6g})"


def spacetime(rho0, rho1, frames=64, method="bb", multilevel=False, *, iterations=None, raise_on_unconverged=False,
              threads=None, progress=None, allowed=None, required=None) -> SpacetimeResult:
    """Dynamic (space-time) optimal transport between two float64 densities on the unit interval, square or cube
    (1 to 3 axes, C order) over ``frames`` time steps, as ``monge spacetime``: ``method="bb"`` (Benamou–Brenier by
    proximal splitting, ``multilevel=True`` for a coarse-to-fine start), ``"fixed"`` (descent on the box),
    ``"evolving"`` (the support found as an active set: Benamou–Brenier on a domain grown until the solution keeps
    clear of its edge, always with the multilevel start) or ``"evolving-descent"`` (the paper's descent with the
    support evolving as a level set; the reference, much slower). ``iterations``: bb's Douglas–Rachford iterations
    (by default 100 on the finest grid after a multilevel start, 1000 on a single grid, as the CLI), the
    Douglas–Rachford iterations of each of evolving's solves, fixed's descent iterations, evolving-descent's support
    updates.

    ``allowed``: a support constraint (the CLI's ``--support-constraint``), ``required``: cells an evolving support
    must keep (``--required``, ``method="evolving"`` or ``"evolving-descent"`` only); each an array (boolean or
    numeric) of the space grid's shape (the same at every time) or of ``(frames, *shape)``, a cell set where its
    value exceeds half the array's peak. The transport then stays inside ``allowed`` (bb and fixed solve on it; the
    evolving methods never grow outside it).

    ``progress``: called during the solve with a dict ``{"phase", "iteration", "action", "stationarity",
    "support_cells"}``: phase ``"bb"`` every 10 Douglas–Rachford iterations (of the finest grid; numbered across
    the solves of ``"evolving"``), ``"descent"`` after every descent step of ``"fixed"``, ``"support"`` after every
    solve of ``"evolving"`` and every support update of ``"evolving-descent"`` (then ``stationarity`` is None and
    ``support_cells`` counts the support); ``iteration`` increases within a phase. An exception it raises is raised
    after the solve.

    >>> import numpy as np, monge
    >>> x = (np.arange(32) + 0.5) / 32
    >>> r = monge.spacetime(np.exp(-(x - 0.3) ** 2 / 0.005), np.exp(-(x - 0.7) ** 2 / 0.005), frames=16)
    >>> r.frames.shape, bool(abs(r.w2_squared - 0.16) < 0.01)
    ((17, 32), True)
    """
    masks = [None if m is None else _np.ascontiguousarray(m, dtype=_np.float64) for m in (allowed, required)]
    f, report = _monge.spacetime(rho0, rho1, frames, method, iterations, multilevel, raise_on_unconverged, threads,
                                 progress, masks[0], masks[1])
    r = SpacetimeResult()
    r.frames, r.report = f, _json.loads(report)
    return r


# ----------------------------------------------------------------------------------------------------------------
# Registration


class Registration:
    """The result of :func:`register`: ``motions`` (``{"ot-icp": (R, t), "icp": (R, t)}`` for the methods run:
    the rigid motion ``x -> R x + t`` taking the cloud onto the surface), ``rotation``/``translation`` (the first
    method's), :meth:`apply` and ``report`` (the fields of ``monge register --json``; ``rotation_error_degrees``
    and ``translation_error`` are null, as for the CLI with ``--points``)."""

    __slots__ = ("motions", "report")

    @property
    def rotation(self):
        return next(iter(self.motions.values()))[0]

    @property
    def translation(self):
        return next(iter(self.motions.values()))[1]

    def apply(self, points, method=None):
        """``points @ R.T + t`` for ``method`` (default: the first method run)."""
        r, t = self.motions[method] if method else next(iter(self.motions.values()))
        return _np.asarray(points) @ r.T + t

    def __repr__(self):
        return f"Registration({', '.join(self.motions)})"


def register(mesh, points, method="both", *, tol=1e-4, max_iterations=100, global_search=False, global_points=250,
             cold=False, anderson=2, coarse=250, coarse_tol=1e-2, center=True, refine=True, refine_tol=3e-2,
             threads=None, progress=None) -> Registration:
    """Rigid registration of an (n, 3) point cloud to a surface by OT-ICP (``"ot"``: matching by Laguerre-cell
    centroids) and plain ICP (``"icp"``), or both (``"both"``), with the same defaults as ``monge register``
    (``global_search=True`` is its ``--global``: any rotation).

    >>> import numpy as np, monge
    >>> from monge import _example_path
    >>> mesh = monge.read_mesh(_example_path("spot.obj"))
    >>> c, s = np.cos(0.2), np.sin(0.2)
    >>> R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> cloud = np.ascontiguousarray(mesh.vertices[::3] @ R.T + [0.02, 0, 0])
    >>> reg = monge.register(mesh, cloud, method="icp")
    >>> bool(np.abs(reg.apply(cloud) - mesh.vertices[::3]).max() < 1e-3)
    True

    ``progress``: called with each registration step (a dict, with the method as ``"matching"``) during the
    solve; an exception it raises is raised after it.
    """
    builtin, v, t, k = _source_args(mesh)
    if k is not None:
        raise InputError("mesh: register needs a surface, got a tetrahedral mesh")
    motions, report = _monge.register(builtin, v, t, points, method, tol, max_iterations, global_search,
                                      global_points, cold, anderson, coarse, coarse_tol, center, refine, refine_tol,
                                      threads, progress)
    r = Registration()
    r.motions = {tag: (rot, tr) for tag, rot, tr in motions}
    r.report = _json.loads(report)
    return r
