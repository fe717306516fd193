#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, running a parameter study through
# spanfe's own submission path (`spanfe study --slurm DIR --submit`):
#
#  1. a study of 48 configurations in 4 shards (a job array of 4 tasks) and its dependent
#     merge job; the merged CSV must equal a single-process run byte for byte;
#  2. the same study again, one array task cancelled mid-run (scancel JOB_INDEX) once it
#     has saved part of its rows, then requeued (scontrol requeue); the task must resume
#     from its saved rows (--resume) and the merge must again equal the single run.
#
# Needs root: installs slurm-wlm and munge from the distribution's packages if missing,
# runs munged, slurmctld and slurmd from a scratch directory (own munge socket, own ports,
# no cgroups) and stops them on every exit. Any failure exits non-zero with the logs.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BIN=$ROOT/target/release/spanfe
START=$(date +%s)
W=""
PIDS=()

say() { echo "slurm-test: $*"; }

dump_logs() {
    [ -n "$W" ] && [ -d "$W" ] || return 0
    for f in "$W"/*.log "$W"/*.out "$W"/run*/logs/*.log; do
        [ -f "$f" ] || continue
        echo "----- $f (last 40 lines)" >&2
        tail -n 40 "$f" >&2 || true
    done
    if command -v squeue >/dev/null 2>&1 && [ -n "${SLURM_CONF:-}" ]; then
        echo "----- squeue" >&2
        squeue -a -o '%.18i %.9P %.20j %.8T %.10M %R' >&2 || true
    fi
}

fail() {
    echo "slurm-test: FAIL: $*" >&2
    dump_logs
    exit 1
}

cleanup() {
    local rc=$?
    if [ -n "${SLURM_CONF:-}" ] && command -v scancel >/dev/null 2>&1; then
        scancel --quiet --user=root >/dev/null 2>&1 || true
        # let the job steps finish with the daemons still up, so none is left orphaned
        for _ in $(seq 60); do
            [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.5
        done
    fi
    # stop the daemons this script started, newest first, by their process ids
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        kill "${PIDS[i]}" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
    done
    # a job step still running would hold files of the scratch directory open: stop it
    if [ -n "$W" ]; then
        for fd in /proc/[0-9]*/fd; do
            pid=${fd#/proc/}
            pid=${pid%/fd}
            [ "$pid" = $$ ] && continue
            if ls -l "$fd" 2>/dev/null | grep -q -- "-> $W/"; then
                kill -9 "$pid" 2>/dev/null || true
            fi
        done
    fi
    if [ -n "$W" ] && [ "$rc" = 0 ]; then
        rm -rf "$W"
    elif [ -n "$W" ]; then
        echo "slurm-test: scratch kept in $W" >&2
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

[ "$(id -u)" = 0 ] || fail "needs root to install and run munged, slurmctld and slurmd"
[ -x "$BIN" ] || fail "$BIN missing: run cargo build --release first"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null || fail "apt-get update failed"
    apt-get install -y -qq slurm-wlm munge >/dev/null || fail "cannot install slurm-wlm munge"
fi
INSTALLED=$(date +%s)

W=$(mktemp -d)
chmod 700 "$W"
mkdir -p "$W/munge" "$W/state" "$W/spool"
chmod 700 "$W/munge"

# munge: a fresh key and a private socket
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$W/munge/munge.key"
munged -F --force --key-file="$W/munge/munge.key" --socket="$W/munge/munge.sock" \
    --pid-file="$W/munge/munged.pid" --log-file="$W/munged.log" \
    --seed-file="$W/munge/munged.seed" >"$W/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do [ -S "$W/munge/munge.sock" ] && break; sleep 0.1; done
[ -S "$W/munge/munge.sock" ] || fail "munged did not start"

HW=$(slurmd -C | head -n 1)
case "$HW" in NodeName=*) ;; *) fail "slurmd -C printed no node line: $HW" ;; esac
NODE=$(echo "$HW" | sed 's/^NodeName=\([^ ]*\).*/\1/')
CPUS=$(echo "$HW" | sed 's/.* CPUs=\([0-9]*\).*/\1/')
export SLURM_CONF="$W/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=spanfeci
SlurmctldHost=$NODE
AuthType=auth/munge
AuthInfo=socket=$W/munge/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobRequeue=1
KillWait=5
MinJobAge=600
InactiveLimit=0
$HW State=UNKNOWN
PartitionName=ci Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$W/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$NODE" >"$W/slurmd.out" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 120); do
    state=$(sinfo -h -n "$NODE" -o '%T' 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
[ "$state" = idle ] || fail "the node did not become idle within 60 s (state '$state')"
UP=$(date +%s)
say "cluster up: node $NODE, $CPUS CPU(s), in $((UP - INSTALLED)) s"

# the study: the Table 2.6 masses at 16 positions on the final bench with its shaker
cat >"$W/study.toml" <<EOF
model = "$ROOT/studies/bench-final-shaker.toml"
[device]
name = "mass"
position = 1.0
mass = 0.0
[[axis]]
key = "mass"
values = [0.132, 0.383, 0.649]
[[axis]]
key = "position"
from = 0.4
to = 6.4
step = 0.4
[output]
modes = [1, 2, 3, 4, 5]
mode = 4
frequency = 16.0
EOF
"$BIN" study "$W/study.toml" --output "$W/single.csv"
[ "$(grep -c . "$W/single.csv")" = 50 ] || fail "the single run has not 48 rows"

# waits (at most $2 s) until job $1 has left the queue; then every task must be COMPLETED
wait_job() {
    local id=$1 limit=$2 t=0
    while [ -n "$(squeue -h -j "$id" -o %i 2>/dev/null)" ]; do
        sleep 1
        t=$((t + 1))
        [ $t -le "$limit" ] || fail "job $id still queued after $limit s"
    done
    local states
    states=$(scontrol -o show job "$id" | grep -o 'JobState=[A-Z_]*' | sort | uniq -c)
    if echo "$states" | grep -qv 'JobState=COMPLETED'; then
        fail "job $id ended in: $(echo $states)"
    fi
}

job_id() { sed -n "s/^$1 job \([0-9]*\).*/\1/p" "$2"; }

say "1/2: 4 shards through study --slurm --submit"
"$BIN" study "$W/study.toml" --slurm "$W/run1" --shards 4 --max-running 4 \
    --cpus-per-task 1 --time 00:10:00 --submit >"$W/submit1.out"
cat "$W/submit1.out"
A1=$(job_id array "$W/submit1.out")
M1=$(job_id merge "$W/submit1.out")
[ -n "$A1" ] && [ -n "$M1" ] || fail "no job ids printed"
wait_job "$A1" 300
wait_job "$M1" 300
cmp "$W/single.csv" "$W/run1/study.csv" || fail "merged CSV differs from the single run"
PHASE1=$(date +%s)
say "merged CSV equals the single run byte for byte ($((PHASE1 - UP)) s)"

say "2/2: one task cancelled mid-run and requeued"
# each save of a task's rows is held 1.5 s before its rename, so a task of 12
# configurations (3 batches of 4) runs for seconds: long enough to be cancelled mid-run
SPANFE_FAULT_PAUSE_MS=1500 "$BIN" study "$W/study.toml" --slurm "$W/run2" --shards 4 \
    --cpus-per-task 1 --checkpoint 0 --time 00:10:00 --submit >"$W/submit2.out"
A2=$(job_id array "$W/submit2.out")
M2=$(job_id merge "$W/submit2.out")
SHARD="$W/run2/shards/shard-1-of-4.csv"
rows=0
for _ in $(seq 600); do
    if [ -f "$SHARD" ]; then rows=$(($(grep -c . "$SHARD") - 2)); fi
    [ "$rows" -gt 0 ] && break
    sleep 0.1
done
[ "$rows" -gt 0 ] || fail "task ${A2}_0 saved no rows within 60 s"
[ "$rows" -lt 12 ] || fail "task ${A2}_0 finished before it could be cancelled"
scancel "${A2}_0"
for _ in $(seq 60); do
    st=$(scontrol -o show job "${A2}_0" | grep -o 'JobState=[A-Z_]*' || true)
    [ "$st" = JobState=CANCELLED ] && break
    sleep 0.5
done
[ "$st" = JobState=CANCELLED ] || fail "task ${A2}_0 not cancelled ($st)"
saved=$(($(grep -c . "$SHARD") - 2))
[ "$saved" -lt 12 ] || fail "the cancelled task saved all its rows"
if ls -A "$W/run2/shards" | grep -q '^\.shard-1-of-4\.csv\.spanfe-tmp-'; then
    fail "the cancelled task's temporary file survived it"
fi
say "task ${A2}_0 cancelled with $saved of 12 rows saved; requeueing it"
scontrol requeue "${A2}_0" || fail "scontrol requeue ${A2}_0 failed"
# a requeued job is held back two minutes by default before it may start again
scontrol update JobId="${A2}_0" StartTime=now || fail "cannot release ${A2}_0 at once"
wait_job "$A2" 300
grep -q "resuming .*: $saved of the 12 configurations of shard 1/4 done" "$W/run2/logs/shard-0.log" ||
    fail "the requeued task did not resume from its $saved saved rows"
# the merge job waits on afterok of the array; a task that was cancelled on the way may
# leave that dependency unsatisfiable, in which case the merge is submitted again
for _ in $(seq 30); do
    reason=$(squeue -h -j "$M2" -o %r 2>/dev/null || true)
    [ "$reason" = DependencyNeverSatisfied ] || [ -z "$reason" ] && break
    sleep 1
done
if [ "$reason" = DependencyNeverSatisfied ]; then
    say "merge job $M2: dependency never satisfied after the cancel; submitting merge.sh again"
    scancel "$M2"
    M2=$(sbatch --parsable "$W/run2/merge.sh")
fi
wait_job "$M2" 300
cmp "$W/single.csv" "$W/run2/study.csv" || fail "merged CSV after the requeue differs from the single run"
END=$(date +%s)
say "requeued task resumed; merged CSV equals the single run byte for byte ($((END - PHASE1)) s)"

# with SLURM_SCALING=1: wall times of studies/bench-final-speed.toml through the cluster in
# 1, 2 and 4 shards (from submission to the merged file), beside one process on every core
if [ "${SLURM_SCALING:-0}" = 1 ]; then
    SPEED="$ROOT/studies/bench-final-speed.toml"
    t0=$(date +%s.%N)
    "$BIN" study "$SPEED" --threads "$CPUS" --output "$W/speed-single.csv"
    t1=$(date +%s.%N)
    say "scaling: one process, $CPUS threads: $(awk "BEGIN { printf \"%.2f\", $t1 - $t0 }") s"
    for n in 1 2 4; do
        c=$((CPUS / n))
        [ $c -ge 1 ] || c=1
        t0=$(date +%s.%N)
        "$BIN" study "$SPEED" --slurm "$W/speed$n" --shards $n --cpus-per-task $c \
            --submit >"$W/speed$n.out"
        m=$(job_id merge "$W/speed$n.out")
        while [ -n "$(squeue -h -j "$m" -o %i 2>/dev/null)" ]; do sleep 0.1; done
        t1=$(date +%s.%N)
        cmp "$W/speed-single.csv" "$W/speed$n/study.csv" || fail "speed study in $n shards differs"
        tasks=$(grep -h "^study: .*in [0-9.]* s" "$W/speed$n"/logs/shard-*.log | sed 's/.* in \([0-9.]*\) s.*/\1/' | tr '\n' ' ')
        say "scaling: $n shard(s) x $c CPU(s): $(awk "BEGIN { printf \"%.2f\", $t1 - $t0 }") s from submission to merged file; tasks: $tasks s"
    done
fi
say "PASS in $((END - START)) s (install $((INSTALLED - START)) s, cluster start $((UP - INSTALLED)) s)"
