#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, clang-14 with ASan+UBSan) and fuzzes each parser
# for a bounded time. New interesting inputs are merged into tests/fuzz/corpus/<target>/, which
# the test suite replays in every build; crashes are written to build/fuzz/crashes/<target>/ —
# fix them, then copy the reproducer into the corpus so it stays a regression test.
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
  # Keep the corpus small: merge only inputs that add coverage.
  "$exe" -merge=1 -artifact_prefix="${crashes}/" "$corpus" "$work" 2>/dev/null >/dev/null || true
done
exit $status
