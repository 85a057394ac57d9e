// Browser (and bundlers): fetch and compile the wasm next to wasm-bindgen's glue.
import init from '../wasm/shardkit_wasm.js';

await init();
