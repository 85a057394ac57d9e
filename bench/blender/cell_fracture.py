"""shardkit in Blender against Blender's bundled Cell Fracture add-on, side by side.

    blender -b --factory-startup --python bench/blender/cell_fracture.py -- \
        [--wheel shardkit-*.whl] [--meshes ../shared/meshes] [--pieces 10,100,400] \
        [--cell-budget 240]

On bunny-reduced and bunny-small (from ../shared/meshes; skipped with a message where
absent), imported with the OBJ importer, both break the same mesh at the same Voronoi
sites (N points spread uniformly inside it, one seeded draw, given to Cell Fracture as a
child object's vertices and to shardkit as its "Sites Object"): shardkit through the
add-on's operator (fracture and making the Blender objects), Cell Fracture
(`object_fracture_cell`) in its boolean mode (`use_debug_bool=True`, the one whose
pieces are closed), margin 0, its time counting the evaluation of the booleans. A piece
is closed when every edge of its (evaluated) mesh has exactly two faces (bmesh); the
volume error is that of the pieces' total (bmesh, world space) against the source's.
Cell Fracture's runs are capped: after a run of one mesh that took more than
--cell-budget seconds (default 150), its larger counts are skipped, and the table says so.
"""

import argparse
import os
import random
import sys
import time

import addon_utils
import bmesh
import bpy
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "blender"))

import shardkit_fracture  # noqa: E402


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--wheel", default=os.environ.get("SHARDKIT_WHEEL"))
    p.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "meshes"))
    p.add_argument("--names", default="bunny-reduced,bunny-small")
    p.add_argument("--pieces", default="10,100,400")
    p.add_argument("--cell-budget", type=float, default=150.0)
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args(argv)


def clear():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    for m in list(bpy.data.meshes):
        bpy.data.meshes.remove(m)
    for c in list(bpy.data.collections):
        bpy.data.collections.remove(c)


def import_obj(path):
    clear()
    bpy.ops.import_scene.obj(filepath=path)
    obj = [o for o in bpy.context.scene.objects if o.type == "MESH"][0]
    return obj


def stats(objs, depsgraph=None):
    """(closed pieces, total volume) of objects, evaluated when a depsgraph is given."""
    closed = 0
    total = 0.0
    for o in objs:
        bm = bmesh.new()
        if depsgraph is not None:
            bm.from_object(o, depsgraph)
        else:
            bm.from_mesh(o.data)
        bm.transform(o.matrix_world)
        if bm.faces and all(len(e.link_faces) == 2 for e in bm.edges):
            closed += 1
        total += bm.calc_volume(signed=True)
        bm.free()
    return closed, total


def inside_points(obj, n, seed):
    """n points uniformly inside obj (rejection in its bounds: inside when the closest
    surface point's normal faces away), in world space."""
    rng = random.Random(seed)
    lo = Vector([min(c[k] for c in obj.bound_box) for k in range(3)])
    hi = Vector([max(c[k] for c in obj.bound_box) for k in range(3)])
    out = []
    while len(out) < n:
        p = Vector([rng.uniform(lo[k], hi[k]) for k in range(3)])
        ok, loc, normal, _ = obj.closest_point_on_mesh(p)
        if ok and (loc - p).dot(normal) > 0:
            out.append(obj.matrix_world @ p)
    return out


def sites_object(source, points):
    me = bpy.data.meshes.new("sites")
    me.from_pydata([tuple(p) for p in points], [], [])
    o = bpy.data.objects.new("sites", me)
    bpy.context.scene.collection.objects.link(o)
    o.parent = source
    o.matrix_parent_inverse = source.matrix_world.inverted()
    return o


def select_only(obj):
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    obj.hide_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def run_shardkit(source, sites, n):
    select_only(source)
    name = f"sk-{n}"
    start = time.perf_counter()
    r = bpy.ops.object.shardkit_fracture(method="VORONOI", pieces=n, sites_object=sites.name,
                                         collection=name, hide_source=False)
    elapsed = time.perf_counter() - start
    assert r == {"FINISHED"}, r
    objs = list(bpy.data.collections[name].objects)
    return elapsed, len(objs), *stats(objs)


def run_cell(source, n):
    select_only(source)
    name = f"cell-{n}"
    before = set(bpy.data.objects)
    start = time.perf_counter()
    bpy.ops.object.add_fracture_cell_objects(
        source={"VERT_CHILD"}, source_limit=0, source_noise=0.0, margin=0.0,
        use_debug_bool=True, use_debug_redraw=False, use_remove_original=False,
        use_recenter=True, collection_name=name,
    )
    objs = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for o in objs:  # the booleans are evaluated here
        o.evaluated_get(depsgraph)
    closed, volume = stats(objs, depsgraph)
    elapsed = time.perf_counter() - start
    return elapsed, len(objs), closed, volume


def main():
    a = args()
    if a.wheel:
        os.environ["SHARDKIT_WHEEL"] = os.path.abspath(a.wheel)
    shardkit_fracture.register()
    shardkit_fracture.load_shardkit()
    addon_utils.enable("object_fracture_cell", default_set=True)
    counts = [int(x) for x in a.pieces.split(",")]
    rows = []
    for name in a.names.split(","):
        path = os.path.join(a.meshes, name + ".obj")
        if not os.path.isfile(path):
            print(f"skip {name}: {path} is absent (the shared meshes sit beside the project)")
            continue
        last_cell = None
        for n in counts:
            source = import_obj(path)
            _, volume = stats([source])
            sites = sites_object(source, inside_points(source, n, a.seed))
            tris = sum(len(p.vertices) - 2 for p in source.data.polygons)
            t, count, closed, total = run_shardkit(source, sites, n)
            rows.append((f"{name} ({tris} tris)", n, "shardkit", t, count, closed, abs(total - volume) / volume))
            print(rows[-1], flush=True)
            if last_cell is not None and last_cell[1] > a.cell_budget:
                why = f"skipped: {last_cell[0]} sites took {last_cell[1]:.0f} s > {a.cell_budget:.0f} s"
                rows.append((f"{name} ({tris} tris)", n, "Cell Fracture", None, why, None, None))
                print(rows[-1], flush=True)
                continue
            t, count, closed, total = run_cell(source, n)
            last_cell = (n, t)
            rows.append((f"{name} ({tris} tris)", n, "Cell Fracture", t, count, closed, abs(total - volume) / volume))
            print(rows[-1], flush=True)
    print()
    print(f"| mesh | sites | tool | time (s) | pieces | closed | volume error |")
    print(f"|---|---:|---|---:|---:|---:|---:|")
    for mesh, n, tool, t, count, closed, err in rows:
        if t is None:
            print(f"| {mesh} | {n} | {tool} | – | {count} | – | – |")
        else:
            print(f"| {mesh} | {n} | {tool} | {t:.3f} | {count} | {closed} | {100 * err:.2e} % |")
    ratios = {}
    for mesh, n, tool, t, *_ in rows:
        ratios.setdefault((mesh, n), {})[tool] = t
    print()
    for (mesh, n), r in ratios.items():
        if r.get("shardkit") and r.get("Cell Fracture"):
            print(f"{mesh}, {n} sites: shardkit {r['Cell Fracture'] / r['shardkit']:.0f}x faster")


main()
