// The heads-up display: frame time, the last fracture's time, fragment and triangle
// counts, and lines a scene adds (decals, damage state).
export class Hud {
  constructor(element) {
    this.element = element;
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
    this.element.textContent = [
      `frame      ${this.frameMs.toFixed(1)} ms`,
      `fracture   ${fracture}`,
      `fragments  ${status.fragments}`,
      `triangles  ${status.triangles}`,
      ...(status.hudLines ?? []),
    ].join('\n');
  }
}
