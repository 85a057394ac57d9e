#!/usr/bin/env bash
# Builds and tests the web side: scripts/setup-web.sh (wasm target, wasm-bindgen-cli,
# Debian's chromium, npm ci), then the npm package's Node tests (web/shardkit/test) on
# the package's full-LTO wasm (release-wasm), and the demo's browser tests (web/demo/test,
# headless chromium on 127.0.0.1; screenshots in target/web-demo/) on the fast build that
# scripts/demo.sh serves (release-wasm-fast). Leaves the fast build in web/shardkit/wasm,
# as the demo uses it.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./scripts/setup-web.sh
WASM_PROFILE=release-wasm ./scripts/build-web.sh
(cd web/shardkit && node --test test/*.test.mjs)
WASM_PROFILE=release-wasm-fast ./scripts/build-web.sh
(cd web/demo && node --test test/*.test.mjs)
