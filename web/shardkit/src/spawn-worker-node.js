// Starts the worker as a Node worker thread, which keeps the process alive only while a
// request is pending.
import { Worker } from 'node:worker_threads';

export function spawnWorker() {
  const worker = new Worker(new URL('./worker.js', import.meta.url));
  worker.unref();
  return {
    post: (message, transfer) => worker.postMessage(message, transfer),
    onMessage: (handler) => worker.on('message', handler),
    onError: (handler) => {
      worker.on('error', (e) => handler(new Error(`shardkit worker failed: ${e.message}`)));
      worker.on('exit', (code) => handler(new Error(`shardkit worker exited (code ${code})`)));
    },
    setBusy: (busy) => (busy ? worker.ref() : worker.unref()),
    terminate: () => worker.terminate(),
  };
}
