#!/bin/bash
# Merges the shard databases of scripts/slurm/array.sbatch into one results database;
# scripts/slurm/submit.sh queues it with --dependency=afterok on the array. By hand:
#   EXPERIMENT=experiments/beam.toml SHARDS=8 sbatch --dependency=afterok:ARRAY_JOB_ID \
#       scripts/slurm/merge.sbatch
# Variables: EXPERIMENT, SHARDS, BENCH, SHARD_DIR as for array.sbatch, and
#   DB  the merged database (default results/results.db)
# It fails, naming them, when shards are missing; merging again adds nothing twice.
#SBATCH --job-name=wrenchbench-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:30:00
#SBATCH --output=results/%x-%j.log
set -euo pipefail

: "${EXPERIMENT:?set EXPERIMENT, e.g. EXPERIMENT=experiments/beam.toml SHARDS=8 sbatch ...}"
: "${SHARDS:?set SHARDS to the number of shards N}"
BENCH="${BENCH:-build/release/bench}"
name="$(basename "$EXPERIMENT" .toml)"
SHARD_DIR="${SHARD_DIR:-results/shards/$name}"
DB="${DB:-results/results.db}"

shards=()
missing=()
for ((i = 0; i < SHARDS; i++)); do
  f="$SHARD_DIR/shard-$i-of-$SHARDS.db"
  if [ -f "$f" ]; then shards+=("$f"); else missing+=("$i"); fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "merge.sbatch: no database for shard(s) ${missing[*]} of $SHARDS in $SHARD_DIR;" \
       "resubmit them: EXPERIMENT=$EXPERIMENT SHARDS=$SHARDS" \
       "sbatch --array=$(IFS=,; echo "${missing[*]}") scripts/slurm/array.sbatch" >&2
  exit 1
fi
mkdir -p "$(dirname "$DB")"
"$BENCH" merge "$DB" "${shards[@]}"
echo "merge.sbatch: $SHARDS shards of $EXPERIMENT merged into $DB"
