#!/bin/sh
# render and analyze leave nothing that looks finished when they fail: an error at a later
# frame leaves no movie.mp4 and no series.csv (nor their .part files); a file without frames is
# an error; a radius <= 0 in the file is refused by both, naming the file and line.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "trajectory_tools: $*"; exit 1; }
"$G" run tests/data/small.ini --out "$tmp/a" --quiet
lines=$(wc -l <"$tmp/a/traj.xyz")
[ "$lines" -eq 2510 ] || fail "traj.xyz has $lines lines, not 5 frames of 502"
# frame 4 of 5 broken in its 10th particle line
awk 'NR == 3 * 502 + 12 { $2 = "x" } 1' "$tmp/a/traj.xyz" >"$tmp/bad.xyz"
rc=0
"$G" analyze "$tmp/bad.xyz" --preset tests/data/small.ini --out "$tmp/an" 2>"$tmp/an.log" || rc=$?
[ "$rc" -ne 0 ] || fail "analyze of a broken frame exited 0"
grep -q "bad.xyz:1518: not a finite number" "$tmp/an.log" || fail "analyze: $(cat "$tmp/an.log")"
[ -z "$(ls "$tmp/an")" ] || [ "$(ls "$tmp/an")" = "" ] || fail "analyze left $(ls "$tmp/an")"
rc=0
"$G" render "$tmp/bad.xyz" --preset tests/data/small.ini --set render.width=64 --out "$tmp/re" \
  2>"$tmp/re.log" || rc=$?
[ "$rc" -ne 0 ] || fail "render of a broken frame exited 0"
[ ! -e "$tmp/re/movie.mp4" ] && [ ! -e "$tmp/re/movie.mp4.part" ] ||
  fail "render left a movie after an error: $(ls "$tmp/re")"
# the same file whole: both succeed
"$G" analyze "$tmp/a/traj.xyz" --preset tests/data/small.ini --out "$tmp/an" 2>/dev/null
[ -f "$tmp/an/series.csv" ] && [ ! -e "$tmp/an/series.csv.part" ] || fail "analyze wrote no series.csv"
[ "$(wc -l <"$tmp/an/series.csv")" -eq 6 ] || fail "analyze: not one row per frame"
: >"$tmp/empty.xyz"
rc=0
"$G" analyze "$tmp/empty.xyz" --out "$tmp/em" 2>"$tmp/em.log" || rc=$?
[ "$rc" -ne 0 ] || fail "analyze of an empty file exited 0"
grep -q "empty.xyz holds no frame" "$tmp/em.log" || fail "analyze empty: $(cat "$tmp/em.log")"
[ ! -e "$tmp/em/series.csv" ] || fail "analyze of an empty file left a series.csv"
# a radius <= 0 in the file
head -n 502 "$tmp/a/traj.xyz" | awk 'NR == 3 { $8 = "-0.001" } 1' >"$tmp/neg.xyz"
for c in analyze render; do
  rc=0
  "$G" $c "$tmp/neg.xyz" --preset tests/data/small.ini --out "$tmp/n$c" 2>"$tmp/n.log" || rc=$?
  [ "$rc" -ne 0 ] || fail "$c accepted a radius <= 0"
  grep -q "neg.xyz:3: radius is not > 0" "$tmp/n.log" || fail "$c: $(cat "$tmp/n.log")"
done
echo ok
