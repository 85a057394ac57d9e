#!/usr/bin/env bash
# Issue 7's checks: the bad-input corpus (library, CLI, the wasm package in Node, and the
# 10-million-triangle mesh), the determinism goldens (fragments native serial/parallel
# and wasm; the physics scene native with enhanced-determinism), the fuzz regressions,
# a short soak, and a short pass of every fuzz target.
#   scripts/test-robustness.sh              (FUZZ_SECONDS=15 per target by default)
# Environment: FUZZ_SECONDS (0 skips fuzzing), SHARDKIT_HUGE_TRIANGLES (default 10
# million), SHARDKIT_SOAK_STEPS (default 2000; 20000 for the full soak), CARGO_TARGET_DIR.
# Needs Python 3, Node 20 with npm, and the nightly toolchain for fuzzing; installs the
# rest (scripts/setup-web.sh, cargo-fuzz) as the other scripts do.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
fuzz_seconds="${FUZZ_SECONDS:-15}"
t0=$SECONDS
stage() { echo "== $* ($((SECONDS - t0)) s so far)"; }

stage "corpus is what scripts/make-corpus.py makes"
python3 scripts/make-corpus.py --check

stage "core: fragment goldens (serial = parallel), regressions, fuzz regressions"
cargo test -p shardkit --features parallel --test goldens --test regressions --test fuzz_regressions
cargo test -p shardkit-io --test fuzz_regressions

stage "corpus through the library and the CLI"
cargo test -p shardkit-cli --test corpus

stage "10 million triangles (library and CLI; time and peak memory)"
cargo test --release -p shardkit-cli --test huge_mesh -- --ignored --nocapture

stage "physics golden (enhanced-determinism; serial and parallel fracture) and a short soak"
cargo test -p shardkit-rapier --features enhanced-determinism --test goldens --test soak -- --nocapture
cargo test -p shardkit-rapier --features enhanced-determinism,parallel --test goldens

stage "wasm: fragment goldens and the corpus in Node"
SKIP_CHROMIUM=1 ./scripts/setup-web.sh
./scripts/build-web.sh
(cd web/shardkit && node --test test/goldens.test.mjs test/corpus.test.mjs)

if [ "$fuzz_seconds" -gt 0 ]; then
  stage "fuzz: every target for ${fuzz_seconds} s"
  ./scripts/fuzz.sh "$fuzz_seconds"
fi
stage "robustness checks passed"
