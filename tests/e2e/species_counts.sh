#!/bin/sh
# Collision counts by species pair across checkpoints. tests/data/checkpoint_v3/ keeps two run
# directories interrupted at t = 1 s whose simulation state is in the GSSMCHK3 layout, without
# the counts by species pair: the one measured by msw and available_area resumes and ends with
# the bytes of an uninterrupted run of the generation that wrote it (below); the one with the
# temperature measure, whose series would need the counts, is refused with the reason and left
# as it was, and --force starts it again.
# A temperature run interrupted and resumed now (GSSMCHK4) ends as the uninterrupted one, and
# runs of one species count only their own pairs and walls.
set -eu
G=${GRANSEG:-build/granseg}
D=tests/data/checkpoint_v3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "species_counts: $*"; exit 1; }

for k in plain temperature; do
  grep -aq 3KHCMSSG "$D/$k/checkpoint.bin" || fail "$D/$k/checkpoint.bin is not in the GSSMCHK3 layout"
  "$G" run "$D/$k.ini" --out "$tmp/fresh_$k" --quiet || fail "a fresh run of $k.ini"
done
cp -r "$D/plain" "$tmp/plain"
"$G" run --resume "$tmp/plain" --quiet || fail "the GSSMCHK3 checkpoint without the temperature measure does not resume"
# The checkpoints were written by the first trajectory generation: under it the resumed run
# ends with the bytes of an uninterrupted one; under a later one it goes on from the file's
# state as that generation moves particles, keeping the rows written before the checkpoint,
# and two resumes of the file end alike.
generation=$("$G" info "$D/plain.ini" | sed -n 's/^trajectory_generation = \([0-9]*\) .*/\1/p')
if [ "$generation" = 1 ]; then
  cmp "$tmp/plain/series.csv" "$tmp/fresh_plain/series.csv" ||
    fail "the run resumed from GSSMCHK3 differs from an uninterrupted one"
else
  rows=$(wc -l < "$D/plain/series.csv")
  head -n "$rows" "$tmp/plain/series.csv" | cmp -s - "$D/plain/series.csv" ||
    fail "the run resumed from GSSMCHK3 rewrote the rows before its checkpoint"
  [ "$(wc -l < "$tmp/plain/series.csv")" -eq "$(wc -l < "$tmp/fresh_plain/series.csv")" ] ||
    fail "the run resumed from GSSMCHK3 does not reach the end of an uninterrupted one"
  cp -r "$D/plain" "$tmp/plain_again"
  "$G" run --resume "$tmp/plain_again" --quiet || fail "the second resume of the GSSMCHK3 checkpoint"
  cmp "$tmp/plain/series.csv" "$tmp/plain_again/series.csv" ||
    fail "two resumes of one GSSMCHK3 checkpoint end differently"
fi
[ ! -e "$tmp/plain/checkpoint.bin" ] || fail "the finished resume left its checkpoint"

cp -r "$D/temperature" "$tmp/temperature"
rc=0
"$G" run --resume "$tmp/temperature" --quiet 2>"$tmp/refused.log" || rc=$?
[ "$rc" -eq 1 ] || fail "resuming GSSMCHK3 with the temperature measure exited $rc: $(cat "$tmp/refused.log")"
for phrase in "without collision counts by species pair" "collisions_cc" "--force"; do
  grep -q -- "$phrase" "$tmp/refused.log" || fail "the refusal does not say '$phrase': $(cat "$tmp/refused.log")"
done
for f in checkpoint.bin series.csv params.ini; do
  cmp -s "$D/temperature/$f" "$tmp/temperature/$f" || fail "the refused resume changed $f"
done
"$G" run "$D/temperature.ini" --out "$tmp/temperature" --force --quiet || fail "--force after the refusal"
cmp "$tmp/temperature/series.csv" "$tmp/fresh_temperature/series.csv" || fail "--force does not start afresh"

# interrupted after its first checkpoint (t = 1 s), then resumed: the counts go on from the file
"$G" run "$D/temperature.ini" --out "$tmp/cut" --quiet 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/cut/checkpoint.bin" ] && [ $k -lt 2000 ]; do sleep 0.005; k=$((k + 1)); done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$tmp/cut/checkpoint.bin" ] || fail "no checkpoint to resume"
grep -aq 4KHCMSSG "$tmp/cut/checkpoint.bin" || fail "a new checkpoint is not in the GSSMCHK4 layout"
"$G" run --resume "$tmp/cut" --quiet || fail "a GSSMCHK4 checkpoint with the temperature measure does not resume"
cmp "$tmp/cut/series.csv" "$tmp/fresh_temperature/series.csv" || fail "the resumed temperature run differs"

# one species: its own pairs and walls only
"$G" run "$D/temperature.ini" --set system.n_c=0 --out "$tmp/only_p" --quiet || fail "a run of p's"
"$G" run "$D/temperature.ini" --set system.n_p=0 --set system.n_c=60 --out "$tmp/only_c" --quiet ||
  fail "a run of c's"
for k in only_p only_c; do
  awk -F, -v k="$k" '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { cc = $c["collisions_cc"]; cp = $c["collisions_cp"]; pp = $c["collisions_pp"]
      cw = $c["collisions_cw"]; pw = $c["collisions_pw"]; n = $c["collisions"]
      own = k == "only_p" ? pp + pw : cc + cw
      if (cp != 0 || own != n) { print "species_counts: " k " row " NR ": " $0; bad = 1; exit 1 }
      last = n }
    END { if (!bad && !(last > 100)) { print "species_counts: " k " has only " last " collisions"; exit 1 } }' \
    "$tmp/$k/series.csv" || exit 1
done
echo "ok: GSSMCHK3 resumes or is refused as documented, GSSMCHK4 resumes the counts, one species counts its own"
