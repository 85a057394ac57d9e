"""Shardkit Fracture: break the active mesh into closed pieces with shardkit.

Object > Shardkit Fracture, or the "Shardkit" tab of the 3D view's sidebar, or
``bpy.ops.object.shardkit_fracture(method="VORONOI", pieces=50, seed=0)``. The pieces
keep the source's UVs, normals and materials; their inside faces get planar UVs and the
inside material. With "Add rigid bodies" each piece gets an active rigid body (convex
hull shape, mass = density x its exact volume), so pressing play drops them. With "Bond
pieces" the pieces that touch are held together by breakable Fixed constraints, one per
bond (``shardkit.bonds``: where their inside faces meet), whose breaking impulse is the
bond strength (Pa) x the bond's area x one substep; with "Anchor bottom" the pieces that
reach the bottom of the source are passive, so a wall or a column stands until its bonds
break.

The add-on needs the ``shardkit`` Python package (crates/shardkit-py in the shardkit
repository). It uses, in this order: a ``shardkit`` already importable in Blender's
Python; the wheel named by the ``SHARDKIT_WHEEL`` environment variable; a wheel shipped
in this add-on's ``wheels/`` folder (``shardkit-*.whl``, abi3, CPython 3.9+), which it
unpacks once next to itself (or in the temporary folder when that is read-only).
"""

bl_info = {
    "name": "Shardkit Fracture",
    "author": "shardkit",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Object > Shardkit Fracture; View3D > Sidebar > Shardkit",
    "description": "Break meshes into closed, textured pieces (Voronoi, planar, glass), with rigid bodies",
    "category": "Object",
}

import glob
import os
import shutil
import sys
import tempfile
import time
import zipfile

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

HERE = os.path.dirname(os.path.abspath(__file__))
INSTALL_HINT = (
    "shardkit is not installed. Build its wheel (in the shardkit repository: "
    "`pip wheel --no-deps -w wheels ./crates/shardkit-py`, needs Rust), then either copy "
    "the .whl into this add-on's wheels/ folder ({wheels}), or set SHARDKIT_WHEEL=/path/to/"
    "the.whl before starting Blender, or install it into Blender's Python "
    "(`{python} -m pip install the.whl`)."
)


def _wheels():
    found = []
    env = os.environ.get("SHARDKIT_WHEEL")
    if env:
        found.append(env)
    found += sorted(glob.glob(os.path.join(HERE, "wheels", "shardkit-*.whl")), reverse=True)
    return found


def _unpack(wheel):
    stem = os.path.splitext(os.path.basename(wheel))[0]
    stamp = f"{os.path.getsize(wheel)}-{int(os.path.getmtime(wheel))}"
    for base in (os.path.join(HERE, "_vendor"), os.path.join(tempfile.gettempdir(), "shardkit_fracture")):
        target = os.path.join(base, f"{stem}-{stamp}")
        try:
            if not os.path.isdir(os.path.join(target, "shardkit")):
                os.makedirs(base, exist_ok=True)
                partial = target + f".partial-{os.getpid()}"
                with zipfile.ZipFile(wheel) as z:
                    z.extractall(partial)
                os.replace(partial, target)
                for old in glob.glob(os.path.join(base, "shardkit-*")):  # earlier builds
                    if old != target:
                        shutil.rmtree(old, ignore_errors=True)
            return target
        except OSError:
            continue
    raise ImportError(f"could not unpack {wheel}")


_MODULE = None


def load_shardkit():
    """The shardkit module, or ImportError with what to do."""
    global _MODULE
    if _MODULE is not None:
        return _MODULE
    try:
        import shardkit

        _MODULE = shardkit
        return shardkit
    except ImportError:
        pass
    errors = []
    for wheel in _wheels():
        if not os.path.isfile(wheel):
            errors.append(f"{wheel}: no such file")
            continue
        try:
            path = _unpack(wheel)
            sys.path.insert(0, path)
            import shardkit

            _MODULE = shardkit
            return shardkit
        except Exception as e:  # a wheel for another platform, a broken file
            if sys.path and sys.path[0] == path:
                sys.path.pop(0)
            errors.append(f"{wheel}: {e}")
    hint = INSTALL_HINT.format(wheels=os.path.join(HERE, "wheels"), python=sys.executable)
    if errors:
        hint += " Tried: " + "; ".join(errors)
    raise ImportError(hint)


# -------------------------------------------------------------- mesh <-> arrays ----


def mesh_arrays(obj, depsgraph):
    """One render vertex per face corner of the evaluated mesh, in world space:
    ``vertices, faces, normals, uvs, materials`` (shardkit welds the corners of one
    position into one point, keeping each corner's normal and UV)."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        if bpy.app.version < (4, 1, 0):
            mesh.calc_normals_split()
        mesh.calc_loop_triangles()
        nl = len(mesh.loops)
        nt = len(mesh.loop_triangles)
        co = np.empty(len(mesh.vertices) * 3, np.float64)
        mesh.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        m = np.array(obj.matrix_world, dtype=np.float64)
        co = co @ m[:3, :3].T + m[:3, 3]
        loop_vertex = np.empty(nl, np.int64)
        mesh.loops.foreach_get("vertex_index", loop_vertex)
        normals = np.empty(nl * 3, np.float32)
        mesh.loops.foreach_get("normal", normals)
        normal_matrix = np.linalg.inv(m[:3, :3]).T
        normals = normals.reshape(-1, 3).astype(np.float64) @ normal_matrix.T
        lengths = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = (normals / np.where(lengths > 0, lengths, 1.0)).astype(np.float32)
        uvs = None
        if mesh.uv_layers.active is not None:
            uvs = np.empty(nl * 2, np.float32)
            mesh.uv_layers.active.data.foreach_get("uv", uvs)
            uvs = uvs.reshape(-1, 2)
        tri_loops = np.empty(nt * 3, np.int64)
        mesh.loop_triangles.foreach_get("loops", tri_loops)
        materials = np.empty(nt, np.int64)
        mesh.loop_triangles.foreach_get("material_index", materials)
        if np.linalg.det(m[:3, :3]) < 0:  # a mirrored object: keep the faces outward
            tri_loops = tri_loops.reshape(-1, 3)[:, ::-1].reshape(-1)
        return co[loop_vertex], tri_loops.reshape(-1, 3), normals, uvs, materials
    finally:
        evaluated.to_mesh_clear()


def piece_mesh(name, fragment, origin, inside_slot):
    """A Blender mesh of one fragment, its vertices relative to ``origin``: one Blender
    vertex per point (so that it is manifold), UVs, custom normals and materials per
    corner."""
    points, inverse = np.unique(fragment.vertices, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    corners = fragment.faces.reshape(-1)
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(points))
    me.vertices.foreach_set("co", (points.astype(np.float64) - origin).astype(np.float32).reshape(-1))
    nt = len(fragment.faces)
    me.loops.add(3 * nt)
    me.loops.foreach_set("vertex_index", inverse[corners].astype(np.int32))
    me.polygons.add(nt)
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * nt, 3, dtype=np.int32))
    if bpy.app.version < (4, 0, 0):
        me.polygons.foreach_set("loop_total", np.full(nt, 3, np.int32))
    mats = fragment.materials.astype(np.int64)
    mats = np.where(mats == fragment_inside_material(), inside_slot, mats).astype(np.int32)
    me.polygons.foreach_set("material_index", mats)
    if fragment.uvs is not None:
        layer = me.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", fragment.uvs[corners].reshape(-1))
    me.update(calc_edges=True)
    if fragment.normals is not None:
        me.polygons.foreach_set("use_smooth", np.ones(nt, bool))
        if bpy.app.version < (4, 1, 0):
            me.use_auto_smooth = True
        me.normals_split_custom_set(fragment.normals[corners].astype(np.float64).tolist())
    return me


def fragment_inside_material():
    return load_shardkit().INSIDE_MATERIAL


# ----------------------------------------------------------------------- operator --

METHODS = [
    ("VORONOI", "Voronoi", "3D Voronoi cells of sites inside the mesh (or clustered at the impact)"),
    ("PLANAR", "Planar", "Repeated plane cuts through each piece's centre (or the impact)"),
    ("GLASS", "Glass", "A radial and concentric crack pattern across a thin pane, at the impact"),
]
AXES = [("X", "X", "Cut normals may have an x component"),
        ("Y", "Y", "Cut normals may have a y component"),
        ("Z", "Z", "Cut normals may have a z component")]


def _props():
    """The options, shared by the operator and the panel's settings."""
    return {
        "method": EnumProperty(name="Method", items=METHODS, default="VORONOI"),
        "pieces": IntProperty(name="Pieces", default=50, min=1, max=10000, soft_max=1000),
        "seed": IntProperty(name="Seed", default=0, min=0),
        "use_impact": BoolProperty(name="Impact at 3D Cursor", default=False,
                                   description="Cluster the sites (or cuts) at the 3D cursor"),
        "radius": FloatProperty(name="Radius", default=0.0, min=0.0, subtype="DISTANCE",
                                description="Impact radius; 0 for the default (half the mesh's size)"),
        "falloff": FloatProperty(name="Falloff", default=1.0, min=0.0,
                                 description="How strongly Voronoi sites cluster at the impact"),
        "axes": EnumProperty(name="Axes", items=AXES, options={"ENUM_FLAG"}, default={"X", "Y", "Z"},
                             description="Planar: the components the cut normals may have"),
        "inside_material": StringProperty(name="Inside Material", default="",
                                          description="Material of the inside faces; empty makes a new one"),
        "collection": StringProperty(name="Collection", default="",
                                     description="Collection for the pieces; empty: '<object> Pieces'"),
        "rigid_bodies": BoolProperty(name="Add Rigid Bodies", default=False),
        "bonds": BoolProperty(name="Bond Pieces", default=False,
                              description="Hold the pieces together where they touch with breakable Fixed "
                                          "constraints (adds rigid bodies)"),
        "bond_strength": FloatProperty(name="Bond Strength", default=1e5, min=0.0, soft_max=1e8,
                                       description="Stress (Pa) a bond holds: its breaking impulse is strength x "
                                                   "bond area x one rigid-body substep"),
        "anchor_bottom": BoolProperty(name="Anchor Bottom", default=False,
                                      description="Pieces that reach the lowest 1% of the source's height become "
                                                  "passive rigid bodies (bonded to the world)"),
        "density": FloatProperty(name="Density", default=1000.0, min=1e-6,
                                 description="Mass per unit volume (mass = density x exact volume)"),
        "hide_source": BoolProperty(name="Hide Source", default=True),
        "sites_object": StringProperty(name="Sites Object", default="",
                                       description="Voronoi: the vertices of this object (in world space) are "
                                                   "the sites, as Cell Fracture's 'Child Verts'"),
    }


class SHARDKIT_OT_fracture(bpy.types.Operator):
    """Break the active mesh into closed pieces with shardkit"""

    bl_idname = "object.shardkit_fracture"
    bl_label = "Shardkit Fracture"
    bl_options = {"REGISTER", "UNDO"}

    __annotations__ = _props()

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH"

    def execute(self, context):
        try:
            sk = load_shardkit()
        except ImportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        source = context.active_object
        start = time.perf_counter()
        vertices, faces, normals, uvs, materials = mesh_arrays(source, context.evaluated_depsgraph_get())
        if len(faces) == 0:
            self.report({"ERROR"}, f"{source.name} has no faces")
            return {"CANCELLED"}
        options = {"method": self.method.lower(), "pieces": self.pieces, "seed": self.seed, "density": self.density}
        if self.use_impact:
            options["impact"] = tuple(context.scene.cursor.location)
            if self.radius > 0:
                options["radius"] = self.radius
            if self.method == "VORONOI":
                options["falloff"] = self.falloff
        elif self.method == "GLASS" and self.radius > 0:
            options["radius"] = self.radius
        if self.method == "PLANAR" and self.axes != {"X", "Y", "Z"}:
            if not self.axes:
                self.report({"ERROR"}, "choose at least one axis")
                return {"CANCELLED"}
            options["axes"] = "".join(sorted(a.lower() for a in self.axes))
        if self.method == "VORONOI" and self.sites_object:
            sites_obj = bpy.data.objects.get(self.sites_object)
            if sites_obj is None or sites_obj.type != "MESH" or not sites_obj.data.vertices:
                self.report({"ERROR"}, f"no mesh object {self.sites_object!r} with vertices for the sites")
                return {"CANCELLED"}
            co = np.empty(len(sites_obj.data.vertices) * 3, np.float64)
            sites_obj.data.vertices.foreach_get("co", co)
            mw = np.array(sites_obj.matrix_world, dtype=np.float64)
            options["sites"] = co.reshape(-1, 3) @ mw[:3, :3].T + mw[:3, 3]
        try:
            fragments = sk.fracture(vertices, faces, normals=normals, uvs=uvs, materials=materials, **options)
        except ValueError as e:
            self.report({"ERROR"}, f"{type(e).__name__}: {e}")
            return {"CANCELLED"}
        broke = time.perf_counter()

        inside = bpy.data.materials.get(self.inside_material) if self.inside_material else None
        if inside is None:
            inside = bpy.data.materials.new(self.inside_material or "Shardkit Inside")
            inside.diffuse_color = (0.8, 0.25, 0.1, 1.0)
        slots = [s.material for s in source.material_slots] or [None]
        inside_slot = len(slots)

        name = self.collection or f"{source.name} Pieces"
        coll = bpy.data.collections.get(name)
        if coll is None:
            coll = bpy.data.collections.new(name)
        if coll.name not in context.scene.collection.children and coll != context.scene.collection:
            try:
                context.scene.collection.children.link(coll)
            except RuntimeError:
                pass  # already linked below another collection

        pieces = []
        for i, fragment in enumerate(fragments):
            origin = fragment.centroid
            me = piece_mesh(f"{source.name}.piece.{i:03d}", fragment, origin, inside_slot)
            for mat in slots:
                me.materials.append(mat)
            me.materials.append(inside)
            obj = bpy.data.objects.new(me.name, me)
            obj.location = tuple(origin)
            obj["shardkit_volume"] = fragment.volume
            obj["shardkit_id"] = str(fragment.id)
            coll.objects.link(obj)
            pieces.append((obj, fragment))

        bonded = 0
        if (self.rigid_bodies or self.bonds) and pieces:
            scene = context.scene
            if scene.rigidbody_world is None:
                with context.temp_override(scene=scene):
                    bpy.ops.rigidbody.world_add()
            for obj, fragment in pieces:
                with context.temp_override(object=obj, active_object=obj, selected_objects=[obj]):
                    bpy.ops.rigidbody.object_add(type="ACTIVE")
                obj.rigid_body.collision_shape = "CONVEX_HULL"
                obj.rigid_body.mass = self.density * fragment.volume
            if self.bonds:
                bonded = self.add_bonds(context, sk, pieces, vertices, name)
        if self.hide_source:
            source.hide_set(True)
            source.hide_render = True
        done = time.perf_counter()
        self.report(
            {"INFO"},
            f"{len(pieces)} pieces in {coll.name}" + (f", {bonded} bonds" if self.bonds else "")
            + f": fracture {1000 * (broke - start):.0f} ms, "
            f"objects {1000 * (done - broke):.0f} ms",
        )
        return {"FINISHED"}

    def add_bonds(self, context, sk, pieces, vertices, name):
        """Breakable Fixed constraints between the pieces that touch (``shardkit.bonds``),
        each at its bond's centroid, in the collection '<name> Bonds'; pieces bonded to
        the world (Anchor Bottom) become passive. Returns the number of constraints."""
        anchors = []
        if self.anchor_bottom:
            low, high = float(vertices[:, 2].min()), float(vertices[:, 2].max())
            anchors.append({"below": {"point": (0.0, 0.0, low + 0.01 * (high - low)), "normal": (0.0, 0.0, 1.0)}})
        bonds = sk.bonds([f for _, f in pieces], anchors=anchors)
        scene = context.scene
        world = scene.rigidbody_world
        # Bullet compares the breaking threshold with the impulse of one substep.
        steps_per_second = scene.render.fps / scene.render.fps_base * max(world.substeps_per_frame, 1)
        coll_name = f"{name} Bonds"
        coll = bpy.data.collections.get(coll_name) or bpy.data.collections.new(coll_name)
        if coll.name not in scene.collection.children:
            scene.collection.children.link(coll)
        layer = context.view_layer
        active = layer.objects.active
        count = 0
        size = 0.1 * float(np.max(vertices.max(axis=0) - vertices.min(axis=0))) / max(len(pieces), 1) ** (1 / 3)
        for (i, j), area, centroid in zip(bonds.pairs.tolist(), bonds.area, bonds.centroid):
            a = pieces[i][0]
            if j == sk.WORLD:
                a.rigid_body.type = "PASSIVE"
                continue
            empty = bpy.data.objects.new(f"{a.name}.bond.{count:04d}", None)
            empty.location = tuple(centroid)
            empty.empty_display_size = size
            coll.objects.link(empty)
            # constraint_add works on the view layer's active object (a context override
            # of `object` is not enough in Blender 3.4).
            layer.objects.active = empty
            bpy.ops.rigidbody.constraint_add(type="FIXED")
            c = empty.rigid_body_constraint
            c.object1 = a
            c.object2 = pieces[j][0]
            c.use_breaking = True
            c.breaking_threshold = self.bond_strength * float(area) / steps_per_second
            empty["shardkit_bond_area"] = float(area)
            count += 1
        layer.objects.active = active
        return count


class SHARDKIT_PG_settings(bpy.types.PropertyGroup):
    __annotations__ = _props()


class SHARDKIT_PT_panel(bpy.types.Panel):
    bl_label = "Shardkit Fracture"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Shardkit"

    def draw(self, context):
        s = context.scene.shardkit
        layout = self.layout
        layout.prop(s, "method")
        layout.prop(s, "pieces")
        layout.prop(s, "seed")
        box = layout.box()
        box.prop(s, "use_impact")
        row = box.row()
        row.enabled = s.use_impact or s.method == "GLASS"
        row.prop(s, "radius")
        row = box.row()
        row.enabled = s.use_impact and s.method == "VORONOI"
        row.prop(s, "falloff")
        row = layout.row()
        row.enabled = s.method == "PLANAR"
        row.prop(s, "axes")
        layout.prop_search(s, "inside_material", bpy.data, "materials")
        layout.prop(s, "collection")
        layout.prop(s, "rigid_bodies")
        row = layout.row()
        row.enabled = s.rigid_bodies or s.bonds  # Bond Pieces adds rigid bodies too
        row.prop(s, "density")
        layout.prop(s, "bonds")
        row = layout.row()
        row.enabled = s.bonds
        row.prop(s, "bond_strength")
        row.prop(s, "anchor_bottom")
        row = layout.row()
        row.enabled = s.method == "VORONOI"
        row.prop_search(s, "sites_object", bpy.data, "objects")
        layout.prop(s, "hide_source")
        op = layout.operator(SHARDKIT_OT_fracture.bl_idname)
        for key in _props():
            setattr(op, key, getattr(s, key))


def menu_func(self, context):
    self.layout.operator(SHARDKIT_OT_fracture.bl_idname)


CLASSES = (SHARDKIT_OT_fracture, SHARDKIT_PG_settings, SHARDKIT_PT_panel)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.shardkit = PointerProperty(type=SHARDKIT_PG_settings)
    bpy.types.VIEW3D_MT_object.append(menu_func)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(menu_func)
    del bpy.types.Scene.shardkit
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
