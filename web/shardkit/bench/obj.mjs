// A minimal OBJ reader for the benchmark: `v` positions and `f` faces (fans), nothing else.
// Runs in Node and in the browser.

/** MeshArrays (positions and indices only) of an OBJ text. */
export function readObj(text) {
  const positions = [];
  const indices = [];
  let vertexCount = 0;
  for (const line of text.split('\n')) {
    if (line.startsWith('v ')) {
      const [, x, y, z] = line.trim().split(/\s+/);
      positions.push(Number(x), Number(y), Number(z));
      vertexCount++;
    } else if (line.startsWith('f ')) {
      const ids = line
        .trim()
        .split(/\s+/)
        .slice(1)
        .map((w) => {
          const i = parseInt(w, 10);
          return i < 0 ? vertexCount + i : i - 1;
        });
      for (let k = 1; k + 1 < ids.length; k++) indices.push(ids[0], ids[k], ids[k + 1]);
    }
  }
  return { positions: Float32Array.from(positions), indices: Uint32Array.from(indices) };
}
