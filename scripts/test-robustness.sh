#!/usr/bin/env bash
# Issue 7's checks: the bad-input corpus (library, CLI, the wasm package in Node, and the
# 10-million-triangle mesh), the determinism goldens (fragments native serial/parallel
# and wasm; the physics scene native with enhanced-determinism), the fuzz regressions,
# a short soak, and a short pass of every fuzz target.
#   scripts/test-robustness.sh              (FUZZ_SECONDS=10 per target by default)
#   scripts/test-robustness.sh --extra      only what scripts/test.sh's other runs leave
#                                           out (scripts/test.sh calls it so), less the
#                                           native serial physics golden, which the
#                                           wasm world's golden in Node stands for
# Environment: FUZZ_SECONDS (0 skips fuzzing), SHARDKIT_HUGE_TRIANGLES (default 10
# million), SHARDKIT_SOAK_STEPS (default 2000; 20000 for the full soak), CARGO_TARGET_DIR.
# Needs Python 3, Node 20 with npm, and the nightly toolchain for fuzzing; installs the
# rest (scripts/setup-web.sh, cargo-fuzz) as the other scripts do.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
fuzz_seconds="${FUZZ_SECONDS:-10}"
extra=0
if [ "${1:-}" = "--extra" ]; then
  extra=1
elif [ $# -gt 0 ]; then
  echo "usage: scripts/test-robustness.sh [--extra]" >&2
  exit 2
fi
t0=$SECONDS
stage() { echo "== $* ($((SECONDS - t0)) s so far)"; }

# The fuzz targets' build (nightly, its own target folder: about 2.5 minutes on 2 cores)
# runs beside the checks below, most of which use one core; the fuzz pass at the end
# waits for it. (scripts/test.sh has built it already, beside its own tests: then this
# build finds nothing to do.)
fuzz_build_job=
if [ "$fuzz_seconds" -gt 0 ]; then
  mkdir -p target
  ./scripts/fuzz.sh --build "$fuzz_seconds" >target/fuzz-build.log 2>&1 &
  fuzz_build_job=$!
fi

stage "corpus is what scripts/make-corpus.py makes"
python3 scripts/make-corpus.py --check
if [ -d web/shardkit/node_modules/three ]; then
  node scripts/make-real-corpus.mjs --check
else
  echo "SKIP: corpus/real not checked against scripts/make-real-corpus.mjs (run scripts/setup-web.sh for three)"
fi

# With --extra, the all-features workspace run of scripts/test.sh has run these already
# (and test-web.sh the wasm ones); the serial builds below are what it cannot run.
stage "core: fragment goldens serial (no parallel feature)"
cargo test -p shardkit --test goldens
if [ "$extra" = 0 ]; then
  stage "core: fragment goldens parallel, regressions, fuzz regressions"
  cargo test -p shardkit --features parallel --test goldens --test regressions --test fuzz_regressions
  cargo test -p shardkit-io --test fuzz_regressions

  stage "corpus through the library and the CLI"
  cargo test -p shardkit-cli --test corpus
fi

# In the test profile of the workspace build (optimised, with debug assertions), so that
# it needs no build of its own after scripts/test.sh's.
stage "10 million triangles (library and CLI; time and peak memory)"
cargo test --workspace --all-features --test huge_mesh -- --ignored --nocapture

if [ "$extra" = 0 ]; then
  # With --extra this is left out: it is a build of its own (about 3 minutes), and
  # test-web.sh's Node run checks the same golden on the wasm world, whose fracture is
  # serial and whose Rapier has enhanced-determinism.
  stage "physics golden (enhanced-determinism, serial fracture)"
  cargo test -p shardkit-rapier --features enhanced-determinism --test goldens

  stage "a short soak"
  cargo test -p shardkit-rapier --features enhanced-determinism --test soak -- --nocapture

  stage "physics golden (enhanced-determinism, parallel fracture)"
  cargo test -p shardkit-rapier --features enhanced-determinism,parallel --test goldens

  stage "wasm: fragment and physics goldens and the corpus in Node"
  SKIP_CHROMIUM=1 ./scripts/setup-web.sh
  ./scripts/build-web.sh
  (cd web/shardkit && node --test test/goldens.test.mjs test/corpus.test.mjs)
fi

if [ "$fuzz_seconds" -gt 0 ]; then
  stage "fuzz: every target for ${fuzz_seconds} s (its build began at the start)"
  if ! wait "$fuzz_build_job"; then
    cat target/fuzz-build.log >&2
    echo "test-robustness.sh: the fuzz targets' build failed (log above)" >&2
    exit 1
  fi
  tail -n 1 target/fuzz-build.log
  ./scripts/fuzz.sh "$fuzz_seconds"
fi
stage "robustness checks passed"
