#!/bin/bash
# One shard of a WrenchBench experiment per task of a Slurm job array; submit it with
#   scripts/slurm/submit.sh EXPERIMENT N
# from the repository root (it also queues merge.sbatch after the array). Task i of the array
# 0..N-1 runs `bench run EXPERIMENT --shard i/N` into a database on node-local disk and copies
# it to SHARD_DIR/shard-i-of-N.db.
#
# Variables, read from the environment sbatch was called in:
#   EXPERIMENT  experiment file, e.g. experiments/beam.toml                        (required)
#   SHARDS      N, the number of shards; the array must be a subset of 0..N-1       (required)
#   BENCH       the bench binary                        (default build/release/bench)
#   SHARD_DIR   where shard databases are kept  (default results/shards/<file name without .toml>)
# The shard comes from SHARDS and the task id only: a task resubmitted alone sees
# SLURM_ARRAY_TASK_MIN = its id and SLURM_ARRAY_TASK_COUNT = 1, which say nothing about N.
#
# What resumes: a task that finds SHARD_DIR/shard-i-of-N.db (a finished or an interrupted
# earlier attempt) starts from a copy of it, and `bench run` computes only the cells that file
# lacks. On SIGTERM (scancel, time limit, pre-emption) bench stops after the cells in progress
# and the cells finished so far are copied back. What does not resume: cells in progress when
# the task stopped, and everything of a task killed outright (SIGKILL, node failure) since its
# last copy-back; the node-local file is always removed, never reused by a later job.
#
# Resubmit task 3 of an 8-shard run (same variables as the first submission):
#   EXPERIMENT=experiments/beam.toml SHARDS=8 sbatch --array=3 scripts/slurm/array.sbatch
#SBATCH --job-name=wrenchbench
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=00:30:00
# Slurm opens the log before the script runs: results/ exists in every checkout.
#SBATCH --output=results/%x-%A_%a.log
set -euo pipefail

: "${EXPERIMENT:?set EXPERIMENT, e.g. EXPERIMENT=experiments/beam.toml SHARDS=8 sbatch ...}"
: "${SHARDS:?set SHARDS to the number of shards N (the array runs 0..N-1)}"
: "${SLURM_ARRAY_TASK_ID:?not a job array task: submit with sbatch --array=0-$((SHARDS - 1))}"
BENCH="${BENCH:-build/release/bench}"
name="$(basename "$EXPERIMENT" .toml)"
SHARD_DIR="${SHARD_DIR:-results/shards/$name}"
task="$SLURM_ARRAY_TASK_ID"
if ! [[ "$SHARDS" =~ ^[1-9][0-9]*$ ]] || [ "$task" -ge "$SHARDS" ]; then
  echo "array.sbatch: task $task is not a shard of SHARDS=$SHARDS (tasks are 0..SHARDS-1)" >&2
  exit 2
fi

mkdir -p "$SHARD_DIR"
shard_db="$SHARD_DIR/shard-$task-of-$SHARDS.db"
# Node-local, unique per user, array job and task; removed however the script ends.
local_db="${TMPDIR:-/tmp}/wrenchbench-${USER:-$(id -un)}-${SLURM_ARRAY_JOB_ID}_${task}.db"
cleanup() { rm -f "$local_db" "$local_db-wal" "$local_db-shm" "$local_db-journal"; }
trap cleanup EXIT
cleanup
if [ -f "$shard_db" ]; then
  cp "$shard_db" "$local_db"
  echo "array.sbatch: resuming from $shard_db"
fi
echo "array.sbatch: shard $task/$SHARDS of $EXPERIMENT on $(hostname) into $local_db"

# At the time limit, scancel or pre-emption Slurm sends SIGTERM to every process of the job:
# bench then stops after the cells in progress; this script waits for it and copies back.
trap 'echo "array.sbatch: SIGTERM: waiting for bench to stop" >&2' TERM INT
status=0
"$BENCH" run "$EXPERIMENT" --shard "$task/$SHARDS" --db "$local_db" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --progress lines --format none &
bench_pid=$!
while :; do
  code=0
  wait "$bench_pid" || code=$?
  if ! kill -0 "$bench_pid" 2>/dev/null; then status=$code; break; fi
done

# Copy back under a temporary name, then rename: the shard file is never half written.
if [ -f "$local_db" ]; then
  cp "$local_db" "$shard_db.part.$SLURM_JOB_ID"
  mv -f "$shard_db.part.$SLURM_JOB_ID" "$shard_db"
  echo "array.sbatch: copied to $shard_db"
fi
exit "$status"
