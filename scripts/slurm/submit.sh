#!/usr/bin/env bash
# Runs a WrenchBench experiment as a Slurm job array of N shards and merges the shards when
# every task has succeeded. From the repository root:
#   scripts/slurm/submit.sh experiments/beam.toml 8 [SBATCH OPTIONS...]
# Options after N go to both sbatch calls (e.g. --partition=short --account=me). Variables
# BENCH, SHARD_DIR and DB are passed on (see array.sbatch and merge.sbatch). Prints the job ids.
set -euo pipefail
usage="usage: scripts/slurm/submit.sh EXPERIMENT N [SBATCH OPTIONS...]   (N shards, N >= 1)"
if [ "$#" -lt 2 ]; then echo "$usage" >&2; exit 2; fi
experiment="$1"
shards="$2"
shift 2
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "submit.sh: N must be a positive integer, not '$shards'" >&2
  echo "$usage" >&2
  exit 2
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bench="${BENCH:-build/release/bench}"
if [ ! -r "$experiment" ]; then echo "submit.sh: cannot read '$experiment'" >&2; exit 2; fi
if [ ! -x "$bench" ]; then
  echo "submit.sh: no bench binary at '$bench' (build it, or set BENCH=/path/to/bench)" >&2
  exit 2
fi
# The tasks check the whole experiment before running their shard; check it once here.
"$bench" run "$experiment" --dry-run --format none > /dev/null
# Slurm opens the --output files before the scripts run: their directory must exist.
mkdir -p results

export EXPERIMENT="$experiment" SHARDS="$shards" BENCH="$bench"
name="$(basename "$experiment" .toml)"
array_id="$(sbatch --parsable --array="0-$((shards - 1))" --job-name="wrenchbench-$name" \
    --export=ALL "$@" "$here/array.sbatch")"
array_id="${array_id%%;*}"  # --parsable prints "id" or "id;cluster"
echo "array job $array_id: shards 0-$((shards - 1)) of $shards," \
     "logs results/wrenchbench-$name-${array_id}_*.log"
merge_id="$(sbatch --parsable --dependency="afterok:$array_id" \
    --job-name="wrenchbench-$name-merge" --export=ALL "$@" "$here/merge.sbatch")"
merge_id="${merge_id%%;*}"
echo "merge job $merge_id: after every task succeeded," \
     "log results/wrenchbench-$name-merge-$merge_id.log"
