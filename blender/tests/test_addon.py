"""Headless test of the Shardkit Fracture add-on (run by scripts/test-python.sh):

    SHARDKIT_WHEEL=path/to/shardkit-*.whl \
    blender -b --factory-startup --python-exit-code 1 --python blender/tests/test_addon.py

or, to test the add-on as users install it (a zip of blender/shardkit_fracture/ with the
wheel in its wheels/ folder; set BLENDER_USER_SCRIPTS to a temporary folder first):

    blender -b --factory-startup --python-exit-code 1 --python blender/tests/test_addon.py \
        -- --zip shardkit_fracture.zip

The add-on registers (operator, menu entry, panel); the operator on the built-in bunny
(made from shardkit.builtin("bunny"), not through an importer) makes N objects in the
collection, each manifold by bmesh (every edge has exactly two faces), whose volumes add
up to the bunny's; with rigid bodies asked, each piece has a convex-hull rigid body whose
mass is density x volume; the source's UVs and materials are kept and the inside faces
get the inside material; with Bond Pieces, the touching pieces are held by breakable Fixed
constraints (threshold = strength x area / substep) and the bottom pieces are passive, so
a bonded column stands for 40 frames and a weakly bonded one falls apart."""

import os
import sys
import time

import bmesh
import bpy
import numpy as np

import addon_utils

HERE = os.path.dirname(os.path.abspath(__file__))
ARGV = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ZIP = ARGV[ARGV.index("--zip") + 1] if "--zip" in ARGV else None

FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)


def bmesh_volume_and_manifold(obj):
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bm.transform(obj.matrix_world)
    manifold = all(len(e.link_faces) == 2 for e in bm.edges) and len(bm.edges) > 0
    volume = bm.calc_volume(signed=True)
    bm.free()
    return manifold, volume


def make_bunny(sk):
    m = sk.builtin("bunny")
    me = bpy.data.meshes.new("Bunny")
    me.from_pydata(m.vertices.astype(float).tolist(), [], m.faces.astype(int).tolist())
    me.update()
    uv = me.uv_layers.new(name="UVMap")
    # Planar UVs from x and y, so that there are UVs to keep.
    co = m.vertices[np.array([l.vertex_index for l in me.loops])]
    uv.data.foreach_set("uv", co[:, :2].reshape(-1))
    outer = bpy.data.materials.new("Fur")
    me.materials.append(outer)
    obj = bpy.data.objects.new("Bunny", me)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj, sk.inspect(m.vertices, m.faces)["volume"]


def run(pieces, rigid, method="VORONOI", collection="Bunny Pieces"):
    start = time.perf_counter()
    result = bpy.ops.object.shardkit_fracture(
        method=method, pieces=pieces, seed=1, collection=collection, rigid_bodies=rigid, density=2.0
    )
    print(f"  {method} {pieces} pieces: {result} in {time.perf_counter() - start:.2f} s")
    return result, bpy.data.collections.get(collection)


def make_column(name, x):
    """A 0.4 x 0.4 x 2 m column standing on z = 0 at (x, 0)."""
    lo, hi = (x - 0.2, -0.2, 0.0), (x + 0.2, 0.2, 2.0)
    co = [tuple(hi[i] if (k >> i) & 1 else lo[i] for i in range(3)) for k in range(8)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    me = bpy.data.meshes.new(name)
    me.from_pydata(co, [], quads)
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    return obj


def world_position(obj):
    return np.array(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).matrix_world.translation)


def check_bonded_columns():
    """Bond Pieces: a column anchored at its bottom stands on its bonds for 40 frames;
    the same column with bonds of almost no strength falls apart."""
    scene = bpy.context.scene
    columns = {}
    for name, x, strength in (("Column", 10.0, 1e7), ("Weak", 14.0, 1e-3)):
        make_column(name, x)
        result = bpy.ops.object.shardkit_fracture(
            method="VORONOI", pieces=6, seed=3, collection=f"{name} Pieces", bonds=True,
            bond_strength=strength, anchor_bottom=True, density=2400.0
        )
        check(result == {"FINISHED"}, f"{name}: the bonded fracture finishes")
        pieces = list(bpy.data.collections[f"{name} Pieces"].objects)
        bonds = list(bpy.data.collections[f"{name} Pieces Bonds"].objects)
        columns[name] = pieces
        check(len(pieces) == 6 and len(bonds) >= 5, f"{name}: 6 pieces, {len(bonds)} bonds (at least 5)")
        steps = scene.render.fps / scene.render.fps_base * scene.rigidbody_world.substeps_per_frame
        ok = True
        for e in bonds:
            c = e.rigid_body_constraint
            ok &= c is not None and c.type == "FIXED" and c.use_breaking
            ok &= c.object1 in pieces and c.object2 in pieces and c.object1 != c.object2
            expected = strength * e["shardkit_bond_area"] / steps
            ok &= e["shardkit_bond_area"] > 0 and abs(c.breaking_threshold - expected) <= 1e-4 * expected
        check(ok, f"{name}: each bond is a breakable Fixed constraint between two pieces, threshold = strength x area / step")
        lowest = {o.name: min((o.matrix_world @ v.co).z for v in o.data.vertices) for o in pieces}
        passive = {o.name for o in pieces if o.rigid_body.type == "PASSIVE"}
        check(passive and passive == {n for n, z in lowest.items() if z < 0.02},
              f"{name}: the pieces at the bottom, and only those, are passive ({len(passive)})")
    start = {o.name: world_position(o) for p in columns.values() for o in p}
    scene.frame_start = 1
    for frame in range(1, 41):
        scene.frame_set(frame)
    moved = {o.name: float(np.linalg.norm(world_position(o) - start[o.name])) for p in columns.values() for o in p}
    stand = max(moved[o.name] for o in columns["Column"])
    check(stand < 0.01, f"the bonded column stands: no piece moved 1 cm in 40 frames (most {stand:.4f} m)")
    top = max(columns["Weak"], key=lambda o: start[o.name][2])
    check(moved[top.name] > 0.3, f"the weakly bonded column falls apart: its top piece moved {moved[top.name]:.2f} m")


def load_addon():
    """The add-on: installed from the zip and enabled as users do, or registered from
    the source folder."""
    if ZIP:
        os.environ.pop("SHARDKIT_WHEEL", None)
        bpy.ops.preferences.addon_install(filepath=os.path.abspath(ZIP), overwrite=True)
        addon_utils.enable("shardkit_fracture", default_set=True)
        module = sys.modules["shardkit_fracture"]
        check(os.path.abspath(module.__file__).startswith(bpy.utils.user_resource("SCRIPTS")),
              f"the add-on is installed from the zip ({module.__file__})")
        return module
    sys.path.insert(0, os.path.dirname(HERE))
    import shardkit_fracture

    shardkit_fracture.register()
    return shardkit_fracture


def main():
    shardkit_fracture = load_addon()
    check(hasattr(bpy.types, "OBJECT_OT_shardkit_fracture"), "the operator class registers")
    check("shardkit_fracture" in dir(bpy.ops.object), "bpy.ops.object.shardkit_fracture exists")
    check(hasattr(bpy.types.Scene, "shardkit"), "the panel's settings register")
    check(hasattr(bpy.types, "SHARDKIT_PT_panel"), "the panel registers")
    check(any(getattr(f, "__name__", "") == "menu_func" for f in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()), "the Object menu has the entry")
    sk = shardkit_fracture.load_shardkit()
    print("  shardkit from", os.path.dirname(sk.__file__))
    if ZIP:
        check(os.path.dirname(sk.__file__).startswith(os.path.dirname(shardkit_fracture.__file__)),
              "shardkit comes from the wheel the add-on ships")

    bunny, volume = make_bunny(sk)
    result, coll = run(20, rigid=False)
    check(result == {"FINISHED"}, "the operator finishes")
    objs = list(coll.objects) if coll else []
    check(len(objs) >= 1, f"the collection holds the pieces ({len(objs)})")
    total = 0.0
    all_manifold = True
    inside_faces = 0
    for obj in objs:
        manifold, v = bmesh_volume_and_manifold(obj)
        all_manifold &= manifold
        total += v
        me = obj.data
        names = [m.name if m else None for m in me.materials]
        inside = names.index("Shardkit Inside")
        inside_faces += sum(1 for p in me.polygons if p.material_index == inside)
        check(len(me.uv_layers) == 1, f"{obj.name} keeps the UVs") if obj is objs[0] else None
        check(names[0] == "Fur", f"{obj.name} keeps the material") if obj is objs[0] else None
    check(all_manifold, "every piece is manifold by bmesh (every edge has two faces)")
    check(abs(total - volume) <= 1e-4 * volume, f"the volumes add up: {total:.7f} vs {volume:.7f}")
    check(inside_faces > 0, f"inside faces get the inside material ({inside_faces})")
    check(bunny.hide_get(), "the source is hidden")
    check(all(o.rigid_body is None for o in objs), "no rigid bodies unless asked")

    bpy.context.view_layer.objects.active = bunny
    result, coll = run(8, rigid=True, method="PLANAR", collection="Rigid Pieces")
    objs = list(coll.objects)
    check(result == {"FINISHED"} and len(objs) >= 8, f"planar: at least 8 pieces ({len(objs)})")
    check(bpy.context.scene.rigidbody_world is not None, "a rigid-body world exists")
    ok = True
    for obj in objs:
        rb = obj.rigid_body
        ok &= rb is not None and rb.type == "ACTIVE" and rb.collision_shape == "CONVEX_HULL"
        ok &= rb is not None and abs(rb.mass - 2.0 * obj["shardkit_volume"]) <= 1e-5 * max(rb.mass, 1e-9)
    check(ok, "each piece has a convex-hull rigid body with mass = density x volume")

    bpy.context.view_layer.objects.active = bunny
    result, coll = run(12, rigid=False, method="GLASS", collection="Glass Pieces")
    check(result == {"FINISHED"} and len(coll.objects) >= 2, f"glass: {len(coll.objects)} pieces")

    check_bonded_columns()

    if ZIP:
        addon_utils.disable("shardkit_fracture", default_set=True)
    else:
        shardkit_fracture.unregister()
    check(not hasattr(bpy.types.Scene, "shardkit"), "the add-on unregisters")
    if FAILURES:
        print(f"{len(FAILURES)} FAILED")
        sys.exit(1)
    print("all Blender checks passed")


main()
