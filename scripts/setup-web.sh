#!/usr/bin/env bash
# Sets up everything the web build and tests need, on a fresh machine that has only
# rustup, cargo, node and npm. Idempotent: each step runs only when its result is missing.
#   - the wasm32-unknown-unknown target (rustup);
#   - wasm-bindgen-cli at the exact version of the wasm-bindgen crate in Cargo.lock,
#     built from crates.io with `cargo install` (no prebuilt binary);
#   - Debian's chromium at /usr/bin/chromium (apt-get; needs root), for the browser tests;
#   - `npm ci` in web/shardkit and web/demo, from their package-lock.json files (while
#     the rest runs).
# Environment: SKIP_CHROMIUM=1 leaves chromium out (Node tests only).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$PWD"
say() { echo "setup-web.sh: $*" >&2; }

# The version cargo resolved for the wasm-bindgen crate: the CLI must match it exactly.
bindgen_version="$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)"
if [ -z "$bindgen_version" ]; then
  say "no wasm-bindgen in Cargo.lock"
  exit 1
fi

# The npm packages install while cargo builds wasm-bindgen-cli: one waits on the network
# and the disk, the other on the CPU.
npm_install() {
  for dir in web/shardkit web/demo; do
    # Reinstall only when package-lock.json changed since the last install.
    stamp="$dir/node_modules/.package-lock.json"
    if [ ! -f "$stamp" ] || [ "$dir/package-lock.json" -nt "$stamp" ]; then
      say "npm ci in $dir"
      (cd "$root/$dir" && npm ci --no-audit --no-fund --loglevel=error)
    fi
  done
}
npm_install &
npm_job=$!

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "rustup target add wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi

if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen $bindgen_version" ]; then
  say "cargo install wasm-bindgen-cli $bindgen_version (a few minutes)"
  # `--locked` is left out on purpose: one of the CLI's locked dependencies is not served
  # by the registry here. The default features only add TLS for downloads it never makes.
  # Unoptimised: it builds in 1 min 54 s instead of 3 min 29 s on 2 cores, and then takes
  # 4.8 s instead of 0.7 s on the package's wasm, with the same output, byte for byte.
  CARGO_PROFILE_RELEASE_OPT_LEVEL=0 nice cargo install wasm-bindgen-cli \
    --version "$bindgen_version" --no-default-features
fi

if [ "${SKIP_CHROMIUM:-0}" != "1" ] && [ ! -x /usr/bin/chromium ]; then
  ./scripts/setup-debian.sh chromium
fi

if ! wait "$npm_job"; then
  say "npm ci failed"
  exit 1
fi
say "done"
