#!/bin/bash
# The SLURM pattern, tested: a single-node SLURM cluster from Debian's packages
# (slurm-wlm, munge), its daemons run as plain processes (no systemd), a 3-task array of
# `certify --shard K/3` and the merge that depends on it, submitted by submit.sh; the
# merged report.json must be byte for byte the unsharded run's.
#
# Where the daemons cannot run (not root, the packages missing, or they do not come up),
# the script says why and runs the array script's commands with SLURM's variables set by
# hand instead (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT), then the merge script.
#   scripts/slurm/test.sh [CORRAL_BINARY]      (default: target/release/corral)
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
here="$root/scripts/slurm"
CORRAL=$(cd "$root" && realpath "${1:-target/release/corral}")
export CORRAL
work=$(mktemp -d /tmp/corral-slurm.XXXXXX)
spec="$work/spec.toml"
# a small campaign: the scenario's pointwise claims at small budgets, 12 sampled runs
sed -e 's/^budget = 3000/budget = 200/' -e 's/^time_limit = 120.0/time_limit = 600.0/' \
    -e 's/^restarts = 6/restarts = 2/' -e 's/^starts = 12/starts = 3/' \
    "$root/properties/paper.toml" > "$spec"
args="--scenario $root/scenarios/paper.toml --properties $spec --runs 12"
pids=()
cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    sleep 1
    for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
    rm -rf "$work"
}
trap cleanup EXIT

echo "slurm test: unsharded reference run"
# shellcheck disable=SC2086
"$CORRAL" certify $args --out "$work/whole" > /dev/null 2>&1
rc=$?
[ "$rc" = 1 ] || { echo "slurm test: the unsharded run exited $rc, expected 1 (falsified)"; exit 1; }

why=""
if [ "$(id -u)" != 0 ]; then why="not root: slurmd must run as root to start jobs as their users";
elif ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v munged > /dev/null; then
    why="slurm-wlm or munge is not installed"
fi

start_cluster() {
    local host; host=$(hostname -s)
    local d="$work/slurm"
    mkdir -p "$d/state" "$d/spool" "$d/munge"
    # munge: a key of our own, a socket of our own
    dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 2>/dev/null
    chmod 0400 "$d/munge/munge.key"
    munged --force --key-file="$d/munge/munge.key" --socket="$d/munge/socket" \
        --pid-file="$d/munge/munged.pid" --log-file="$d/munge/munged.log" --seed-file="$d/munge/seed" || return 1
    pids+=("$(cat "$d/munge/munged.pid")")
    local cpus; cpus=$(nproc)
    cat > "$d/slurm.conf" <<CONF
ClusterName=corraltest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/socket
CredType=cred/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$d/slurm.conf"
    slurmctld -D -i -f "$SLURM_CONF" > "$d/slurmctld.out" 2>&1 &
    pids+=($!)
    slurmd -D -f "$SLURM_CONF" > "$d/slurmd.out" 2>&1 &
    pids+=($!)
    for _ in $(seq 1 60); do
        if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed)'; then return 0; fi
        sleep 1
    done
    echo "slurm test: the node did not become idle; slurmctld log:"; tail -5 "$d/slurmctld.log" 2>/dev/null
    tail -5 "$d/slurmd.log" 2>/dev/null
    return 1
}

out="$work/sharded"
if [ -z "$why" ]; then
    if start_cluster; then
        echo "slurm test: single-node cluster up ($(sinfo -h -o '%N %c CPUs %T'))"
        # shellcheck disable=SC2086
        ids=$("$here/submit.sh" 3 "$out" -- $args) || { echo "slurm test: submission failed"; exit 1; }
        echo "slurm test: submitted: $ids"
        merge=${ids##* }
        for _ in $(seq 1 900); do
            [ -f "$out/report.exit" ] && break
            state=$(squeue -h -j "$merge" -o '%T' 2>/dev/null)
            [ -z "$state" ] && [ ! -f "$out/report.exit" ] && sleep 2 && [ ! -f "$out/report.exit" ] && break
            sleep 1
        done
        if [ ! -f "$out/report.exit" ]; then
            echo "slurm test: the merge job did not run; logs:"; cat "$out"/*.log 2>/dev/null | tail -20
            exit 1
        fi
        mode="SLURM (sbatch --array=1-3, merge with --dependency=afterok)"
    else
        why="the daemons did not come up on this machine (see above)"
    fi
fi
if [ -n "$why" ]; then
    echo "slurm test: no SLURM daemons: $why; running the array script's commands by hand"
    mkdir -p "$out"
    for k in 1 2 3; do
        SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=3 CORRAL_OUT="$out" CORRAL_ARGS="$args" \
            bash "$here/certify-array.sbatch" > "$out/shard-$k.log" 2>&1 || { echo "slurm test: task $k failed"; cat "$out/shard-$k.log"; exit 1; }
    done
    CORRAL_OUT="$out" CORRAL_SHARDS=3 bash "$here/merge.sbatch" > "$out/merge.log" 2>&1
    mode="the array script's commands with SLURM's variables set by hand"
fi
rc=$(cat "$out/report.exit")
[ "$rc" = 1 ] || { echo "slurm test: the merge exited $rc, expected 1"; cat "$out"/*.log | tail -20; exit 1; }
if cmp -s "$work/whole/report.json" "$out/report/report.json"; then
    echo "slurm test: passed via $mode: the merged report.json is the unsharded one, byte for byte"
else
    echo "slurm test: FAILED via $mode: the merged report.json differs from the unsharded one"
    diff <(python3 -m json.tool "$work/whole/report.json") <(python3 -m json.tool "$out/report/report.json") | head -20
    exit 1
fi
