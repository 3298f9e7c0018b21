#!/bin/sh
# granseg batch: members run as processes on two workers; a batch killed at a random moment and
# run again keeps its finished members, resumes the others from their checkpoints and ends with
# the bytes of an uninterrupted batch; a failing member is reported with its log while the
# others finish; --list shows the expansion with a --set sweep override.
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

"$G" batch "$tmp/s.ini" --out "$tmp/ref" -j 2 --quiet
for m in m000 m001 m002 m003; do [ -f "$tmp/ref/$m/.done" ]; done
[ "$(($(wc -l < "$tmp/ref/aggregate.csv") - 1))" -eq 2 ]
head -c 8 "$tmp/ref/figure_msw.png" | od -An -c | grep -q 'P   N   G'
head -c 4 "$tmp/ref/figure_msw.pdf" | grep -q '%PDF'

# interrupt after a random delay, then run the same command again
delay=$(awk 'BEGIN { srand(); printf "%.2f", 1.0 + rand() * 1.5 }')
"$G" batch "$tmp/s.ini" --out "$tmp/b" -j 2 --quiet &
pid=$!
sleep "$delay"
kill -TERM "$pid" 2>/dev/null || true
krc=0
wait "$pid" || krc=$?
kept=$(ls "$tmp"/b/m*/.done 2>/dev/null | wc -l)
ckpt=$(ls "$tmp"/b/m*/checkpoint.bin 2>/dev/null | wc -l)
"$G" batch "$tmp/s.ini" --out "$tmp/b" -j 2 --quiet
for m in m000 m001 m002 m003; do
  cmp "$tmp/ref/$m/series.csv" "$tmp/b/$m/series.csv"
done
cmp "$tmp/ref/aggregate.csv" "$tmp/b/aggregate.csv"

# a member that fails (too few p's for the paper's initial condition) is reported, others go on
rc=0
"$G" batch "$tmp/s.ini" --out "$tmp/f" -j 2 --quiet --set sweep.system.n_p=300,5 --set sweep.runs=1 \
  2> "$tmp/err" || rc=$?
[ "$rc" -eq 1 ] || { cat "$tmp/err"; echo "expected exit 1, got $rc"; exit 1; }
grep -q 'member m001 failed' "$tmp/err"
grep -q 'log .*m001/log.txt' "$tmp/err"
[ -f "$tmp/f/m000/.done" ] && [ ! -f "$tmp/f/m001/.done" ]
[ "$(($(wc -l < "$tmp/f/aggregate.csv") - 1))" -eq 1 ]
# --member K (a Slurm task): SIGINT to the batch process alone reaches its run, which
# checkpoints and stops; the same command then finishes the member
"$G" batch "$tmp/s.ini" --out "$tmp/m" --member 0 --quiet --set run.duration=30 &
mpid=$!
sleep 1
kill -INT "$mpid"
mrc=0
wait "$mpid" || mrc=$?
[ "$mrc" -ne 0 ] || { echo "--member finished before the signal"; exit 1; }
[ -f "$tmp/m/m000/checkpoint.bin" ] || { echo "--member: no checkpoint after SIGINT"; exit 1; }
[ ! -f "$tmp/m/m000/.done" ]
if pgrep -f "run --resume $tmp/m/m000|--out $tmp/m/m000" > /dev/null; then
  echo "--member: its run goes on after SIGINT"; exit 1
fi
echo "ok (killed after ${delay}s with exit $krc: $kept finished, $ckpt checkpoints)"
