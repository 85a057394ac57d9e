//! wasm-bindgen bindings of shardkit, for the browser and Node (the npm package
//! `web/shardkit` wraps them for three.js).
//!
//! They translate types and hold no algorithm: flat typed arrays into a
//! [`shardkit::Mesh`], an options object into a [`shardkit::Method`], fragments into
//! [`Packed`] buffers (one set for all fragments, with per-fragment offsets, each
//! fragment's triangles ordered by material into draw groups). Bad input comes back as a
//! JS `Error` whose `name` is [`ErrorKind::name`] and whose message is the Rust error's;
//! everything is checked before the core runs, so that no input makes the module trap.

#![warn(missing_docs)]

mod bindings;
mod error;
mod input;
mod options;
mod packed;
mod value;

pub use bindings::{
    builtin, builtin_names, check_closed, fracture, inside_material, inspect, max_fragments,
    JsSolid, MeshReport, PackedMeshes,
};
pub use error::{BindError, ErrorKind};
pub use options::{method, MAX_FRAGMENTS};
pub use packed::Packed;
pub use value::{from_js, Value, MAX_DEPTH};
