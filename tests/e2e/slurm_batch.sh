#!/bin/sh
# granseg batch --slurm --submit against a real single-node Slurm: munged, slurmctld and slurmd
# started here with a configuration in a temporary directory (SLURM_CONF), a four-task job
# array (one task per distinct simulation, in the run store) and its dependent collect job run
# to the end, the members drawn and the aggregate checked; then granseg
# paper --slurm --submit, its array over the distinct simulations and its draw job; daemons
# stopped.
# Skips (exit 0 with a message) when Slurm cannot be had: not installed and not installable
# (not root, no apt), or its daemons cannot start in this environment.
set -u
G=${GRANSEG:-build/granseg}
G=$(cd "$(dirname "$G")" && pwd)/$(basename "$G")
root=$(pwd)
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 ||
      { apt-get update -qq >/dev/null 2>&1 &&
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1; }
  fi
fi
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  echo "SKIP: slurm-wlm and munge are not installed and cannot be installed (needs root and apt)"
  exit 0
fi
if [ "$(id -u)" != 0 ]; then
  echo "SKIP: slurmd must run as root to start job steps; run the suite as root"
  exit 0
fi
tmp=$(mktemp -d /tmp/granseg-slurm.XXXXXX)
chmod 755 "$tmp"
pids=""
cleanup() {
  for p in $pids; do kill "$p" 2>/dev/null; done
  sleep 1
  for p in $pids; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }
# daemons that cannot start here are the environment's limit, not granseg's: skip, with logs
skip() { echo "SKIP: $*"; for f in "$tmp"/*.log; do echo "--- $f"; tail -n 5 "$f"; done; exit 0; }

# munge: a key and socket of our own, so no system munged is touched
mkdir -p "$tmp/munge" && chmod 755 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$tmp/munge/munge.key"
munged --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.sock" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munged.log" \
  --seed-file="$tmp/munge/seed" || skip "munged did not start"
sleep 0.5
pids="$pids $(cat "$tmp/munge/munged.pid")"

host=$(hostname -s)
cpus=$(nproc)
port=$((20000 + $$ % 20000))
mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" <<CONF
ClusterName=granseg-test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -c -f "$SLURM_CONF" || skip "slurmctld did not start"
sleep 1
[ -f "$tmp/slurmctld.pid" ] && pids="$pids $(cat "$tmp/slurmctld.pid")"
slurmd -f "$SLURM_CONF" || skip "slurmd did not start"
i=0
while [ $i -lt 40 ]; do
  [ -f "$tmp/slurmd.pid" ] && break
  sleep 0.25; i=$((i + 1))
done
[ -f "$tmp/slurmd.pid" ] && pids="$pids $(cat "$tmp/slurmd.pid")"
i=0
until sinfo -h -o %T 2>/dev/null | grep -q idle; do
  i=$((i + 1)); [ $i -lt 60 ] || skip "the node never became idle: $(sinfo 2>&1)"
  sleep 0.5
done

# a four-member sweep of a tiny system, two runs per value
cat > "$tmp/sweep.ini" <<INI
base = $root/presets/fig06_area_vs_c.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 0.3
sample_interval = 0.05
checkpoint_interval = 0
[sample]
area_interval = 0.05
[sweep]
system.n_p = 300, 400
runs = 2
INI
out="$tmp/batch"
"$G" batch "$tmp/sweep.ini" --out "$out" --store "$tmp/runs_batch" --slurm --submit || fail "submit failed"
grep -q -- '--array=0-3' "$out/batch.sbatch" || fail "no 4-task array in batch.sbatch"
read -r _ array < "$out/slurm_jobs.txt"
collect=$(sed -n 's/^collect //p' "$out/slurm_jobs.txt")
i=0
while squeue -h -j "$array,$collect" 2>/dev/null | grep -q .; do
  i=$((i + 1)); [ $i -lt 240 ] || fail "jobs still queued after 120 s: $(squeue 2>&1)"
  sleep 0.5
done
for m in m000 m001 m002 m003; do
  [ -f "$out/$m/.done" ] || { cat "$out"/slurm-*.out 2>/dev/null; fail "member $m not finished"; }
done
[ "$(ls "$tmp"/runs_batch/*/o-*/.done | wc -l)" -eq 4 ] || fail "the array's runs are not in the store"
[ -f "$out/aggregate.csv" ] || { cat "$out"/slurm-collect-*.out; fail "collect job wrote no aggregate.csv"; }
rows=$(($(wc -l < "$out/aggregate.csv") - 1))
[ "$rows" -eq 2 ] || fail "aggregate.csv has $rows rows, expected 2"
head -c 8 "$out/figure_available_area.png" | od -An -c | grep -q 'P   N   G' || fail "no PNG figure"

# granseg paper --slurm --submit: one task per distinct simulation (figures 3 and 4 share
# both), then the draw job; the figures are the bytes of a local batch of each preset
mkdir -p "$tmp/presets"
for f in fig03_msw_time fig04_area_time; do
  cat > "$tmp/presets/${f%%_*}_s.ini" <<INI
base = $root/presets/$f.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 0.3
sample_interval = 0.05
checkpoint_interval = 0
[sample]
msw_interval = 0.05
area_interval = 0.05
[sweep]
system.n_p = 300, 400
INI
done
"$G" paper --presets "$tmp/presets" --store "$tmp/runs" --out "$tmp/paper" --slurm --submit ||
  fail "paper submit failed"
grep -q -- '--array=0-1' "$tmp/paper/paper.sbatch" || fail "no 2-task array in paper.sbatch"
grep -q -- '--sim "$SLURM_ARRAY_TASK_ID"' "$tmp/paper/paper.sbatch" || fail "paper.sbatch runs no --sim"
grep -q -- '--draw' "$tmp/paper/draw.sbatch" || fail "draw.sbatch does not draw"
parray=$(sed -n 's/^array //p' "$tmp/paper/slurm_jobs.txt")
pdraw=$(sed -n 's/^draw //p' "$tmp/paper/slurm_jobs.txt")
i=0
while squeue -h -j "$parray,$pdraw" 2>/dev/null | grep -q .; do
  i=$((i + 1)); [ $i -lt 240 ] || fail "paper jobs still queued after 120 s: $(squeue 2>&1)"
  sleep 0.5
done
for f in fig03 fig04; do
  "$G" batch "$tmp/presets/${f}_s.ini" --out "$tmp/sep/$f" --store "$tmp/sep_runs/$f" -j 2 --quiet
  for c in m000/series.csv m001/series.csv; do
    cmp "$tmp/sep/$f/$c" "$tmp/paper/$f/$c" ||
      { cat "$tmp/paper"/slurm-*.out 2>/dev/null; fail "paper $f/$c differs from its batch"; }
  done
done
cmp "$tmp/sep/fig03/figure_msw.csv" "$tmp/paper/fig03/figure_msw.csv" || fail "paper fig03 plot data"
echo "ok: job array $array and collect job $collect ran; paper array $parray and draw job $pdraw ran"
