// Starts the worker as a module Web Worker (bundlers see `new Worker(new URL(…))`).
export function spawnWorker() {
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  return {
    post: (message, transfer) => worker.postMessage(message, transfer),
    onMessage: (handler) => worker.addEventListener('message', (e) => handler(e.data)),
    onError: (handler) =>
      worker.addEventListener('error', (e) => {
        e.preventDefault?.();
        handler(new Error(`shardkit worker failed: ${e.message ?? 'could not load'}`));
      }),
    setBusy: () => {},
    terminate: () => worker.terminate(),
  };
}
