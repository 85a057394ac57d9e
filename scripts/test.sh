#!/usr/bin/env bash
# Runs every test of the workspace. Needs the Rust toolchains (stable; nightly for the fuzz
# pass), Python 3 (with venv) and Node 20; the scripts install the rest (crates, npm
# packages, the wasm target, wasm-bindgen-cli, cargo-fuzz, Python packages in a venv,
# Debian's chromium and blender). The built-in meshes are in the repository.
# Tests that read ../shared/meshes skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
# Debian's chromium and blender download and unpack while cargo builds; the scripts that
# need them wait for this job (each would install what is still missing itself).
mkdir -p target
./scripts/setup-debian.sh chromium blender python3-numpy >target/setup-debian.log 2>&1 &
debian_job=$!
wait_for_debian() {
  if ! wait "$debian_job"; then
    cat target/setup-debian.log >&2
    echo "test.sh: scripts/setup-debian.sh failed (log above)" >&2
    exit 1
  fi
}
# Every feature on, so that the core's `parallel` and `hulls` code is tested too; then the
# core alone with none, as the wasm build uses it. `--tests` (not `--all-targets`) leaves
# out the unit-test builds of the targets that have no unit tests (`test = false`: the
# CLI and benchmark binaries, the Rapier layer's library); benches build and run in test
# mode as well. The one example (shardkit-wasm's native_fracture) has no test: clippy's
# `--all-targets` checks that it compiles, so the test build leaves it out.
# Each part says when it starts, so that a log shows where the time goes.
part() { echo "== test.sh: $* (at ${SECONDS} s)"; }
fuzz_seconds="${FUZZ_SECONDS:-5}"
part "workspace tests, every feature"
cargo test --workspace --all-features --tests --benches --no-run "$@"
# The fuzz targets' build (nightly, in fuzz/target: about 2.5 minutes of both cores) runs
# from here at low priority, beside the test runs below, which leave a core idle about
# half the time; the web tests wait for what is left of it, as the browser tests are
# slowed by a build beside them.
fuzz_build_job=
if [ "$fuzz_seconds" -gt 0 ]; then
  nice ./scripts/fuzz.sh --build "$fuzz_seconds" >target/fuzz-build-early.log 2>&1 &
  fuzz_build_job=$!
fi
cargo test --workspace --all-features --tests --benches "$@"
part "the core without features"
cargo test -p shardkit --no-default-features --lib
part "doc tests"
cargo test --workspace --doc --all-features
wait_for_debian
part "glTF files in three.js"
./scripts/test-gltf.sh
part "the fuzz targets' build, begun beside the tests"
if [ -n "$fuzz_build_job" ] && ! wait "$fuzz_build_job"; then
  cat target/fuzz-build-early.log >&2
  echo "test.sh: the fuzz targets' build failed (log above)" >&2
  exit 1
fi
part "the npm package and the demo"
./scripts/test-web.sh
# The Python package (pytest) and the Blender add-on (headless Blender), beside issue 7's
# checks that the runs above leave out (serial goldens, 10 million triangles on one core,
# a short pass of every fuzz target: nightly, 5 s each unless FUZZ_SECONDS says). The
# Python log is printed when both are done.
part "Python and Blender (log: target/test-python.log), beside the robustness checks"
./scripts/test-python.sh >target/test-python.log 2>&1 &
python_job=$!
robustness_status=0
FUZZ_SECONDS="$fuzz_seconds" ./scripts/test-robustness.sh --extra || robustness_status=$?
part "Python and Blender: the result"
python_status=0
wait "$python_job" || python_status=$?
cat target/test-python.log
if [ "$python_status" -ne 0 ]; then
  echo "test.sh: the Python and Blender tests failed (log above)" >&2
fi
if [ "$robustness_status" -ne 0 ]; then
  echo "test.sh: the robustness checks failed (scripts/test-robustness.sh, above the Python log)" >&2
fi
if [ "$python_status" -ne 0 ] || [ "$robustness_status" -ne 0 ]; then
  exit 1
fi
part "every test passed"
