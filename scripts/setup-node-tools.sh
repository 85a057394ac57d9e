#!/usr/bin/env bash
# Installs the Node tools that check shardkit's glTF output (tools/gltf: the Khronos
# glTF validator and three.js), exactly as tools/gltf/package-lock.json pins them.
# Idempotent: skips `npm ci` when node_modules was installed from the same lock file.
# Needs only node and npm.
set -euo pipefail
cd "$(dirname "$0")/../tools/gltf"
command -v npm >/dev/null || { echo "setup-node-tools: npm is not installed" >&2; exit 1; }
want=$(sha256sum package-lock.json | cut -d' ' -f1)
stamp=node_modules/.shardkit-lock-sha256
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    echo "setup-node-tools: tools/gltf is up to date"
    exit 0
fi
npm ci --no-audit --no-fund
echo "$want" > "$stamp"
