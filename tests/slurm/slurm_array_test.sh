#!/usr/bin/env bash
# End-to-end test of scripts/slurm on a private single-node Slurm cluster.
#   tests/slurm/slurm_array_test.sh BENCH SOURCE_DIR
# Starts slurmctld and slurmd with their own slurm.conf, ports, spool, state and log
# directories in a temporary folder (and a munged of its own, with the system's key, when no
# munged answers on the system socket), submits a shortened beam study through
# scripts/slurm/submit.sh, waits for the array and the merge job, and compares the merged
# database with an unsharded run. Then it resubmits single tasks with plain
# `sbatch --array=...` as the scripts document and checks that they ran their own shard.
# Everything it started is stopped and the folder removed however it ends.
# Exit 0: passed; 1: a check failed; 77: skipped (Slurm or munge binaries missing).
set -uo pipefail

if [ "$#" -ne 2 ]; then
  echo "usage: $0 BENCH SOURCE_DIR" >&2
  exit 2
fi
bench="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
src="$(cd "$2" && pwd)"
shards=4

PATH="$PATH:/usr/sbin:/sbin"  # the daemons, outside a user's PATH on Debian
missing=()
for tool in slurmctld slurmd sbatch squeue scontrol sinfo munged munge unmunge sqlite3; do
  command -v "$tool" > /dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "SKIP: not installed: ${missing[*]} (Debian: slurmctld slurmd slurm-client munge sqlite3;" \
       "scripts/setup.sh installs them)"
  exit 77
fi

start_s=$SECONDS
tmp="$(mktemp -d "${TMPDIR:-/tmp}/wb_slurm.XXXXXX")"
chmod 755 "$tmp"  # munged wants every directory above its socket searchable by all
munged_pid_file=""
failures=0

log() { echo "[$((SECONDS - start_s))s] $*"; }
check() {  # check NAME COMMAND...: runs the command, reports PASS or FAIL
  local name="$1"
  shift
  if "$@"; then
    echo "PASS: $name"
  else
    echo "FAIL: $name"
    failures=$((failures + 1))
  fi
}

stop_daemons() {  # stops the daemons whose pids are in files $@, SIGKILL after 10 s
  local f pids=()
  for f in "$@"; do
    local pid
    pid="$(cat "$f" 2> /dev/null)"
    if [ -n "$pid" ] && kill "$pid" 2> /dev/null; then pids+=("$pid"); fi
  done
  for _ in $(seq 100); do
    local alive=0 p
    for p in "${pids[@]}"; do kill -0 "$p" 2> /dev/null && alive=1; done
    [ "$alive" -eq 0 ] && return 0
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null; done
  return 0
}

cleanup() {
  local rc=$?
  if [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --user="$(id -un)" 2> /dev/null || true
  fi
  stop_daemons "$tmp/slurmd.pid" "$tmp/slurmctld.pid"
  # slurmstepd of a job that did not end (only after a failure)
  local d
  for d in /proc/[0-9]*; do
    if grep -qs slurmstepd "$d/cmdline" && grep -qs "$tmp" "$d/environ"; then
      kill -9 "${d#/proc/}" 2> /dev/null
    fi
  done
  [ -n "$munged_pid_file" ] && stop_daemons "$munged_pid_file"
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$tmp"/log/*.log "$tmp"/work/results/*.log; do
      [ -f "$f" ] || continue
      echo "----- $f (last 30 lines)"
      tail -n 30 "$f"
    done
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# --- munge: the system daemon when it answers, otherwise our own with the system's key
mkdir -p "$tmp"/{munge,munge-key,log,state,spool,node-tmp,work}
chmod 755 "$tmp/munge"
chmod 700 "$tmp/munge-key"
auth_info=""
if munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
  log "munge: the system's munged answers"
else
  key="$tmp/munge-key/munge.key"
  if [ -r /etc/munge/munge.key ]; then
    cp /etc/munge/munge.key "$key"
  else  # not root: a key of our own (only this test's daemons use it)
    head -c 1024 /dev/urandom > "$key"
  fi
  chmod 600 "$key"
  socket="$tmp/munge/munge.socket"
  munged_pid_file="$tmp/munge/munged.pid"
  if ! munged --socket="$socket" --key-file="$key" --pid-file="$munged_pid_file" \
      --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge-key/munged.seed"; then
    echo "FAIL: munged did not start"
    exit 1
  fi
  if ! munge -n -S "$socket" | unmunge -S "$socket" > /dev/null; then
    echo "FAIL: our munged does not answer on $socket"
    exit 1
  fi
  auth_info="AuthInfo=socket=$socket"
  log "munge: started munged on $socket"
fi

# --- two free TCP ports (not in /proc/net/tcp*), slurm.conf, daemons
used_ports() {
  cat /proc/net/tcp /proc/net/tcp6 2> /dev/null | awk 'NR > 1 { split($2, a, ":"); print a[2] }' |
    while read -r hex; do [ -n "$hex" ] && echo $((16#$hex)); done | sort -u
}
ports=()
used="$(used_ports)"
while [ ${#ports[@]} -lt 2 ]; do
  p=$((20000 + RANDOM % 40000))
  if ! grep -qx "$p" <<< "$used" && [[ " ${ports[*]-} " != *" $p "* ]]; then ports+=("$p"); fi
done
user="$(id -un)"
node_line="$(slurmd -C | head -n 1)"  # NodeName=host CPUs=... RealMemory=... of this machine
cpus="$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<< "$node_line")"
memory="$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<< "$node_line")"
host="$(hostname -s)"
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" << EOF
# Private single-node cluster of tests/slurm/slurm_array_test.sh
ClusterName=wbtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
$auth_info
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
InactiveLimit=0
KillWait=5
MinJobAge=600
Waittime=0
NodeName=wbnode NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=wbtest Nodes=wbnode Default=YES MaxTime=INFINITE State=UP
EOF
if ! slurmctld -i -f "$SLURM_CONF"; then echo "FAIL: slurmctld did not start"; exit 1; fi
if ! slurmd -N wbnode -f "$SLURM_CONF"; then echo "FAIL: slurmd did not start"; exit 1; fi
state=""
for _ in $(seq 100); do
  state="$(sinfo -h -n wbnode -o %T 2> /dev/null)"
  [ "$state" = "idle" ] && break
  sleep 0.2
done
if [ "$state" != "idle" ]; then
  echo "FAIL: node wbnode is '$state', not idle, after 20 s"
  exit 1
fi
log "slurm: slurmctld :${ports[0]}, slurmd :${ports[1]}, node wbnode ($cpus CPUs, $memory MB) idle"

# --- the experiment (15 cells, well under a second), its unsharded run
cd "$tmp/work" || exit 1
cat > tiny_beam.toml << 'EOF'
name = "tiny_beam"
description = "Slurm test: a shortened beam study"
database = "results/results.db"
seeds = [1]
methods = ["pm", "pinv", "nonsqueezing"]

[[scenes]]
id = "beam"
label = "sweep"
[scenes.params]
duration_s = 0.2
dt_s = 0.01
[scenes.paired]
m_star_min_kg = [1.0, 2.0]
m_star_max_kg = [1.0, 2.0]
[scenes.sweep]
alpha_peak = [0.5, 1.0]

[[scenes]]
id = "beam"
label = "squeeze"
[scenes.params]
duration_s = 0.2
dt_s = 0.01
squeeze_N = 2.0
opposing_torque_Nm = 0.5

[series]
every = 1
EOF
if ! "$bench" run tiny_beam.toml --db "$tmp/unsharded.db" --format none --progress none \
    2> "$tmp/unsharded.log"; then
  cat "$tmp/unsharded.log"
  echo "FAIL: the unsharded run failed"
  exit 1
fi
# Databases a previous array left on the node under a name shared by every array and user
# (another study's cells): a task must never pick them up.
export TMPDIR="$tmp/node-tmp"
"$bench" run tiny_beam.toml --set 'scenes[1].params.squeeze_N=7.0' --db "$tmp/stale.db" \
    --format none --progress none 2> /dev/null
for ((i = 0; i < shards; i++)); do cp "$tmp/stale.db" "$TMPDIR/beam-$i.db"; done
node_files() { (cd "$TMPDIR" && find . -type f -exec sha256sum {} + | sort); }
stale_files="$(node_files)"
log "unsharded run: $(sqlite3 "$tmp/unsharded.db" 'SELECT COUNT(*) FROM cells') cells"

wait_for_jobs() {  # wait_for_jobs ID...: until squeue lists none of them (120 s at most)
  local ids
  ids="$(IFS=,; echo "$*")"
  local deadline=$((SECONDS + 120))
  while [ "$SECONDS" -lt "$deadline" ]; do
    local queued
    queued="$(squeue -h -j "$ids" -o '%i %r' 2> /dev/null)"
    if [ -z "$queued" ]; then take_snapshot; return 0; fi
    if grep -q DependencyNeverSatisfied <<< "$queued"; then
      echo "  waiting for a dependency that can no longer be satisfied: $queued"
      take_snapshot
      return 1
    fi
    sleep 0.2
  done
  echo "jobs $ids still queued after 120 s:"
  squeue -j "$ids"
  return 1
}
jobs_snapshot=""
take_snapshot() { jobs_snapshot="$(scontrol -o show job 2> /dev/null)"; }
job_field() {  # job_field JOB|ARRAY_TASK FIELD: one field of the job in the last snapshot
  local line
  if [[ "$1" == *_* ]]; then
    line="$(grep -E " ArrayJobId=${1%_*} ArrayTaskId=${1#*_} " <<< "$jobs_snapshot")"
  else
    line="$(grep -E "^JobId=$1 " <<< "$jobs_snapshot")"
  fi
  tr ' ' '\n' <<< "$line" | sed -n "s/^$2=//p" | head -n 1
}
all_tasks_completed() {  # every task of array $1 (tasks $2...) COMPLETED with exit code 0:0
  local job="$1" t ok=0
  shift
  for t in "$@"; do
    local s e
    s="$(job_field "${job}_$t" JobState)"
    e="$(job_field "${job}_$t" ExitCode)"
    if [ "$s" != COMPLETED ] || [ "$e" != 0:0 ]; then
      echo "  task ${job}_$t: JobState=$s ExitCode=$e"
      ok=1
    fi
  done
  return $ok
}
same_aggregates() {  # the aggregates of $1 and $2 by cell key, bit for bit, timings aside
  local sql diff rows
  sql="ATTACH '$2' AS b;
       CREATE TEMP VIEW x AS SELECT c.cell_key, a.metric, a.value FROM main.aggregates a
         JOIN main.cells c USING (cell_id) WHERE a.metric NOT LIKE 'solve_ns%';
       CREATE TEMP VIEW y AS SELECT c.cell_key, a.metric, a.value FROM b.aggregates a
         JOIN b.cells c USING (cell_id) WHERE a.metric NOT LIKE 'solve_ns%';
       SELECT (SELECT COUNT(*) FROM (SELECT * FROM x EXCEPT SELECT * FROM y))
            + (SELECT COUNT(*) FROM (SELECT * FROM y EXCEPT SELECT * FROM x)),
              (SELECT COUNT(*) FROM x) || ' ' || (SELECT COUNT(*) FROM y);"
  read -r diff rows <<< "$(sqlite3 -separator ' ' "$1" "$sql" | tr '\n' ' ')"
  echo "  aggregates rows (merged, unsharded): $rows; rows in one and not the other: $diff"
  [ "$diff" = 0 ] && [ "${rows% *}" = "${rows#* }" ] && [ "${rows% *}" -gt 0 ]
}
shard_of() {  # the shards recorded in database $1
  sqlite3 "$1" "SELECT group_concat(s, ' ') FROM
                  (SELECT DISTINCT shard_index || '/' || shard_count AS s FROM experiments)"
}

# --- submit.sh: the array and the merge job after it, with the default BENCH as in a checkout
mkdir -p build/release
ln -s "$bench" build/release/bench
# --hold (passed to both sbatch calls) keeps the jobs queued until the dependency is checked.
log "submit: $src/scripts/slurm/submit.sh tiny_beam.toml $shards --cpus-per-task=1 --hold"
if ! out="$("$src/scripts/slurm/submit.sh" tiny_beam.toml "$shards" --cpus-per-task=1 --hold \
    2>&1)"; then
  echo "$out"
  echo "FAIL: submit.sh failed"
  exit 1
fi
echo "$out" | sed 's/^/  /'
array_id="$(sed -n 's/^array job \([0-9]*\): .*/\1/p' <<< "$out")"
merge_id="$(sed -n 's/^merge job \([0-9]*\): .*/\1/p' <<< "$out")"
if [ -z "$array_id" ] || [ -z "$merge_id" ]; then
  echo "FAIL: no job ids in submit.sh's output"
  exit 1
fi
take_snapshot
check "merge job $merge_id depends on afterok of the array $array_id" \
  grep -q "^afterok:${array_id}_\*" <<< "$(job_field "$merge_id" Dependency)"
scontrol release "$array_id" "$merge_id"
wait_for_jobs "$array_id" || { echo "FAIL: the array did not finish"; exit 1; }
log "array job done"

# 6: the log directory exists when Slurm opens the logs, in a tree that had no results/
check "every task of array $array_id COMPLETED with exit code 0:0" \
  all_tasks_completed "$array_id" $(seq 0 $((shards - 1)))
wait_for_jobs "$merge_id" || { echo "FAIL: the merge job did not run"; exit 1; }
log "merge job done"
logs_ok() {
  local t
  for ((t = 0; t < shards; t++)); do
    grep -qs "copied to results/shards/tiny_beam/shard-$t-of-$shards.db" \
      "results/wrenchbench-tiny_beam-${array_id}_$t.log" || return 1
  done
}
check "every task wrote its log results/wrenchbench-tiny_beam-${array_id}_i.log" logs_ok

# 7: the merge job ran after the array, and its database equals the unsharded run
check "merge job $merge_id COMPLETED with exit code 0:0" \
  test "$(job_field "$merge_id" JobState) $(job_field "$merge_id" ExitCode)" = "COMPLETED 0:0"
merge_after_tasks() {
  local start t end
  start="$(job_field "$merge_id" StartTime)"
  for ((t = 0; t < shards; t++)); do
    end="$(job_field "${array_id}_$t" EndTime)"
    [[ "$start" > "$end" || "$start" == "$end" ]] || return 1
  done
}
check "merge job started after every task ended" merge_after_tasks
check "merged results/results.db has the aggregates of the unsharded run" \
  same_aggregates results/results.db "$tmp/unsharded.db"
check "merged results/results.db has the cells of the unsharded run" test \
  "$(sqlite3 results/results.db 'SELECT COUNT(*) FROM cells')" = \
  "$(sqlite3 "$tmp/unsharded.db" 'SELECT COUNT(*) FROM cells')"

# 8 and 9: each shard ran i/N, into a node-local file named by user and job, removed after
local_names_ok() {
  local t
  for ((t = 0; t < shards; t++)); do
    grep -qs "into $TMPDIR/wrenchbench-$user-${array_id}_$t.db" \
      "results/wrenchbench-tiny_beam-${array_id}_$t.log" || return 1
  done
}
check "each task's local database is named by user, array job and task" local_names_ok
shards_ok() {
  local t
  for ((t = 0; t < shards; t++)); do
    [ "$(shard_of "results/shards/tiny_beam/shard-$t-of-$shards.db")" = "$t/$shards" ] || return 1
  done
}
check "shard-i-of-$shards.db records shard i/$shards" shards_ok
check "TMPDIR holds only the files there before, unchanged (no local database left)" \
  test "$(node_files)" = "$stale_files"

# --- resubmission as documented: task 3 failed (its database is gone), task 2 is rerun
shard3="results/shards/tiny_beam/shard-3-of-$shards.db"
sqlite3 "$shard3" 'SELECT cell_key FROM cells ORDER BY 1' > "$tmp/shard3.keys"
rm -f "$shard3"
cmd=(sbatch --parsable --array=2,3 --cpus-per-task=1 "$src/scripts/slurm/array.sbatch")
log "resubmit: EXPERIMENT=tiny_beam.toml SHARDS=$shards ${cmd[*]}"
resubmit_id="$(EXPERIMENT=tiny_beam.toml SHARDS=$shards "${cmd[@]}")"
resubmit_id="${resubmit_id%%;*}"
wait_for_jobs "$resubmit_id" || { echo "FAIL: the resubmitted tasks did not finish"; exit 1; }
check "resubmitted tasks ${resubmit_id}_2, _3 COMPLETED with exit code 0:0" \
  all_tasks_completed "$resubmit_id" 2 3
check "resubmitted task 3 ran shard 3/$shards (recorded: $(shard_of "$shard3" 2> /dev/null))" \
  test "$(shard_of "$shard3")" = "3/$shards"
check "resubmitted task 3 computed the cells of shard 3/$shards, no more" \
  test "$(sqlite3 "$shard3" 'SELECT cell_key FROM cells ORDER BY 1')" = "$(cat "$tmp/shard3.keys")"
check "resubmitted task 2 resumed from its shard file and computed nothing" \
  grep -q "computed 0 cells, [1-9][0-9]* already stored" "results/wrenchbench-${resubmit_id}_2.log"
check "TMPDIR holds only the files there before, unchanged, after the resubmission" \
  test "$(node_files)" = "$stale_files"
remerge_id="$(EXPERIMENT=tiny_beam.toml SHARDS=$shards sbatch --parsable \
  "$src/scripts/slurm/merge.sbatch")"
remerge_id="${remerge_id%%;*}"
wait_for_jobs "$remerge_id" || { echo "FAIL: the second merge did not finish"; exit 1; }
check "merging again (sbatch merge.sbatch) keeps the aggregates of the unsharded run" \
  same_aggregates results/results.db "$tmp/unsharded.db"

log "done: $failures failed check(s)"
[ "$failures" -eq 0 ]
