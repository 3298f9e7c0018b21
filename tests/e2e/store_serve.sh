#!/bin/sh
# The run store serves a request from a stored observer that differs only in its duration, and
# what it serves is the bytes of the same batch into an empty store: a batch of 4.05 s into S,
# then a batch sweeping run.duration = 3.05, 3 into S (3.05: the stored rows before 3.05; 3: a
# row is due at its end, so it runs) against the same batch into an empty store, member by
# member and the aggregate; a batch of 4.5 s continues the 4.05 s observer from its final
# state, against an empty store too; a stored observer whose params.ini is missing is run
# again, to the same bytes. One small batch of the three kinds of service (rows served, run,
# continued) runs under valgrind, parent and workers: no memory error (skipped where valgrind
# cannot run granseg: tests/support/valgrind.sh).
set -eu
. tests/support/e2e_setup.sh
. tests/support/valgrind.sh
cd "$tmp"
cat > base.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 550
[run]
duration = 4.05
[sample]
measures = msw
[output]
products = series
INI
printf 'base = base.ini\n[sweep]\nsystem.n_p = 550\naggregate = series\n' > a.ini
printf 'base = base.ini\n[sweep]\nrun.duration = 3.05, 3\naggregate = series\n' > b.ini
printf 'base = base.ini\n[sweep]\nrun.duration = 4.5\naggregate = series\n' > c.ini
# the CSV files of two batch directories, byte for byte
same() { # a b
  for f in figure_msw.csv m000/series.csv m000/params.ini; do
    cmp "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"
  done
  [ ! -e "$1/m001" ] || cmp "$1/m001/series.csv" "$2/m001/series.csv" ||
    fail "$2/m001/series.csv differs from $1/m001/series.csv"
}

"$G" batch a.ini --store S --out A -j 1 --quiet
"$G" batch b.ini --store S --out B -j 1 --quiet
"$G" batch b.ini --store E1 --out B_empty -j 1 --quiet
[ "$(wc -l < B_empty/m001/series.csv)" -eq 32 ] || fail "3 s: not 31 rows (0 .. 3) in an empty store"
same B_empty B
"$G" batch c.ini --store S --out C -j 1 --quiet
"$G" batch c.ini --store E2 --out C_empty -j 1 --quiet
same C_empty C

# the 4.05 s observer without its params.ini: run again, the same bytes
obs=$(dirname "$(grep -l '^duration = 4.0499' S/*/o-*/params.ini)")
rm "$obs/params.ini"
"$G" batch a.ini --store S --out A2 -j 1 --quiet 2> err || { cat err; fail "a missing params.ini"; }
same A A2
[ -f "$obs/params.ini" ] || fail "the observer was not run again"

why=$(cd "$root" && valgrind_skip_reason "$G")
if [ -n "$why" ]; then
  echo "ok (the valgrind check skipped: $why)"
else
  cat > tiny.ini <<INI
base = $root/presets/standard.ini
[system]
lx = 0.03
ly = 0.01
n_c = 30
n_p = 60
[run]
duration = 0.35
checkpoint_interval = 0.2
[sample]
measures = msw
[output]
products = series
[sweep]
run.duration = 0.35
aggregate = series
INI
  "$G" batch tiny.ini --store V --out V1 -j 1 --quiet
  rc=0
  valgrind -q --error-exitcode=9 --trace-children=yes "$G" batch tiny.ini --store V --out VB \
    --set sweep.run.duration=0.25,0.2,0.45 -j 1 --quiet 2> vg || rc=$?
  [ "$rc" -eq 0 ] || { cat vg V/*/log.txt; fail "valgrind: exit $rc"; }
  echo "ok (valgrind clean)"
fi
