"""Structures: the bonds between fragments and a stress solver over them
(``shardkit::fragment_bonds``, ``shardkit::anchor_bonds``, ``shardkit::StressSolver``).

A fracture's fragments touch where their inside faces meet. :func:`bonds` finds those
regions (area, centroid, normal per pair of fragments) and the fragments that reach into
anchor volumes (bonded to the world, ``WORLD``). :class:`StressSolver` loads the bonded
structure (gravity, forces and torques per fragment), solves each bond's force and
torque, wears and breaks bonds past a material's limits, and keeps the islands of
fragments still bonded together, as NVIDIA Blast's stress solver does.
"""

from __future__ import annotations

import numpy as np

from . import (
    INSIDE_MATERIAL,
    Mesh,
    OptionsError,
    _array,
    _floats,
    _indices,
    _integer,
    _native,
    _number,
    _point,
)

WORLD = _native.WORLD
"""The fragment index of the world in a bond's pair (an anchor bond)."""

CONCRETE = {
    "compression": _native.CONCRETE[0],
    "tension": _native.CONCRETE[1],
    "shear": _native.CONCRETE[2],
    "friction": _native.CONCRETE[3],
}
"""The core's plain concrete: ``(elastic, fatal)`` limits in pascals, and friction."""


class Bonds:
    """Bonds as NumPy arrays: ``pairs`` (k x 2 uint32: two fragment indices, the smaller
    first, or a fragment and ``WORLD``), ``area`` (k,), ``centroid`` (k x 3) and
    ``normal`` (k x 3, unit, from the first fragment towards the second) as float64."""

    __slots__ = ("pairs", "area", "centroid", "normal")

    def __init__(self, pairs, area, centroid, normal):
        self.pairs = np.asarray(pairs, dtype=np.uint32).reshape(-1, 2)
        self.area = np.asarray(area, dtype=np.float64).reshape(-1)
        self.centroid = np.asarray(centroid, dtype=np.float64).reshape(-1, 3)
        self.normal = np.asarray(normal, dtype=np.float64).reshape(-1, 3)
        k = len(self.area)
        if len(self.pairs) != k or len(self.centroid) != k or len(self.normal) != k:
            raise OptionsError(
                f"bonds need one pair, centroid and normal per area: {len(self.pairs)} pairs, "
                f"{k} areas, {len(self.centroid)} centroids, {len(self.normal)} normals"
            )

    @classmethod
    def _from(cls, d):
        f64 = np.dtype("<f8")
        return cls(
            np.frombuffer(d["pairs"], np.dtype("<u4")),
            np.frombuffer(d["area"], f64),
            np.frombuffer(d["centroid"], f64),
            np.frombuffer(d["normal"], f64),
        )

    def anchored(self):
        """A mask of the bonds to the world."""
        return self.pairs[:, 1] == WORLD

    def __len__(self):
        return len(self.area)

    def __repr__(self):
        return f"<Bonds: {len(self)} ({int(self.anchored().sum())} to the world)>"


def _anchor(a, i):
    if not isinstance(a, dict) or len(a) != 1 or next(iter(a)) not in ("below", "box"):
        raise OptionsError(
            f'anchors[{i}] must be {{"below": {{"point": p, "normal": n}}}} or '
            f'{{"box": {{"min": a, "max": b}}}}, got {a!r}'
        )
    kind, spec = next(iter(a.items()))
    keys = ("point", "normal") if kind == "below" else ("min", "max")
    if not isinstance(spec, dict) or set(spec) != set(keys):
        raise OptionsError(f"anchors[{i}][{kind!r}] must have exactly the keys {keys}, got {spec!r}")
    return kind, tuple(_point(spec[k], f"anchors[{i}][{kind!r}][{k!r}]") for k in keys)


def bonds(fragments, *, anchors=(), min_area=1e-12):
    """The bonds of a structure: between each pair of ``fragments`` (:class:`Mesh` es,
    as :func:`fracture` returns them) whose inside faces (``INSIDE_MATERIAL``) meet, then
    between each fragment and each anchor its surface reaches into, to ``WORLD``.

    - ``anchors``: ``{"below": {"point": p, "normal": n}}`` (everything behind the plane:
      below a ground whose normal points up) or ``{"box": {"min": a, "max": b}}``.
    - ``min_area``: bonds smaller than this share of the fragments' bounding-box diagonal
      squared are dropped.

    Returns :class:`Bonds`."""
    if isinstance(fragments, Mesh):
        raise OptionsError("fragments must be a sequence of meshes, got one Mesh")
    meshes = []
    for i, f in enumerate(fragments):
        if not isinstance(f, Mesh):
            raise OptionsError(f"fragments[{i}] must be a Mesh, got {type(f).__name__}")
        materials = f.materials if f.materials is not None else np.zeros(len(f.faces), np.uint32)
        meshes.append(
            (
                _floats(f.vertices, f"fragments[{i}].vertices", 3),
                _indices(f.faces, f"fragments[{i}].faces", 3),
                _indices(materials, f"fragments[{i}].materials", None),
            )
        )
    if isinstance(anchors, dict):
        anchors = [anchors]
    below, boxes = [], []
    for i, a in enumerate(anchors):
        kind, spec = _anchor(a, i)
        (below if kind == "below" else boxes).append(spec)
    min_area = _number(min_area, "min_area", allow_none=False)
    return Bonds._from(_native.bonds(meshes, INSIDE_MATERIAL, min_area, below, boxes))


def _limit(value, name):
    """A limit in pascals: a number of 0 or more, or infinity (never)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise OptionsError(f"{name} must be a number, got {type(value).__name__}")
    x = float(value)
    if not x >= 0:
        raise OptionsError(f"{name} must be 0 or more (or inf), got {x}")
    return x


def _limits(value, name):
    """``(elastic, fatal)`` from a pair, or one number for both."""
    if not isinstance(value, (tuple, list)):
        x = _limit(value, name)
        return (x, x)
    if len(value) != 2:
        raise OptionsError(f"{name} must be a number or (elastic, fatal), got {value!r}")
    elastic = _limit(value[0], f"{name} elastic")
    fatal = _limit(value[1], f"{name} fatal")
    if fatal < elastic:
        raise OptionsError(f"{name}: the fatal limit {fatal} is below the elastic limit {elastic}")
    return (elastic, fatal)


def _material(material):
    if material is None:
        material = CONCRETE
    if not isinstance(material, dict) or set(material) - {"compression", "tension", "shear", "friction"}:
        raise OptionsError(
            'material must be a dict with "compression", "tension", "shear" (each a number or '
            f'(elastic, fatal), in pascals) and "friction", got {material!r}'
        )
    limits = [
        _limits(material.get(k, CONCRETE[k]), f"material[{k!r}]") for k in ("compression", "tension", "shear")
    ]
    friction = _number(material.get("friction", 0.0), "material['friction']", allow_none=False)
    return limits, friction


class StressStep:
    """What one :meth:`StressSolver.step` did: ``iterations`` and ``residual`` (the force
    imbalance left, as a share of the loads) of the solve, the bonds ``damaged`` and
    ``broken`` (uint32 index arrays) and the islands that split, as
    ``(island, new_islands)`` pairs."""

    __slots__ = ("iterations", "residual", "damaged", "broken", "splits")

    def __init__(self, iterations, residual, damaged, broken, splits):
        self.iterations = iterations
        self.residual = residual
        self.damaged = np.frombuffer(damaged, np.dtype("<u4")).astype(np.uint32)
        self.broken = np.frombuffer(broken, np.dtype("<u4")).astype(np.uint32)
        self.splits = [(int(i), list(new)) for i, new in splits]

    def __repr__(self):
        return (
            f"<StressStep: {self.iterations} iterations, residual {self.residual:.2g}, "
            f"{len(self.damaged)} damaged, {len(self.broken)} broken, {len(self.splits)} splits>"
        )


class StressSolver:
    """A bonded structure under load (``shardkit::StressSolver``).

    - ``fragments``: the nodes, each with ``centroid`` (3,), ``mass`` and ``inertia``
      (3 x 3; the solver uses a third of its trace), as :func:`fracture` gives them
      (its ``density`` sets both).
    - ``bonds``: :class:`Bonds` between them (and to ``WORLD``), from :func:`bonds`.
    - ``material``: ``{"compression", "tension", "shear"}``, each a limit in pascals or
      ``(elastic, fatal)``: past the elastic limit a bond wears, at the fatal one it
      breaks; and ``"friction"`` (Mohr–Coulomb: compression raises the shear limits).
      Default: ``CONCRETE``.
    - ``iterations``, ``tolerance``: the conjugate-gradient budget per solve.
    - ``area_weighted``: bonds share loads by area (default), or alike as in Blast.
    - ``max_breaks``: bonds broken by stress per step at most (0: no limit).
    - ``wear_residual``: bonds wear only on solves within this share of balance.
    """

    def __init__(
        self,
        fragments,
        bonds,
        *,
        material=None,
        iterations=25,
        tolerance=1e-6,
        area_weighted=True,
        max_breaks=0,
        wear_residual=1e-2,
    ):
        if not isinstance(bonds, Bonds):
            raise OptionsError(f"bonds must be Bonds (from shardkit.bonds), got {type(bonds).__name__}")
        try:
            centroids = np.array([np.asarray(f.centroid, np.float64).reshape(3) for f in fragments])
            masses = np.array([float(f.mass) for f in fragments], np.float64)
            inertias = np.array([np.trace(np.asarray(f.inertia, np.float64)) / 3.0 for f in fragments])
        except (AttributeError, TypeError, ValueError) as e:
            raise OptionsError(f"fragments must each have a centroid (3,), a mass and an inertia (3 x 3): {e}") from None
        self._count = len(masses)
        self._masses = masses
        limits, friction = _material(material)
        self._native = _native.StressSolver(
            centroids.reshape(-1).astype("<f8").tobytes(),
            masses.astype("<f8").tobytes(),
            inertias.astype("<f8").tobytes(),
            bonds.pairs.astype("<u4").tobytes(),
            bonds.area.astype("<f8").tobytes(),
            bonds.centroid.astype("<f8").tobytes(),
            bonds.normal.astype("<f8").tobytes(),
            limits,
            friction,
            _integer(iterations, "iterations", 1, 2**32 - 1),
            _number(tolerance, "tolerance", allow_none=False),
            bool(area_weighted),
            _integer(max_breaks, "max_breaks", 0, 2**32 - 1),
            _number(wear_residual, "wear_residual", allow_none=False),
        )

    def _loads(self, gravity, forces, torques):
        n = self._count
        f = np.zeros((n, 3), np.float64)
        t = np.zeros((n, 3), np.float64)
        if gravity is not None:
            f += self._masses[:, None] * np.asarray(_point(gravity, "gravity"))[None, :]
        for name, value, out in (("forces", forces, f), ("torques", torques, t)):
            if value is None:
                continue
            a = _array(value, name, 3, "fiu").astype(np.float64)
            if len(a) != n:
                raise OptionsError(f"{name} must have one row per fragment ({n}), got {len(a)}")
            if not np.all(np.isfinite(a)):
                raise OptionsError(f"{name} must be finite")
            out += a
        return f.astype("<f8").tobytes(), t.astype("<f8").tobytes()

    def step(self, gravity=None, *, forces=None, torques=None):
        """One step under ``gravity`` (3,: mass x gravity on each fragment) plus
        ``forces`` and ``torques`` (n x 3, about each fragment's centroid): solves,
        wears and breaks bonds past the limits, splits islands. Returns a
        :class:`StressStep`."""
        return StressStep(*self._native.step(*self._loads(gravity, forces, torques)))

    def solve(self, gravity=None, *, forces=None, torques=None):
        """Solves under the loads (as :meth:`step`) without wearing any bond; returns
        ``(iterations, residual)``."""
        return self._native.solve(*self._loads(gravity, forces, torques))

    def break_bonds(self, bonds):
        """Breaks the bonds (indices) now, as an impact does; returns the islands that
        split, as ``(island, new_islands)`` pairs."""
        a = _array(np.atleast_1d(np.asarray(bonds)), "bonds", None, "iu")
        if a.size and (a.min() < 0 or a.max() > 0xFFFFFFFF):
            raise OptionsError("bonds must be indices from 0 to 4294967295")
        return [(int(i), list(new)) for i, new in self._native.break_bonds([int(b) for b in a])]

    @property
    def health(self):
        """Each bond's health: 1 whole, 0 broken (float64, k)."""
        return np.frombuffer(self._native.health(), np.dtype("<f8")).astype(np.float64)

    @property
    def stresses(self):
        """Each bond's stress of the last solve, ``[compression, tension, shear]`` in
        pascals (k x 3)."""
        return np.frombuffer(self._native.stresses(), np.dtype("<f8")).reshape(-1, 3).astype(np.float64)

    @property
    def impulses(self):
        """Each bond's force and torque of the last solve on its first fragment (k x 6)."""
        return np.frombuffer(self._native.impulses(), np.dtype("<f8")).reshape(-1, 6).astype(np.float64)

    @property
    def islands(self):
        """Each fragment's island (uint32, n)."""
        return np.frombuffer(self._native.islands(), np.dtype("<u4")).astype(np.uint32)

    @property
    def anchored_islands(self):
        """Whether each island has a bond to the world (bool, one per island)."""
        return np.array(self._native.anchored_islands(), dtype=bool)

    @property
    def alive_bonds(self):
        """How many bonds hold."""
        return self._native.alive_bond_count()

    def __repr__(self):
        return f"<StressSolver: {self._count} fragments, {self.alive_bonds} bonds holding>"
