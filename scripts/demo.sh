#!/usr/bin/env bash
# The main job: builds everything and serves the demo on 127.0.0.1.
#   1. scripts/setup-web.sh without chromium (wasm32 target, wasm-bindgen-cli by
#      `cargo install`, `npm ci`; each step only when its result is missing);
#   2. scripts/build-web.sh (the wasm into web/shardkit/wasm; the CLI's pre-fractured
#      GLB into web/demo/public/generated);
#   3. Vite's build of web/demo into web/demo/dist;
#   4. `vite preview` of that build at http://127.0.0.1:$PORT/ (PORT defaults to 5173),
#      whose address it prints; Ctrl-C stops it.
# With --check it serves the build, fetches the page and its assets over HTTP
# (web/demo/scripts/check-served.mjs), prints the address, stops the server and exits 0
# (1 if anything failed): for CI, since a server never ends.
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

SKIP_CHROMIUM=1 ./scripts/setup-web.sh
./scripts/build-web.sh
(cd web/demo && node "$vite" build --logLevel warn)
echo "demo.sh: built web/demo/dist" >&2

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
