#!/bin/sh
# A checkpoint holds only defined bytes: two identical batches keep byte-identical final.bin
# files in their run stores (struct padding and the unused ends of the neighbour lists and
# cells are written as zeros, not as what the heap held), and valgrind finds no uninitialised
# byte written by a run that checkpoints (skipped where valgrind is absent or cannot run
# granseg: tests/support/valgrind.sh).
set -eu
G=$(realpath "${GRANSEG:-build/granseg}")
root=$(pwd)
. tests/support/valgrind.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "checkpoint_bytes: $*"; exit 1; }
cat >"$tmp/s.ini" <<INI
base = $root/tests/data/small.ini
[run]
duration = 0.3
checkpoint_interval = 0.1
[sample]
measures = msw, temperature
msw_interval = 0.1
[sweep]
system.n_p = 300:400:100
runs = 1
INI
for k in 1 2; do
  "$G" batch "$tmp/s.ini" --out "$tmp/out$k" --store "$tmp/store$k" -j 1 --quiet
done
n=0
for f in "$tmp"/store1/*/o-*/final.bin; do
  [ -f "$f" ] || continue
  rel=${f#"$tmp/store1/"}
  cmp "$f" "$tmp/store2/$rel" || fail "final.bin differs between identical batches: $rel"
  n=$((n + 1))
done
[ "$n" -eq 2 ] || fail "$n final.bin files, expected 2"
why=$(valgrind_skip_reason "$G")
if [ -n "$why" ]; then
  echo "ok ($n final.bin files equal; the valgrind check skipped: $why)"
else
  valgrind --error-exitcode=9 "$G" run tests/data/small.ini --out "$tmp/vg" --quiet \
    --set run.duration=0.06 --set run.checkpoint_interval=0.02 --set output.products=series \
    --set sample.measures=msw,temperature 2>"$tmp/vg.log" ||
    fail "valgrind: $(grep -A12 -m 1 'uninitialised\|Invalid\|Illegal' "$tmp/vg.log")"
  ! grep -q uninitialised "$tmp/vg.log" || fail "$(grep -A12 -m 1 uninitialised "$tmp/vg.log")"
  echo "ok ($n final.bin files equal; valgrind clean)"
fi
