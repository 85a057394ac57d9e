#!/usr/bin/env bash
# Runs the cargo-fuzz targets in fuzz/ (issue 7), each for SECONDS, and prints the
# executions of each.
#   scripts/fuzz.sh SECONDS [TARGET...]     (default: every target; 0 replays the seeds
#                                            and past crashes only)
#   scripts/fuzz.sh --build SECONDS         only the build a pass of SECONDS would use
#                                           (scripts/test.sh and test-robustness.sh run
#                                           it beside other work, so that the pass finds
#                                           it done)
# Needs the nightly toolchain (rustup); installs cargo-fuzz 0.13.1 if it is missing. Each
# target starts from its seed corpus fuzz/corpus/<target>/ (committed, small) and grows a
# working corpus in target/fuzz-corpus/<target>/ (not committed). A crash leaves its input
# in fuzz/artifacts/<target>/ and makes this script exit 1; turn it into a named
# regression test (crates/shardkit/tests/regressions.rs) with the input kept in the repo.
# The targets run two at a time (FUZZ_JOBS, default 2): each libFuzzer process is one
# thread, and the machines CI uses have two cores.
# Environment: FUZZ_SANITIZER (default none: the targets check properties, not memory;
# address for unsafe code); SHARDKIT_FUZZ_ALL=1 takes self-intersecting solids too (any
# typed error is accepted for them, a broken piece is not). A pass of at most 60 s a target
# builds the targets at opt-level 1 (CARGO_PROFILE_RELEASE_OPT_LEVEL, unless set): on 2
# cores the build took 150 s instead of 256 s at opt-level 3, which a short pass never
# wins back in executions.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$PWD"
build_only=0
if [ "${1:-}" = "--build" ]; then
  build_only=1
  shift
fi
if [ $# -lt 1 ] || ! [[ "$1" =~ ^[0-9]+$ ]] || { [ "$build_only" = 1 ] && [ $# -ne 1 ]; }; then
  echo "usage: scripts/fuzz.sh SECONDS [TARGET...] | scripts/fuzz.sh --build SECONDS" >&2
  exit 2
fi
seconds="$1"
shift
jobs="${FUZZ_JOBS:-2}"
sanitizer="${FUZZ_SANITIZER:-none}"
if [ "$seconds" -le 60 ]; then
  export CARGO_PROFILE_RELEASE_OPT_LEVEL="${CARGO_PROFILE_RELEASE_OPT_LEVEL:-1}"
fi

if ! rustup toolchain list | grep -q '^nightly'; then
  rustup toolchain install nightly --profile minimal
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  # --locked is left out: a locked dependency of cargo-fuzz may not be served here.
  # Unoptimised: it only drives cargo, and builds in half the time.
  CARGO_PROFILE_RELEASE_OPT_LEVEL=0 cargo install cargo-fuzz --version 0.13.1
fi

cd fuzz
# One build of every target: optimised, with debug assertions and overflow checks, so that
# the core's own debug checks (closed pieces after every cut) fire too.
nice cargo +nightly fuzz build --sanitizer "$sanitizer" --debug-assertions
if [ "$build_only" = 1 ]; then
  exit 0
fi
if [ $# -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list)
else
  targets=("$@")
fi

# One target's pass: its summary line in $root/target/fuzz-corpus/<target>.summary, and
# its exit status that of the fuzzer.
fuzz_target() {
  local t="$1"
  local work="$root/target/fuzz-corpus/$t"
  mkdir -p "$work" "artifacts/$t"
  local log="$root/target/fuzz-corpus/$t.log"
  # The seed corpus and the inputs of past crashes (fuzz/regressions/<target>/) are run
  # first; SECONDS = 0 runs only them.
  local dirs=("$work" "corpus/$t") limit rc
  [ -d "regressions/$t" ] && dirs+=("regressions/$t")
  if [ "$seconds" -eq 0 ]; then limit=(-runs=0); else limit=(-max_total_time="$seconds"); fi
  set +e
  nice cargo +nightly fuzz run --sanitizer "$sanitizer" --debug-assertions "$t" "${dirs[@]}" -- \
    "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 >"$log" 2>&1
  rc=$?
  set -e
  local execs
  execs=$({ grep -h 'stat::number_of_executed_units' "$log" || true; } | awk '{s += $2} END {print s + 0}')
  printf '%-18s %12s executions in %ss, exit %s\n' "$t" "$execs" "$seconds" "$rc" \
    >"$root/target/fuzz-corpus/$t.summary"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz.sh: $t failed (exit $rc); log $log:" >&2
    grep -E 'panicked|ERROR|SUMMARY|Test unit written' "$log" | head -20 >&2
  fi
  return "$rc"
}

mkdir -p "$root/target/fuzz-corpus"
status=0
running=()
for t in "${targets[@]}"; do
  rm -f "$root/target/fuzz-corpus/$t.summary"
  fuzz_target "$t" &
  running+=("$!")
  if [ "${#running[@]}" -ge "$jobs" ]; then
    wait "${running[0]}" || status=1
    running=("${running[@]:1}")
  fi
done
for pid in "${running[@]}"; do
  wait "$pid" || status=1
done
for t in "${targets[@]}"; do
  printf 'fuzz.sh: %s\n' "$(cat "$root/target/fuzz-corpus/$t.summary")"
done
exit "$status"
