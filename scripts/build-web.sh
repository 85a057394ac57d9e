#!/usr/bin/env bash
# Builds the wasm of crates/shardkit-wasm (profile release-wasm, wasm32-unknown-unknown)
# and runs wasm-bindgen (--target web) into web/shardkit/wasm/, which the npm package
# loads in the browser (fetch) and in Node (initSync with the file's bytes). The output
# is git-ignored. Prints the .wasm's size, raw and gzipped.
# Then makes the demo's pre-fractured fragments with the package in Node,
# web/demo/public/generated/prefractured.glb (git-ignored), with prefractured.json saying
# what they were made from.
# Environment: CARGO_TARGET_DIR (default target/), WASM_PROFILE (default release-wasm).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
target_dir="${CARGO_TARGET_DIR:-$PWD/target}"
profile="${WASM_PROFILE:-release-wasm}"
out=web/shardkit/wasm

bindgen_version="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)"
if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen $bindgen_version" ]; then
  echo "build-web.sh: wasm-bindgen $bindgen_version is needed; run scripts/setup-web.sh" >&2
  exit 1
fi

nice cargo build -p shardkit-wasm --target wasm32-unknown-unknown --profile "$profile"
wasm="$target_dir/wasm32-unknown-unknown/$profile/shardkit_wasm.wasm"
# wasm-bindgen's output, unless it was made from this very file (profile and time).
built_from="$profile $(stat -c %Y "$wasm") $(stat -c %s "$wasm")"
if [ "$(cat "$out/.built-from" 2>/dev/null || true)" != "$built_from" ]; then
  rm -rf "$out"
  wasm-bindgen --target web --out-dir "$out" --out-name shardkit_wasm "$wasm"
  echo "$built_from" >"$out/.built-from"
fi
raw=$(stat -c %s "$out/shardkit_wasm_bg.wasm")
gz=$(gzip -9 -c "$out/shardkit_wasm_bg.wasm" | wc -c)
echo "build-web.sh: $out/shardkit_wasm_bg.wasm ($profile): $raw bytes, $gz gzipped" >&2

# The demo's pre-fractured fragments, made by the npm package in Node with the wasm just
# built (web/demo/scripts/make-prefractured.mjs; never a hand-made file), so that the demo
# does not wait for a native build of the CLI.
glb=web/demo/public/generated/prefractured.glb
if [ ! -f "$glb" ] || [ -n "$(find "$out/.built-from" web/demo/scripts/make-prefractured.mjs -newer "$glb" -print -quit)" ]; then
  (cd web/demo && node scripts/make-prefractured.mjs)
fi
