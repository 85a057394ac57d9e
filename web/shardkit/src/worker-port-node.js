// The worker's side of its channel, in a Node worker thread (its port queues messages
// until a listener is added).
import { parentPort } from 'node:worker_threads';

export function onMessage(handler) {
  parentPort.on('message', handler);
}

export function reply(message, transfer = []) {
  parentPort.postMessage(message, transfer);
}
