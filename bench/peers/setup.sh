#!/usr/bin/env bash
# Set up the peer benchmarks in bench/peers. Idempotent: run it as often as you like.
#   - three-pinata (Node >= 20): `npm ci` from package-lock.json, from the npm registry.
#   - manifold3d (Python >= 3.11): `pip install -r requirements.txt`, from PyPI.
# Both use the machine's configured registries. Environment: PYTHON (default python3),
# SKIP_PYTHON_PEER=1 to leave the Python peer out.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

PYTHON="${PYTHON:-python3}"

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup.sh: node and npm are needed for the three-pinata peer" >&2
  exit 1
fi
node_major="$(node -p 'process.versions.node.split(".")[0]')"
if [ "$node_major" -lt 20 ]; then
  echo "setup.sh: Node >= 20 is needed (found $(node --version))" >&2
  exit 1
fi

echo "setup.sh: npm ci (three-pinata, three)" >&2
npm ci --no-audit --no-fund --loglevel=error

if [ -f manifold.py ] && [ -f requirements.txt ] && [ "${SKIP_PYTHON_PEER:-0}" != "1" ]; then
  if command -v "$PYTHON" >/dev/null 2>&1; then
    echo "setup.sh: $PYTHON -m pip install -r requirements.txt" >&2
    "$PYTHON" -m pip install --disable-pip-version-check -q -r requirements.txt
  else
    echo "setup.sh: $PYTHON not found; skipping the manifold3d peer" >&2
  fi
fi
echo "setup.sh: done" >&2
