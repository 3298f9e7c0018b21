#!/bin/sh
# Same preset and seed, same plot bytes, PDFs included: two identical runs a second apart give
# byte-identical plot PNGs and PDFs (cairo's /CreationDate is blanked: cairo 1.16 takes no
# SOURCE_DATE_EPOCH), and a run interrupted by SIGTERM and resumed gives the uninterrupted
# run's plots (its title is the preset's name, read back from params.ini, not "params").
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
pid=
cleanup() { [ -z "$pid" ] || kill -KILL "$pid" 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "plot_bytes: $*"; exit 1; }
S="--set run.duration=3 --set run.checkpoint_interval=0 --set run.trajectory_interval=0
   --set output.products=series,plot --set sample.measures=msw"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/a" --quiet $S
sleep 1.1
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/b" --quiet $S
n=0
for f in "$tmp"/a/plot_*.png "$tmp"/a/plot_*.pdf; do
  [ -f "$f" ] || continue
  cmp "$f" "$tmp/b/${f##*/}" || fail "${f##*/} differs between identical runs"
  n=$((n + 1))
done
[ "$n" -ge 2 ] || fail "only $n plot files"
! grep -q CreationDate "$tmp"/a/plot_*.pdf || fail "a PDF holds a /CreationDate"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/c" --quiet $S 2>"$tmp/c.log" &
pid=$!
k=0
# The signal waits for the run to be a little way in, counted in samples rather than seconds,
# which a fast build outruns.
lines() { if [ -f "$1" ]; then wc -l <"$1"; else echo 0; fi; }
while [ "$(lines "$tmp/c/series.csv")" -lt 20 ] && [ $k -lt 3000 ] && kill -0 "$pid" 2>/dev/null; do
  sleep 0.01
  k=$((k + 1))
done
kill -TERM "$pid" 2>/dev/null || fail "the run ended before the signal"
rc=0
wait "$pid" || rc=$?
pid=
[ "$rc" -eq 130 ] || fail "exit $rc, not 130: $(cat "$tmp/c.log")"
"$G" run --resume "$tmp/c" --quiet
for f in "$tmp"/a/plot_*.png "$tmp"/a/plot_*.pdf "$tmp/a/series.csv"; do
  [ -f "$f" ] || continue
  cmp "$f" "$tmp/c/${f##*/}" || fail "${f##*/} of the resumed run differs"
done
echo "ok ($n plot files equal)"
