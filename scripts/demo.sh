#!/usr/bin/env bash
# The main job: builds everything and serves the demo on 127.0.0.1.
#   1. scripts/setup-web.sh without chromium (wasm32 target, wasm-bindgen-cli by
#      `cargo install`, `npm ci` at the same time; each step only when its result is
#      missing);
#   2. scripts/build-web.sh with the package's profile, release-wasm (the wasm into
#      web/shardkit/wasm; the pre-fractured GLB made in Node into
#      web/demo/public/generated), the one the tests use, so that scripts/test.sh and this
#      script share one build; WASM_PROFILE=release-wasm-fast builds without LTO, which
#      is quicker only where there are many cores (on 2 cores both take 2.5 minutes);
#   3. Vite's build of web/demo into web/demo/dist (skipped when nothing changed);
#   4. `vite preview` of that build at http://127.0.0.1:$PORT/ (PORT defaults to 5173),
#      whose address is the last line it prints; Ctrl-C stops it.
# Each stage prints one line when it starts, with how long it took last time
# (target/demo-stages.tsv) or, the first time, a rough figure measured on a 2-core machine.
# With --check it serves the build, fetches the page and its assets over HTTP
# (web/demo/scripts/check-served.mjs), prints the address, stops the server and exits 0
# (1 if anything failed): for CI, since a server never ends.
# Environment: PORT, WASM_PROFILE (default release-wasm), CARGO_TARGET_DIR.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$PWD"
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "usage: scripts/demo.sh [--check]" >&2; exit 2 ;;
esac
port="${PORT:-5173}"
url="http://127.0.0.1:$port/"
vite="$root/web/demo/node_modules/vite/bin/vite.js"
export WASM_PROFILE="${WASM_PROFILE:-release-wasm}"
target_dir="${CARGO_TARGET_DIR:-$root/target}"
timings="$target_dir/demo-stages.tsv"
mkdir -p "$target_dir"
touch "$timings"
t0=$SECONDS

# stage NAME FIRST-TIME-ESTIMATE COMMAND...: one line before, its time recorded after.
stage() {
  local name="$1" estimate="$2" last start
  shift 2
  last="$(awk -F'\t' -v n="$name" '$1 == n { t = $2 } END { print t }' "$timings")"
  if [ -n "$last" ]; then
    echo "demo.sh: $name (took ${last} s last time)" >&2
  else
    echo "demo.sh: $name (about $estimate the first time)" >&2
  fi
  start=$SECONDS
  "$@"
  awk -F'\t' -v n="$name" -v t="$((SECONDS - start))" \
    '$1 != n { print } END { printf "%s\t%s\n", n, t }' "$timings" >"$timings.new"
  mv "$timings.new" "$timings"
}

# Vite's build, unless web/demo/dist is newer than everything it is made from.
vite_build() {
  local stamp=web/demo/dist/index.html
  if [ -f "$stamp" ] && [ -z "$(find web/demo/src web/demo/index.html web/demo/vite.config.js \
      web/demo/public web/shardkit/src web/shardkit/wasm -newer "$stamp" -print -quit)" ]; then
    echo "demo.sh: web/demo/dist is up to date" >&2
    return
  fi
  (cd web/demo && node "$vite" build --logLevel warn)
}

stage "set-up: wasm target, wasm-bindgen-cli, npm packages" "3 minutes (wasm-bindgen-cli builds from source)" \
  env SKIP_CHROMIUM=1 ./scripts/setup-web.sh
stage "wasm build ($WASM_PROFILE) and the pre-fractured GLB" "3 minutes" ./scripts/build-web.sh
stage "Vite build of web/demo" "20 seconds" vite_build
echo "demo.sh: built in $((SECONDS - t0)) s" >&2

if [ "$check" = 0 ]; then
  echo "shardkit demo: $url"
  cd web/demo
  exec node "$vite" preview --host 127.0.0.1 --port "$port" --strictPort
fi

log="$(mktemp)"
(cd web/demo && exec node "$vite" preview --host 127.0.0.1 --port "$port" --strictPort) >"$log" 2>&1 &
server=$!
stop() { kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; rm -f "$log"; }
trap stop EXIT
if ! node web/demo/scripts/check-served.mjs "$url"; then
  echo "demo.sh: the server said:" >&2
  cat "$log" >&2
  exit 1
fi
echo "shardkit demo: $url (checked; stopping the server)"
