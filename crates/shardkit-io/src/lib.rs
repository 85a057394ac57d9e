//! Mesh files for shardkit: OBJ (with `.mtl`), glTF 2.0 (`.gltf`, `.glb`) and PLY
//! (ASCII and binary) in; GLB, glTF and OBJ out; PNG previews of fragments.
//!
//! The core (`shardkit`) has no file dependencies; this crate turns files into
//! [`Scene`]s (named [`Object`]s, each a world-space [`shardkit::Mesh`], and their
//! [`Material`]s) and pieces back into files. Every read error names the file and
//! where in it (line, element, accessor) and what was wrong; every write is atomic (a
//! temporary file in the same folder, then a rename).
//!
//! An engine loads a pre-fractured structure with [`read_fractured`]: each group's
//! fragments and the bonds between them ([`parse_bonds`] reads the same bonds from a
//! `shardkit fracture --bonds` sidecar).
//!
//! ```
//! use shardkit::{builtin, fracture, Method, PlanarOptions, Solid};
//! use shardkit_io::{read_scene, write_gltf, FragmentInfo, Group, Piece, Scene};
//!
//! let scene = Scene::single("torus", builtin::torus(1.0, 0.4, 32, 16));
//! let solid = Solid::new(scene.objects[0].mesh.clone()).unwrap();
//! let method = Method::Planar(PlanarOptions { pieces: 6, ..Default::default() });
//! let fragments = fracture(&solid, &method).unwrap();
//! let pieces = fragments.iter().enumerate().map(|(i, f)| Piece {
//!     name: format!("fragment_{i}"),
//!     mesh: f.mesh(),
//!     info: Some(FragmentInfo {
//!         volume: f.mass.volume, mass: f.mass.volume, centroid: f.mass.centroid,
//!         depth: f.depth, id: f.id, parent: f.parent,
//!     }),
//!     colliders: Vec::new(),
//! }).collect();
//! let path = std::env::temp_dir().join(format!("shardkit-doc-{}.glb", std::process::id()));
//! write_gltf(&path, &[Group { name: "torus".into(), pieces, bonds: Vec::new() }], &scene).unwrap();
//! let back = read_scene(&path).unwrap();
//! assert_eq!(back.objects.len(), fragments.len());
//! # std::fs::remove_file(&path).unwrap();
//! ```

#![warn(missing_docs)]

mod atomic;
mod bonds_read;
mod error;
mod fractured_read;
mod gltf_read;
mod gltf_write;
mod obj;
mod ply;
mod preview;
mod read;
mod repair;
mod scene;

pub use atomic::{remove_stale_temporaries, TEMP_SUFFIX};
pub use bonds_read::{parse_bonds, BondsError};
pub use error::{ReadError, ReadErrorKind, WriteError, WriteErrorKind};
pub use fractured_read::{read_fractured, Fractured};
pub use gltf_read::read_gltf;
pub use gltf_write::{bonds_json, write_gltf, FragmentInfo, Group, Piece, WriteStats, BONDS_KEY};
pub use obj::{read_obj, write_obj};
pub use ply::read_ply;
pub use preview::{render_preview, write_preview, Picture, PreviewOptions};
pub use read::{read_scene, write_pieces, Format, INPUT_EXTENSIONS};
pub use repair::{merge_vertices, orient_coherently, repair_mesh, FullRepairReport};
pub use scene::{Material, Object, Scene, Texture};
