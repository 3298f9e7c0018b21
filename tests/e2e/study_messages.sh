#!/bin/sh
# A batch refuses, before anything runs (exit 2, nothing in the store, no time spent on its
# 100 s members), a [sweep] measure that is not a series.csv column of its members, a ratio
# with one such column, an x that is neither compacity nor a swept key, and a swept key that no
# section has; each message names the preset file and line, [sweep] and the key. A worker that
# dies without writing to its log (SIGKILL) is reported with "its log ... is empty".
set -eu
G=${GRANSEG:-build/granseg}
G=$(cd "$(dirname "$G")" && pwd)/$(basename "$G")
root=$(pwd)
tmp=$(mktemp -d)
workers() { pgrep -f -- "$tmp/S --out .* --sim [0-9]" || true; }
cleanup() {
  for p in $(workers); do kill -KILL "$p" 2> /dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$tmp"
cat > base.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 550
[run]
duration = 100
[sample]
measures = msw
[output]
products = series
INI
refused() { # name, expected message, [sweep] lines
  printf 'base = base.ini\n[sweep]\n%s\n' "$3" > "$1.ini"
  rc=0
  "$G" batch "$1.ini" --store "R_$1" --out "O_$1" -j 1 --quiet 2> "$1.err" || rc=$?
  [ "$rc" -eq 2 ] || { cat "$1.err"; fail "$1: exit $rc, not 2"; }
  grep -qF "$2" "$1.err" || { cat "$1.err"; fail "$1: the message does not say: $2"; }
  [ ! -e "R_$1" ] || fail "$1: the store was written"
}
refused measure "granseg batch: measure.ini:4: [sweep] measure = bogus: 'bogus' is not a series.csv column of member m000 (its columns: t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,msw;" \
  "system.n_p = 500, 550
measure = bogus"
refused ratio "ratio.ini:4: [sweep] measure = msw/nope: 'nope' is not a series.csv column" \
  "system.n_p = 500, 550
measure = msw/nope"
refused x "granseg batch: x.ini:4: [sweep] x = bogus is neither compacity nor a swept key (swept: system.n_p)" \
  "system.n_p = 500, 550
x = bogus"
refused nokey "granseg batch: nokey.ini:3: [sweep] system.nokey = 1: unknown key 'nokey' in [system]" \
  "system.nokey = 1, 2"
if grep -q -- "--set" nokey.err; then cat nokey.err; fail "a [sweep] key is named as a --set override"; fi
# the same from the command line names --set
rc=0
"$G" batch measure.ini --set sweep.measure=nope --store R_set --out O_set --quiet 2> set.err || rc=$?
[ "$rc" -eq 2 ] && grep -qF -- "--set: [sweep] measure = nope:" set.err || { cat set.err; fail "--set sweep.measure"; }

# a worker killed before it writes anything: its empty log is said to be empty
printf 'base = base.ini\n[sweep]\nsystem.n_p = 550\naggregate = series\n' > slow.ini
"$G" batch slow.ini --store S --out B -j 1 --quiet 2> killed.err &
pid=$!
i=0
while [ -z "$(workers)" ]; do
  i=$((i + 1))
  [ "$i" -lt 200 ] || { cat killed.err; fail "the worker did not start"; }
  sleep 0.05
done
kill -KILL "$(workers)"
rc=0
wait "$pid" || rc=$?
[ "$rc" -eq 1 ] || { cat killed.err; fail "a killed worker: exit $rc, not 1"; }
grep -q "^granseg batch: member m000 killed by signal 9; its log $tmp/S/[0-9a-f]\{16\}/log.txt is empty$" killed.err ||
  { cat killed.err; fail "the empty log is not said to be empty"; }
echo "ok"
