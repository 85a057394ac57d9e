// The heads-up display: frame time, the last fracture's time, fragment and triangle
// counts, lines a scene adds (decals, damage state, bonds), and a graph of the last
// seconds of frames with the worst frame, so that a hitch (or its absence) shows.

/** Seconds of frames the graph shows. */
const GRAPH_SECONDS = 5;
/** The graph's height is at least this many ms (two 60 Hz frames). */
const GRAPH_MIN_MS = 33.4;
const FRAME_60HZ_MS = 1000 / 60;

export class Hud {
  constructor(element) {
    this.element = element;
    this.text = document.createElement('div');
    this.graph = document.createElement('canvas');
    this.graph.id = 'hud-graph';
    this.graph.width = 240;
    this.graph.height = 56;
    this.graph.setAttribute('role', 'img');
    element.replaceChildren(this.text, this.graph);
    this.frameMs = 0;
    this.shown = 0;
  }

  /** Called once per frame with the frame's duration in ms. */
  frame(dt, status) {
    // An exponential moving average, shown four times a second.
    this.frameMs = this.frameMs ? this.frameMs * 0.9 + dt * 0.1 : dt;
    const now = performance.now();
    if (now - this.shown < 250) return;
    this.shown = now;
    const fracture = status.lastFractureMs === null ? '—' : `${status.lastFractureMs.toFixed(1)} ms`;
    const frames = recent(status.frameLog ?? []);
    const worst = frames.reduce((w, f) => (f.dt > w.dt ? f : w), { dt: 0, fractured: false });
    const hit = status.worstFractureFrameMs;
    this.text.textContent = [
      `frame      ${this.frameMs.toFixed(1)} ms`,
      `worst ${GRAPH_SECONDS} s  ${worst.dt.toFixed(1)} ms${worst.fractured ? ' (a fracture)' : ''}`,
      `worst hit  ${hit === null ? '—' : `${hit.toFixed(1)} ms`}`,
      `fracture   ${fracture}`,
      `fragments  ${status.fragments}`,
      `triangles  ${status.triangles}`,
      ...(status.hudLines ?? []),
    ].join('\n');
    status.hudGraph = draw(this.graph, frames);
  }
}

/** The frames of the last `GRAPH_SECONDS` of `log` (oldest first). */
function recent(log) {
  let total = 0;
  let i = log.length;
  while (i > 0 && total < GRAPH_SECONDS * 1000) total += log[--i].dt;
  return log.slice(i);
}

/**
 * Draws one bar per frame, right-aligned, its height the frame's time; the physics and
 * fracture share of it darker, frames with a fracture in orange; lines at 16.7 and
 * 33.3 ms. Returns what it drew: `{ frames, scaleMs, worstMs }`.
 */
function draw(canvas, frames) {
  const g = canvas.getContext('2d');
  const { width: w, height: h } = canvas;
  g.clearRect(0, 0, w, h);
  const worstMs = frames.reduce((m, f) => Math.max(m, f.dt), 0);
  const scaleMs = Math.max(GRAPH_MIN_MS, worstMs);
  const y = (ms) => h - (Math.min(ms, scaleMs) / scaleMs) * h;
  const bar = w / Math.max(frames.length, 1);
  frames.forEach((f, i) => {
    const x = i * bar;
    const width = Math.max(bar, 1);
    g.fillStyle = f.fractured ? '#ff9a3c' : '#6f8fb3';
    g.fillRect(x, y(f.dt), width, h - y(f.dt));
    g.fillStyle = f.fractured ? '#b85a10' : '#3c5570';
    g.fillRect(x, y(f.stepMs), width, h - y(f.stepMs));
  });
  g.fillStyle = '#e8e8e8';
  for (const ms of [FRAME_60HZ_MS, 2 * FRAME_60HZ_MS]) {
    if (ms < scaleMs) g.fillRect(0, Math.round(y(ms)), w, 1);
  }
  return { frames: frames.length, scaleMs, worstMs };
}
