#!/usr/bin/env python3
"""Writes the bad-input corpus, corpus/, and its expected outcomes, corpus/expected.json.

Run from anywhere: `python3 scripts/make-corpus.py` (Python 3.8+, standard library only).
The output is committed; run it again after changing this script, and the runners
(crates/shardkit-cli/tests/corpus.rs for the library and the CLI,
web/shardkit/test/corpus.test.mjs for the wasm package) check every file against it.
`--check` only compares what it would write with what is there (exit 1 on a difference).

Each entry of expected.json says, for one file, what each path must give. A message is
a substring of the error's text (`{"error": "..."}`), or "ok":
  read      shardkit_io::read_scene(file)
  solid     shardkit::Solid::new of every object read (when "read" is ok)
  planar    planar fracture (4 pieces, seed 0) of every solid; "ok" means fragments that
            pass check_closed and check_degenerate, have finite mass properties and add
            up to the input's volume
  voronoi   the same for a Voronoi fracture (4 uniform sites, seed 0)
  repair    shardkit_io::repair_mesh, then Solid::new and a planar fracture ("ok"), or
            the first error on that way (when "read" is ok)
  wasm      for a file that holds one mesh (OBJ only): the npm package's fracture() of
            its arrays in Node, planar and Voronoi (4 pieces, seed 0): "ok" (checked
            fragments) or {"error": NAME, "message": ...}, or {"planar": ..., "voronoi":
            ...} where the two differ
The CLI's outcomes follow from these (see the runner): `shardkit validate` exits 0 when
the file reads, else 1 with the read message; `shardkit fracture` (planar) exits 0 when
every object is a solid that fractures, else 1 with the first message; `shardkit fracture
--repair` exits 0 when "repair" is ok. Never a panic (101), a signal or a time-out.

The 10-million-triangle mesh is not here: crates/shardkit-cli/tests/huge_mesh.rs makes it
at test time (a binary PLY in a temporary folder) and reports its time and peak memory.
"""

import base64
import json
import math
import os
import struct
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "corpus")


# ---------------------------------------------------------------- meshes ----------------

def signed_volume(pos, tris):
    v = 0.0
    for a, b, c in tris:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = pos[a], pos[b], pos[c]
        v += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return v / 6.0


def outward(pos, tris):
    """The triangles, all reversed if the closed mesh they make has negative volume."""
    if signed_volume(pos, tris) < 0:
        return [(a, c, b) for a, b, c in tris]
    return list(tris)


def cube(size=1.0, at=(0.0, 0.0, 0.0)):
    h = size / 2.0
    pos = [(at[0] + x * h, at[1] + y * h, at[2] + z * h)
           for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
    # Vertex i has x = bit 0, y = bit 1, z = bit 2. Each face as a quad, any winding;
    # then each face is turned to face away from the centre.
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    tris = []
    for q in quads:
        for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
            a, b, c = (pos[i] for i in t)
            n = cross(sub(b, a), sub(c, a))
            centre = [sum(p[k] for p in (a, b, c)) / 3 - at[k] for k in range(3)]
            tris.append(t if dot(n, centre) > 0 else (t[0], t[2], t[1]))
    assert signed_volume(pos, tris) > 0
    return pos, tris


def tetrahedron():
    pos = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    tris = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    assert signed_volume(pos, tris) > 0
    return pos, tris


def sub(a, b):
    return [a[k] - b[k] for k in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[k] * b[k] for k in range(3))


def join(*meshes):
    pos, tris = [], []
    for p, t in meshes:
        base = len(pos)
        pos += list(p)
        tris += [tuple(i + base for i in tri) for tri in t]
    return pos, tris


def scaled(mesh, s):
    p, t = mesh
    return [tuple(c * s for c in q) for q in p], t


# ---------------------------------------------------------------- formats ---------------

def fmt(x):
    if isinstance(x, str):
        return x
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def obj(mesh, comment):
    pos, tris = mesh
    lines = [f"# {comment}"]
    lines += ["v " + " ".join(fmt(c) for c in p) for p in pos]
    lines += ["f " + " ".join(str(i + 1) for i in t) for t in tris]
    return ("\n".join(lines) + "\n").encode()


def ply_ascii(mesh, comment):
    pos, tris = mesh
    head = ["ply", "format ascii 1.0", f"comment {comment}",
            f"element vertex {len(pos)}", "property float x", "property float y",
            "property float z", f"element face {len(tris)}",
            "property list uchar int vertex_indices", "end_header"]
    body = [" ".join(fmt(c) for c in p) for p in pos]
    body += [f"{len(t)} " + " ".join(str(i) for i in t) for t in tris]
    return ("\n".join(head + body) + "\n").encode()


def ply_binary(mesh, comment, vertex_count=None, face_count=None):
    pos, tris = mesh
    head = ["ply", "format binary_little_endian 1.0", f"comment {comment}",
            f"element vertex {len(pos) if vertex_count is None else vertex_count}",
            "property float x", "property float y", "property float z",
            f"element face {len(tris) if face_count is None else face_count}",
            "property list uchar int vertex_indices", "end_header"]
    out = ("\n".join(head) + "\n").encode()
    for p in pos:
        out += struct.pack("<3f", *p)
    for t in tris:
        out += struct.pack("<B", len(t)) + struct.pack(f"<{len(t)}i", *t)
    return out


def gltf_parts(mesh, with_bounds=True):
    """The JSON document and the binary buffer of one mesh (positions, u32 indices)."""
    pos, tris = mesh
    bin_pos = b"".join(struct.pack("<3f", *p) for p in pos)
    bin_idx = b"".join(struct.pack("<3I", *t) for t in tris)
    buf = bin_pos + bin_idx
    accessor = {"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3"}
    if with_bounds:
        # The bounds of the finite values only: a file that lies about a NaN.
        f32 = [struct.unpack("<3f", struct.pack("<3f", *p)) for p in pos]
        finite = [p for p in f32 if all(math.isfinite(c) for c in p)]
        accessor["min"] = [min(p[k] for p in finite) for k in range(3)]
        accessor["max"] = [max(p[k] for p in finite) for k in range(3)]
    doc = {
        "asset": {"version": "2.0", "generator": "shardkit scripts/make-corpus.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "corpus"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(buf)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(bin_pos)},
            {"buffer": 0, "byteOffset": len(bin_pos), "byteLength": len(bin_idx)},
        ],
        "accessors": [
            accessor,
            {"bufferView": 1, "componentType": 5125, "count": 3 * len(tris), "type": "SCALAR"},
        ],
    }
    return doc, buf


def glb(doc, buf):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    buf = buf + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(buf), 0x004E4942) + buf
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def gltf_embedded(doc, buf):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    return (json.dumps(doc, indent=1) + "\n").encode()


# ---------------------------------------------------------------- the corpus ------------

ENTRIES = []


def entry(name, data, what, read="ok", solid="ok", planar="ok", voronoi="ok", repair="ok", wasm=None):
    """One corpus file and its expected outcomes (see the module's documentation)."""
    e = {"file": name, "what": what, "read": read}
    if read == "ok":
        e["solid"] = solid
        if solid == "ok":
            e["planar"] = planar
            e["voronoi"] = voronoi
        e["repair"] = repair
    if wasm is not None:
        e["wasm"] = wasm
    ENTRIES.append((name, data, e))


def err(message):
    return {"error": message}


def wasm_err(name, message):
    return {"error": name, "message": message}


def make():
    cube_mesh = cube()
    tet = tetrahedron()
    MESH_NONFINITE = "has a NaN or infinite coordinate"
    OPEN = "the mesh is open"

    # Good files in each format: the runners must accept what they should.
    entry("good_cube.obj", obj(cube_mesh, "a unit cube"), "a closed unit cube", wasm="ok")
    entry("good_cube_ascii.ply", ply_ascii(cube_mesh, "a unit cube"), "a closed unit cube, ASCII PLY")
    entry("good_cube_binary.ply", ply_binary(cube_mesh, "a unit cube"), "a closed unit cube, binary PLY")
    doc, buf = gltf_parts(cube_mesh)
    entry("good_cube.glb", glb(doc, buf), "a closed unit cube, GLB")
    entry("good_cube.gltf", gltf_embedded(doc, buf), "a closed unit cube, glTF with a data URI")

    # Non-finite coordinates.
    p, t = cube_mesh
    nan = ([list(q) for q in p], t)
    nan[0][3][1] = float("nan")
    entry("nan.obj", obj(nan, "vertex 4 has y = nan"), "a NaN coordinate",
          read=err(MESH_NONFINITE), wasm=wasm_err("MeshError", "vertex 3 has a NaN or infinite coordinate"))
    inf = ([list(q) for q in p], t)
    inf[0][5][2] = float("inf")
    entry("inf.obj", obj(inf, "vertex 6 has z = inf"), "an infinite coordinate",
          read=err(MESH_NONFINITE), wasm=wasm_err("MeshError", "vertex 5 has a NaN or infinite coordinate"))
    entry("nan_binary.ply", ply_binary(nan, "vertex 3 has y = nan"), "a NaN coordinate, binary PLY",
          read=err(MESH_NONFINITE))
    entry("inf_ascii.ply", ply_ascii(inf, "vertex 5 has z = inf"), "an infinite coordinate, ASCII PLY",
          read=err("not a valid PLY file"))
    doc, buf = gltf_parts(nan)
    entry("nan.glb", glb(doc, buf), "a NaN coordinate, GLB (accessor bounds of the finite values)",
          read=err(MESH_NONFINITE))

    # Empty files and files without a triangle.
    for ext in ("obj", "ply", "glb", "gltf"):
        entry(f"empty.{ext}", b"", f"an empty .{ext} file", read=err(
            {"obj": "no faces", "ply": "not a valid PLY file", "glb": "", "gltf": ""}[ext]),
            wasm=wasm_err("MeshError", "the mesh has no triangles") if ext == "obj" else None)
    entry("no_faces.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "vertices and no face",
          read=err("no faces"), wasm=wasm_err("MeshError", "the mesh has no triangles"))

    # One triangle: open; the repair closes it into a flat two-sided sheet, closed and
    # non-degenerate but enclosing nothing, which Solid::new refuses.
    entry("single_triangle.obj", obj(([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)]), "one triangle"),
          "a single triangle", solid=err(OPEN), repair=err("is flat: it encloses no volume"),
          wasm=wasm_err("InvariantError", OPEN))

    # Zero-area triangles. (a) A collapsed triangle (three times the same point) added to
    # a cube. (b) A T-junction closed by a sliver: face ABC of the tetrahedron split at
    # the midpoint M of AB, and the zero-area triangle (M, A, B) closing the seam.
    p, t = cube_mesh
    collapsed = (list(p) + [(0.1, 0.2, 0.3)], list(t) + [(8, 8, 8)])
    entry("zero_area_collapsed.obj", obj(collapsed, "a cube and a triangle 9 9 9"),
          "a zero-area triangle (one point three times) beside a closed cube: dropped as collapsed when the solid is made",
          wasm="ok")
    p, t = tet
    m = tuple((p[0][k] + p[2][k]) / 2 for k in range(3))  # midpoint of edge 0-2
    sliver_p = list(p) + [m]
    # Face (0, 2, 1) becomes (0, 4, 1) and (4, 2, 1); (4, 0, 2) closes the seam.
    sliver_t = [(0, 4, 1), (4, 2, 1), (4, 0, 2), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    entry("zero_area_sliver.obj", obj((sliver_p, sliver_t), "a collinear triangle closing a T-junction"),
          "a zero-area (collinear) triangle in a closed mesh: removed by splitting its neighbour when the solid is made",
          wasm="ok")

    # Duplicate triangles.
    p, t = cube_mesh
    entry("duplicate_triangle.obj", obj((p, list(t) + [t[3]]), "a cube with triangle 4 twice"),
          "a duplicated triangle: one copy dropped when the solid is made", wasm="ok")

    # Non-manifold edges and vertices.
    p, t = tet
    # A second tetrahedron on the other side of edge 0-1, sharing its two points: local
    # vertices (0, 1, 2, 3) are the mesh's (0, 1, 4, 5).
    second = [p[0], p[1], (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)]
    local = outward(second, [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])
    p2 = list(p) + second[2:]
    t2 = list(t) + [tuple((0, 1, 4, 5)[i] for i in tri) for tri in local]
    entry("non_manifold_edge.obj", obj((p2, t2), "two tetrahedra sharing edge 1-2"),
          "an edge shared by four triangles", solid=err("non-manifold"), repair=err("non-manifold"),
          wasm=wasm_err("InvariantError", "non-manifold"))
    a, b = cube(1.0, (0, 0, 0)), cube(1.0, (1.0, 1.0, 1.0))
    pa, ta = a
    pb, tb = b
    # The cubes touch at one corner: (0.5, 0.5, 0.5) is a vertex of both; weld it.
    shared = pb.index((0.5, 0.5, 0.5))
    corner = pa.index((0.5, 0.5, 0.5))
    remap = {}
    pos = list(pa)
    for i, q in enumerate(pb):
        if i == shared:
            remap[i] = corner
        else:
            remap[i] = len(pos)
            pos.append(q)
    tris = list(ta) + [tuple(remap[i] for i in tri) for tri in tb]
    entry("non_manifold_vertex.obj", obj((pos, tris), "two cubes touching at one corner"),
          "a vertex where two solids touch (edge-manifold, closed)", wasm="ok")

    # Flipped faces.
    p, t = cube_mesh
    flipped = list(t)
    flipped[0] = (t[0][0], t[0][2], t[0][1])
    flipped[1] = (t[1][0], t[1][2], t[1][1])
    entry("flipped_faces.obj", obj((p, flipped), "a cube with one face's triangles reversed"),
          "a face turned inward", solid=err("orientation is inconsistent"),
          wasm=wasm_err("InvariantError", "orientation is inconsistent"))
    entry("inside_out.obj", obj((p, [(a_, c_, b_) for a_, b_, c_ in t]), "every triangle reversed"),
          "a cube turned inside out (closed, negative volume)",
          solid=err("inside out"), wasm=wasm_err("InvariantError", "inside out"))

    # Self-intersection: two closed cubes in one object, passing through each other.
    entry("self_intersecting.obj", obj(join(cube(1.0), cube(1.0, (0.5, 0.3, 0.2))), "two overlapping cubes"),
          "two closed cubes that pass through each other (planar: other planes are drawn)",
          voronoi=err("passes through itself"),
          wasm={"planar": "ok", "voronoi": wasm_err("FractureError", "passes through itself")})

    # Open mesh: a cube with one face missing.
    p, t = cube_mesh
    entry("open_box.obj", obj((p, t[2:]), "a cube without its first face"), "an open box",
          solid=err(OPEN), wasm=wasm_err("InvariantError", OPEN))

    # Extreme scales.
    entry("huge_1e30.obj", obj(scaled(cube_mesh, 1e30), "a cube 1e30 across"),
          "coordinates of 1e30", wasm="ok")
    entry("tiny_1e-30.obj", obj(scaled(cube_mesh, 1e-30), "a cube 1e-30 across"),
          "coordinates of 1e-30", wasm="ok")
    entry("huge_3e38.obj", obj(scaled(cube_mesh, 6e38), "a cube to within 10% of f32's largest"),
          "coordinates of 3e38 (volumes and cut points overflow f32)", wasm="ok")

    # Indices out of range.
    p, t = tet
    bad = list(t)
    bad[2] = (0, 3, 9)
    entry("index_out_of_range.obj", obj((p, bad), "face 3 refers to vertex 10 of 4"),
          "a face index past the last vertex", read=err("face refers to vertex 10, but there are only 4"),
          wasm=wasm_err("MeshError", "triangle 2 refers to vertex 9, but there are only 4 vertices"))
    entry("index_zero.obj", obj(tet, "then a face with index 0").replace(b"f 1 3 2", b"f 0 3 2"),
          "a face index of 0 (OBJ counts from 1)", read=err("face index 0"),
          wasm=wasm_err("MeshError", "is -1, not an integer from 0 to 4294967295"))
    entry("index_out_of_range.ply", ply_ascii((p, bad), "face 2 refers to vertex 9 of 4"),
          "a PLY face index past the last vertex", read=err("9"))
    entry("index_negative.ply", ply_binary((p, [(0, 2, 1), (0, 1, -5), (0, 3, 2), (1, 2, 3)]), "index -5"),
          "a negative PLY face index", read=err("-5"))
    doc, buf = gltf_parts((p, bad))
    entry("index_out_of_range.glb", glb(doc, buf), "a GLB index past the last vertex", read=err("9"))

    # Truncated and malformed OBJ.
    whole = obj(cube_mesh, "a cube, cut off in the middle of a line")
    cut = whole.index(b"\nf ")
    for _ in range(6):
        cut = whole.index(b"\nf ", cut + 1)
    entry("truncated.obj", whole[: cut + 5], "an OBJ cut off in its seventh face",
          solid=err(OPEN), wasm=wasm_err("InvariantError", OPEN))
    entry("malformed_vertex.obj", b"v 0 0 zero\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
          "a vertex coordinate that is not a number", read=err("position parse error"))
    entry("malformed_face.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 two 3\n",
          "a face index that is not a number", read=err("face parse error"))
    entry("binary_garbage.obj", bytes(range(256)) * 4, "bytes that are not text", read=err("not UTF-8"))

    # Truncated and malformed PLY.
    full = ply_binary(cube_mesh, "a cube")
    entry("truncated_binary.ply", full[: len(full) - 40], "a binary PLY 40 bytes short",
          read=err("not a valid PLY file"))
    entry("lying_count.ply", ply_binary(cube_mesh, "says 4 billion vertices", vertex_count=4000000000),
          "a header that claims 4e9 vertices (must fail before allocating)", read=err(""))
    entry("malformed_header.ply", b"ply\nformat ascii 1.0\nelement vertex three\nend_header\n",
          "a header with a count that is not a number", read=err("not a valid PLY file"))
    entry("ascii_short_row.ply", ply_ascii(cube_mesh, "vertex 2 has two values").replace(b"\n0.5 -0.5 -0.5\n", b"\n0.5 -0.5\n", 1),
          "an ASCII PLY vertex row with too few values", read=err("not a valid PLY file"))
    entry("no_header_end.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
          "a PLY header that never ends", read=err("not a valid PLY file"))

    # Truncated and malformed GLB and glTF.
    doc, buf = gltf_parts(cube_mesh)
    g = glb(doc, buf)
    entry("truncated.glb", g[: len(g) // 2], "a GLB cut in half", read=err(""))
    entry("bad_magic.glb", b"glTX" + g[4:], "a GLB with the wrong magic", read=err(""))
    entry("bad_length.glb", g[:8] + struct.pack("<I", len(g) + 1000) + g[12:],
          "a GLB whose header length passes the end", read=err(""))
    broken = json.loads(json.dumps(doc))
    broken["bufferViews"][1]["byteLength"] = 1 << 30
    entry("view_out_of_buffer.glb", glb(broken, buf), "a bufferView reaching past its buffer", read=err(""))
    broken = json.loads(json.dumps(doc))
    broken["accessors"][0]["count"] = 1000000
    entry("accessor_too_long.glb", glb(broken, buf), "an accessor longer than its bufferView", read=err(""))
    broken = json.loads(json.dumps(doc))
    broken["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7
    entry("missing_accessor.glb", glb(broken, buf), "an attribute naming accessor 7 of 2", read=err(""))
    entry("malformed_json.gltf", b'{"asset": {"version": "2.0"}, "meshes": [', "glTF JSON cut off",
          read=err(""))
    entry("not_gltf.gltf", b'{"hello": "world"}\n', "JSON that is not glTF", read=err(""))


def main():
    check = "--check" in sys.argv[1:]
    make()
    want = {name: data for name, data, _ in ENTRIES}
    expected = {
        "about": "Expected outcome of each corpus file; written by scripts/make-corpus.py "
                 "(its docstring says what each field means).",
        "files": [e for _, _, e in ENTRIES],
    }
    want["expected.json"] = (json.dumps(expected, indent=1, ensure_ascii=False) + "\n").encode()
    names = [n for n, _, _ in ENTRIES]
    assert len(names) == len(set(names)), "duplicate corpus names"
    differ = []
    os.makedirs(ROOT, exist_ok=True)
    for name, data in want.items():
        path = os.path.join(ROOT, name)
        old = open(path, "rb").read() if os.path.exists(path) else None
        if old != data:
            differ.append(name)
            if not check:
                with open(path, "wb") as f:
                    f.write(data)
    # corpus/real holds the real-mesh corpus (scripts/make-real-corpus.mjs, issue 18).
    extra = sorted(set(os.listdir(ROOT)) - set(want) - {"README.md", "real"})
    for name in extra:
        differ.append(name + " (not made by this script)")
        if not check:
            os.remove(os.path.join(ROOT, name))
    if check and differ:
        print("corpus/ differs from scripts/make-corpus.py: " + ", ".join(differ), file=sys.stderr)
        sys.exit(1)
    print(f"corpus/: {len(ENTRIES)} files" + ("" if check else f", {len(differ)} written or removed"))


if __name__ == "__main__":
    main()
