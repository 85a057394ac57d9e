//! Mesh files for shardkit.
