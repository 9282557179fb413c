#!/usr/bin/env bash
# Runs every shipped study (experiments/*.toml but smoke) and `bench analyze` of the shipped
# recording with one job each, into a temporary folder, and prints opt's table per cell:
# iterations mean / max, the largest count of a cold-started sample, the warm-started samples'
# mean / max, solve time median / p95 / max (µs), fallbacks and failures, plus the
# wall time of each study. This is how the README's "opt on the shipped studies" row is
# measured; compare two builds by running it with each (--bench PATH).
#   scripts/opt_studies.sh [--bench PATH] [--studies "walker beam …"] [--keep DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bench=build/release/bench
studies="walker beam grasp scaling cooperative_arms ur5_plate"
keep=""
while [ "$#" -gt 0 ]; do
  case "$1" in
    --bench) bench="$2"; shift 2 ;;
    --studies) studies="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "opt_studies: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [ ! -x "$bench" ]; then
  echo "opt_studies: no executable '$bench' (build with: cmake --preset release && cmake --build build/release)" >&2
  exit 2
fi
dir="${keep:-$(mktemp -d)}"
mkdir -p "$dir"
[ -n "$keep" ] || trap 'rm -rf "$dir"' EXIT

query="SELECT experiment || ' ' || entry || ' ' || scenario || ' ' || replace(run, 'seed=1', '') AS cell,
  printf('%.2f / %d', MAX(CASE WHEN metric='iterations_mean' THEN value END),
                      MAX(CASE WHEN metric='iterations_max' THEN value END)) AS iterations,
  printf('%d', MAX(CASE WHEN metric='iterations_cold_max' THEN value END)) AS cold_max,
  printf('%.2f / %d', MAX(CASE WHEN metric='iterations_warm_mean' THEN value END),
                      MAX(CASE WHEN metric='iterations_warm_max' THEN value END)) AS warm,
  printf('%.1f / %.1f / %.1f', MAX(CASE WHEN metric='solve_ns_median' THEN value END) / 1e3,
         MAX(CASE WHEN metric='solve_ns_p95' THEN value END) / 1e3,
         MAX(CASE WHEN metric='solve_ns_max' THEN value END) / 1e3) AS solve_us,
  MAX(CASE WHEN metric='fallbacks' THEN value END) AS fallbacks,
  MAX(CASE WHEN metric='failures' THEN value END) AS failures
  FROM summary WHERE method LIKE 'opt%' GROUP BY experiment, entry, scenario, run"

for s in $studies; do
  start=$(date +%s.%N)
  if ! "$bench" run "experiments/$s.toml" --db "$dir/$s.db" --jobs 1 --format none \
       --progress none > "$dir/$s.log" 2>&1; then
    echo "opt_studies: bench run experiments/$s.toml failed (log: $dir/$s.log)" >&2
    exit 1
  fi
  end=$(date +%s.%N)
  awk -v s="$s" -v a="$start" -v b="$end" 'BEGIN { printf "%s: %.2f s wall\n", s, b - a }'
  "$bench" query "$query" --db "$dir/$s.db" --max-rows 0
done
"$bench" analyze experiments/data/beam_noisy.csv --grasp experiments/data/beam_noisy.toml \
  --methods opt --db "$dir/analyze.db" > "$dir/analyze.log" 2>&1
echo "analyze beam_noisy:"
"$bench" query "$query" --db "$dir/analyze.db" --max-rows 0
