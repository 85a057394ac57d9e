"""shardkit: real-time mesh fracture into closed pieces with textured inside faces.

Python bindings of the Rust library shardkit (crates/shardkit-py). Every
function takes NumPy arrays (``vertices``: n x 3 float32 or float64; ``faces``: m x 3
integers) and returns NumPy arrays (``float32`` positions, normals and UVs; ``uint32``
faces and materials). The work is done by the Rust core with the GIL released; this
module only checks shapes and dtypes and converts arrays.

Errors are subclasses of ``ValueError`` named like the Rust ones (``MeshError``,
``InvariantError``, ``FractureError``, ``CutError``, ``PlaneError``, ``RepairError``,
``StressError``), with the core's message; a bad argument raises ``OptionsError``.

Structures: :func:`bonds` finds where fragments touch (and the anchors they reach), and
:class:`StressSolver` loads them and breaks the bonds past a material's limits.
"""

from __future__ import annotations

import numbers

import numpy as np

from . import _native
from ._native import (
    BUILTIN_NAMES,
    INSIDE_MATERIAL,
    MAX_FRAGMENTS,
    CutError,
    FractureError,
    InvariantError,
    MeshError,
    OptionsError,
    PlaneError,
    RepairError,
    StressError,
)

__all__ = [
    "BUILTIN_NAMES",
    "INSIDE_MATERIAL",
    "CutError",
    "Fragment",
    "FractureError",
    "InvariantError",
    "Mesh",
    "MeshError",
    "OptionsError",
    "PlaneError",
    "RepairError",
    "StressError",
    "StressSolver",
    "StressStep",
    "Bonds",
    "CONCRETE",
    "WORLD",
    "bonds",
    "builtin",
    "fracture",
    "inspect",
    "mass_properties",
    "prepare",
    "repair",
    "slice",
]

METHODS = ("voronoi", "planar", "glass")


class Mesh:
    """A triangle mesh as NumPy arrays: ``vertices`` (n x 3 float32), ``faces`` (m x 3
    uint32), ``normals`` (n x 3 float32 or None), ``uvs`` (n x 2 float32 or None) and
    ``materials`` (m uint32; inside faces hold ``INSIDE_MATERIAL``)."""

    __slots__ = ("vertices", "faces", "normals", "uvs", "materials")

    def __init__(self, vertices, faces, normals=None, uvs=None, materials=None):
        self.vertices = vertices
        self.faces = faces
        self.normals = normals
        self.uvs = uvs
        self.materials = materials

    @classmethod
    def _from(cls, d):
        f32 = np.dtype("<f4")
        u32 = np.dtype("<u4")
        return cls(
            np.frombuffer(d["vertices"], f32).reshape(-1, 3).astype(np.float32),
            np.frombuffer(d["faces"], u32).reshape(-1, 3).astype(np.uint32),
            None if d["normals"] is None else np.frombuffer(d["normals"], f32).reshape(-1, 3).astype(np.float32),
            None if d["uvs"] is None else np.frombuffer(d["uvs"], f32).reshape(-1, 2).astype(np.float32),
            np.frombuffer(d["materials"], u32).astype(np.uint32),
        )

    def __iter__(self):
        """``vertices, faces = mesh`` unpacks the two arrays every function takes."""
        return iter((self.vertices, self.faces))

    def __repr__(self):
        return f"<{type(self).__name__}: {len(self.vertices)} vertices, {len(self.faces)} faces>"


class Fragment(Mesh):
    """One closed piece of a fracture: its mesh arrays, and ``volume``, ``mass``
    (density x volume), ``centroid`` (3,), ``inertia`` (3 x 3, about the centroid, for
    the density given), ``id``, ``parent`` (the id of what broke; the root's is 0) and
    ``depth`` (1 for a first fracture)."""

    __slots__ = ("volume", "mass", "centroid", "inertia", "id", "parent", "depth")

    @classmethod
    def _from(cls, d, density=1.0):
        f = super()._from(d)
        f.volume = float(d["volume"])
        f.mass = density * f.volume
        f.centroid = np.asarray(d["centroid"], dtype=np.float64)
        f.inertia = density * np.asarray(d["inertia"], dtype=np.float64)
        f.id = int(d["id"])
        f.parent = int(d["parent"])
        f.depth = int(d["depth"])
        return f

    def __repr__(self):
        return (
            f"<Fragment {self.id:#x}: {len(self.vertices)} vertices, {len(self.faces)} faces, "
            f"volume {self.volume:.6g}>"
        )


class FractureResult(list):
    """The fragments of :func:`fracture` (a list), with ``welding``: what welding the
    input changed (``points_welded``, ``collapsed_removed``, ``duplicates_removed``,
    ``slivers_split``, ...), as a dict."""

    welding: dict


# ------------------------------------------------------------------ argument checks --


def _array(value, name, width, kinds):
    if isinstance(value, (str, bytes)) or value is None:
        raise OptionsError(f"{name} must be an array of shape (n, {width}), got {type(value).__name__}")
    try:
        a = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise OptionsError(f"{name} is not an array: {e}") from None
    if a.dtype.kind not in kinds:
        raise OptionsError(f"{name} must hold {'floats' if 'f' in kinds else 'integers'}, got dtype {a.dtype}")
    if width is None:
        if a.ndim != 1:
            raise OptionsError(f"{name} must have shape (m,), got {a.shape}")
    elif a.ndim != 2 or a.shape[1] != width:
        raise OptionsError(f"{name} must have shape (n, {width}), got {a.shape}")
    return a


def _floats(value, name, width):
    a = _array(value, name, width, "f")
    return np.ascontiguousarray(a, dtype="<f4").tobytes()


def _indices(value, name, width):
    a = _array(value, name, width, "iu")
    if a.size:
        lo = a.min()
        hi = a.max()
        if lo < 0 or hi > 0xFFFFFFFF:
            bad = np.argwhere((a < 0) | (a > 0xFFFFFFFF))[0]
            at = ", ".join(str(int(i)) for i in bad)
            raise MeshError(f"{name}[{at}] is {int(a[tuple(bad)])}, not an integer from 0 to 4294967295")
    return np.ascontiguousarray(a, dtype="<u4").tobytes()


def _mesh_args(vertices, faces, normals=None, uvs=None, materials=None):
    return (
        _floats(vertices, "vertices", 3),
        _indices(faces, "faces", 3),
        None if normals is None else _floats(normals, "normals", 3),
        None if uvs is None else _floats(uvs, "uvs", 2),
        None if materials is None else _indices(materials, "materials", None),
    )


def _point(value, name):
    if value is None:
        return None
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise OptionsError(f"{name} must be 3 numbers, got {value!r}") from None
    if a.shape != (3,):
        raise OptionsError(f"{name} must be 3 numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise OptionsError(f"{name} must be finite, got {a.tolist()}")
    return tuple(float(x) for x in a)


def _number(value, name, *, positive=False, allow_none=True):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise OptionsError(f"{name} must be a number, got {type(value).__name__}")
    x = float(value)
    if not np.isfinite(x) or (positive and x <= 0) or x < 0:
        raise OptionsError(f"{name} must be {'positive' if positive else '0 or more'} and finite, got {x}")
    return x


def _integer(value, name, lo, hi):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise OptionsError(f"{name} must be an integer, got {type(value).__name__}")
    v = int(value)
    if not lo <= v <= hi:
        raise OptionsError(f"{name} must be from {lo} to {hi}, got {v}")
    return v


def _weld(weld):
    """``True`` (the core's tolerance), ``False`` (no welding) or a tolerance."""
    if weld is True:
        return "auto", 0.0
    if weld is False:
        return "off", 0.0
    return "within", _number(weld, "weld", allow_none=False)


def _axes(axes):
    if axes is None:
        return None
    if not isinstance(axes, str) or not axes or set(axes) - set("xyz"):
        raise OptionsError(f'axes must be a string of the allowed normal components, like "xz", got {axes!r}')
    return ("x" in axes, "y" in axes, "z" in axes)


# ------------------------------------------------------------------------- the API --


def fracture(
    vertices,
    faces,
    *,
    method="voronoi",
    pieces=50,
    seed=0,
    impact=None,
    radius=None,
    falloff=None,
    axes=None,
    normal=None,
    sites=None,
    max_attempts=8,
    normals=None,
    uvs=None,
    materials=None,
    weld=True,
    density=1.0,
):
    """Breaks a closed mesh into closed fragments (``shardkit::fracture``).

    - ``method``: ``"voronoi"`` (3D Voronoi cells of ``pieces`` sites, uniform inside
      the mesh, or clustered at ``impact`` within ``radius`` with ``falloff``, or the
      given ``sites``, k x 3), ``"planar"`` (repeated plane cuts through each piece's
      centre, or ``impact``, or near it within ``radius``; ``axes="xz"`` limits the
      normals' components; ``max_attempts`` planes per cut) or ``"glass"`` (a radial
      pattern of about ``pieces`` cells at ``impact``, default the centroid, within
      ``radius``, across the pane whose normal is ``normal`` or its thinnest axis).
    - ``seed``: the same seed gives the same fragments, bit for bit.
    - ``normals`` (n x 3), ``uvs`` (n x 2), ``materials`` (m,): kept on the fragments;
      inside faces get planar UVs, the cut plane's normal and ``INSIDE_MATERIAL``.
    - ``weld``: ``True`` welds points within the core's rounding tolerance, ``False``
      not at all (the mesh must be a solid as it is), a float within that distance.
    - ``density``: scales ``mass`` and ``inertia``.

    Returns a list of :class:`Fragment` (a :class:`FractureResult`, whose ``welding``
    says what welding changed).
    """
    if not isinstance(method, str) or method not in METHODS:
        raise OptionsError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    pieces = _integer(pieces, "pieces", 1, MAX_FRAGMENTS)
    seed = _integer(seed, "seed", 0, 2**64 - 1)
    max_attempts = _integer(max_attempts, "max_attempts", 1, 1000)
    density = _number(density, "density", positive=True, allow_none=False)
    site_list = None
    if sites is not None:
        s = _array(sites, "sites", 3, "fiu").astype(np.float64)
        site_list = [tuple(map(float, p)) for p in s]
    args = _mesh_args(vertices, faces, normals, uvs, materials)
    mode, tolerance = _weld(weld)
    raw, welding = _native.fracture(
        *args,
        method,
        pieces,
        seed,
        _point(impact, "impact"),
        _number(radius, "radius", positive=True),
        _number(falloff, "falloff"),
        _axes(axes),
        _point(normal, "normal"),
        site_list,
        max_attempts,
        mode,
        tolerance,
    )
    out = FractureResult(Fragment._from(d, density) for d in raw)
    out.welding = welding
    return out


def prepare(vertices, faces, *, normals=None, uvs=None, materials=None, weld=True):
    """Welds and checks a mesh as :func:`fracture` does first (``shardkit::Solid``),
    without breaking it. Returns ``(mesh, welding)``: the welded :class:`Mesh`, with
    ``volume``/``centroid``/``inertia`` in ``welding["mass"]``, and the dict of what
    welding changed. Raises ``InvariantError`` for a mesh that is not a solid."""
    mode, tolerance = _weld(weld)
    d, welding = _native.prepare(*_mesh_args(vertices, faces, normals, uvs, materials), mode, tolerance)
    welding = dict(welding)
    welding["mass"] = {"volume": d["volume"], "centroid": d["centroid"], "inertia": d["inertia"]}
    return Mesh._from(d), welding


def slice(vertices, faces, point, normal, *, normals=None, uvs=None, materials=None, weld=True):
    """Cuts a closed mesh by the plane through ``point`` with ``normal``
    (``shardkit::plane_split``, with capped, closed pieces). Returns ``(below, above)``:
    :class:`Mesh` es (``below`` is behind the normal), each ``None`` when empty."""
    p = _point(point, "point")
    n = _point(normal, "normal")
    if p is None or n is None:
        raise OptionsError("point and normal are required")
    mode, tolerance = _weld(weld)
    below, above = _native.slice(*_mesh_args(vertices, faces, normals, uvs, materials), p, n, mode, tolerance)
    return (None if below is None else Mesh._from(below), None if above is None else Mesh._from(above))


def inspect(vertices, faces):
    """The report of ``shardkit validate --json`` as a dict: ``closed``, ``oriented``,
    ``boundary_edges``, ``non_manifold_edges``, ``inconsistent_edges``,
    ``degenerate_triangles``, ``components``, ``self_intersections``, ``volume``,
    ``vertices``, ``points``, ``triangles``."""
    return _native.inspect(_floats(vertices, "vertices", 3), _indices(faces, "faces", 3))


def mass_properties(vertices, faces, *, density=1.0):
    """``volume``, ``mass``, ``centroid`` and ``inertia`` (about the centroid) of a closed
    mesh, as a dict of floats and NumPy arrays."""
    density = _number(density, "density", positive=True, allow_none=False)
    d = _native.mass_properties(_floats(vertices, "vertices", 3), _indices(faces, "faces", 3))
    return {
        "volume": d["volume"],
        "mass": density * d["volume"],
        "centroid": np.asarray(d["centroid"]),
        "inertia": density * np.asarray(d["inertia"]),
    }


def repair(vertices, faces, *, normals=None, uvs=None, materials=None, max_hole_edges=1000, weld=True):
    """``shardkit::repair``: welds, drops degenerate and duplicate triangles and closes
    holes of up to ``max_hole_edges`` edges. Returns ``(mesh, report)``."""
    max_hole_edges = _integer(max_hole_edges, "max_hole_edges", 0, 2**32)
    mode, tolerance = _weld(weld)
    d, report = _native.repair(
        *_mesh_args(vertices, faces, normals, uvs, materials), max_hole_edges, mode, tolerance
    )
    return Mesh._from(d), report


def builtin(name):
    """One of the core's built-in meshes (``BUILTIN_NAMES``: cube, sphere, torus,
    box-with-hole, bunny) as a :class:`Mesh`; ``vertices, faces = builtin("bunny")``."""
    if not isinstance(name, str):
        raise OptionsError(f"name must be a string, got {type(name).__name__}")
    return Mesh._from(_native.builtin(name))


# Structures (bonds and the stress solver) use the helpers above.
from .structures import CONCRETE, WORLD, Bonds, StressSolver, StressStep, bonds  # noqa: E402
