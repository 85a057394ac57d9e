// The timed case, shared by Node and the browser: a solid checked once (not timed), then
// planar fracture into `pieces` with seed 1, planes through each piece's centre (the
// options of the native `thesis-table`), once to warm up and `repeat` times timed.

/** { fragments, triangles, first_ms, median_ms, min_ms } of the case. */
export function timeFracture(Solid, mesh, { pieces, repeat }) {
  const solid = new Solid(mesh);
  const options = { fractureMethod: 'planar', fragmentCount: pieces, seed: 1 };
  try {
    const times = [];
    let fragments = 0;
    let triangles = 0;
    for (let i = 0; i <= repeat; i++) {
      const t = performance.now();
      const packed = solid.fracture(options);
      times.push(performance.now() - t);
      fragments = packed.count;
      triangles = packed.indices.length / 3;
    }
    const first = times.shift();
    times.sort((a, b) => a - b);
    return { fragments, triangles, first_ms: first, median_ms: times[times.length >> 1], min_ms: times[0] };
  } finally {
    solid.dispose();
  }
}
