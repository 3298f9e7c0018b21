#!/bin/sh
# A stop request acts within 1 s of wall time whatever the physics: in the slow configurations
# (a 1 MHz tray, where each sample interval holds millions of update epochs; a hot start, where
# it holds millions of collisions) SIGTERM and SIGINT checkpoint and exit 130 within 1 s. A run
# stopped between two events, at any moment, resumes to the bytes of the uninterrupted run.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "signals: $*"; exit 1; }
now() { date +%s.%N; }
n=0
for conf in "tray.frequency=1e6" "init.velocity_rms=1e3"; do
  for sig in TERM INT; do
    n=$((n + 1))
    d="$tmp/slow$n"
    "$G" run tests/data/small.ini --out "$d" --quiet --set run.duration=1000 \
      --set run.checkpoint_interval=0 --set "$conf" 2>"$d.log" &
    pid=$!
    # wait until the run is in its event loop (params.ini is written before it starts)
    k=0
    while [ ! -f "$d/series.csv" ] && [ $k -lt 500 ]; do sleep 0.02; k=$((k + 1)); done
    sleep 0.5
    t0=$(now)
    kill -"$sig" "$pid"
    k=0
    while kill -0 "$pid" 2>/dev/null && [ $k -lt 100 ]; do sleep 0.02; k=$((k + 1)); done
    t1=$(now)
    kill -0 "$pid" 2>/dev/null && { kill -KILL "$pid"; fail "$conf: still running 2 s after SIG$sig"; }
    rc=0
    wait "$pid" || rc=$?
    [ "$rc" -eq 130 ] || fail "$conf, SIG$sig: exit $rc, not 130: $(cat "$d.log")"
    awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 1.0) }' ||
      fail "$conf, SIG$sig: $(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }') s to stop"
    [ -f "$d/checkpoint.bin" ] || fail "$conf, SIG$sig: no checkpoint"
    grep -q "continue with: granseg run --resume" "$d.log" || fail "$conf: no resume hint"
  done
done
# Interrupted at a few moments between samples, each resumes to the same bytes.
S="--set run.duration=1.5 --set run.checkpoint_interval=0"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/ref" --quiet $S
for wait_s in 0.01 0.1 0.3; do
  d="$tmp/cut$wait_s"
  # shellcheck disable=SC2086
  "$G" run tests/data/small.ini --out "$d" --quiet $S 2>"$d.log" &
  pid=$!
  k=0
  while [ ! -f "$d/series.csv" ] && [ $k -lt 500 ]; do sleep 0.01; k=$((k + 1)); done
  sleep "$wait_s"
  kill -TERM "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" || rc=$?
  [ "$rc" -eq 130 ] || [ "$rc" -eq 0 ] || fail "exit $rc after SIGTERM: $(cat "$d.log")"
  if [ "$rc" -eq 130 ]; then
    "$G" run --resume "$d" --quiet || fail "the resume after $wait_s s failed"
  fi
  cmp "$tmp/ref/series.csv" "$d/series.csv" || fail "series.csv differs ($(cat "$d.log"))"
  cmp "$tmp/ref/traj.xyz" "$d/traj.xyz" || fail "traj.xyz differs ($(cat "$d.log"))"
done
echo ok
