#!/usr/bin/env bash
# Runs every test of the workspace. Needs only the Rust toolchain: cargo fetches the
# crates, and the built-in meshes are in the repository. Tests that read
# ../shared/meshes skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
# Every feature on, so that the core's `parallel` and `hulls` code is tested too; then the
# core alone with none, as the wasm build uses it.
cargo test --workspace --all-targets --all-features "$@"
cargo test -p shardkit --no-default-features --lib
cargo test --workspace --doc --all-features
./scripts/test-gltf.sh
./scripts/test-web.sh
