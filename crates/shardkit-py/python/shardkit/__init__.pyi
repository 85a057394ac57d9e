from typing import Iterator, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

INSIDE_MATERIAL: int
BUILTIN_NAMES: list[str]
MAX_FRAGMENTS: int

class MeshError(ValueError): ...
class InvariantError(ValueError): ...
class FractureError(ValueError): ...
class CutError(ValueError): ...
class PlaneError(ValueError): ...
class RepairError(ValueError): ...
class OptionsError(ValueError): ...

_Point = Union[Sequence[float], npt.ArrayLike]

class Mesh:
    vertices: npt.NDArray[np.float32]
    faces: npt.NDArray[np.uint32]
    normals: Optional[npt.NDArray[np.float32]]
    uvs: Optional[npt.NDArray[np.float32]]
    materials: npt.NDArray[np.uint32]
    def __iter__(self) -> Iterator[np.ndarray]: ...

class Fragment(Mesh):
    volume: float
    mass: float
    centroid: npt.NDArray[np.float64]
    inertia: npt.NDArray[np.float64]
    id: int
    parent: int
    depth: int

class FractureResult(list[Fragment]):
    welding: dict

def fracture(
    vertices: npt.ArrayLike,
    faces: npt.ArrayLike,
    *,
    method: str = "voronoi",
    pieces: int = 50,
    seed: int = 0,
    impact: Optional[_Point] = None,
    radius: Optional[float] = None,
    falloff: Optional[float] = None,
    axes: Optional[str] = None,
    normal: Optional[_Point] = None,
    sites: Optional[npt.ArrayLike] = None,
    max_attempts: int = 8,
    normals: Optional[npt.ArrayLike] = None,
    uvs: Optional[npt.ArrayLike] = None,
    materials: Optional[npt.ArrayLike] = None,
    weld: Union[bool, float] = True,
    density: float = 1.0,
) -> FractureResult: ...
def prepare(
    vertices: npt.ArrayLike, faces: npt.ArrayLike, *, normals: Optional[npt.ArrayLike] = None,
    uvs: Optional[npt.ArrayLike] = None, materials: Optional[npt.ArrayLike] = None,
    weld: Union[bool, float] = True,
) -> Tuple[Mesh, dict]: ...
def slice(
    vertices: npt.ArrayLike, faces: npt.ArrayLike, point: _Point, normal: _Point, *,
    normals: Optional[npt.ArrayLike] = None, uvs: Optional[npt.ArrayLike] = None,
    materials: Optional[npt.ArrayLike] = None, weld: Union[bool, float] = True,
) -> Tuple[Optional[Mesh], Optional[Mesh]]: ...
def inspect(vertices: npt.ArrayLike, faces: npt.ArrayLike) -> dict: ...
def mass_properties(vertices: npt.ArrayLike, faces: npt.ArrayLike, *, density: float = 1.0) -> dict: ...
def repair(
    vertices: npt.ArrayLike, faces: npt.ArrayLike, *, normals: Optional[npt.ArrayLike] = None,
    uvs: Optional[npt.ArrayLike] = None, materials: Optional[npt.ArrayLike] = None,
    max_hole_edges: int = 1000, weld: Union[bool, float] = True,
) -> Tuple[Mesh, dict]: ...
def builtin(name: str) -> Mesh: ...

class StressError(ValueError): ...

WORLD: int
CONCRETE: dict

class Bonds:
    pairs: npt.NDArray[np.uint32]
    area: npt.NDArray[np.float64]
    centroid: npt.NDArray[np.float64]
    normal: npt.NDArray[np.float64]
    def __init__(
        self, pairs: npt.ArrayLike, area: npt.ArrayLike, centroid: npt.ArrayLike, normal: npt.ArrayLike
    ) -> None: ...
    def anchored(self) -> npt.NDArray[np.bool_]: ...
    def __len__(self) -> int: ...

def bonds(fragments: Sequence[Mesh], *, anchors: Union[dict, Sequence[dict]] = (), min_area: float = 1e-12) -> Bonds: ...

class StressStep:
    iterations: int
    residual: float
    damaged: npt.NDArray[np.uint32]
    broken: npt.NDArray[np.uint32]
    splits: list[Tuple[int, list[int]]]

class StressSolver:
    def __init__(
        self,
        fragments: Sequence[Fragment],
        bonds: Bonds,
        *,
        material: Optional[dict] = None,
        iterations: int = 25,
        tolerance: float = 1e-6,
        area_weighted: bool = True,
        max_breaks: int = 0,
        wear_residual: float = 1e-2,
    ) -> None: ...
    def step(
        self, gravity: Optional[_Point] = None, *, forces: Optional[npt.ArrayLike] = None,
        torques: Optional[npt.ArrayLike] = None,
    ) -> StressStep: ...
    def solve(
        self, gravity: Optional[_Point] = None, *, forces: Optional[npt.ArrayLike] = None,
        torques: Optional[npt.ArrayLike] = None,
    ) -> Tuple[int, float]: ...
    def break_bonds(self, bonds: npt.ArrayLike) -> list[Tuple[int, list[int]]]: ...
    @property
    def health(self) -> npt.NDArray[np.float64]: ...
    @property
    def stresses(self) -> npt.NDArray[np.float64]: ...
    @property
    def impulses(self) -> npt.NDArray[np.float64]: ...
    @property
    def islands(self) -> npt.NDArray[np.uint32]: ...
    @property
    def anchored_islands(self) -> npt.NDArray[np.bool_]: ...
    @property
    def alive_bonds(self) -> int: ...
