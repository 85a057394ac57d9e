//! wasm-bindgen bindings of shardkit.
