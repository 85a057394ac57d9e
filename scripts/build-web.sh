#!/usr/bin/env bash
# Builds the wasm of crates/shardkit-wasm (profile release-wasm, wasm32-unknown-unknown)
# and runs wasm-bindgen (--target web) into web/shardkit/wasm/, which the npm package
# loads in the browser (fetch) and in Node (initSync with the file's bytes). The output
# is git-ignored. Prints the .wasm's size, raw and gzipped.
# Then builds the CLI (release) and runs `shardkit fracture` to make the demo's
# pre-fractured fragments, web/demo/public/generated/prefractured.glb (git-ignored), with
# prefractured.json saying what it was made from.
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
rm -rf "$out"
wasm-bindgen --target web --out-dir "$out" --out-name shardkit_wasm "$wasm"
raw=$(stat -c %s "$out/shardkit_wasm_bg.wasm")
gz=$(gzip -9 -c "$out/shardkit_wasm_bg.wasm" | wc -c)
echo "build-web.sh: $out/shardkit_wasm_bg.wasm: $raw bytes, $gz gzipped" >&2

# The demo's pre-fractured fragments, made by the CLI (issue 5: never a hand-made file).
generated=web/demo/public/generated
prefractured_mesh=torus
prefractured_args=(--method voronoi --pieces 24 --seed 7)
nice cargo build --release -p shardkit-cli
mkdir -p "$generated"
"$target_dir/release/shardkit" fracture "builtin:$prefractured_mesh" -o "$generated/prefractured.glb" "${prefractured_args[@]}"
cat > "$generated/prefractured.json" <<JSON
{
  "mesh": "$prefractured_mesh",
  "file": "prefractured.glb",
  "command": "shardkit fracture builtin:$prefractured_mesh -o prefractured.glb ${prefractured_args[*]}"
}
JSON
echo "build-web.sh: $generated/prefractured.glb: $(stat -c %s "$generated/prefractured.glb") bytes" >&2
