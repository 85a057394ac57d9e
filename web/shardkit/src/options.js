// Options as plain data, for the wasm and for a worker. Loads no wasm.
import { ShardkitError } from './errors.js';

/**
 * A plain-data copy of fracture options without the JS-only `insideMaterialIndex`
 * (three.js vectors become { x, y, z }); undefined for none. Copying here runs getters
 * and refuses functions and proxies in JS, so that Rust only ever reads plain values.
 */
export function rawOptions(options) {
  if (options === undefined || options === null) return undefined;
  if (typeof options !== 'object' || Array.isArray(options)) {
    throw new ShardkitError('OptionsError', `options must be an object, not ${Array.isArray(options) ? 'an array' : typeof options}`);
  }
  const { insideMaterialIndex: _, ...rest } = options;
  try {
    return structuredClone(rest);
  } catch (e) {
    throw new ShardkitError(
      'OptionsError',
      `options may hold only numbers, booleans, strings, arrays and objects (${e.message})`,
    );
  }
}

/**
 * The options of a one-call fracture split into the solid's (`{ weld }`, read when the
 * solid is made) and the fracture's (the rest); the solid's are undefined where `weld` is
 * absent. Anything but a plain object goes to the fracture's unchanged (to be refused).
 */
export function splitOptions(options) {
  if (options === null || typeof options !== 'object' || Array.isArray(options) || !('weld' in options)) {
    return [undefined, options];
  }
  const { weld, ...rest } = options;
  return [{ weld }, rest];
}

/**
 * A plain-data copy of an options object (world, material, decal style) for the wasm;
 * undefined for none. `what` names it in errors.
 */
export function plainOptions(options, what) {
  if (options === undefined || options === null) return undefined;
  if (typeof options === 'boolean') return options;
  if (typeof options !== 'object' || Array.isArray(options)) {
    throw new ShardkitError('OptionsError', `${what} must be an object, not ${Array.isArray(options) ? 'an array' : typeof options}`);
  }
  try {
    return structuredClone(options);
  } catch (e) {
    throw new ShardkitError('OptionsError', `${what} may hold only numbers, booleans, strings, arrays and objects (${e.message})`);
  }
}
