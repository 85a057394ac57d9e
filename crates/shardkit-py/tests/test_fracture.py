"""Fracture through the Python package: every fragment closed (by shardkit.inspect and
by trimesh), volumes adding up to the welded input's, seeded runs equal, the documented
dtypes and shapes, attributes kept."""

import threading
import time

import numpy as np
import pytest
import trimesh

import shardkit
from conftest import CORPUS, read_obj

REAL = sorted(p for p in (CORPUS / "real").glob("*.obj"))
VOLUME_TOL = 1e-6


def check_fragments(fragments, vertices, faces, **prepare):
    welded, welding = shardkit.prepare(vertices, faces, **prepare)
    expected = welding["mass"]["volume"]
    assert len(fragments) >= 1
    total = 0.0
    for f in fragments:
        assert f.vertices.dtype == np.float32 and f.vertices.ndim == 2 and f.vertices.shape[1] == 3
        assert f.faces.dtype == np.uint32 and f.faces.ndim == 2 and f.faces.shape[1] == 3
        assert f.materials.dtype == np.uint32 and f.materials.shape == (len(f.faces),)
        assert f.faces.max() < len(f.vertices)
        assert f.centroid.shape == (3,) and f.inertia.shape == (3, 3)
        assert f.depth == 1 and f.parent == 0 and f.id != 0
        r = shardkit.inspect(f.vertices, f.faces)
        assert r["closed"] and r["oriented"], r
        assert r["boundary_edges"] == 0 and r["non_manifold_edges"] == 0, r
        assert r["degenerate_triangles"] == 0, r
        assert f.volume > 0
        assert abs(r["volume"] - f.volume) <= 1e-9 * max(1.0, abs(f.volume))
        # trimesh merges vertices by position only (seams stay split in shardkit's output).
        t = trimesh.Trimesh(f.vertices, f.faces, process=False)
        t.merge_vertices(merge_tex=True, merge_norm=True)
        assert t.is_watertight, f
        total += f.volume
    assert abs(total - expected) <= VOLUME_TOL * abs(expected), (total, expected)
    assert len({f.id for f in fragments}) == len(fragments)


@pytest.mark.parametrize("name", shardkit.BUILTIN_NAMES)
@pytest.mark.parametrize("method", ["voronoi", "planar"])
def test_builtins_break_into_closed_fragments(name, method):
    v, f = shardkit.builtin(name)
    fragments = shardkit.fracture(v, f, method=method, pieces=12, seed=3)
    assert len(fragments) >= (12 if method == "planar" else 1)
    check_fragments(fragments, v, f)


def test_glass_breaks_a_pane():
    v, f = shardkit.builtin("cube")
    pane = v * np.array([1.0, 1.0, 0.05], dtype=np.float32)
    fragments = shardkit.fracture(pane, f, method="glass", pieces=30, seed=1, impact=(0.1, 0.1, 0.0))
    assert len(fragments) >= 10
    check_fragments(fragments, pane, f)


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.stem)
@pytest.mark.parametrize("method", ["voronoi", "planar"])
def test_real_meshes_break_into_closed_fragments(path, method):
    v, f = read_obj(path)
    fragments = shardkit.fracture(v, f, method=method, pieces=8, seed=1)
    check_fragments(fragments, v, f)


def test_impact_and_falloff():
    v, f = shardkit.builtin("bunny")
    fragments = shardkit.fracture(v, f, pieces=40, seed=2, impact=(0.0, 0.6, 0.0), radius=0.3, falloff=2.0)
    check_fragments(fragments, v, f)
    planar = shardkit.fracture(v, f, method="planar", pieces=10, impact=(0.0, 0.6, 0.0), axes="xz")
    check_fragments(planar, v, f)


def test_given_sites():
    v, f = shardkit.builtin("cube")
    sites = np.array([[-0.25, 0, 0], [0.25, 0, 0]])
    fragments = shardkit.fracture(v, f, sites=sites)
    assert len(fragments) == 2
    check_fragments(fragments, v, f)


def test_the_same_seed_gives_equal_arrays():
    v, f = shardkit.builtin("torus")
    a = shardkit.fracture(v, f, pieces=20, seed=9)
    b = shardkit.fracture(v, f, pieces=20, seed=9)
    c = shardkit.fracture(v, f, pieces=20, seed=10)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        for k in ("vertices", "faces", "materials"):
            assert np.array_equal(getattr(x, k), getattr(y, k))
        assert x.id == y.id and x.volume == y.volume
        assert np.array_equal(x.inertia, y.inertia)
    assert any(not np.array_equal(x.vertices, y.vertices) for x, y in zip(a, c)) or len(a) != len(c)


def test_float64_and_float32_give_the_same_fragments():
    v, f = shardkit.builtin("sphere")
    a = shardkit.fracture(v.astype(np.float64), f.astype(np.int64), pieces=6)
    b = shardkit.fracture(v, f, pieces=6)
    assert [x.volume for x in a] == [x.volume for x in b]


def test_normals_uvs_and_materials_are_kept():
    v, f = shardkit.builtin("box-with-hole")
    m = shardkit.builtin("box-with-hole")
    assert m.normals is not None and m.uvs is not None
    materials = np.arange(len(f), dtype=np.int32) % 3
    fragments = shardkit.fracture(v, f, normals=m.normals, uvs=m.uvs, materials=materials, pieces=10)
    inside = 0
    for fr in fragments:
        assert fr.normals.shape == fr.vertices.shape and fr.normals.dtype == np.float32
        assert fr.uvs.shape == (len(fr.vertices), 2) and fr.uvs.dtype == np.float32
        assert set(np.unique(fr.materials)) <= {0, 1, 2, shardkit.INSIDE_MATERIAL}
        inside += int(np.count_nonzero(fr.materials == shardkit.INSIDE_MATERIAL))
        assert np.allclose(np.linalg.norm(fr.normals, axis=1), 1.0, atol=1e-4)
    assert inside > 0
    check_fragments(fragments, v, f)


def test_density_scales_mass_and_inertia():
    v, f = shardkit.builtin("cube")
    a = shardkit.fracture(v, f, pieces=5)
    b = shardkit.fracture(v, f, pieces=5, density=2500.0)
    for x, y in zip(a, b):
        assert x.mass == x.volume and y.mass == pytest.approx(2500.0 * x.volume)
        assert np.allclose(y.inertia, 2500.0 * x.inertia)


def test_welding_is_reported_and_can_be_turned_off():
    v, f = read_obj(CORPUS / "real" / "threejs-sphere-32x16.obj")
    fragments = shardkit.fracture(v, f, pieces=4)
    assert fragments.welding["points_welded"] > 0 or fragments.welding["collapsed_removed"] > 0
    with pytest.raises(shardkit.InvariantError):
        shardkit.fracture(v, f, pieces=4, weld=False)
    fragments = shardkit.fracture(v, f, pieces=4, weld=1e-5)
    check_fragments(fragments, v, f, weld=1e-5)


def test_slice_gives_two_closed_halves():
    v, f = shardkit.builtin("bunny")
    below, above = shardkit.slice(v, f, (0, 0.5, 0), (0, 1, 0))
    total = 0.0
    for part in (below, above):
        r = shardkit.inspect(part.vertices, part.faces)
        assert r["closed"] and r["oriented"]
        total += r["volume"]
    assert abs(total - shardkit.inspect(v, f)["volume"]) < 1e-6 * total
    below, above = shardkit.slice(v, f, (0, 10, 0), (0, 1, 0))
    assert above is None and below is not None
    with pytest.raises(shardkit.PlaneError):
        shardkit.slice(v, f, (0, 0, 0), (0, 0, 0))


def test_repair_closes_an_open_box():
    v, f = read_obj(CORPUS / "open_box.obj")
    assert not shardkit.inspect(v, f)["closed"]
    m, report = shardkit.repair(v, f)
    assert report["holes_closed"] >= 1
    assert shardkit.inspect(m.vertices, m.faces)["closed"]
    assert len(shardkit.fracture(m.vertices, m.faces, method="planar", pieces=4)) >= 4


def test_inspect_reports_like_validate_json():
    v, f = shardkit.builtin("cube")
    r = shardkit.inspect(v, f)
    for k in ("closed", "oriented", "boundary_edges", "non_manifold_edges", "degenerate_triangles",
              "components", "self_intersections", "volume", "vertices", "points", "triangles"):
        assert k in r
    assert r["closed"] and r["components"] == 1 and r["volume"] == pytest.approx(1.0)
    mp = shardkit.mass_properties(v, f, density=2.0)
    assert mp["mass"] == pytest.approx(2.0) and mp["centroid"].shape == (3,)


def test_builtin_names():
    for name in shardkit.BUILTIN_NAMES:
        m = shardkit.builtin(name)
        assert m.vertices.dtype == np.float32 and m.faces.dtype == np.uint32
    with pytest.raises(shardkit.OptionsError, match="no built-in mesh"):
        shardkit.builtin("teapot")


def test_the_gil_is_released_during_a_fracture():
    v, f = shardkit.builtin("bunny")
    done = threading.Event()
    ticks = 0

    def work():
        shardkit.fracture(v, f, pieces=150, seed=4)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    # Held GIL: the loop would hardly run. Released: about one tick a millisecond.
    assert elapsed < 0.05 or ticks >= 0.2 * elapsed * 1000, (ticks, elapsed)


def test_trimesh_helpers():
    import shardkit.trimesh as skt

    box = trimesh.creation.box(extents=(1.0, 2.0, 0.5))
    pieces = skt.fracture(box, method="planar", pieces=6, seed=1)
    assert len(pieces) >= 6
    assert all(isinstance(p, trimesh.Trimesh) for p in pieces)
    total = 0.0
    for p in pieces:
        q = p.copy()
        q.merge_vertices(merge_tex=True, merge_norm=True)
        assert q.is_watertight and q.is_winding_consistent
        assert p.metadata["volume"] == pytest.approx(abs(q.volume), rel=1e-5)
        total += p.metadata["volume"]
    assert total == pytest.approx(box.volume, rel=1e-6)
    assert skt.inspect(box)["closed"]
    below, above = skt.slice(box, (0, 0, 0), (1, 0, 0))
    assert below.metadata["materials"].dtype == np.uint32
    assert isinstance(skt.builtin("bunny"), trimesh.Trimesh)
    with pytest.raises(shardkit.OptionsError):
        skt.fracture("not a mesh")
