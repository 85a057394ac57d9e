"""Structures through the Python package: bonds equal the cut area and come in one per
touching pair, anchors bond what reaches into them, the stress solver loads a cantilever
hardest at its anchor, breaks what a weak material cannot hold and splits the islands,
and bad arguments raise typed errors."""

import numpy as np
import pytest

import shardkit

INSIDE = shardkit.INSIDE_MATERIAL


def box(lo, hi):
    """A closed box from corner ``lo`` to ``hi`` (12 outward triangles)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[hi[i] if (k >> i) & 1 else lo[i] for i in range(3)] for k in range(8)])
    f = np.array(
        [
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6],
            [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7],
            [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ]
    )
    return v, f


def inside_area(mesh):
    """Area of a mesh's inside (cap) faces."""
    t = mesh.vertices.astype(np.float64)[mesh.faces[mesh.materials == INSIDE]]
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum()


def test_the_bond_of_two_halves_is_the_cut():
    below, above = shardkit.slice(*box([0, 0, 0], [1, 1, 1]), point=(0.3, 0.5, 0.5), normal=(1, 0, 0))
    b = shardkit.bonds([below, above])
    assert len(b) == 1
    assert b.pairs.tolist() == [[0, 1]]
    assert abs(b.area[0] - 1.0) <= 1e-9
    assert abs(b.area[0] - inside_area(below)) <= 1e-9 and abs(b.area[0] - inside_area(above)) <= 1e-9
    assert np.allclose(b.centroid[0], [0.3, 0.5, 0.5], atol=1e-7)
    assert np.allclose(b.normal[0], [1, 0, 0], atol=1e-9)


def test_fracture_bonds_pair_each_touching_couple_once_with_its_cap_area():
    v, f = box([-1, -0.5, -0.25], [1, 0.5, 0.25])
    fragments = shardkit.fracture(v, f, method="voronoi", pieces=12, seed=4)
    b = shardkit.bonds(fragments)
    assert len(b) >= len(fragments) - 1
    assert (b.pairs[:, 0] < b.pairs[:, 1]).all() and (b.pairs[:, 1] < len(fragments)).all()
    assert len({tuple(p) for p in b.pairs.tolist()}) == len(b)
    assert (b.area > 0).all() and np.allclose(np.linalg.norm(b.normal, axis=1), 1.0)
    # A convex input's caps all face another fragment: each fragment's bonds add up to its
    # inside area.
    for i, frag in enumerate(fragments):
        mine = b.area[(b.pairs == i).any(axis=1)].sum()
        assert abs(mine - inside_area(frag)) <= 1e-6 * inside_area(frag), i
    # The normal points from the first fragment towards the second.
    for (i, j), n in zip(b.pairs, b.normal):
        assert np.dot(fragments[j].centroid - fragments[i].centroid, n) > 0


def test_anchors_bond_the_fragments_that_reach_into_them():
    v, f = box([0, 0, 0], [2, 1, 1])
    fragments = shardkit.fracture(v, f, method="voronoi", pieces=10, seed=2)
    ground = {"below": {"point": (0, 0, 0.01), "normal": (0, 0, 1)}}
    b = shardkit.bonds(fragments, anchors=[ground])
    world = b.anchored()
    assert world.any() and (~world).any()
    anchored = set(b.pairs[world, 0].tolist())
    for i, frag in enumerate(fragments):
        assert (i in anchored) == bool(frag.vertices[:, 2].min() < 0.01), i
    # A box anchor holds only what reaches into it.
    boxed = shardkit.bonds(fragments, anchors={"box": {"min": (-1, -1, -1), "max": (0.2, 2, 2)}})
    for i in boxed.pairs[boxed.anchored(), 0]:
        assert fragments[i].vertices[:, 0].min() < 0.2


def cantilever(pieces=8, density=2400.0):
    """A 4 x 0.2 x 0.2 m beam along x cut across into ``pieces`` slices, anchored by its end face (x < -1.999)."""
    v, f = box([-2, -0.1, -0.1], [2, 0.1, 0.1])
    sites = [(x, 0.0, 0.0) for x in np.linspace(-1.75, 1.75, pieces)]
    fragments = shardkit.fracture(v, f, method="voronoi", sites=sites, density=density)
    fragments = sorted(fragments, key=lambda fr: fr.centroid[0])
    anchor = {"box": {"min": (-3, -1, -1), "max": (-1.999, 1, 1)}}
    return fragments, shardkit.bonds(fragments, anchors=[anchor])


def test_a_cantilever_is_stressed_most_at_its_anchor():
    fragments, b = cantilever()
    assert len(fragments) == 8 and int(b.anchored().sum()) == 1
    solver = shardkit.StressSolver(fragments, b)
    iterations, residual = solver.solve((0, 0, -9.81))
    assert iterations >= 1 and residual < 1e-3
    s = solver.stresses
    worst = s.max(axis=1)
    # Stress grows towards the anchor: the bond nearest it carries the most.
    order = np.argsort([c[0] for c in b.centroid])
    assert worst[order[0]] == worst.max()
    assert all(worst[order[k]] > worst[order[k + 1]] for k in range(len(order) - 2))
    # The anchor bond holds the whole beam's weight across it: shear = weight / area.
    weight = 9.81 * sum(fr.mass for fr in fragments)
    shear = weight / b.area[order[0]]
    assert abs(s[order[0], 2] - shear) <= 1e-2 * shear, (s[order[0]], shear)
    assert (solver.health == 1).all() and solver.alive_bonds == len(b)


def test_a_weak_cantilever_breaks_and_its_tip_is_no_longer_anchored():
    fragments, b = cantilever()
    weak = {"compression": 1e9, "tension": 2e3, "shear": 2e3}
    solver = shardkit.StressSolver(fragments, b, material=weak, max_breaks=1)
    broken = []
    for _ in range(20):
        step = solver.step((0, 0, -9.81))
        broken.extend(step.broken.tolist())
        if step.splits:
            break
    assert broken, "nothing broke"
    assert (solver.health[broken] == 0).all()
    islands = solver.islands
    assert len(set(islands.tolist())) >= 2
    anchored = solver.anchored_islands
    assert anchored[islands[0]] and not anchored[islands[-1]]


def test_cutting_the_one_bond_of_two_halves_splits_the_island():
    parts = shardkit.fracture(*box([0, 0, 0], [1, 1, 1]), method="planar", pieces=2, seed=1)
    b = shardkit.bonds(parts)
    assert len(parts) == 2 and len(b) == 1
    solver = shardkit.StressSolver(parts, b)
    assert len(set(solver.islands.tolist())) == 1
    splits = solver.break_bonds([0])
    assert len(splits) == 1 and len(set(solver.islands.tolist())) == 2
    assert solver.alive_bonds == 0 and solver.health[0] == 0


def test_bad_structures_raise_typed_errors():
    fragments, b = cantilever(4)
    with pytest.raises(shardkit.OptionsError):
        shardkit.bonds(fragments[0])
    with pytest.raises(shardkit.OptionsError):
        shardkit.bonds(fragments, anchors=[{"under": {}}])
    with pytest.raises(shardkit.OptionsError):
        shardkit.bonds(fragments, anchors=[{"below": {"point": (0, 0, float("nan")), "normal": (0, 0, 1)}}])
    with pytest.raises(shardkit.PlaneError):
        shardkit.bonds(fragments, anchors=[{"below": {"point": (0, 0, 0), "normal": (0, 0, 0)}}])
    with pytest.raises(shardkit.OptionsError):
        shardkit.StressSolver(fragments, b, material={"tension": (5.0, 1.0)})
    with pytest.raises(shardkit.OptionsError):
        shardkit.StressSolver(fragments, b, material={"tension": -1.0})
    with pytest.raises(shardkit.OptionsError):
        shardkit.StressSolver(fragments, "bonds")
    with pytest.raises(shardkit.OptionsError):
        shardkit.StressSolver(fragments, b, iterations=0)
    bad = shardkit.Bonds(b.pairs.copy(), b.area, b.centroid, b.normal)
    bad.pairs[0, 1] = 99
    with pytest.raises(shardkit.StressError):
        shardkit.StressSolver(fragments, bad)
    nan_area = shardkit.Bonds(b.pairs, np.full(len(b), np.nan), b.centroid, b.normal)
    with pytest.raises(shardkit.StressError):
        shardkit.StressSolver(fragments, nan_area)

    class Massless:
        centroid = (0, 0, 0)
        mass = 0.0
        inertia = np.eye(3)

    with pytest.raises(shardkit.StressError):
        shardkit.StressSolver([Massless()] + list(fragments[1:]), b)
    solver = shardkit.StressSolver(fragments, b)
    with pytest.raises(shardkit.OptionsError):
        solver.step((0, 0, float("nan")))
    with pytest.raises(shardkit.OptionsError):
        solver.step(forces=np.zeros((2, 3)))
    # Finite but too large to square: refused, not read as no load.
    with pytest.raises(shardkit.StressError):
        solver.step(forces=np.full((len(fragments), 3), 1e300))
    with pytest.raises(shardkit.OptionsError):
        solver.break_bonds([-1])
    assert solver.break_bonds([10**6]) == []
