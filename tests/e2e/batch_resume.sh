#!/bin/sh
# granseg batch: the members' simulations run as processes on two workers, each in its own run
# store here (--store); a batch killed at a random moment and run again keeps what finished,
# resumes the others from their checkpoints in the store and ends with the bytes of an
# uninterrupted batch; a failing member is reported, named, with its log in the store while the
# others finish; --member K runs in the foreground and checkpoints on SIGINT; --list shows the
# expansion with a --set sweep override.
set -eu
G=${GRANSEG:-build/granseg}
root=$(pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/s.ini" <<INI
base = $root/presets/fig05_msw_vs_c.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 1.2
sample_interval = 0.05
checkpoint_interval = 0.1
[sample]
msw_interval = 0.05
[sweep]
system.n_p = 300:400:100
runs = 2
INI
# the expansion, with a command-line override of the swept key
"$G" batch "$tmp/s.ini" --list --set sweep.system.n_p=300:700:200 > "$tmp/list"
[ "$(wc -l < "$tmp/list")" -eq 6 ] || { cat "$tmp/list"; echo "expected 6 members"; exit 1; }
grep -q '^m005 system.n_p=700 run.seed=2$' "$tmp/list"

"$G" batch "$tmp/s.ini" --out "$tmp/ref" --store "$tmp/runs_ref" -j 2 --quiet
for m in m000 m001 m002 m003; do [ -f "$tmp/ref/$m/.done" ]; done
[ "$(($(wc -l < "$tmp/ref/aggregate.csv") - 1))" -eq 2 ]
head -c 8 "$tmp/ref/figure_msw.png" | od -An -c | grep -q 'P   N   G'
head -c 4 "$tmp/ref/figure_msw.pdf" | grep -q '%PDF'

# interrupt after a random delay, then run the same command again
delay=$(awk 'BEGIN { srand(); printf "%.2f", 1.0 + rand() * 1.5 }')
"$G" batch "$tmp/s.ini" --out "$tmp/b" --store "$tmp/runs_b" -j 2 --quiet &
pid=$!
sleep "$delay"
kill -TERM "$pid" 2>/dev/null || true
krc=0
wait "$pid" || krc=$?
kept=$(ls "$tmp"/runs_b/*/o-*/.done 2>/dev/null | wc -l)
ckpt=$(ls "$tmp"/runs_b/*/o-*/checkpoint.bin 2>/dev/null | wc -l)
"$G" batch "$tmp/s.ini" --out "$tmp/b" --store "$tmp/runs_b" -j 2 --quiet
for m in m000 m001 m002 m003; do
  cmp "$tmp/ref/$m/series.csv" "$tmp/b/$m/series.csv"
done
cmp "$tmp/ref/aggregate.csv" "$tmp/b/aggregate.csv"

# a member that fails (too few p's for the paper's initial condition) is reported, others go on
rc=0
"$G" batch "$tmp/s.ini" --out "$tmp/f" --store "$tmp/runs_f" -j 2 --quiet --set sweep.system.n_p=300,5 --set sweep.runs=1 \
  2> "$tmp/err" || rc=$?
[ "$rc" -eq 1 ] || { cat "$tmp/err"; echo "expected exit 1, got $rc"; exit 1; }
grep -q 'member m001 failed' "$tmp/err"
grep -q "log .*/runs_f/[0-9a-f]\{16\}/log.txt" "$tmp/err"
[ -f "$tmp/f/m000/.done" ] && [ ! -f "$tmp/f/m001/.done" ]
[ "$(($(wc -l < "$tmp/f/aggregate.csv") - 1))" -eq 1 ]
# --member K: its simulation runs in the batch process itself, so SIGINT to it reaches the run,
# which checkpoints in the store and stops with exit 130
"$G" batch "$tmp/s.ini" --out "$tmp/m" --store "$tmp/runs_m" --member 0 --quiet --set run.duration=30 &
mpid=$!
sleep 1
# while it runs, its checkpoints are only its latest: the plan does not list it as stopped
n=0
while [ -z "$(ls "$tmp"/runs_m/*/o-*/checkpoint.bin 2>/dev/null)" ] && [ $n -lt 100 ]; do
  sleep 0.1
  n=$((n + 1))
done
GRANSEG_CALIBRATION=none "$G" plan "$tmp/s.ini" --set run.duration=30 --store "$tmp/runs_m" \
  > "$tmp/plan_running"
kill -0 "$mpid" 2>/dev/null || { echo "--member: the run ended before the plan looked"; exit 1; }
[ -n "$(ls "$tmp"/runs_m/*/o-*/checkpoint.bin 2>/dev/null)" ] ||
  { echo "--member: no checkpoint while it runs"; exit 1; }
if grep -q 'stopped at' "$tmp/plan_running"; then
  kill -INT "$mpid"; wait "$mpid" || true
  echo "plan: a running simulation is listed as stopped"; exit 1
fi
kill -INT "$mpid"
mrc=0
wait "$mpid" || mrc=$?
[ "$mrc" -eq 130 ] || { echo "--member: exit $mrc after SIGINT, not 130"; exit 1; }
[ "$(ls "$tmp"/runs_m/*/o-*/checkpoint.bin | wc -l)" -eq 1 ] ||
  { echo "--member: no checkpoint in the store after SIGINT"; exit 1; }
[ ! -f "$tmp/m/m000/.done" ]
# the plan sees how far the stopped simulation got: its checkpoint's time over the duration
# (the last stored row lies at most a checkpoint interval, 0.1 s, past the checkpoint)
GRANSEG_CALIBRATION=none "$G" plan "$tmp/s.ini" --set run.duration=30 --store "$tmp/runs_m" \
  > "$tmp/plan_m"
t_last=$(tail -n 1 "$tmp"/runs_m/*/o-*/series.csv | cut -d, -f1)
share=$(sed -n 's/^sim [0-9]*: stopped at \([0-9]*\) % of its run, est\. .* s left$/\1/p' \
  "$tmp/plan_m")
awk -v s="$share" -v t="$t_last" 'BEGIN { exit !(s != "" && (s - 100 * t / 30) ^ 2 <= 1) }' ||
  { echo "plan: the stopped share '$share' % against t = $t_last of 30 s"; exit 1; }
# --member 1 runs that member's simulation and draws it: the bytes of the batch's member
"$G" batch "$tmp/s.ini" --out "$tmp/m" --store "$tmp/runs_m" --member 1 --quiet
[ -f "$tmp/m/m001/.done" ] && cmp "$tmp/ref/m001/series.csv" "$tmp/m/m001/series.csv" ||
  { echo "--member 1: not drawn, or not the batch's bytes"; exit 1; }
echo "ok (killed after ${delay}s with exit $krc: $kept finished, $ckpt checkpoints)"
