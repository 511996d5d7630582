"""Type stubs of monge (see the docstrings in monge/__init__.py)."""
from os import PathLike
from typing import Any, Callable, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
U32 = npt.NDArray[np.uint32]
I8 = npt.NDArray[np.int8]
Ints = npt.NDArray[np.integer[Any]]
Path = Union[str, "PathLike[str]"]
Norm = Literal["l2", "max", "max-relative", "max_relative"]
Solver = Literal["auto", "cholesky", "cg", "amg"]
Density = Union[str, F64, None]
Progress = Optional[Callable[[dict], Any]]

BUILTINS: Tuple[str, str, str]

class MongeError(Exception): ...
class InputError(MongeError, ValueError): ...
class ConvergenceError(MongeError): ...

class Mesh:
    vertices: F64
    triangles: Optional[U32]
    tets: Optional[U32]
    def __init__(self, vertices: F64, triangles: Optional[Ints] = ..., tets: Optional[Ints] = ...) -> None: ...
    @property
    def is_volume(self) -> bool: ...
    @classmethod
    def from_meshio(cls, m: Any) -> "Mesh": ...

def read_mesh(path: Path) -> Mesh: ...
def write_mesh(path: Path, mesh: Mesh, overwrite: bool = ...) -> None: ...

def orient2d(a: F64, b: F64, c: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
             threads: Optional[int] = ...) -> I8: ...
def orient3d(a: F64, b: F64, c: F64, d: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
             threads: Optional[int] = ...) -> I8: ...
def incircle(a: F64, b: F64, c: F64, d: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
             threads: Optional[int] = ...) -> I8: ...
def insphere(a: F64, b: F64, c: F64, d: F64, e: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
             threads: Optional[int] = ...) -> I8: ...
def power_incircle(a: F64, b: F64, c: F64, d: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
                   threads: Optional[int] = ...) -> I8: ...
def power_insphere(a: F64, b: F64, c: F64, d: F64, e: F64, *, sos: bool = ..., indices: Optional[Ints] = ...,
                   threads: Optional[int] = ...) -> I8: ...

class Triangulation(np.ndarray):
    hidden: U32
    report: dict

def triangulate(points: F64, weights: Optional[F64] = ..., threads: Optional[int] = ...) -> Triangulation: ...

class Cells:
    masses: F64
    centroids: F64
    costs: F64
    hessian: Any  # scipy.sparse.csr_matrix, or (rows, cols, values) without scipy
    report: dict

def laguerre(mesh: Mesh, sites: F64, psi: Optional[F64] = ..., threads: Optional[int] = ...) -> Cells: ...

class Solution:
    weights: F64
    masses: F64
    centroids: F64
    target_masses: F64
    report: dict
    @property
    def newton_iterations(self) -> int: ...
    @property
    def residual_max(self) -> float: ...
    @property
    def residual_l2(self) -> float: ...
    @property
    def transport_cost(self) -> float: ...
    @property
    def converged(self) -> bool: ...

def sdot(source: Union[Mesh, str], targets: F64, masses: Optional[F64] = ..., tol: float = ...,
         norm: Norm = ..., density: Density = ..., *, solver: Solver = ..., max_iterations: int = ...,
         merge_duplicates: bool = ..., raise_on_unconverged: bool = ..., threads: Optional[int] = ...,
         progress: Progress = ...) -> Solution: ...

class Quantization(Solution):
    points: F64

def quantize(mesh: Union[Mesh, str] = ..., n: int = ..., *, density: Density = ..., iterations: int = ...,
             project: bool = ..., tol: float = ..., seed: int = ..., noise: float = ..., solver: Solver = ...,
             initial: Optional[F64] = ..., raise_on_unconverged: bool = ..., threads: Optional[int] = ...,
             progress: Progress = ...) -> Quantization: ...

class Remeshing(Solution):
    mesh: Mesh
    sites: F64
    @property
    def quality(self) -> dict: ...

def remesh(mesh: Union[Mesh, str], n: int, *, density: Density = ..., lloyd: int = ..., tol: float = ...,
           seed: int = ..., raise_on_unconverged: bool = ..., threads: Optional[int] = ...,
           progress: Progress = ...) -> Remeshing: ...

class MeshMap:
    mesh: Mesh
    vertices: F64
    stretch: Optional[F64]
    report: dict

def ball_map(mesh: Mesh, method: Literal["vsem", "vomt"] = ..., iterations: int = ..., *, outer: int = ...,
             fista: bool = ..., step_cap: Optional[float] = ..., remove_boundary_tets: bool = ..., unfold: bool = ...,
             threads: Optional[int] = ..., progress: Progress = ...) -> MeshMap: ...
def sphere_map(mesh: Mesh, method: Literal["sem", "aomt"] = ..., iterations: Optional[int] = ..., *,
               fista: bool = ..., threads: Optional[int] = ..., progress: Progress = ...,
               unfold: bool = ...) -> MeshMap: ...

class SqpResult:
    map: F64
    jacobian: F64
    report: dict
    @property
    def w2_squared(self) -> float: ...
    @property
    def converged(self) -> bool: ...

def sqp(mu0: F64, mu1: F64, beta: float = ..., *, floor: float = ..., interpolation: Literal["cubic", "linear"] = ...,
        quadrature: Literal["gauss", "midpoint"] = ..., multilevel: bool = ..., min_multilevel_cells: int = ...,
        solver: Literal["direct", "gmres"] = ..., max_iterations: int = ..., raise_on_unconverged: bool = ...,
        threads: Optional[int] = ..., progress: Progress = ...) -> SqpResult: ...

class SpacetimeResult:
    frames: F64
    report: dict
    @property
    def w2_squared(self) -> float: ...
    @property
    def converged(self) -> bool: ...

def spacetime(rho0: F64, rho1: F64, frames: int = ..., method: Literal["bb", "fixed", "evolving", "evolving-descent"] = ...,
              multilevel: bool = ..., *, iterations: Optional[int] = ..., raise_on_unconverged: bool = ...,
              threads: Optional[int] = ..., progress: Progress = ..., allowed: Optional[npt.ArrayLike] = ...,
              required: Optional[npt.ArrayLike] = ...) -> SpacetimeResult: ...

class Registration:
    motions: dict
    report: dict
    @property
    def rotation(self) -> F64: ...
    @property
    def translation(self) -> F64: ...
    def apply(self, points: F64, method: Optional[str] = ...) -> F64: ...

def register(mesh: Union[Mesh, str], points: F64, method: Literal["both", "ot", "icp"] = ..., *, tol: float = ...,
             max_iterations: int = ..., global_search: bool = ..., global_points: int = ..., cold: bool = ...,
             anderson: int = ..., coarse: int = ..., coarse_tol: float = ..., center: bool = ..., refine: bool = ...,
             refine_tol: float = ..., threads: Optional[int] = ..., progress: Progress = ...) -> Registration: ...
