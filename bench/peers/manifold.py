#!/usr/bin/env python3
"""Peer benchmark: planar fracture of the thesis's bunny meshes with manifold3d.

Fracture to N pieces the way the thesis (section 3.4) and three-pinata's
"simple" method do it: a FIFO queue of pieces; pop the front piece, cut it with
Manifold.split_by_plane along a seeded random plane through the centre of that
piece's bounding box, and push both halves; stop when N pieces exist.

    python3 manifold.py --meshes DIR --sizes reduced,small,medium,large \
        --pieces 1,10,50,100,200,400 --repeat 3 [--timeout-ms 60000] [--seed 1]
        [--decompose]

Prints one JSON object per case (JSON Lines) on stdout; progress goes to stderr.
Each case runs in a fresh child process (this script with --child) with a
timeout, so that peak RSS and a hang are per case. A case that raises, crashes
or times out gives a line with an "error" field, and the run goes on.
"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
# bench/peers -> repository root -> ../shared/meshes
DEFAULT_MESHES = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "meshes"))
PEER = "manifold3d"
METHOD = "simple"
# A plane that leaves one side empty (it can, for a piece made of islands) is
# redrawn up to this many times before the piece is set aside, uncut.
MAX_PLANE_TRIES = 16


def parse_obj(path):
    """Reads `v` and `f` lines (corners `i`, `i/t`, `i//n`, `i/t/n`, negative
    indices allowed); polygons are fan-triangulated."""
    pos = []
    tris = []
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        for ln, line in enumerate(fh, 1):
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                if len(p) < 4:
                    raise ValueError(f"OBJ line {ln}: vertex needs 3 coordinates")
                pos.append((float(p[1]), float(p[2]), float(p[3])))
            elif p[0] == "f":
                nv = len(pos)
                corner = []
                for tok in p[1:]:
                    i = int(tok.split("/", 1)[0])
                    if i == 0:
                        raise ValueError(f"OBJ line {ln}: face index 0")
                    i = i - 1 if i > 0 else nv + i
                    if not 0 <= i < nv:
                        raise ValueError(f"OBJ line {ln}: face index {tok} out of range")
                    corner.append(i)
                if len(corner) < 3:
                    raise ValueError(f"OBJ line {ln}: face with fewer than 3 corners")
                for k in range(1, len(corner) - 1):
                    tris.append((corner[0], corner[k], corner[k + 1]))
    if not pos or not tris:
        raise ValueError("OBJ has no vertices or no faces")
    return pos, tris


def random_unit(rng):
    """A direction uniform on the sphere."""
    while True:
        x, y, z = rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1)
        n = math.sqrt(x * x + y * y + z * z)
        if n > 1e-12:
            return (x / n, y / n, z / n)


def fracture(m3d, solid, pieces, seed, decompose):
    rng = random.Random(seed)
    queue = [solid]
    head = 0  # FIFO: queue[head:] are the pieces; popping moves head on
    stuck = 0  # pieces set aside in a row without a cut
    while len(queue) - head < pieces:
        piece = queue[head]
        head += 1
        xmin, ymin, zmin, xmax, ymax, zmax = piece.bounding_box()
        cx, cy, cz = (xmin + xmax) / 2, (ymin + ymax) / 2, (zmin + zmax) / 2
        halves = None
        for _ in range(MAX_PLANE_TRIES):
            n = random_unit(rng)
            a, b = piece.split_by_plane(n, n[0] * cx + n[1] * cy + n[2] * cz)
            if not a.is_empty() and not b.is_empty():
                halves = (a, b)
                break
        if halves is None:
            queue.append(piece)  # cannot cut it: put it back, uncut
            stuck += 1
            if stuck > len(queue) - head:
                break  # no piece left that a plane through its centre can cut
            continue
        stuck = 0
        for h in halves:
            if decompose:
                queue.extend(h.decompose())
            else:
                queue.append(h)
    out = queue[head:]
    # Manifold evaluates lazily; make sure every piece's mesh is built inside
    # the timed region.
    for p in out:
        p.num_tri()
    return out


def run_child(args):
    import numpy as np
    import manifold3d as m3d

    pos, tris = parse_obj(args.mesh)
    mesh = m3d.Mesh(
        vert_properties=np.asarray(pos, dtype=np.float32),
        tri_verts=np.asarray(tris, dtype=np.uint32),
    )
    solid = m3d.Manifold(mesh)
    status = solid.status()
    if status != m3d.Error.NoError:
        raise RuntimeError(f"manifold3d rejected the mesh: {status}")
    solid.num_tri()  # build it before timing

    times = []
    frags = None
    for _ in range(args.warmup):
        fracture(m3d, solid, args.pieces[0], args.seed, args.decompose)
    for _ in range(args.repeat):
        frags = None
        t0 = time.perf_counter()
        frags = fracture(m3d, solid, args.pieces[0], args.seed, args.decompose)
        times.append((time.perf_counter() - t0) * 1000.0)

    vertices = sum(p.num_vert() for p in frags)
    triangles = sum(p.num_tri() for p in frags)
    islands = sum(len(p.decompose()) for p in frags)  # counted after timing

    import resource

    times.sort()
    k = len(times) // 2
    med = times[k] if len(times) % 2 else (times[k - 1] + times[k]) / 2
    return {
        "peer": PEER,
        "method": METHOD,
        "mesh": os.path.splitext(os.path.basename(args.mesh))[0],
        "pieces": args.pieces[0],
        "median_ms": round(med, 3),
        "min_ms": round(times[0], 3),
        "fragments": len(frags),
        "vertices": vertices,
        "triangles": triangles,
        # ru_maxrss is in kilobytes on Linux.
        "max_rss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "repeat": args.repeat,
        "seed": args.seed,
        "decompose": args.decompose,
        "islands": islands,
        "input_vertices": len(pos),
        "input_triangles": len(tris),
        "manifold3d": getattr(m3d, "__version__", None) or _dist_version(),
    }


def _dist_version():
    try:
        from importlib.metadata import version

        return version("manifold3d")
    except Exception:
        return None


def run_case(mesh, pieces, args):
    head = {"peer": PEER, "method": METHOD, "mesh": os.path.splitext(os.path.basename(mesh))[0], "pieces": pieces}
    cmd = [
        sys.executable, os.path.abspath(__file__), "--child",
        "--mesh", mesh, "--pieces", str(pieces), "--repeat", str(args.repeat),
        "--seed", str(args.seed), "--warmup", str(args.warmup),
    ]
    if args.decompose:
        cmd.append("--decompose")
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout_ms / 1000.0, cwd=HERE)
    except subprocess.TimeoutExpired:
        return {**head, "error": f"timeout after {args.timeout_ms} ms"}
    for line in reversed(proc.stdout.splitlines()):
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            continue
        if isinstance(rec, dict) and rec.get("peer") == PEER:
            return rec
    how = f"killed by signal {-proc.returncode}" if proc.returncode < 0 else f"exit code {proc.returncode}"
    tail = " | ".join(proc.stderr.strip().splitlines()[-3:])[:500]
    return {**head, "error": f"child {how}" + (f": {tail}" if tail else "")}


def int_list(s):
    out = []
    for x in s.split(","):
        x = x.strip()
        if not x:
            continue
        n = int(x)
        if n < 1:
            raise argparse.ArgumentTypeError(f"bad count {x}")
        out.append(n)
    if not out:
        raise argparse.ArgumentTypeError("empty list")
    return out


def main():
    ap = argparse.ArgumentParser(description="manifold3d split_by_plane peer benchmark (JSON Lines on stdout)")
    ap.add_argument("--meshes", default=DEFAULT_MESHES, help=f"folder holding bunny-<size>.obj (default {DEFAULT_MESHES})")
    ap.add_argument("--sizes", default="reduced,small,medium,large")
    ap.add_argument("--pieces", type=int_list, default=int_list("1,10,50,100,200,400"))
    ap.add_argument("--methods", default="simple", help="only 'simple' (planar) exists for this peer")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timeout-ms", type=int, default=60000, help="limit for one case's child process")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=0)
    ap.add_argument("--decompose", action="store_true",
                    help="split each half into its connected components (islands) as it is cut, as three-pinata does")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--mesh", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.repeat < 1 or args.timeout_ms < 1 or args.warmup < 0:
        ap.error("--repeat and --timeout-ms must be >= 1, --warmup >= 0")

    if args.child:
        try:
            rec = run_child(args)
        except Exception as e:  # report, don't crash the parent
            rec = {
                "peer": PEER, "method": METHOD,
                "mesh": os.path.splitext(os.path.basename(str(args.mesh)))[0],
                "pieces": args.pieces[0], "error": f"{type(e).__name__}: {e}"[:500],
            }
            print(json.dumps(rec), flush=True)
            sys.exit(1)
        print(json.dumps(rec), flush=True)
        return

    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    if "simple" not in methods:
        print(f"manifold3d: only the 'simple' (planar) method exists for this peer; nothing to do for {methods}.",
              file=sys.stderr)
        return
    meshes = os.path.abspath(args.meshes)
    if not os.path.isdir(meshes):
        print(f"manifold3d: mesh folder {meshes} not found; skipping the manifold3d peer benchmark.", file=sys.stderr)
        return
    try:
        import manifold3d  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        print(f"manifold3d: {e}; run ./setup.sh (pip install -r requirements.txt) first.", file=sys.stderr)
        sys.exit(1)

    cases = []
    for size in [s.strip() for s in args.sizes.split(",") if s.strip()]:
        mesh = os.path.join(meshes, f"bunny-{size}.obj")
        if not os.path.isfile(mesh):
            print(f"manifold3d: {mesh} not found; skipping size {size}.", file=sys.stderr)
            continue
        cases.extend((mesh, n) for n in args.pieces)

    for i, (mesh, n) in enumerate(cases, 1):
        print(f"manifold3d: [{i}/{len(cases)}] {os.path.basename(mesh)} {n} pieces x{args.repeat}",
              file=sys.stderr, flush=True)
        print(json.dumps(run_case(mesh, n, args)), flush=True)


if __name__ == "__main__":
    main()
