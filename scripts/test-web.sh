#!/usr/bin/env bash
# Builds and tests the web side: scripts/setup-web.sh (wasm target, wasm-bindgen-cli,
# Debian's chromium, npm ci), then the npm package's Node tests (web/shardkit/test) on
# the package's full-LTO wasm (release-wasm), and the demo's browser tests (web/demo/test,
# headless chromium on 127.0.0.1; screenshots in target/web-demo/) on the same wasm, which
# scripts/demo.sh serves too: one wasm build for both (about 3.5 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./scripts/setup-web.sh
WASM_PROFILE=release-wasm ./scripts/build-web.sh
# The package's test files, two at a time (Node runs one at a time on 2 cores, and each
# uses one core); the demo's browser tests one file at a time, as each drives chromium.
(cd web/shardkit && node --test --test-concurrency=2 test/*.test.mjs)
(cd web/demo && node --test test/*.test.mjs)
