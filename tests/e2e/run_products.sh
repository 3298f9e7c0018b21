#!/bin/sh
# granseg run: same seed, same bytes; a run killed at a random moment and resumed ends with
# the bytes of the uninterrupted run; series.csv has its contract columns; a run with the
# voronoi measure interrupted inside its window resumes to the same voronoi_hist.csv.
set -eu
G=${GRANSEG:-build/granseg}
. tests/support/interrupt_run.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$G" run tests/data/small.ini --out "$tmp/a" --quiet
"$G" run tests/data/small.ini --out "$tmp/b" --quiet
cmp "$tmp/a/series.csv" "$tmp/b/series.csv"
cmp "$tmp/a/traj.xyz" "$tmp/b/traj.xyz"
head -n 1 "$tmp/a/series.csv" | grep -q '^t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure'
rows=$(($(wc -l < "$tmp/a/series.csv") - 1))
[ "$rows" -eq 21 ] || { echo "expected 21 rows, got $rows"; exit 1; }
frames=$(grep -c '^500$' "$tmp/a/traj.xyz")
[ "$frames" -eq 5 ] || { echo "expected 5 trajectory frames, got $frames"; exit 1; }
grep -q 'Properties=species:S:1:pos:R:3:velo:R:3' "$tmp/a/traj.xyz"
# params.ini holds every resolved value and reads back
grep -q '^n_p = 400' "$tmp/a/params.ini"
"$G" info "$tmp/a/params.ini" > /dev/null
# a different seed gives a different run
"$G" run tests/data/small.ini --out "$tmp/c" --seed 2 --quiet
! cmp -s "$tmp/a/series.csv" "$tmp/c/series.csv"
# interrupt after a random delay, then resume
delay=$(awk 'BEGIN { srand(); printf "%.2f", 0.5 + rand() * 1.5 }')
"$G" run tests/data/small.ini --out "$tmp/d" --quiet --set run.duration=2 &
pid=$!
sleep "$delay"
kill -TERM "$pid" 2>/dev/null || true
wait "$pid" || true
"$G" run tests/data/small.ini --out "$tmp/e" --quiet --set run.duration=2
if [ -f "$tmp/d/checkpoint.bin" ]; then
  "$G" run --resume "$tmp/d" --quiet
elif [ ! -f "$tmp/d/series.csv" ] || ! cmp -s "$tmp/d/series.csv" "$tmp/e/series.csv"; then
  # killed before its first checkpoint: nothing to resume, so a user starts it again
  echo "interrupted before the first checkpoint; running again"
  "$G" run tests/data/small.ini --out "$tmp/d" --quiet --force --set run.duration=2
fi
cmp "$tmp/d/series.csv" "$tmp/e/series.csv"
cmp "$tmp/d/traj.xyz" "$tmp/e/traj.xyz"
# The rho histogram accumulates over the run, so it must travel in the checkpoint. Intervals
# that are not multiples of the sample interval also check that each measure's schedule does.
V="--set sample.measures=voronoi,msw --set sample.voronoi_interval=0.05 --set sample.msw_interval=0.07 --set run.duration=4"
"$G" run tests/data/small.ini --out "$tmp/f" --quiet $V
interrupt_after_checkpoint "$tmp/g" tests/data/small.ini $V ||
  { echo "the voronoi run ended before it was interrupted"; exit 1; }
# a checkpoint of the format without a checksum: refused, with the reason
mkdir "$tmp/old" && cp "$tmp/g/params.ini" "$tmp/g/checkpoint.bin" "$tmp/g/series.csv" "$tmp/old/"
printf '1URSG\000\000\000' | dd of="$tmp/old/checkpoint.bin" conv=notrunc 2>/dev/null
if "$G" run --resume "$tmp/old" --quiet 2>"$tmp/old.err"; then
  echo "an old checkpoint of a run with measures was accepted"; exit 1
fi
grep -q "written by an older granseg, in a format without a checksum" "$tmp/old.err"
"$G" run --resume "$tmp/g" --quiet
cmp "$tmp/g/series.csv" "$tmp/f/series.csv"
cmp "$tmp/g/voronoi_hist.csv" "$tmp/f/voronoi_hist.csv"
echo "ok (interrupted after ${delay}s; the voronoi run at $(sed -n 's/.*interrupted at t = \([^ ]*\) s.*/\1/p' "$tmp/g.log") s)"
