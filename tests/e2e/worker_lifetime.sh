#!/bin/sh
# The pool's workers end with their batch: a batch of two slow simulations on two workers,
# killed by SIGKILL (no handler runs in it) once both workers run, leaves no worker behind
# within a few seconds (each is stopped as SIGTERM stops it, at a checkpoint), and the same
# command again is not refused with an observer "in use": it resumes and finishes both.
set -eu
G=${GRANSEG:-build/granseg}
G=$(cd "$(dirname "$G")" && pwd)/$(basename "$G")
root=$(pwd)
tmp=$(mktemp -d)
# the workers' command lines name the store by its absolute path, the batch's by the one given
workers() { pgrep -f -- "$tmp/S --out .* --sim [0-9]" || true; }
cleanup() {
  for p in $(workers); do kill -KILL "$p" 2> /dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$tmp"
cat > slow.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 550
[run]
duration = 30
checkpoint_interval = 5
[sample]
measures = msw
[output]
products = series
[sweep]
run.seed = 1, 2
aggregate = series
INI

"$G" batch slow.ini --store S --out B -j 2 --quiet 2> first.err &
pid=$!
i=0
while [ "$(workers | wc -l)" -lt 2 ]; do
  i=$((i + 1))
  [ "$i" -lt 200 ] || { cat first.err; fail "the two workers did not start"; }
  kill -0 "$pid" 2> /dev/null || { cat first.err; fail "the batch ended before its workers ran"; }
  sleep 0.05
done
sleep 0.5
kill -KILL "$pid"
wait "$pid" 2> /dev/null || true
i=0
while [ -n "$(workers)" ]; do
  i=$((i + 1))
  [ "$i" -lt 60 ] || { ps -o pid,ppid,args -p "$(workers | tr '\n' ',' | sed 's/,$//')"; fail "workers outlive their killed batch"; }
  sleep 0.05
done

rc=0
"$G" batch slow.ini --store S --out B -j 2 --quiet 2> again.err || rc=$?
if grep -q "in use" again.err; then cat again.err; fail "the rerun was refused: an observer in use"; fi
[ "$rc" -eq 0 ] || { cat again.err; fail "the rerun failed with exit $rc"; }
[ -f B/m000/.done ] && [ -f B/m001/.done ] || fail "the rerun did not finish both members"
echo "ok (no worker left within $((i * 50)) ms of the SIGKILL)"
