//! wasm-bindgen bindings of shardkit, for the browser and Node (the npm package
//! `web/shardkit` wraps them for three.js).
//!
//! They translate types and hold no algorithm: flat typed arrays into a
//! [`shardkit::Mesh`], a solid's options (`{ weld }`) into [`shardkit::SolidOptions`] (the
//! core welds when it makes the [`shardkit::Solid`]; [`WeldReport`] says what changed), an
//! options object into a [`shardkit::Method`], fragments into
//! [`Packed`] buffers (one set for all fragments, with per-fragment offsets, each
//! fragment's triangles ordered by material into draw groups). Bad input comes back as a
//! JS `Error` whose `name` is [`ErrorKind::name`] and whose message is the Rust error's;
//! everything is checked before the core runs, so that no input makes the module trap.
//!
//! [`World`] wraps `shardkit_rapier`'s destruction world in the same way: options into
//! its types (`world_options`), its reports into plain classes (`world_report`), and the
//! objects' poses into one buffer a frame that JS views in wasm memory.

#![warn(missing_docs)]

mod bindings;
mod error;
mod input;
mod options;
mod packed;
mod structure_options;
mod value;
mod world;
mod world_options;
mod world_report;

pub use bindings::{
    builtin, builtin_names, check_closed, fracture, inside_material, inspect, max_fragments,
    JsSolid, MeshReport, PackedMeshes, WeldReport,
};
pub use error::{BindError, ErrorKind};
pub use options::{method, solid_options, split_solid_options, weld, MAX_FRAGMENTS, SOLID_KEYS};
pub use packed::Packed;
pub use value::{from_js, Value, MAX_DEPTH};
pub use world::{scene_names, wasm_memory, World};
pub use world_options::{MAX_COORDINATE, MAX_FORCE, MAX_SPEED};
pub use world_report::{
    DecalMeshes, FractureReport, ObjectInfo, StepReport, EVENT_ADDED, EVENT_DECAL,
    EVENT_MESH_CHANGED, EVENT_REMOVED,
};
