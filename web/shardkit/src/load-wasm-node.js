// Node: instantiate the wasm from the file's bytes (fetch cannot read file: URLs).
import { readFileSync } from 'node:fs';
import { initSync } from '../wasm/shardkit_wasm.js';

initSync({ module: readFileSync(new URL('../wasm/shardkit_wasm_bg.wasm', import.meta.url)) });
