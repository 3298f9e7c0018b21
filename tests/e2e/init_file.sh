#!/bin/sh
# init.method = file: the file decides the particles. params.ini and info record the file's
# counts and radii (not the base preset's); a --set that contradicts the file is refused with
# both numbers; a last frame without particles is an error; such a run resumes to the bytes of
# the uninterrupted one.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "init_file: $*"; exit 1; }
"$G" run tests/data/small.ini --out "$tmp/src" --quiet --set system.n_c=80 --set system.n_p=300 \
  --set run.duration=0.1 --set run.trajectory_interval=0.1
cat >"$tmp/from_file.ini" <<INI
base = $(pwd)/tests/data/small.ini
[init]
method = file
file = $tmp/src/traj.xyz
[run]
duration = 0.8
checkpoint_interval = 0.2
INI
"$G" info "$tmp/from_file.ini" >"$tmp/info.txt"
grep -q "^n_c = 80$" "$tmp/info.txt" && grep -q "^n_p = 300$" "$tmp/info.txt" ||
  fail "info does not show the file's counts: $(grep '^n_[cp] =' "$tmp/info.txt")"
"$G" run "$tmp/from_file.ini" --out "$tmp/a" --quiet
grep -q "^n_c = 80$" "$tmp/a/params.ini" && grep -q "^n_p = 300$" "$tmp/a/params.ini" ||
  fail "params.ini does not record the file's counts"
[ "$(head -n 1 "$tmp/a/traj.xyz")" = 380 ] || fail "the run did not start from the file's 380"
rc=0
"$G" run "$tmp/from_file.ini" --out "$tmp/b" --quiet --set system.n_c=30 --set system.n_p=100 \
  2>"$tmp/b.log" || rc=$?
[ "$rc" -ne 0 ] || fail "a contradicting --set system.n_c ran"
grep -q "\[system\] n_c = 30, but init.file .* holds 80 c particles" "$tmp/b.log" ||
  fail "n_c: $(cat "$tmp/b.log")"
rc=0
"$G" run "$tmp/from_file.ini" --out "$tmp/c" --quiet --set c.radius=5e-4 2>"$tmp/c.log" || rc=$?
[ "$rc" -ne 0 ] || fail "a contradicting --set c.radius ran"
grep -q "\[c\] radius = 0.0005.*have radius 0.00075" "$tmp/c.log" || fail "radius: $(cat "$tmp/c.log")"
printf '0\nLattice="0.045 0 0 0 0.0225 0 0 0 0" Properties=species:S:1:pos:R:3 Time=0\n' >"$tmp/empty.xyz"
rc=0
"$G" run "$tmp/from_file.ini" --out "$tmp/d" --quiet --set "init.file=$tmp/empty.xyz" \
  2>"$tmp/d.log" || rc=$?
[ "$rc" -ne 0 ] || fail "an empty frame ran"
grep -q "its last frame holds no particles" "$tmp/d.log" || fail "empty: $(cat "$tmp/d.log")"
# interrupted and resumed: the bytes of the uninterrupted run
"$G" run "$tmp/from_file.ini" --out "$tmp/e" --quiet --set run.duration=1000 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/e/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.01; k=$((k + 1)); done
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
sed -i 's/^duration = 1000$/duration = 0.8/' "$tmp/e/params.ini"
rc=0
"$G" run --resume "$tmp/e" --quiet 2>"$tmp/e.log" || rc=$?
# the duration is part of the definition the checkpoint holds: an edit is refused, naming it
[ "$rc" -eq 1 ] && grep -q "\[run\] duration = 1000 (checkpoint) vs 0.8.* (params.ini)" "$tmp/e.log" ||
  fail "edited duration: exit $rc: $(cat "$tmp/e.log")"
"$G" run "$tmp/from_file.ini" --out "$tmp/f" --quiet 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/f/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.005; k=$((k + 1)); done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$tmp/f/checkpoint.bin" ]; then
  "$G" run --resume "$tmp/f" --quiet || fail "the resume of a file-started run failed"
fi
cmp "$tmp/a/series.csv" "$tmp/f/series.csv" || fail "series.csv differs after the resume"
cmp "$tmp/a/traj.xyz" "$tmp/f/traj.xyz" || fail "traj.xyz differs after the resume"
echo ok
