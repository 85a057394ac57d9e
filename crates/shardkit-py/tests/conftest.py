"""Shared helpers of the shardkit Python tests: the repository's corpus and a plain
OBJ reader (``v`` and ``f`` lines, 1-based, polygons fanned), so the tests need no
loader of their own."""

import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[3]
CORPUS = ROOT / "corpus"


def number(token):
    t = token.lower()
    if t in ("nan", "-nan", "+nan"):
        return float("nan")
    if t in ("inf", "+inf", "infinity"):
        return float("inf")
    if t in ("-inf", "-infinity"):
        return float("-inf")
    return float(token)


def read_obj(path):
    """``(vertices float64 n x 3, faces int64 m x 3)``; a 0 index becomes -1, so that it
    reaches the package's own check (as the npm package's corpus runner does)."""
    positions = []
    faces = []
    text = pathlib.Path(path).read_text(encoding="utf-8")
    for line in text.split("\n"):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            positions.append([number(x) for x in parts[1:4]])
        elif parts[0] == "f" and len(parts) >= 4:
            ids = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            for k in range(1, len(ids) - 1):
                faces.append([ids[0], ids[k], ids[k + 1]])
    v = np.array(positions, dtype=np.float64).reshape(-1, 3)
    f = np.array(faces, dtype=np.int64).reshape(-1, 3)
    return v, f
