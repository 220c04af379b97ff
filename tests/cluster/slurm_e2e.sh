#!/usr/bin/env bash
# End-to-end test of docs/cluster.md on a real, single-node Slurm.
#
#   tests/cluster/slurm_e2e.sh            # from anywhere in the repository
#
# It starts a private munged, slurmctld and slurmd (configuration, state,
# sockets and logs in a temporary folder; nothing under /etc is used), takes
# the job array script and the submit commands of docs/cluster.md as written,
# scales them down (a tiny profile written here, N shards instead of 10, 1 CPU
# per task; every substitution is printed), submits them, waits for the array
# and its dependent merge job, runs the same matrix locally without sharding,
# and compares the merged records with the local ones. It stops exactly the
# daemons it started, on success and on failure.
#
# Needs: Debian's slurmctld, slurmd, slurm-client and munge (`apt-get install
# slurmctld slurmd slurm-client munge`), jq, and root (slurmd runs jobs as
# their user). CI does not run it. Outputs: results/slurm-e2e/ (records,
# shard logs, local run, transcript.txt).
#
# Environment: SLURM_E2E_SHARDS (default 3), SLURM_E2E_PORT (slurmctld port,
# default 16817; slurmd uses the next one), SLURM_E2E_TIMEOUT (seconds to wait
# for the array, default 900), SLURM_E2E_KEEP=1 keeps the daemons' folder.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"

N=${SLURM_E2E_SHARDS:-3}
PORT=${SLURM_E2E_PORT:-16817}
TIMEOUT=${SLURM_E2E_TIMEOUT:-900}
EXP=slurm-e2e
OUT="results/$EXP"
BIN=target/release/dynoflux-bench

say() { printf '%s\n' "$*" | tee -a "$OUT/transcript.txt"; }
die() { printf 'FAIL: %s\n' "$*" | tee -a "$OUT/transcript.txt" >&2; exit 1; }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo jq; do
  command -v "$tool" >/dev/null || {
    echo "missing $tool: apt-get install slurmctld slurmd slurm-client munge jq" >&2
    exit 2
  }
done
[ "$(id -u)" = 0 ] || { echo "run as root (slurmd must start jobs)" >&2; exit 2; }

rm -rf "$OUT"
mkdir -p "$OUT"
: >"$OUT/transcript.txt"

# ---------------------------------------------------------------- the binary
if [ ! -x "$BIN" ]; then
  say "building $BIN"
  nice -n 10 cargo build --release -p dynoflux-bench
fi

# ------------------------------------------------------------- the daemons
WORK=$(mktemp -d /tmp/dynoflux-slurm-e2e.XXXXXX)
chmod 700 "$WORK"
mkdir -p "$WORK/munge" "$WORK/state" "$WORK/spool" "$WORK/log"
PIDS=()   # "name:pid" of every daemon this script started
JOBS=()   # Slurm job ids this script submitted

stop_all() {
  local rc=$?
  set +e
  if [ "${#JOBS[@]}" -gt 0 ] && [ -n "${SLURM_CONF:-}" ]; then
    # Cancel whatever of ours is still queued or running, so that no
    # slurmstepd or run outlives the daemons.
    local active
    active=$(squeue -h -j "$(IFS=,; echo "${JOBS[*]}")" -o %i 2>/dev/null)
    if [ -n "$active" ]; then
      scancel "${JOBS[@]}" 2>/dev/null
      for _ in $(seq 30); do
        [ -z "$(squeue -h -j "$(IFS=,; echo "${JOBS[*]}")" -o %i 2>/dev/null)" ] && break
        sleep 1
      done
    fi
  fi
  # Stop in reverse start order: slurmd, slurmctld, munged.
  local i entry name pid
  for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
    entry=${PIDS[$i]}; name=${entry%%:*}; pid=${entry##*:}
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
      if kill -0 "$pid" 2>/dev/null; then
        echo "$name ($pid) ignored SIGTERM; SIGKILL" >&2
        kill -KILL "$pid" 2>/dev/null
      fi
    fi
    wait "$pid" 2>/dev/null
  done
  if [ "$rc" -ne 0 ] || [ "${SLURM_E2E_KEEP:-0}" = 1 ]; then
    echo "daemon logs and state kept in $WORK" >&2
  else
    rm -rf "$WORK"
  fi
  exit "$rc"
}
trap stop_all EXIT
trap 'exit 130' INT TERM

NODE=$(hostname -s)
CPUS=$(nproc)
SOCK="$WORK/munge/munge.socket"
mungekey --create --keyfile="$WORK/munge/munge.key" --force
chmod 400 "$WORK/munge/munge.key"
munged --foreground --force --socket="$SOCK" --key-file="$WORK/munge/munge.key" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/log/munged.log" \
  --seed-file="$WORK/munge/munged.seed" >"$WORK/log/munged.out" 2>&1 &
PIDS+=("munged:$!")
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.2; done
[ -S "$SOCK" ] || die "munged did not create $SOCK (see $WORK/log/munged.log)"

export SLURM_CONF="$WORK/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# Written by tests/cluster/slurm_e2e.sh: one node, no accounting, no cgroups.
ClusterName=dynoflux-e2e
SlurmctldHost=$NODE
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=3600
InactiveLimit=0
KillWait=10
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=1000 State=UNKNOWN
PartitionName=e2e Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -c -f "$SLURM_CONF" >"$WORK/log/slurmctld.out" 2>&1 &
PIDS+=("slurmctld:$!")
for _ in $(seq 50); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.2; done
scontrol ping | grep -q UP || die "slurmctld is not up (see $WORK/log/slurmctld.log)"
slurmd -D -f "$SLURM_CONF" -N "$NODE" >"$WORK/log/slurmd.out" 2>&1 &
PIDS+=("slurmd:$!")
state=
for _ in $(seq 100); do
  state=$(sinfo -h -N -n "$NODE" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || die "node $NODE is '$state', not idle (see $WORK/log/slurmd.log)"
VERSION=$(sinfo -V)
say "== $VERSION: node $NODE ($CPUS CPUs) up; daemons: ${PIDS[*]}"

# ----------------------------------------------------- the tiny experiment
# Runs whose first solution comes far below the 2 s limit even on a loaded
# machine (t_1 at most 0.6 s at a load of 12 on 2 cores), so that every run
# is solved both on the cluster and locally. ST-Db-RRT's first batch of
# 12 000 samples alone takes 1.3 to 1.9 s at that load: its outcome at 2 s
# would depend on the load, so it is left out.
PROFILE="$WORK/$EXP.toml"
cat >"$PROFILE" <<'EOF'
name = "slurm-e2e"
description = "tests/cluster/slurm_e2e.sh: 2 scenarios x 2 planners x 2 seeds, 2 s, first solution"
scenarios = ["scenarios/unicycle1/revolving_door.toml", "scenarios/unicycle1/double_moving_windows.toml"]
planners = ["naive-db-rrt", "kist"]
runs = 2
time_limit = 2.0
stop_at_first_solution = true
EOF
TOTAL=$("$BIN" run --profile "$PROFILE" --root . --dry-run | sed -n 's/.* = \([0-9]*\) runs.*/\1/p')
[ -n "$TOTAL" ] || die "cannot read the matrix size from --dry-run"

# ------------------------------- docs/cluster.md's two blocks, scaled down
# The job script is the fenced block that starts with `#!/bin/bash`, the
# submission the block that starts with `mkdir -p logs`.
block() {
  awk -v first="$1" '
    /^```/ { if (inside) exit; fence = 1; next }
    fence { fence = 0; if ($0 == first) inside = 1 }
    inside { print }
  ' docs/cluster.md
}
block '#!/bin/bash' >"$WORK/doc.sbatch"
block 'mkdir -p logs' >"$WORK/doc.submit"
[ -s "$WORK/doc.sbatch" ] || die "docs/cluster.md: no fenced block starting with #!/bin/bash"
[ -s "$WORK/doc.submit" ] || die "docs/cluster.md: no fenced block starting with mkdir -p logs"

# pattern|replacement|why (sed -E, '#' as the delimiter); each must match.
SUBS=(
  "--array=1-10|--array=1-$N|$N array tasks"
  "^N=10$|N=$N|$N shards"
  "of10\\.jsonl|of$N.jsonl|the shards' file names"
  "--cpus-per-task=16|--cpus-per-task=1|1 CPU per task (2 tasks at a time on 2 CPUs)"
  "--mem=32G|--mem=200M|the node has RealMemory=1000"
  "--time=01:30:00|--time=00:10:00|a 2 s profile"
  "--profile paper|--profile $PROFILE|the tiny profile"
  "results/paper/|$OUT/|its experiment name"
  "logs/|$OUT/logs/|logs beside the records, not in the repository root"
  "mkdir -p logs|mkdir -p $OUT/logs|same"
  "bench-paper\\.sbatch|$WORK/bench-paper.sbatch|the script file"
)
cp "$WORK/doc.sbatch" "$WORK/bench-paper.sbatch"
cp "$WORK/doc.submit" "$WORK/submit.sh"
say "== docs/cluster.md, scaled down:"
for s in "${SUBS[@]}"; do
  IFS='|' read -r pat rep why <<<"$s"
  cat "$WORK/bench-paper.sbatch" "$WORK/submit.sh" | grep -Eq -- "$pat" \
    || die "docs/cluster.md changed: no match for /$pat/ (update the substitutions)"
  sed -E -i "s#$pat#$rep#g" "$WORK/bench-paper.sbatch" "$WORK/submit.sh"
  say "   /$pat/ -> $rep   ($why)"
done
say "   everything else as written"

# ------------------------------------------------------------- submission
t0=$(now)
# The documented commands, with `jid` printed so that we know the array.
# shellcheck disable=SC2016  # ${jid} expands in submit.sh, not here
printf '\necho "array job: ${jid}"\n' >>"$WORK/submit.sh"
bash -euo pipefail "$WORK/submit.sh" >"$WORK/submit.out" 2>&1 || {
  cat "$WORK/submit.out" >&2
  die "the documented submission failed"
}
ARRAY=$(sed -n 's/^array job: \([0-9]*\).*/\1/p' "$WORK/submit.out")
MERGE=$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$WORK/submit.out")
if [ -z "$ARRAY" ] || [ -z "$MERGE" ]; then
  cat "$WORK/submit.out" >&2
  die "no job ids in the sbatch output"
fi
JOBS=("$ARRAY" "$MERGE")
say "== submitted: array job $ARRAY ($N tasks), merge job $MERGE (afterok:$ARRAY); $TOTAL runs in the matrix"

# Wait until squeue shows neither job as pending or running.
ACTIVE=PENDING,CONFIGURING,RUNNING,COMPLETING,SUSPENDED,REQUEUED,RESIZING
t_array=
while :; do
  elapsed=$(secs "$t0" "$(now)")
  left_array=$(squeue -h -j "$ARRAY" -t "$ACTIVE" -o %i)
  left_merge=$(squeue -h -j "$MERGE" -t "$ACTIVE" -o %i)
  if [ -z "$t_array" ] && [ -z "$left_array" ]; then t_array=$elapsed; fi
  [ -z "$left_array" ] && [ -z "$left_merge" ] && break
  if [ -n "$t_array" ] && squeue -h -j "$MERGE" -o %r | grep -q DependencyNeverSatisfied; then
    die "the merge job's dependency can never be satisfied: an array task failed (logs in $OUT/logs)"
  fi
  awk -v e="$elapsed" -v t="$TIMEOUT" 'BEGIN { exit !(e > t) }' && die "timeout after $TIMEOUT s"
  sleep 1
done
t_merge=$(secs "$t0" "$(now)")

# Every job must have completed with exit code 0.
scontrol -o show job "$ARRAY" >"$WORK/array.jobs"
scontrol -o show job "$MERGE" >"$WORK/merge.jobs"
tasks=$(wc -l <"$WORK/array.jobs")
[ "$tasks" -eq "$N" ] || die "the array has $tasks tasks, expected $N"
while read -r line; do
  id=$(grep -o '^JobId=[0-9]*' <<<"$line"); st=$(grep -o 'JobState=[A-Z_]*' <<<"$line")
  ec=$(grep -o ' ExitCode=[0-9:]*' <<<"$line"); task=$(grep -o 'ArrayTaskId=[0-9]*' <<<"$line" || true)
  start=$(grep -o 'StartTime=[^ ]*' <<<"$line"); end=$(grep -o 'EndTime=[^ ]*' <<<"$line")
  say "   ${id} ${task:-(merge)} ${st} ${ec# } ${start} ${end}"
  if [ "$st" != JobState=COMPLETED ] || [ "${ec# }" != ExitCode=0:0 ]; then
    die "job ${id#JobId=} did not complete cleanly"
  fi
done < <(cat "$WORK/array.jobs" "$WORK/merge.jobs")
say "== array done after $t_array s, merge done after $t_merge s (from submission)"

# ------------------------------------------------------- what the jobs wrote
records() { jq -c 'select(.schema == "dynoflux-run/1")' "$1"; }
sum=0
for k in $(seq "$N"); do
  f="$OUT/records-shard${k}of${N}.jsonl"
  [ -f "$f" ] || die "missing $f"
  n=$(records "$f" | wc -l)
  bad=$(jq -r --argjson n "$N" --argjson k "$k" 'select(.index % $n != $k - 1) | .run_id' "$f")
  [ -z "$bad" ] || die "$f holds runs of another shard: $bad"
  outcomes=$(jq -r .outcome "$f" | sort | uniq -c | awk '{printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2}')
  say "   shard $k/$N: $n records${outcomes:+ ($outcomes)}"
  sum=$((sum + n))
done
MERGED="$OUT/records.jsonl"
[ -f "$MERGED" ] || die "the merge job wrote no $MERGED"
[ -s "$OUT/summary.md" ] || die "the merge job wrote no $OUT/summary.md"
say "   merged: $(records "$MERGED" | wc -l) records from $sum shard records; summary.md $(wc -l <"$OUT/summary.md") lines"
for f in "$OUT"/logs/*; do say "   log $(basename "$f"): $(grep -c . "$f") lines"; done

# ------------------------- resubmitting one task skips what it recorded
# docs/cluster.md: "resubmitting the same array task skips the runs it
# already recorded". Task 2 again, with the same script.
RESUB_TASK=2
f="$OUT/records-shard${RESUB_TASK}of${N}.jsonl"
before=$(sha256sum <"$f")
t2=$(now)
RESUB=$(sbatch --parsable --array="$RESUB_TASK" "$WORK/bench-paper.sbatch")
RESUB=${RESUB%%;*}
JOBS+=("$RESUB")
for _ in $(seq "$TIMEOUT"); do
  [ -z "$(squeue -h -j "$RESUB" -t "$ACTIVE" -o %i)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$RESUB" -t "$ACTIVE" -o %i)" ] || die "the resubmitted task $RESUB did not end"
scontrol -o show job "$RESUB" | grep 'JobState=COMPLETED' | grep -q ' ExitCode=0:0' \
  || die "the resubmitted task $RESUB did not complete cleanly"
log="$OUT/logs/paper-${RESUB}_${RESUB_TASK}.log"
[ -f "$log" ] || die "no log $log"
grep -q "^0 runs made (0 solved, 0 errors), [0-9]* skipped as already recorded" "$log" \
  || { cat "$log" >&2; die "the resubmitted task made runs again"; }
[ "$(sha256sum <"$f")" = "$before" ] || die "the resubmitted task changed $f"
say "== resubmitted task $RESUB_TASK as job $RESUB: $(grep -o '[0-9]* skipped as already recorded' "$log"), $f unchanged ($(secs "$t2" "$(now)") s)"

# ------------------------------------------------------ the same, locally
say "== the same matrix locally, unsharded (--jobs $CPUS)"
t1=$(now)
"$BIN" run --profile "$PROFILE" --root . --out "$OUT/local" --jobs "$CPUS" \
  --no-progress-bar --no-summary 2>"$OUT/local.log"
say "   local: $(records "$OUT/local/records.jsonl" | wc -l) records in $(secs "$t1" "$(now)") s"

# ----------------------------------------------------------------- compare
# Fields that must agree between two runs of one matrix: the identity of
# the run (run_id and what it is made of), its place in the matrix, its
# inputs (file hashes, parameters, primitives, limits, mode) and its outcome:
# every run of this matrix solves far below its 2 s limit, so `solved` does
# not depend on the load. Wall times, t_first, started_unix, stats and
# trajectory file names legitimately differ; costs may too (a planner's
# search can depend on time), so cost_first agreement is reported, not required.
KEY='{experiment, index, run_id, scenario, scenario_file, scenario_hash, robot, planner, config, params, tags,
      primitives, primitive_count, primitives_hash, seed, time_limit, iteration_limit, stop_at_first_solution, outcome}'
jq -c "$KEY" "$MERGED" | sort >"$WORK/merged.keys"
jq -c "$KEY" "$OUT/local/records.jsonl" | sort >"$WORK/local.keys"
ids_merged=$(jq -r .run_id "$MERGED" | sort)
ids_local=$(jq -r .run_id "$OUT/local/records.jsonl" | sort)
dup=$(uniq -d <<<"$ids_merged")
[ -z "$dup" ] || die "duplicate run ids in the merged records: $dup"
[ "$(wc -l <<<"$ids_local")" -eq "$TOTAL" ] || die "the local run has $(wc -l <<<"$ids_local") records, the matrix $TOTAL"
lost=$(comm -13 <(echo "$ids_merged") <(echo "$ids_local"))
extra=$(comm -23 <(echo "$ids_merged") <(echo "$ids_local"))
[ -z "$lost" ] || die "run ids lost on the cluster: $lost"
[ -z "$extra" ] || die "run ids only on the cluster: $extra"
[ "$sum" -eq "$TOTAL" ] || die "the shards hold $sum records, the matrix $TOTAL"
diff -u "$WORK/local.keys" "$WORK/merged.keys" >"$WORK/keys.diff" || {
  cat "$WORK/keys.diff" >&2
  echo "outcome, t_first and wall_time of every run (merged, then local):" >&2
  for f in "$MERGED" "$OUT/local/records.jsonl"; do
    jq -r '[.run_id, .outcome, .t_first, .wall_time] | @tsv' "$f" | sort >&2
  done
  die "merged and local records differ in the compared fields"
}
order=$(jq -r .index "$MERGED" | paste -sd' ')
[ "$order" = "$(seq 0 $((TOTAL - 1)) | paste -sd' ')" ] || die "merged records not in matrix order: $order"
trajs=$(jq -r 'select(.trajectory != null) | .trajectory' "$MERGED")
for t in $trajs; do [ -f "$OUT/$t" ] || die "merged record names a missing trajectory $t"; done
same_cost=$(join <(jq -r '"\(.run_id) \(.cost_first)"' "$MERGED" | sort) \
  <(jq -r '"\(.run_id) \(.cost_first)"' "$OUT/local/records.jsonl" | sort) | awk '$2 == $3' | wc -l)
say "== compared: $TOTAL run ids, none lost, no duplicates, none extra; equal in"
say "   ${KEY//[$'\n' ]/}"
say "   merged index order 0..$((TOTAL - 1)); $(wc -w <<<"$trajs") trajectories resolve"
say "   (not required) cost_first equal on $same_cost of $TOTAL run ids"
say "== OK; total $(secs "$t0" "$(now)") s; transcript: $OUT/transcript.txt"
