#!/usr/bin/env node
// Peer benchmark: fracture the thesis's bunny meshes with three-pinata
// (@dgreenheck/three-pinata) under Node, with no DOM, and print one JSON object
// per case (JSON Lines) on stdout.
//
//   node three-pinata.mjs --meshes DIR --sizes reduced,small,medium,large \
//     --pieces 1,10,50,100,200,400 --methods simple,voronoi --repeat 3 \
//     [--timeout-ms 60000] [--seed 1] [--warmup 0]
//
// The parent process runs every case in a fresh child process (this same
// script with --child), so that a case's memory (peak RSS) and any hang are
// isolated. A case that throws, crashes or passes --timeout-ms gives a line
// with an "error" field, and the run goes on. Progress and notes go to stderr.

import { spawn } from "node:child_process";
import { existsSync, readFileSync, statSync } from "node:fs";
import { basename, dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";

const HERE = dirname(fileURLToPath(import.meta.url));
// bench/peers -> repository root -> ../shared/meshes
const DEFAULT_MESHES = resolve(HERE, "..", "..", "..", "shared", "meshes");
const PEER = "three-pinata";

function usage() {
  return [
    "usage: node three-pinata.mjs [--meshes DIR] [--sizes reduced,small,medium,large]",
    "         [--pieces 1,10,50,100,200,400] [--methods simple,voronoi] [--repeat 3]",
    "         [--timeout-ms 60000] [--seed 1] [--warmup 0]",
    `  --meshes     folder holding bunny-<size>.obj (default ${DEFAULT_MESHES})`,
    "  --timeout-ms wall-clock limit for one case's child process (load + warm-up + repeats)",
    "  --seed       FractureOptions.seed, the same for every repeat",
    "  --warmup     untimed fracture runs before the timed repeats (default 0)",
  ].join("\n");
}

function parseList(s, what, asInt = false) {
  const items = String(s).split(",").map((x) => x.trim()).filter((x) => x.length > 0);
  if (items.length === 0) throw new Error(`empty --${what}`);
  if (!asInt) return items;
  return items.map((x) => {
    const n = Number(x);
    if (!Number.isInteger(n) || n < 1) throw new Error(`bad --${what} entry: ${x}`);
    return n;
  });
}

function positiveInt(s, what, min = 1) {
  const n = Number(s);
  if (!Number.isInteger(n) || n < min) throw new Error(`bad --${what}: ${s}`);
  return n;
}

// ---------------------------------------------------------------- OBJ reader
// Reads `v` and `f` lines only (other lines are ignored). Face corners may be
// `i`, `i/t`, `i//n` or `i/t/n`; negative (relative) indices are accepted.
// Polygons are triangulated as a fan from their first corner.
export function parseObj(text) {
  const positions = [];
  const indices = [];
  let nv = 0;
  const lines = text.split("\n");
  for (let ln = 0; ln < lines.length; ln++) {
    const line = lines[ln].trim();
    if (line.length < 2) continue;
    const c0 = line.charCodeAt(0);
    const c1 = line.charCodeAt(1);
    if (c1 !== 32 && c1 !== 9) continue; // not "v " / "f " (vt, vn, vp, ...)
    if (c0 === 118 /* v */) {
      const p = line.split(/\s+/);
      if (p.length < 4) throw new Error(`OBJ line ${ln + 1}: vertex needs 3 coordinates`);
      const x = Number(p[1]), y = Number(p[2]), z = Number(p[3]);
      if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) {
        throw new Error(`OBJ line ${ln + 1}: bad vertex coordinate`);
      }
      positions.push(x, y, z);
      nv++;
    } else if (c0 === 102 /* f */) {
      const p = line.split(/\s+/);
      const corner = [];
      for (let k = 1; k < p.length; k++) {
        const tok = p[k];
        if (tok.length === 0) continue;
        const slash = tok.indexOf("/");
        let i = parseInt(slash < 0 ? tok : tok.slice(0, slash), 10);
        if (!Number.isInteger(i) || i === 0) throw new Error(`OBJ line ${ln + 1}: bad face index ${tok}`);
        i = i > 0 ? i - 1 : nv + i;
        if (i < 0 || i >= nv) throw new Error(`OBJ line ${ln + 1}: face index ${tok} out of range`);
        corner.push(i);
      }
      if (corner.length < 3) throw new Error(`OBJ line ${ln + 1}: face with fewer than 3 corners`);
      for (let k = 1; k + 1 < corner.length; k++) indices.push(corner[0], corner[k], corner[k + 1]);
    }
  }
  if (nv === 0 || indices.length === 0) throw new Error("OBJ has no vertices or no faces");
  return { positions: new Float32Array(positions), indices: new Uint32Array(indices) };
}

// ---------------------------------------------------------------- child: one case
function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

function round3(x) {
  return Math.round(x * 1000) / 1000;
}

async function runChild(opts) {
  const THREE = await import("three");
  const { DestructibleMesh, FractureOptions } = await import("@dgreenheck/three-pinata");

  const { positions, indices } = parseObj(readFileSync(opts.mesh, "utf8"));
  const base = new THREE.BufferGeometry();
  base.setAttribute("position", new THREE.BufferAttribute(positions, 3));
  base.setIndex(new THREE.BufferAttribute(indices, 1));
  // three-pinata reads the `normal` attribute (uv is optional), so give it
  // smooth vertex normals. This is set-up, outside the timed region.
  base.computeVertexNormals();

  const outer = new THREE.MeshBasicMaterial({ color: 0xcccccc });
  const inner = new THREE.MeshBasicMaterial({ color: 0xff5533 });
  const gc = typeof globalThis.gc === "function" ? globalThis.gc : () => {};

  const once = () => {
    // A fresh mesh and geometry copy per run, made before the clock starts.
    const mesh = new DestructibleMesh(base.clone(), outer, inner);
    const options = new FractureOptions({
      fractureMethod: opts.method,
      fragmentCount: opts.pieces,
      seed: opts.seed,
      voronoiOptions: { mode: "3D" },
    });
    gc();
    const t0 = performance.now();
    const fragments = mesh.fracture(options);
    const t1 = performance.now();
    return { ms: t1 - t0, fragments };
  };

  for (let w = 0; w < opts.warmup; w++) once();
  const times = [];
  let last = null;
  for (let r = 0; r < opts.repeat; r++) {
    last = null; // let the previous run's fragments go before the next one
    const res = once();
    times.push(res.ms);
    last = res.fragments;
  }

  let vertices = 0;
  let triangles = 0;
  for (const frag of last) {
    const g = frag.geometry;
    const pos = g.getAttribute("position");
    const nverts = pos ? pos.count : 0;
    vertices += nverts;
    triangles += g.index ? g.index.count / 3 : nverts / 3;
  }

  return {
    peer: PEER,
    method: opts.method,
    mesh: basename(opts.mesh, ".obj"),
    pieces: opts.pieces,
    median_ms: round3(median(times)),
    min_ms: round3(Math.min(...times)),
    fragments: last.length,
    vertices,
    triangles,
    max_rss_kb: process.resourceUsage().maxRSS,
    repeat: opts.repeat,
    seed: opts.seed,
    input_vertices: positions.length / 3,
    input_triangles: indices.length / 3,
  };
}

// ---------------------------------------------------------------- parent: all cases
function runCase(c, timeoutMs) {
  return new Promise((resolveCase) => {
    const args = [
      "--expose-gc",
      fileURLToPath(import.meta.url),
      "--child",
      "--mesh", c.mesh,
      "--methods", c.method,
      "--pieces", String(c.pieces),
      "--repeat", String(c.repeat),
      "--seed", String(c.seed),
      "--warmup", String(c.warmup),
    ];
    const child = spawn(process.execPath, args, { cwd: HERE, stdio: ["ignore", "pipe", "pipe"] });
    let out = "";
    let err = "";
    let timedOut = false;
    child.stdout.on("data", (d) => { out += d; });
    child.stderr.on("data", (d) => { err += d; if (err.length > 65536) err = err.slice(-32768); });
    const timer = setTimeout(() => { timedOut = true; child.kill("SIGKILL"); }, timeoutMs);
    const finish = (code, signal, spawnError) => {
      clearTimeout(timer);
      const head = { peer: PEER, method: c.method, mesh: basename(c.mesh, ".obj"), pieces: c.pieces };
      if (timedOut) return resolveCase({ ...head, error: `timeout after ${timeoutMs} ms` });
      if (spawnError) return resolveCase({ ...head, error: `spawn failed: ${spawnError.message}` });
      // The result is the last stdout line that parses as our JSON record.
      const lines = out.split("\n").map((l) => l.trim()).filter((l) => l.startsWith("{"));
      for (let i = lines.length - 1; i >= 0; i--) {
        try {
          const rec = JSON.parse(lines[i]);
          if (rec && rec.peer === PEER) return resolveCase(rec);
        } catch { /* not ours */ }
      }
      const tail = err.trim().split("\n").slice(-3).join(" | ").slice(0, 500);
      const how = signal ? `killed by ${signal}` : `exit code ${code}`;
      resolveCase({ ...head, error: `child ${how}${tail ? `: ${tail}` : ""}` });
    };
    child.on("error", (e) => finish(null, null, e));
    child.on("close", (code, signal) => finish(code, signal, null));
  });
}

async function main() {
  let values;
  try {
    ({ values } = parseArgs({
      options: {
        child: { type: "boolean", default: false },
        mesh: { type: "string" },
        meshes: { type: "string", default: DEFAULT_MESHES },
        sizes: { type: "string", default: "reduced,small,medium,large" },
        pieces: { type: "string", default: "1,10,50,100,200,400" },
        methods: { type: "string", default: "simple,voronoi" },
        repeat: { type: "string", default: "3" },
        "timeout-ms": { type: "string", default: "60000" },
        seed: { type: "string", default: "1" },
        warmup: { type: "string", default: "0" },
        help: { type: "boolean", short: "h", default: false },
      },
      strict: true,
    }));
  } catch (e) {
    console.error(`${e.message}\n${usage()}`);
    process.exit(2);
  }
  if (values.help) {
    console.log(usage());
    return;
  }

  let sizes, pieces, methods, repeat, timeoutMs, seed, warmup;
  try {
    sizes = parseList(values.sizes, "sizes");
    pieces = parseList(values.pieces, "pieces", true);
    methods = parseList(values.methods, "methods");
    for (const m of methods) {
      if (m !== "simple" && m !== "voronoi") throw new Error(`bad --methods entry: ${m} (simple or voronoi)`);
    }
    repeat = positiveInt(values.repeat, "repeat");
    timeoutMs = positiveInt(values["timeout-ms"], "timeout-ms");
    seed = positiveInt(values.seed, "seed", 0);
    warmup = positiveInt(values.warmup, "warmup", 0);
  } catch (e) {
    console.error(`${e.message}\n${usage()}`);
    process.exit(2);
  }

  if (values.child) {
    const opts = { mesh: values.mesh, method: methods[0], pieces: pieces[0], repeat, seed, warmup };
    try {
      process.stdout.write(JSON.stringify(await runChild(opts)) + "\n");
    } catch (e) {
      const rec = {
        peer: PEER, method: opts.method, mesh: basename(String(opts.mesh), ".obj"), pieces: opts.pieces,
        error: String(e && e.message ? e.message : e).split("\n")[0].slice(0, 500),
      };
      process.stdout.write(JSON.stringify(rec) + "\n");
      process.exitCode = 1;
    }
    return;
  }

  const meshDir = resolve(values.meshes);
  if (!existsSync(meshDir) || !statSync(meshDir).isDirectory()) {
    console.error(`three-pinata: mesh folder ${meshDir} not found; skipping the three-pinata peer benchmark.`);
    return;
  }
  if (!existsSync(join(HERE, "node_modules", "@dgreenheck", "three-pinata"))) {
    console.error(`three-pinata: ${join(HERE, "node_modules")} lacks @dgreenheck/three-pinata; run ./setup.sh (npm ci) first.`);
    process.exit(1);
  }

  const cases = [];
  for (const size of sizes) {
    const mesh = join(meshDir, `bunny-${size}.obj`);
    if (!existsSync(mesh)) {
      console.error(`three-pinata: ${mesh} not found; skipping size ${size}.`);
      continue;
    }
    for (const method of methods) {
      for (const n of pieces) cases.push({ mesh, method, pieces: n, repeat, seed, warmup });
    }
  }

  let i = 0;
  for (const c of cases) {
    i++;
    console.error(`three-pinata: [${i}/${cases.length}] ${c.method} ${basename(c.mesh, ".obj")} ${c.pieces} pieces x${c.repeat}`);
    const rec = await runCase(c, timeoutMs);
    process.stdout.write(JSON.stringify(rec) + "\n");
  }
}

main().catch((e) => {
  console.error(e && e.stack ? e.stack : String(e));
  process.exit(1);
});
