#!/bin/sh
# A real scheduler: starts a one-node SLURM cluster on this machine (munged,
# slurmctld and slurmd on 127.0.0.1, private ports, state and spool folders
# in a temporary folder; stopped at the end), submits the bundled small
# campaign (fixtures/campaigns/small.ini, 8 jobs) with
# tools/slurm/campaign.sbatch as a job array of 3 tasks (at most 2 at once),
# waits, merges the shards, and checks that the merged table (CSV and JSON)
# is byte-identical to the same campaign run by `moldseg sweep` in one
# process; then runs task 2 again alone, as after a failure, and merges
# again to the same bytes.
#
# usage: tests/slurm/slurm_test.sh BUILD_DIR
# Needs root (the daemons run as root) and Debian slurm-wlm and munge.
# Exit 0: passed; 1: failed; 77: cannot run here (said why).
set -u
top=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-build}" && pwd)
moldseg=$build/src/moldseg
say() { echo "slurm_test: $*"; }
[ "$(id -u)" = 0 ] || { say "needs root to start slurmd and munged"; exit 77; }
for p in munged slurmctld slurmd sbatch squeue scontrol; do
    command -v "$p" >/dev/null || { say "$p not found (apt-get install slurm-wlm munge)"; exit 77; }
done
[ -x "$moldseg" ] || { say "$moldseg not built"; exit 1; }

tmp=$(mktemp -d /tmp/moldseg-slurm.XXXXXX)
pids=""
cleanup() {
    for p in $pids; do kill "$p" 2>/dev/null; done
    sleep 1
    for p in $pids; do kill -9 "$p" 2>/dev/null; done
    [ -n "${KEEP:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
    say "FAILED: $*"
    for f in "$tmp"/slurmctld.log "$tmp"/slurmd.log "$tmp"/munged.log "$tmp"/out/*.log; do
        [ -f "$f" ] && { echo "--- $f"; tail -n 30 "$f"; }
    done
    exit 1
}

# munge: a key of our own, a socket in the folder
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/out"
chmod 711 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$tmp/munge/munge.key"
sock=$tmp/munge/munge.socket
munged --force --foreground --key-file="$tmp/munge/munge.key" --socket="$sock" \
    --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munge.seed" \
    --log-file="$tmp/munged.log" >"$tmp/munged.out" 2>&1 &
pids="$pids $!"
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || fail "munged did not start"

# private ports: two free ones from the process id
base=$((20000 + $$ % 20000))
free_port() {
    p=$1
    while ss -ltn 2>/dev/null | awk '{print $4}' | grep -q ":$p\$"; do p=$((p + 1)); done
    echo "$p"
}
ctl_port=$(free_port "$base")
d_port=$(free_port $((ctl_port + 1)))
host=$(hostname -s)
cpus=$(nproc)
cat > "$tmp/slurm.conf" <<CONF
ClusterName=moldsegtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=moldsegnode NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=moldsegnode Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids="$pids $!"
slurmd -D -N moldsegnode -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids="$pids $!"
up=0
for _ in $(seq 60); do
    if sinfo -h -o '%t' 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; then up=1; break; fi
    sleep 0.5
done
[ "$up" = 1 ] || fail "the node did not come up (sinfo: $(sinfo 2>&1 | tail -n 2))"
say "cluster up: slurmctld on port $ctl_port, slurmd on $d_port, $cpus CPUs"

# the campaign as a job array of 3 tasks (1-3, at most 2 at once), with the
# bundled sbatch script
camp=$top/fixtures/campaigns/small.ini
submit() { # array spec; prints the job id
    (cd "$tmp/out" && MOLDSEG=$moldseg sbatch --parsable --array="$1" \
        --output="$tmp/out/task_%a.log" --export=ALL "$top/tools/slurm/campaign.sbatch" \
        "$camp" "$tmp/out" 3)
}
wait_for() { # job id
    t=0
    while squeue -h -j "$1" 2>/dev/null | grep -q .; do
        sleep 1
        t=$((t + 1))
        [ "$t" -lt 600 ] || fail "job $1 did not finish in 600 s"
    done
    say "job $1 finished after ${t} s"
}
jobid=$(submit '1-3%2') || fail "sbatch refused the job"
say "submitted job array $jobid (tasks 1-3, at most 2 at once)"
wait_for "$jobid"
for i in 1 2 3; do
    [ -s "$tmp/out/shard_${i}_of_3.json" ] || fail "shard $i/3 was not written"
done
"$moldseg" merge "$tmp"/out/shard_*_of_3.json --csv "$tmp/merged.csv" --json "$tmp/merged.json" \
    >/dev/null || fail "merge refused the shards"
"$moldseg" sweep "$camp" --quiet --csv "$tmp/one.csv" --json "$tmp/one.json" >/dev/null ||
    fail "sweep in one process failed"
cmp "$tmp/merged.csv" "$tmp/one.csv" || fail "merged CSV differs from one process's"
cmp "$tmp/merged.json" "$tmp/one.json" || fail "merged JSON differs from one process's"
# a task run again alone (as after a failure) replaces its shard; the set
# still merges to the same bytes
rm "$tmp/out/shard_2_of_3.json"
jobid=$(submit 2) || fail "sbatch refused the rerun of task 2"
wait_for "$jobid"
"$moldseg" merge "$tmp"/out/shard_*_of_3.json --csv "$tmp/again.csv" >/dev/null ||
    fail "merge refused the set with task 2 run again"
cmp "$tmp/again.csv" "$tmp/one.csv" || fail "the set with task 2 run again differs"
# a shard missing is refused by name
if "$moldseg" merge "$tmp/out/shard_1_of_3.json" "$tmp/out/shard_3_of_3.json" >/dev/null 2>"$tmp/err"; then
    fail "merge took an incomplete set"
fi
grep -q "missing shard 2/3" "$tmp/err" || fail "merge said: $(cat "$tmp/err")"
say "passed: 3 array tasks merged = one process, byte for byte ($(wc -l < "$tmp/one.csv") lines), also with a task run again"
exit 0
