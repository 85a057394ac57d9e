// Errors and constants shared by every layer; loads no wasm.

/** The material of inside (cap) triangles in packed draw groups. */
export const INSIDE_MATERIAL = 0xffffffff;

/** The `name`s of the errors that shardkit throws for bad input. */
export const ERROR_NAMES = Object.freeze(['MeshError', 'InvariantError', 'FractureError', 'OptionsError', 'WorldError']);

/**
 * An error for bad input: `name` says its kind (`MeshError`, `InvariantError`,
 * `FractureError`, `OptionsError`, or `WorldError` for a call the destruction world
 * refuses) and `message` is the Rust error's.
 */
export class ShardkitError extends Error {
  constructor(name, message) {
    super(message);
    this.name = name;
  }
}

/** A `ShardkitError` from an error thrown by the wasm or sent by the worker. */
export function toShardkitError(e) {
  if (e instanceof ShardkitError) return e;
  if (e && ERROR_NAMES.includes(e.name)) return new ShardkitError(e.name, e.message);
  return e;
}
