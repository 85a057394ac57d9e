#!/usr/bin/env bash
# Builds and tests the web side: scripts/setup-web.sh (wasm target, wasm-bindgen-cli,
# Debian's chromium, npm ci), scripts/build-web.sh (the wasm into web/shardkit/wasm), the
# npm package's Node tests (web/shardkit/test) and the demo's browser tests (web/demo/test,
# headless chromium on 127.0.0.1; screenshots in target/web-demo/).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./scripts/setup-web.sh
./scripts/build-web.sh
(cd web/shardkit && node --test test/*.test.mjs)
(cd web/demo && node --test test/*.test.mjs)
