#!/usr/bin/env node
// convert-bunny.mjs — writes crates/shardkit/assets/bunny.bin from the npm package `bunny` 1.0.1.
//
// Stanford Bunny, Stanford 3D Scanning Repository, Stanford Computer Graphics Laboratory
// (via the npm package `bunny`, https://github.com/mikolalysenko/bunny, "Public Domain").
//
// Usage (Node 20, ESM):
//   node scripts/convert-bunny.mjs [--package DIR] [--out FILE]
//
//   --package DIR  read the package from DIR (the folder holding bunny's package.json and
//                  index.js) instead of running `npm install bunny@1.0.1` into a temp dir.
//   --out FILE     where to write (default: crates/shardkit/assets/bunny.bin next to this
//                  script's parent folder).
//
// Output format, all little-endian:
//   u32 vertex_count, u32 triangle_count,
//   f32 positions[3 * vertex_count]   (x, y, z per vertex, exactly the package's values
//                                      rounded to the nearest f32 — no scaling, no centring),
//   u32 indices[3 * triangle_count]   (the package's `cells`, in the package's order).
//
// What the package holds (checked by this script on every run; it refuses to write
// anything if a check fails):
//   - 1839 vertices, 3674 triangles, every cell a triangle, every index in range;
//   - every vertex used, no two vertices at the same position (before and after f32
//     rounding), no triangle with a repeated index or zero area (after f32 rounding);
//   - closed and consistently oriented: every directed edge (a, b) occurs exactly once and
//     its reverse (b, a) exactly once; every vertex's triangle fan is one cycle (manifold);
//   - one connected component, Euler characteristic V - E + F = 2 (genus 0);
//   - signed volume > 0 (about 194.29 in the package's units), i.e. oriented outward.
//
// Fixes applied: none are needed for bunny@1.0.1 — it is already closed (no holes) and
// outward-oriented. The only repair this script would make is deterministic: if the
// signed volume were negative it would reverse every triangle (a, b, c) -> (a, c, b).
// Holes, non-manifold edges or inconsistent orientation are not repaired; the script
// fails with a message instead, since any such repair would be a guess.

import { execFileSync } from "node:child_process";
import { createHash } from "node:crypto";
import { mkdtempSync, readFileSync, renameSync, rmSync, writeFileSync, mkdirSync } from "node:fs";
import { createRequire } from "node:module";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const VERSION = "1.0.1";
const here = dirname(fileURLToPath(import.meta.url));

function fail(msg) {
  console.error(`convert-bunny: ${msg}`);
  process.exit(1);
}

function parseArgs(argv) {
  const args = { pkg: null, out: resolve(here, "../crates/shardkit/assets/bunny.bin") };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "--package" && i + 1 < argv.length) args.pkg = resolve(argv[++i]);
    else if (a === "--out" && i + 1 < argv.length) args.out = resolve(argv[++i]);
    else fail(`unknown argument ${JSON.stringify(a)} (use --package DIR, --out FILE)`);
  }
  return args;
}

function loadPackage(pkgDir) {
  let tmp = null;
  if (pkgDir === null) {
    tmp = mkdtempSync(join(tmpdir(), "convert-bunny-"));
    writeFileSync(join(tmp, "package.json"), '{"private":true}\n');
    execFileSync(
      "npm",
      ["install", "--no-audit", "--no-fund", "--no-save", "--ignore-scripts", `bunny@${VERSION}`],
      { cwd: tmp, stdio: ["ignore", "inherit", "inherit"] },
    );
    pkgDir = join(tmp, "node_modules", "bunny");
  }
  try {
    const meta = JSON.parse(readFileSync(join(pkgDir, "package.json"), "utf8"));
    if (meta.name !== "bunny" || meta.version !== VERSION) {
      fail(`${pkgDir} holds ${meta.name}@${meta.version}, expected bunny@${VERSION}`);
    }
    const require = createRequire(join(pkgDir, "package.json"));
    const { positions, cells } = require(join(pkgDir, meta.main || "index.js"));
    return { positions, cells };
  } finally {
    if (tmp !== null) rmSync(tmp, { recursive: true, force: true });
  }
}

function check(positions, cells) {
  if (!Array.isArray(positions) || !Array.isArray(cells)) fail("exports are not {positions, cells}");
  const nv = positions.length;
  const nt = cells.length;
  const P = new Float32Array(nv * 3);
  const P64 = [];
  positions.forEach((p, i) => {
    if (!Array.isArray(p) || p.length !== 3 || !p.every(Number.isFinite)) {
      fail(`position ${i} is not three finite numbers`);
    }
    P.set(p, i * 3);
    P64.push(p);
  });
  const T = new Uint32Array(nt * 3);
  cells.forEach((c, t) => {
    if (!Array.isArray(c) || c.length !== 3) fail(`cell ${t} is not a triangle`);
    for (const i of c) {
      if (!Number.isInteger(i) || i < 0 || i >= nv) fail(`cell ${t} refers to vertex ${i} of ${nv}`);
    }
    if (c[0] === c[1] || c[1] === c[2] || c[0] === c[2]) fail(`cell ${t} repeats a vertex`);
    T.set(c, t * 3);
  });

  // Distinct positions, before and after f32 rounding.
  for (const [name, key] of [
    ["f64", (i) => P64[i].join(",")],
    ["f32", (i) => `${P[3 * i]},${P[3 * i + 1]},${P[3 * i + 2]}`],
  ]) {
    const seen = new Map();
    for (let i = 0; i < nv; i++) {
      const k = key(i);
      if (seen.has(k)) fail(`vertices ${seen.get(k)} and ${i} share a position (${name})`);
      seen.set(k, i);
    }
  }

  // Every vertex used; directed edges once each, each with its reverse.
  const used = new Uint8Array(nv);
  const dir = new Map();
  const ekey = (a, b) => a * nv + b;
  for (let t = 0; t < nt; t++) {
    for (let k = 0; k < 3; k++) {
      const a = T[3 * t + k];
      const b = T[3 * t + ((k + 1) % 3)];
      used[a] = 1;
      const e = ekey(a, b);
      if (dir.has(e)) fail(`directed edge ${a}->${b} is used twice (inconsistent orientation or non-manifold)`);
      dir.set(e, t);
    }
  }
  const unused = used.reduce((n, u) => n + (u ? 0 : 1), 0);
  if (unused) fail(`${unused} vertices are not used by any triangle`);
  let boundary = 0;
  for (const e of dir.keys()) {
    const a = Math.floor(e / nv);
    const b = e % nv;
    if (!dir.has(ekey(b, a))) boundary++;
  }
  if (boundary) fail(`${boundary} boundary edges: the mesh has holes`);
  const edges = dir.size / 2;

  // Vertex manifoldness: the fan around each vertex is one cycle.
  const fanNext = Array.from({ length: nv }, () => new Map());
  for (let t = 0; t < nt; t++) {
    for (let k = 0; k < 3; k++) {
      const v = T[3 * t + k];
      const a = T[3 * t + ((k + 1) % 3)];
      const b = T[3 * t + ((k + 2) % 3)];
      fanNext[v].set(a, b);
    }
  }
  for (let v = 0; v < nv; v++) {
    const m = fanNext[v];
    const start = m.keys().next().value;
    let c = start;
    let steps = 0;
    do {
      c = m.get(c);
      steps++;
    } while (c !== start && c !== undefined && steps <= m.size);
    if (c !== start || steps !== m.size) fail(`vertex ${v} is not manifold (its fan is not one cycle)`);
  }

  // Connected components (union-find over triangles' vertices).
  const parent = Int32Array.from({ length: nv }, (_, i) => i);
  const find = (x) => {
    while (parent[x] !== x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (let t = 0; t < nt; t++) {
    parent[find(T[3 * t])] = find(T[3 * t + 1]);
    parent[find(T[3 * t + 1])] = find(T[3 * t + 2]);
  }
  let components = 0;
  for (let v = 0; v < nv; v++) if (find(v) === v) components++;
  const euler = nv - edges + nt;

  // Areas (f32 positions, evaluated in f64) and signed volume.
  let volume = 0;
  let minArea = Infinity;
  for (let t = 0; t < nt; t++) {
    const [a, b, c] = [T[3 * t], T[3 * t + 1], T[3 * t + 2]].map((i) => [P[3 * i], P[3 * i + 1], P[3 * i + 2]]);
    const u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    const n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    minArea = Math.min(minArea, Math.hypot(...n) / 2);
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
  }
  if (!(minArea > 0)) fail("a triangle has zero area");
  return { P, T, nv, nt, edges, components, euler, volume, minArea };
}

const args = parseArgs(process.argv.slice(2));
const { positions, cells } = loadPackage(args.pkg);
let r = check(positions, cells);
let flipped = false;
if (r.volume < 0) {
  // Deterministic repair: reverse every triangle.
  for (let t = 0; t < r.nt; t++) {
    const b = r.T[3 * t + 1];
    r.T[3 * t + 1] = r.T[3 * t + 2];
    r.T[3 * t + 2] = b;
  }
  r.volume = -r.volume;
  flipped = true;
}
if (r.components !== 1 || r.euler !== 2) {
  fail(`expected one genus-0 component, found ${r.components} components, V-E+F = ${r.euler}`);
}

const buf = Buffer.alloc(8 + 4 * (r.P.length + r.T.length));
buf.writeUInt32LE(r.nv, 0);
buf.writeUInt32LE(r.nt, 4);
let off = 8;
for (const x of r.P) off = buf.writeFloatLE(x, off);
for (const i of r.T) off = buf.writeUInt32LE(i, off);

mkdirSync(dirname(args.out), { recursive: true });
const tmpOut = `${args.out}.tmp-${process.pid}`;
writeFileSync(tmpOut, buf);
renameSync(tmpOut, args.out);

const sha = createHash("sha256").update(buf).digest("hex");
console.log(
  [
    `bunny@${VERSION}: ${r.nv} vertices, ${r.nt} triangles, ${r.edges} edges`,
    `closed, manifold, consistently oriented; ${r.components} component(s), V-E+F = ${r.euler}`,
    `signed volume ${r.volume.toFixed(6)} (${flipped ? "was negative: every triangle reversed" : "positive: no fix needed"})`,
    `smallest triangle area ${r.minArea.toPrecision(6)}`,
    `wrote ${args.out} (${buf.length} bytes, sha256 ${sha})`,
  ].join("\n"),
);
