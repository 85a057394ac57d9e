"""The bad-input corpus (corpus/expected.json: the OBJ entries' "wasm" outcomes, which
are those of a binding of one mesh's arrays) and bad arguments: each raises the
documented exception with the documented message, and nothing crashes."""

import json

import numpy as np
import pytest

import shardkit
from conftest import CORPUS, read_obj

EXPECTED = json.loads((CORPUS / "expected.json").read_text())
ENTRIES = [e for e in EXPECTED["files"] if e["file"].endswith(".obj") and "wasm" in e]
METHODS = ["planar", "voronoi"]


def outcome_of(entry, method):
    w = entry["wasm"]
    return w[method] if isinstance(w, dict) and method in w else w


def test_the_corpus_has_entries():
    assert len(ENTRIES) >= 15
    assert any(e["wasm"] == "ok" for e in ENTRIES)


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: e["file"])
@pytest.mark.parametrize("method", METHODS)
def test_corpus_file(entry, method):
    v, f = read_obj(CORPUS / entry["file"])
    want = outcome_of(entry, method)
    if want == "ok":
        fragments = shardkit.fracture(v, f, method=method, pieces=4, seed=0)
        assert len(fragments) >= 1
        for fr in fragments:
            r = shardkit.inspect(fr.vertices, fr.faces)
            assert r["closed"] and r["oriented"] and r["degenerate_triangles"] == 0
            assert np.isfinite(fr.volume) and np.all(np.isfinite(fr.inertia))
        return
    cls = getattr(shardkit, want["error"])
    assert issubclass(cls, ValueError)
    with pytest.raises(cls) as info:
        shardkit.fracture(v, f, method=method, pieces=4, seed=0)
    assert want["message"] in str(info.value)
    # The package still works afterwards.
    assert len(shardkit.fracture(*shardkit.builtin("cube"), pieces=2)) == 2


def test_every_error_is_a_value_error():
    for name in ("MeshError", "InvariantError", "FractureError", "CutError", "PlaneError",
                 "RepairError", "OptionsError"):
        assert issubclass(getattr(shardkit, name), ValueError)


CUBE = shardkit.builtin("cube")


@pytest.mark.parametrize(
    "kwargs",
    [
        {"method": "cells"},
        {"method": 3},
        {"pieces": 0},
        {"pieces": 10**6},
        {"pieces": 2.5},
        {"pieces": "4"},
        {"pieces": True},
        {"seed": -1},
        {"seed": 2**64},
        {"impact": (0, 0)},
        {"impact": "centre"},
        {"impact": (0, float("nan"), 0)},
        {"radius": 0.1},
        {"impact": (0, 0, 0), "radius": -1.0},
        {"impact": (0, 0, 0), "falloff": float("inf")},
        {"method": "planar", "axes": "w"},
        {"method": "planar", "axes": ""},
        {"method": "planar", "max_attempts": 0},
        {"weld": -1.0},
        {"weld": "yes"},
        {"density": 0},
        {"uvs": np.zeros((8, 3), np.float32)},
        {"materials": np.zeros((12, 2), np.int32)},
        {"materials": np.zeros(12, np.float32)},
        {"sites": np.zeros((0, 3))},
    ],
    ids=repr,
)
def test_bad_arguments_raise_options_error(kwargs):
    with pytest.raises(shardkit.OptionsError):
        shardkit.fracture(CUBE.vertices, CUBE.faces, **kwargs)


@pytest.mark.parametrize(
    "vertices, faces",
    [
        (None, CUBE.faces),
        ("abc", CUBE.faces),
        (np.zeros((8, 2), np.float32), CUBE.faces),
        (np.zeros(24, np.float32), CUBE.faces),
        (CUBE.vertices.astype(np.int32), CUBE.faces),
        (CUBE.vertices, CUBE.faces.astype(np.float32)),
        (CUBE.vertices, CUBE.faces.reshape(-1, 6)),
        (CUBE.vertices, [[0, 1], [2, 3]]),
        ([[0, 1, 2], [0, 1]], CUBE.faces),
    ],
)
def test_bad_array_shapes_and_dtypes_raise_options_error(vertices, faces):
    with pytest.raises(shardkit.OptionsError):
        shardkit.fracture(vertices, faces)
    with pytest.raises(shardkit.OptionsError):
        shardkit.inspect(vertices, faces)


def test_bad_meshes_raise_mesh_error():
    v, f = CUBE
    with pytest.raises(shardkit.MeshError, match="refers to vertex 99"):
        shardkit.fracture(v, np.where(f == 3, 99, f))
    with pytest.raises(shardkit.MeshError, match="not an integer from 0 to 4294967295"):
        shardkit.fracture(v, np.where(f == 3, -5, f.astype(np.int64)))
    with pytest.raises(shardkit.MeshError, match="no triangles"):
        shardkit.fracture(v, np.zeros((0, 3), np.int64))
    with pytest.raises(shardkit.MeshError, match="has a NaN or infinite coordinate"):
        bad = v.copy()
        bad[2, 1] = np.inf
        shardkit.inspect(bad, f)
    with pytest.raises(shardkit.MeshError, match="entries"):
        shardkit.fracture(v, f, normals=np.zeros((3, 3), np.float32)[:0].reshape(0, 3))
    with pytest.raises(shardkit.InvariantError, match="open"):
        shardkit.fracture(v, f[:-1])
    with pytest.raises(shardkit.InvariantError):
        shardkit.prepare(v, f[:, ::-1])


def test_non_contiguous_and_big_endian_arrays_are_read():
    v, f = CUBE
    wide = np.zeros((len(v), 6), np.float64)
    wide[:, ::2] = v
    big = f.astype(">i8")
    a = shardkit.fracture(wide[:, ::2], big, pieces=3)
    b = shardkit.fracture(v, f, pieces=3)
    assert [x.volume for x in a] == [x.volume for x in b]


def test_seeded_garbage_never_crashes():
    """Random triangle soups, duplicated and collapsed points, extreme coordinates: every
    call returns or raises a ValueError subclass (a panic would be a RuntimeError)."""
    rng = np.random.default_rng(16)
    for i in range(40):
        n = int(rng.integers(1, 30))
        v = rng.normal(size=(n, 3)) * 10.0 ** float(rng.integers(-20, 20))
        if i % 4 == 0:
            v[: n // 2] = v[0]
        f = rng.integers(0, n, size=(int(rng.integers(1, 40)), 3))
        for call in (
            lambda: shardkit.fracture(v, f, method=["voronoi", "planar", "glass"][i % 3], pieces=4, seed=i),
            lambda: shardkit.inspect(v, f),
            lambda: shardkit.repair(v, f),
            lambda: shardkit.slice(v, f, v[0], (0.0, 0.0, 1.0)),
            lambda: shardkit.prepare(v, f, weld=float(rng.uniform(0, 1))),
        ):
            try:
                call()
            except ValueError:
                pass
