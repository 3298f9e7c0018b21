#!/bin/sh
# The start of a run is bounded too. A start that cannot be placed (radii 1e26 apart, a tray of
# 1e300 m, a lattice too small for its disks) is refused at once with exit 2, naming the keys,
# alone and inside a batch; a start that merely takes long (a million collisions per particle
# to equilibrate, or 100,000 disks in a tray of 6 x 3 m, or a long trajectory to start from)
# stops within 1.5 s of SIGTERM or SIGINT with exit 130, alone and inside a batch, and leaves
# nothing that a plain run would refuse.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "start_signals: $*"; exit 1; }
now() { date +%s.%N; }
# impossible starts: exit 2 within 5 s, naming the key
n=0
while IFS='|' read -r want sets; do
  n=$((n + 1))
  rc=0
  # shellcheck disable=SC2086
  timeout -k 1 5 "$G" run tests/data/small.ini --out "$tmp/imp$n" --quiet $sets 2>"$tmp/imp.log" ||
    rc=$?
  [ "$rc" -eq 2 ] || fail "$sets: exit $rc, not 2: $(cat "$tmp/imp.log")"
  grep -qF -- "$want" "$tmp/imp.log" || fail "$sets: the refusal names no $want: $(cat "$tmp/imp.log")"
  [ ! -e "$tmp/imp$n" ] || fail "$sets: the refused run created its directory"
done <<EOF
[c] radius = 1e-30 m|--set c.radius=1e-30
[p] radius = 1e-30 m|--set p.radius=1e-30
[system] lx = 1e+300 m|--set system.lx=1e300
[system] lx = 1e+300 m|--set system.lx=1e300 --set init.method=lattice
[system] lx = 1e+300 m|--set system.lx=1e300 --set init.method=random
[init] method = lattice: 600 disks do not fit|--set init.method=lattice --set system.n_p=500
EOF
# slow starts: stopped within 1.5 s (none has reached its first sample when the signal comes)
stop_within() { # PID NAME: the process ends within 1.5 s of SIGTERM (sent now) with exit 130
  t0=$(now)
  kill -"$3" "$1"
  k=0
  while kill -0 "$1" 2>/dev/null && [ $k -lt 150 ]; do sleep 0.02; k=$((k + 1)); done
  t1=$(now)
  kill -0 "$1" 2>/dev/null && { kill -KILL "$1"; fail "$2: still running 3 s after SIG$3"; }
  rc=0
  wait "$1" || rc=$?
  [ "$rc" -eq 130 ] || fail "$2, SIG$3: exit $rc, not 130"
  awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 1.5) }' ||
    fail "$2, SIG$3: $(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }') s to stop"
}
n=0
for conf in "--set init.equilibrate=1000000 --set init.velocity_rms=1e3" \
  "--set system.lx=6 --set system.ly=3 --set system.n_p=100000"; do
  for sig in TERM INT; do
    n=$((n + 1))
    d="$tmp/slow$n"
    # shellcheck disable=SC2086
    "$G" run tests/data/small.ini --out "$d" --quiet $conf 2>"$d.log" &
    pid=$!
    sleep 0.7
    [ ! -f "$d/series.csv" ] || fail "$conf: the start ended before the signal; make it slower"
    stop_within "$pid" "$conf" "$sig"
    grep -q "interrupted while the initial condition was being built" "$d.log" ||
      fail "$conf: $(cat "$d.log")"
    # nothing is left to resume, and nothing that a new run would call another run's
    [ -z "$(ls "$d")" ] || fail "$conf: the interrupted start left $(ls "$d")"
  done
done
"$G" run tests/data/small.ini --out "$tmp/slow1" --quiet --set run.duration=0.02 ||
  fail "a plain run into the directory of an interrupted start failed"
# a long trajectory to start from (1,500 frames, 95 MB) is read frame by frame, when the preset
# loads and when the run starts, and a stop request ends either reading
"$G" run tests/data/small.ini --out "$tmp/short" --quiet
i=0
while [ $i -lt 300 ]; do cat "$tmp/short/traj.xyz"; i=$((i + 1)); done >"$tmp/long.xyz"
"$G" run tests/data/small.ini --out "$tmp/from_file" --quiet --set init.method=file \
  --set "init.file=$tmp/long.xyz" 2>"$tmp/from_file.log" &
pid=$!
sleep 0.5
stop_within "$pid" "init.file of 95 MB" TERM
grep -Eq "interrupted while (init.file )?$tmp/long.xyz was read" "$tmp/from_file.log" ||
  fail "init.file of 95 MB: $(cat "$tmp/from_file.log")"
rm -f "$tmp/long.xyz"
# inside a batch: an impossible member is refused before anything runs; a slow start in a
# worker stops with the batch
cat >"$tmp/s.ini" <<INI
base = $(pwd)/tests/data/small.ini
[init]
equilibrate = 1000000
velocity_rms = 1e3
[sweep]
system.n_p = 300:400:100
aggregate = none
INI
rc=0
timeout -k 1 10 "$G" batch "$tmp/s.ini" --out "$tmp/bi" --store "$tmp/runs_i" -j 2 --quiet \
  --set c.radius=1e-30 2>"$tmp/bi.log" || rc=$?
[ "$rc" -eq 2 ] && grep -qF "[c] radius = 1e-30 m" "$tmp/bi.log" ||
  fail "a batch of impossible members: exit $rc: $(cat "$tmp/bi.log")"
"$G" batch "$tmp/s.ini" --out "$tmp/b" --store "$tmp/runs_b" -j 2 --quiet 2>"$tmp/b.log" &
pid=$!
k=0
while [ "$(ls "$tmp"/runs_b/*/o-*/params.ini 2>/dev/null | wc -l)" -lt 2 ] && [ $k -lt 250 ]; do
  sleep 0.02
  k=$((k + 1))
done
sleep 0.3
stop_within "$pid" "batch" TERM
echo ok
