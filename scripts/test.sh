#!/usr/bin/env bash
# Runs every test of the workspace. Needs only the Rust toolchain: cargo fetches the
# crates, and the built-in meshes are in the repository. Tests that read
# ../shared/meshes skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --all-targets "$@"
cargo test --workspace --doc
