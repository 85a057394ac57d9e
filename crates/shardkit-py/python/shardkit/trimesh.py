"""shardkit on ``trimesh.Trimesh`` objects (``pip install shardkit[trimesh]``).

The same functions as :mod:`shardkit`, taking and returning ``Trimesh``es. A fragment's
``metadata`` holds its ``volume``, ``mass``, ``centroid``, ``inertia``, ``id``,
``parent``, ``depth`` and per-face ``materials`` (inside faces hold
``shardkit.INSIDE_MATERIAL``); the UVs, when there are any, are its ``visual.uv``.
"""

from __future__ import annotations

import numpy as np
import trimesh as _trimesh

import shardkit as _sk


def _arrays(mesh):
    if not isinstance(mesh, _trimesh.Trimesh):
        raise _sk.OptionsError(f"expected a trimesh.Trimesh, got {type(mesh).__name__}")
    uvs = getattr(mesh.visual, "uv", None)
    if uvs is not None and len(uvs) != len(mesh.vertices):
        uvs = None
    return np.asarray(mesh.vertices), np.asarray(mesh.faces), uvs


def _to_trimesh(m, metadata=None):
    visual = None
    if m.uvs is not None:
        visual = _trimesh.visual.TextureVisuals(uv=m.uvs)
    t = _trimesh.Trimesh(
        vertices=m.vertices.astype(np.float64),
        faces=m.faces.astype(np.int64),
        vertex_normals=m.normals,
        visual=visual,
        process=False,
    )
    t.metadata["materials"] = m.materials
    if metadata:
        t.metadata.update(metadata)
    return t


def fracture(mesh, **options):
    """Breaks a ``Trimesh`` (see :func:`shardkit.fracture` for the options) into a list
    of ``Trimesh``es. Keeps the UVs; the normals are shardkit's (smooth where the input
    is, the plane's on the inside faces)."""
    vertices, faces, uvs = _arrays(mesh)
    if uvs is not None and "uvs" not in options:
        options["uvs"] = uvs
    fragments = _sk.fracture(vertices, faces, **options)
    out = []
    for f in fragments:
        out.append(
            _to_trimesh(
                f,
                {
                    "volume": f.volume,
                    "mass": f.mass,
                    "centroid": f.centroid,
                    "inertia": f.inertia,
                    "id": f.id,
                    "parent": f.parent,
                    "depth": f.depth,
                },
            )
        )
    return out


def slice(mesh, point, normal, **options):
    """Cuts a ``Trimesh`` by a plane into ``(below, above)`` closed ``Trimesh``es."""
    vertices, faces, uvs = _arrays(mesh)
    if uvs is not None and "uvs" not in options:
        options["uvs"] = uvs
    below, above = _sk.slice(vertices, faces, point, normal, **options)
    return tuple(None if m is None else _to_trimesh(m) for m in (below, above))


def inspect(mesh):
    """:func:`shardkit.inspect` of a ``Trimesh``."""
    vertices, faces, _ = _arrays(mesh)
    return _sk.inspect(vertices, faces)


def repair(mesh, **options):
    """:func:`shardkit.repair` of a ``Trimesh``: ``(repaired, report)``."""
    vertices, faces, _ = _arrays(mesh)
    m, report = _sk.repair(vertices, faces, **options)
    return _to_trimesh(m), report


def builtin(name):
    """A built-in mesh (:func:`shardkit.builtin`) as a ``Trimesh``."""
    return _to_trimesh(_sk.builtin(name))
