#!/bin/sh
# One writer per run directory, one run per directory. A second process on a directory in use
# (run, run --resume, render, analyze) refuses at once, naming the holder's process id. A new
# run into a directory with another run's products refuses, naming them and the two ways on;
# --force removes them first, so that no traj.xyz or frame of the old run stays beside the new
# params.ini.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "run_dir: $*"; exit 1; }
# a run that goes on until stopped, holding $tmp/busy
"$G" run tests/data/small.ini --out "$tmp/busy" --quiet --set run.duration=1000 \
  --set run.checkpoint_interval=0.05 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/busy/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.01; k=$((k + 1)); done
[ -f "$tmp/busy/checkpoint.bin" ] || fail "the long run never wrote a checkpoint"
try() { # the command must exit non-zero at once and name the holder
  rc=0
  "$@" 2>"$tmp/try.log" || rc=$?
  [ "$rc" -ne 0 ] || fail "$* ran beside process $pid"
  grep -q "$tmp/busy is in use by process $pid" "$tmp/try.log" || fail "$*: $(cat "$tmp/try.log")"
}
try "$G" run tests/data/small.ini --out "$tmp/busy" --quiet --force --seed 2
try "$G" run --resume "$tmp/busy" --quiet
"$G" run tests/data/small.ini --out "$tmp/t" --quiet
try "$G" render "$tmp/t/traj.xyz" --preset tests/data/small.ini --out "$tmp/busy"
try "$G" analyze "$tmp/t/traj.xyz" --preset tests/data/small.ini --out "$tmp/busy"
kill -TERM "$pid"
wait "$pid" || true
# the lock goes with its process, however it ended: the resume may start now
"$G" run --resume "$tmp/busy" --quiet --set run.duration=0.2 2>/dev/null && fail "a --set was accepted"
"$G" run tests/data/small.ini --out "$tmp/busy" --quiet --force --set run.duration=0.2 ||
  fail "--force after the holder ended failed"

# another run's products
d="$tmp/mixed"
"$G" run tests/data/small.ini --out "$d" --quiet --set output.products=series,frames \
  --set render.width=64 --set render.frame_interval=0.02
[ -f "$d/traj.xyz" ] || fail "the first run has no trajectory"
n_old=$(ls "$d/frames" | wc -l)
rc=0
"$G" run tests/data/small.ini --out "$d" --quiet --set run.trajectory_interval=0 2>"$tmp/m.log" || rc=$?
[ "$rc" -eq 1 ] || fail "a run into another run's directory exited $rc"
for word in params.ini traj.xyz frames "--resume" "--force"; do
  grep -q -- "$word" "$tmp/m.log" || fail "the refusal does not name $word: $(cat "$tmp/m.log")"
done
[ "$(ls "$d/frames" | wc -l)" -eq "$n_old" ] || fail "the refused run changed the frames"
cat >"$tmp/notraj.ini" <<INI
base = $(pwd)/tests/data/small.ini
[run]
trajectory_interval = 0
[output]
products = series
INI
"$G" run "$tmp/notraj.ini" --out "$d" --quiet --force || fail "--force failed"
[ ! -e "$d/traj.xyz" ] || fail "--force kept the old traj.xyz"
[ ! -e "$d/frames" ] || fail "--force kept the old frames"
grep -q "^products = series$" "$d/params.ini" || fail "params.ini is not the new run's"
# an interrupted directory: the refusal says it can be resumed
interrupted="$tmp/int"
"$G" run tests/data/small.ini --out "$interrupted" --quiet --set run.duration=1000 2>/dev/null &
p2=$!
k=0
while [ ! -f "$interrupted/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.01; k=$((k + 1)); done
kill -TERM "$p2"
wait "$p2" || true
rc=0
"$G" run tests/data/small.ini --out "$interrupted" --quiet 2>"$tmp/i.log" || rc=$?
[ "$rc" -eq 1 ] && grep -q "checkpoint.bin" "$tmp/i.log" && grep -q "continue it with granseg run --resume" "$tmp/i.log" ||
  fail "rerun into an interrupted directory: exit $rc: $(cat "$tmp/i.log")"
[ -f "$interrupted/checkpoint.bin" ] || fail "the refused rerun discarded the checkpoint"
# a directory longer than PATH_MAX (25 nested names of 200 bytes): refused at once, naming the
# path, never cut into a shorter path that names another directory
long="$tmp/long"
name=$(printf '%0200d' 0 | tr 0 d)
i=0
while [ $i -lt 25 ]; do long="$long/$name"; i=$((i + 1)); done
for how in "--out" "--resume"; do
  rc=0
  if [ "$how" = --out ]; then
    "$G" run presets/demo.ini --out "$long" --quiet 2>"$tmp/long.log" || rc=$?
  else
    "$G" run --resume "$long" --quiet 2>"$tmp/long.log" || rc=$?
  fi
  [ "$rc" -ne 0 ] || fail "a run with $how of ${#long} bytes exited 0"
  grep -Eq "path too long|File name too long" "$tmp/long.log" ||
    fail "$how of ${#long} bytes: no 'path too long': $(cut -c1-300 "$tmp/long.log")"
  grep -qF "$tmp/long/ddd" "$tmp/long.log" || fail "$how of ${#long} bytes: the path is not named"
  [ -z "$(find "$tmp/long" -type f 2>/dev/null)" ] || fail "$how of ${#long} bytes left files"
done
echo ok
