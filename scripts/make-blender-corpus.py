"""Writes corpus/real/blender-*.glb: Blender's own primitives exported by its glTF add-on
(issue 18), the other kind of real asset besides three.js's (scripts/make-real-corpus.mjs).

    blender -b --factory-startup --python scripts/make-blender-corpus.py

Needs Debian's `blender` (3.4) and `python3-numpy`. The files are committed; Blender's
exporter is not byte-for-byte repeatable across versions, so this is run by hand, and the
tests check what the files are (closed solids that break), not their bytes.
"""

import os
import sys

import numpy as np

# Blender 3.4's glTF add-on still uses np.bool, which NumPy 1.24 removed.
np.bool = bool

import bpy  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "corpus", "real")


def clear():
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()


def export(name):
    path = os.path.join(OUT, f"blender-{name}.glb")
    bpy.ops.export_scene.gltf(
        filepath=path,
        export_format="GLB",
        use_selection=True,
        export_apply=True,
        export_normals=True,
        export_texcoords=True,
        export_materials="NONE",
        export_animations=False,
    )
    print(f"make-blender-corpus: {path}: {os.path.getsize(path)} bytes")


def bevelled_cube():
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    mod = bpy.context.object.modifiers.new("bevel", "BEVEL")
    mod.width = 0.1
    mod.segments = 3


def smooth_uv_sphere():
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    bpy.ops.object.shade_smooth()


PRIMITIVES = {
    "uv-sphere": smooth_uv_sphere,
    "cylinder": lambda: bpy.ops.mesh.primitive_cylinder_add(vertices=24, radius=0.5, depth=1.5),
    "torus": lambda: bpy.ops.mesh.primitive_torus_add(major_segments=32, minor_segments=12),
    "icosphere": lambda: bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=1.0),
    "bevelled-cube": bevelled_cube,
    "cone": lambda: bpy.ops.mesh.primitive_cone_add(vertices=16, radius1=0.8, depth=1.4),
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, make in PRIMITIVES.items():
        clear()
        make()
        bpy.context.object.select_set(True)
        export(name)


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # Blender keeps running after a script error; exit non-zero.
        print(f"make-blender-corpus: {e}", file=sys.stderr)
        sys.exit(1)
