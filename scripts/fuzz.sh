#!/usr/bin/env bash
# Runs the cargo-fuzz targets in fuzz/ (issue 7), each for SECONDS, and prints the
# executions of each.
#   scripts/fuzz.sh SECONDS [TARGET...]     (default: every target; 0 replays the seeds
#                                            and past crashes only)
# Needs the nightly toolchain (rustup); installs cargo-fuzz 0.13.1 if it is missing. Each
# target starts from its seed corpus fuzz/corpus/<target>/ (committed, small) and grows a
# working corpus in target/fuzz-corpus/<target>/ (not committed). A crash leaves its input
# in fuzz/artifacts/<target>/ and makes this script exit 1; turn it into a named
# regression test (crates/shardkit/tests/regressions.rs) with the input kept in the repo.
# Environment: FUZZ_SANITIZER (default none: the targets check properties, not memory;
# address for unsafe code); SHARDKIT_FUZZ_ALL=1 takes self-intersecting solids too (any
# typed error is accepted for them, a broken piece is not). A pass of at most 60 s a target
# builds the targets at opt-level 1 (CARGO_PROFILE_RELEASE_OPT_LEVEL, unless set): on 2
# cores the build took 150 s instead of 256 s at opt-level 3, which a short pass never
# wins back in executions.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$PWD"
if [ $# -lt 1 ] || ! [[ "$1" =~ ^[0-9]+$ ]]; then
  echo "usage: scripts/fuzz.sh SECONDS [TARGET...]" >&2
  exit 2
fi
seconds="$1"
shift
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
if [ $# -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list)
else
  targets=("$@")
fi
# One build of every target: optimised, with debug assertions and overflow checks, so that
# the core's own debug checks (closed pieces after every cut) fire too.
nice cargo +nightly fuzz build --sanitizer "$sanitizer" --debug-assertions
status=0
summary=()
for t in "${targets[@]}"; do
  work="$root/target/fuzz-corpus/$t"
  mkdir -p "$work" "artifacts/$t"
  log="$root/target/fuzz-corpus/$t.log"
  set +e
  # The seed corpus and the inputs of past crashes (fuzz/regressions/<target>/) are run
  # first; SECONDS = 0 runs only them.
  dirs=("$work" "corpus/$t")
  [ -d "regressions/$t" ] && dirs+=("regressions/$t")
  if [ "$seconds" -eq 0 ]; then limit=(-runs=0); else limit=(-max_total_time="$seconds"); fi
  nice cargo +nightly fuzz run --sanitizer "$sanitizer" --debug-assertions "$t" "${dirs[@]}" -- \
    "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -h 'stat::number_of_executed_units' "$log" | awk '{s += $2} END {print s + 0}')
  crashes=$(find "artifacts/$t" -type f -newer "$log" 2>/dev/null | wc -l)
  if [ "$rc" -ne 0 ]; then
    status=1
    echo "fuzz.sh: $t failed (exit $rc); log $log:" >&2
    grep -E 'panicked|ERROR|SUMMARY|Test unit written' "$log" | head -20 >&2
  fi
  summary+=("$(printf '%-18s %12s executions in %ss, exit %s' "$t" "$execs" "$seconds" "$rc")")
done
printf 'fuzz.sh: %s\n' "${summary[@]}"
exit "$status"
