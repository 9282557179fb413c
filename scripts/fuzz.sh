#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, clang-14 with ASan+UBSan) and fuzzes each parser
# for a bounded time. New interesting inputs are merged into tests/fuzz/corpus/<target>/, which
# the test suite replays in every build; crashes are written to build/fuzz/crashes/<target>/ —
# fix them, then copy the reproducer into the corpus so it stays a regression test.
# UBSan reports abort the run like ASan's (the build recovers from them by default, which would
# only print them). The kept corpus takes only inputs that reach new edges (hit counts ignored);
# the full working corpus, with hit-count coverage, stays in build/fuzz/corpus/<target>/.
# Usage: scripts/fuzz.sh [seconds-per-target, default 120]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-120}"
if ! command -v clang++-14 >/dev/null 2>&1; then
  echo "fuzz: needs clang-14 and libclang-rt-14-dev (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 1
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:${UBSAN_OPTIONS}}"
status=0
for target in decompose_json recording_csv grasp_description experiment_toml; do
  exe="build/fuzz/tests/fuzz/fuzz_${target//_/}"
  corpus="tests/fuzz/corpus/${target}"
  work="build/fuzz/corpus/${target}"
  crashes="build/fuzz/crashes/${target}"
  mkdir -p "$work" "$crashes"
  echo "fuzz: ${target} for ${seconds} s"
  if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
       -artifact_prefix="${crashes}/" -print_final_stats=1 "$work" "$corpus" \
       2> "build/fuzz/${target}.log"; then
    echo "fuzz: ${target} FOUND A CRASH; see build/fuzz/${target}.log and ${crashes}/" >&2
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build/fuzz/${target}.log" || true
  # Keep the corpus small: merge only inputs that reach new edges.
  "$exe" -merge=1 -use_counters=0 -artifact_prefix="${crashes}/" "$corpus" "$work" \
    2>/dev/null >/dev/null || true
done
exit $status
