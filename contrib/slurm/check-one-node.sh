#!/usr/bin/env bash
# A real check of the Slurm array job on this machine: brings up a one-node Slurm cluster
# (Debian's slurmctld, slurmd and munge, installed if missing; needs root), submits
# macc-array.sbatch over a small suite of the repository in three tasks, waits, merges the
# shards with merge.sh (`macc report`), and checks that the merged per-structure results equal an
# unsharded `macc batch` of the same suite: `macc report` of the unsharded run and the shards
# together must find every structure twice with the same results (it exits 2 on any difference
# but the times). The daemons it started are stopped and its folders removed at the end.
#
#   contrib/slurm/check-one-node.sh [SUITE]      (default scenarios/suites/random-8x8x4-10)
#
# The macc binary is $MACC, else target/release/macc (built if missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
suite=$(realpath "${1:-scenarios/suites/random-8x8x4-10}")
tasks=3
# No structure of the suite comes near this budget, so no time limit strikes and every run gives
# the same results.
time_limit=300

say() { echo "check-one-node: $*"; }
fail() { echo "check-one-node: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || fail "needs root (it starts munged, slurmctld and slurmd)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
   || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurmctld slurmd slurm-client munge"
  export DEBIAN_FRONTEND=noninteractive
  apt_install() {
    apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends \
      slurmctld slurmd slurm-client munge >/dev/null
  }
  apt_install || { apt-get -o DPkg::Lock::Timeout=600 update -qq && apt_install; }
fi

macc=${MACC:-$repo/target/release/macc}
if [ ! -x "$macc" ]; then
  say "building $macc"
  cargo build --release -p macc --locked
fi
macc=$(realpath "$macc")

work=$(mktemp -d /tmp/macc-slurm.XXXXXX)
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    wait "$pid" 2>/dev/null || true
  done
  if [ $status -eq 0 ]; then
    rm -rf "$work"
  else
    # The state and spool folders go; the logs and outputs stay for a look.
    rm -rf "$work/state" "$work/spool"
    echo "check-one-node: logs and outputs kept in $work" >&2
  fi
}
trap cleanup EXIT

# munge: a key, its run folder, and the daemon (unless one already answers).
if ! (munge -n | unmunge) >/dev/null 2>&1; then
  mkdir -p /run/munge /var/log/munge /var/lib/munge /etc/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  if [ ! -s /etc/munge/munge.key ]; then
    if command -v mungekey >/dev/null; then mungekey --create --keyfile=/etc/munge/munge.key
    else create-munge-key -f; fi
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  setpriv --reuid munge --regid munge --clear-groups munged --foreground \
    >"$work/munged.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do
    (munge -n | unmunge) >/dev/null 2>&1 && break
    sleep 0.1
  done
  (munge -n | unmunge) >/dev/null 2>&1 || fail "munged did not start (see $work/munged.log)"
fi

host=$(hostname -s)
node=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*/NodeName=$host/")
mkdir -p "$work/state" "$work/spool" "$work/out"
cat >"$work/slurm.conf" <<CONF
ClusterName=macc-check
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
$node State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf

slurmctld -D -c -f "$SLURM_CONF" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -c -f "$SLURM_CONF" >"$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 120); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the node is not idle after 60 s (state '$state'; see $work/slurm*.log)"
say "one-node Slurm up on $host"

start=$(date +%s)
MACC=$macc sbatch --wait --array=0-$((tasks - 1)) --chdir="$work" \
  --output="$work/task-%a.log" \
  "$repo/contrib/slurm/macc-array.sbatch" "$suite" "$work/out" --time-limit "$time_limit" \
  >"$work/sbatch.out" || fail "the array job failed ($(cat "$work/sbatch.out"); see $work/task-*.log)"
say "array job of $tasks tasks done in $(( $(date +%s) - start )) s: $(cat "$work/sbatch.out")"

MACC=$macc "$repo/contrib/slurm/merge.sh" "$work/out" "$suite" >"$work/merged.txt" \
  || fail "merging the shards failed: $(tail -n 3 "$work/merged.txt")"
grep -q "every structure of the suite is covered" "$work/merged.txt" \
  || fail "the merge does not cover the suite"
[ -s "$work/out/report.html" ] && [ -s "$work/out/merged.csv" ] || fail "no report.html or merged.csv"

"$macc" batch "$suite" --time-limit "$time_limit" --out "$work/unsharded.jsonl" \
  >"$work/unsharded.txt"
structures=$(grep -c . "$work/unsharded.jsonl")
"$macc" report "$work/unsharded.jsonl" "$work"/out/shard-*.jsonl >"$work/both.txt" \
  || fail "the shards' results differ from the unsharded run's"
grep -q "$structures structures ($structures lines repeated" "$work/both.txt" \
  || fail "the shards do not hold every structure of the unsharded run: $(head -n 1 "$work/both.txt")"
counts() { grep '^structures: ' "$1"; }
[ "$(counts "$work/merged.txt")" = "$(counts "$work/unsharded.txt")" ] \
  || fail "solved counts differ: $(counts "$work/merged.txt") vs $(counts "$work/unsharded.txt")"

say "$(counts "$work/merged.txt")"
say "PASSED: $tasks Slurm shards merged to the unsharded run's results on all $structures structures"
