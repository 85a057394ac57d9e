// The worker's side of its channel, in a Web Worker. The listener is added as soon as
// this module runs (worker.js imports it first), before the wasm has loaded: a module
// worker drops messages that arrive while no listener is registered, so they wait here.
const queue = [];
let handler = null;

self.addEventListener('message', (e) => (handler ? handler(e.data) : queue.push(e.data)));

export function onMessage(h) {
  handler = h;
  for (const m of queue.splice(0)) h(m);
}

export function reply(message, transfer = []) {
  self.postMessage(message, transfer);
}
