#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, clang-14 with ASan+UBSan) and fuzzes each target
# for a time budget and/or a fixed number of executions. See --help.
set -euo pipefail
cd "$(dirname "$0")/.."

all_targets=(decompose_json recording_csv grasp_description experiment_toml experiment_planning
             analyze_recording)

usage() {
  cat <<EOF
Usage: scripts/fuzz.sh [options] [target...]

Fuzzes the given targets (default: all) one after the other with libFuzzer, ASan and UBSan
(preset \`fuzz\`, clang-14). Run long campaigns under \`nice -n 19\`.

Targets:
  decompose_json       bench decompose JSON Lines, every fast method on each parsed problem
  recording_csv        recording CSV parsing and processing against a fixed grasp description
  grasp_description    grasp description TOML
  experiment_toml      experiment TOML (random documents)
  experiment_planning  a shipped experiment plus --set overrides, parsed, validated and planned
  analyze_recording    grasp description + recording processed, methods and measures run

Options:
  -t, --time SECONDS  time budget per target (default 120; 0 = none, needs --runs)
  -r, --runs N        stop each target after N executions (with --time, whichever comes first)
  --no-build          use the fuzz executables as they are
  --no-merge          leave tests/fuzz/corpus/ as it is
  --list              print the target names
  -h, --help          this text

Resuming: each target's working corpus build/fuzz/corpus/<target>/ is kept and reused by the
next run (with tests/fuzz/corpus/<target>/ as seeds), so repeated runs continue a campaign. Each
run appends one line (date, target, executions, exec/s, edges, features, working corpus) to
build/fuzz/campaign.tsv; add up the executions there.

Kept corpus: after each target, tests/fuzz/corpus/<target>/ is rebuilt as its named seed files
(any file whose name is not a 40-digit hash; never removed) plus the smallest set of inputs of
the kept and working corpora that reaches every edge they reach (libFuzzer -merge=1, edge
coverage only, inputs up to 4096 bytes). The test suite replays it in every build.

Crashes, leaks, timeouts and UBSan reports stop the target (exit status 1); the reproducer is
written to build/fuzz/crashes/<target>/ and the log to build/fuzz/<target>.log. Fix the bug,
then copy the reproducer into tests/fuzz/corpus/<target>/ under a descriptive name so that it
stays a regression test.

Examples:
  nice -n 19 scripts/fuzz.sh --runs 1000000 --time 0 experiment_planning
  scripts/fuzz.sh --time 60
EOF
}

seconds=120
runs=-1
build=1
merge=1
targets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -t|--time) seconds="${2:?--time needs SECONDS}"; shift 2 ;;
    -r|--runs) runs="${2:?--runs needs N}"; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-merge) merge=0; shift ;;
    --list) printf '%s\n' "${all_targets[@]}"; exit 0 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "fuzz: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *)
      if [[ " ${all_targets[*]} " != *" $1 "* ]]; then
        echo "fuzz: unknown target '$1'; known: ${all_targets[*]}" >&2
        exit 2
      fi
      targets+=("$1"); shift ;;
  esac
done
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")
if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then echo "fuzz: --time needs whole seconds" >&2; exit 2; fi
if ! [[ "$runs" =~ ^-?[0-9]+$ ]]; then echo "fuzz: --runs needs a count" >&2; exit 2; fi
if [[ "$seconds" == 0 && "$runs" -lt 0 ]]; then
  echo "fuzz: --time 0 needs --runs (otherwise it never stops)" >&2
  exit 2
fi

if [[ $build == 1 ]]; then
  if ! command -v clang++-14 >/dev/null 2>&1; then
    echo "fuzz: needs clang-14 and libclang-rt-14-dev (apt-get install clang-14 libclang-rt-14-dev)" >&2
    exit 1
  fi
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
fi
# UBSan reports abort the run like ASan's (the build recovers from them by default, which would
# only print them).
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:${UBSAN_OPTIONS}}"
max_len=4096
status=0
for target in "${targets[@]}"; do
  exe="build/fuzz/tests/fuzz/fuzz_${target//_/}"
  corpus="tests/fuzz/corpus/${target}"
  work="build/fuzz/corpus/${target}"
  crashes="build/fuzz/crashes/${target}"
  log="build/fuzz/${target}.log"
  mkdir -p "$work" "$crashes" "$corpus"
  echo "fuzz: ${target}: time ${seconds} s, runs ${runs}"
  if ! "$exe" -max_total_time="$seconds" -runs="$runs" -timeout=10 -rss_limit_mb=2048 \
       -max_len="$max_len" -artifact_prefix="${crashes}/" -print_final_stats=1 \
       "$work" "$corpus" 2> "$log"; then
    echo "fuzz: ${target} FOUND A CRASH; see ${log} and ${crashes}/" >&2
    status=1
  fi
  # The last status line (#N ... cov: E ft: F corp: C/...) and the final statistics.
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  per_second=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  edges=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  features=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  working=$(find "$work" -type f | wc -l)
  echo "fuzz: ${target}: ${executed:-?} executions, ${per_second:-?} exec/s, cov ${edges:-?} edges," \
       "ft ${features:-?}, working corpus ${working} files"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$target" "${executed:-}" \
    "${per_second:-}" "${edges:-}" "${features:-}" "$working" >> build/fuzz/campaign.tsv
  if [[ $merge == 1 ]]; then
    # Named seeds first, so that the merge keeps them and adds only what they do not reach.
    fresh=$(mktemp -d build/fuzz/merge.XXXXXX)
    find "$corpus" -maxdepth 1 -type f -regextype posix-basic -not -regex '.*/[0-9a-f]\{40\}$' -exec cp {} "$fresh"/ \;
    if "$exe" -merge=1 -use_counters=0 -max_len="$max_len" -artifact_prefix="${crashes}/" \
         "$fresh" "$corpus" "$work" > "build/fuzz/${target}.merge.log" 2>&1; then
      find "$corpus" -maxdepth 1 -type f -regextype posix-basic -regex '.*/[0-9a-f]\{40\}$' -delete
      find "$fresh" -maxdepth 1 -type f -regextype posix-basic -regex '.*/[0-9a-f]\{40\}$' -exec cp {} "$corpus"/ \;
      echo "fuzz: ${target}: kept corpus $(find "$corpus" -type f | wc -l) files," \
           "$(cat "$corpus"/* | wc -c) bytes"
    else
      echo "fuzz: ${target}: merge failed, kept corpus unchanged; see build/fuzz/${target}.merge.log" >&2
      status=1
    fi
    rm -rf "$fresh"
  fi
done
exit $status
