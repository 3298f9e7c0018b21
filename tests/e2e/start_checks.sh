#!/bin/sh
# What a run would refuse at its start is refused before anything is written (exit 2, naming
# the key and where it was set): a colour that is no #rrggbb, a crop of the wrong length or
# empty, a figure without times, frames too large, a video preset the codec does not have, a
# lattice too small for its disks. A start that fails at run time all the same leaves nothing
# behind, so that the corrected run needs no --force. run, analyze and render agree on a
# malformed trajectory (exit 2). Messages name the file, the key and the reason: out of memory
# at a large render.width, a key reference that cannot be written, a compacity beyond any
# tray (no 300-digit numbers).
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "start_checks: $*"; exit 1; }
P=tests/data/small.ini
IMG="--set output.products=series,movie,figure --set render.frame_times=0.1,0.2 --set render.width=64"
n=0
while IFS='|' read -r want sets; do
  n=$((n + 1))
  rc=0
  # shellcheck disable=SC2086
  "$G" run $P --out "$tmp/c$n" --quiet $IMG $sets 2>"$tmp/c.log" || rc=$?
  [ "$rc" -eq 2 ] || fail "$sets: exit $rc, not 2: $(cat "$tmp/c.log")"
  grep -qF -- "$want" "$tmp/c.log" || fail "$sets: not '$want': $(cat "$tmp/c.log")"
  [ ! -e "$tmp/c$n" ] || fail "$sets: the refused run wrote $(ls -A "$tmp/c$n")"
done <<EOF
--set: [render] background: 'bogus' is not a colour #rrggbb|--set render.background=bogus
--set: [render] p_colour: '#12345' is not a colour #rrggbb|--set render.p_colour=#12345
--set: [render] crop needs 4 numbers (x0, y0, x1, y1), got 2|--set render.crop=1,2
--set: [render] crop 0.01, 0.01, 0.01, 0.02 is empty|--set render.crop=0.01,0.01,0.01,0.02
small.ini: the figure needs [output] figure_times or [render] frame_times|--set render.frame_times=
--set: [render] width = 16384 gives frames of 16384 x 8192 px|--set render.width=16384 --set render.supersample=2
--set: [video] preset: 'bogus' is not an x264 preset (with codec = h264: ultrafast, superfast,|--set video.preset=bogus
--set: [video] preset: '20' is not a libvpx cpu-used value|--set video.codec=vp9 --set video.preset=20
[init] method = lattice: 791 disks do not fit on a square lattice|--set init.method=lattice --set system.compacity=0.8
EOF
# a key set in a file is named by its file and line
printf 'base = %s/%s\n[render]\nbackground = #e6e2d8\nc_colour = brown\n' "$(pwd)" "$P" >"$tmp/colour.ini"
rc=0
# shellcheck disable=SC2086
"$G" run "$tmp/colour.ini" --out "$tmp/cf" --quiet $IMG 2>"$tmp/cf.log" || rc=$?
[ "$rc" -eq 2 ] && grep -qF "$tmp/colour.ini:4: [render] c_colour: 'brown' is not a colour #rrggbb" "$tmp/cf.log" ||
  fail "a colour in a file: exit $rc: $(cat "$tmp/cf.log")"
# a start that fails when it runs leaves nothing: the plain rerun is not refused
d="$tmp/jam"
rc=0
"$G" run $P --out "$d" --quiet --set init.method=random --set system.compacity=0.72 2>"$tmp/j.log" || rc=$?
[ "$rc" -eq 1 ] && grep -q "method = random cannot place disk" "$tmp/j.log" || fail "jam: exit $rc: $(cat "$tmp/j.log")"
[ -z "$(ls "$d")" ] || fail "the failed start left $(ls "$d")"
"$G" run $P --out "$d" --quiet --set run.duration=0.04 || fail "the corrected run into $d failed"
# one malformed trajectory, one exit code
"$G" run $P --out "$tmp/t" --quiet
awk 'NR == 12 { $2 = "x" } 1' "$tmp/t/traj.xyz" >"$tmp/bad.xyz"
for cmd in analyze render run; do
  rc=0
  if [ $cmd = run ]; then
    "$G" run $P --out "$tmp/b_$cmd" --quiet --set init.method=file --set "init.file=$tmp/bad.xyz" \
      2>"$tmp/b.log" || rc=$?
  else
    "$G" $cmd "$tmp/bad.xyz" --preset $P --set render.width=64 --out "$tmp/b_$cmd" --quiet \
      2>"$tmp/b.log" || rc=$?
  fi
  [ "$rc" -eq 2 ] && grep -q "bad.xyz:12: not a finite number" "$tmp/b.log" ||
    fail "$cmd of a malformed trajectory: exit $rc: $(cat "$tmp/b.log")"
done
# out of memory at a large width names the file, the key and the reason (not under a
# sanitizer, whose shadow memory no address-space limit admits)
rc=0
(
  ulimit -v 2500000
  exec "$G" run $P --out "$tmp/big" --quiet --set output.products=figure --set run.duration=0.12 \
    --set render.frame_times=0.02,0.04,0.06,0.08,0.1,0.12 --set render.width=16384
) 2>"$tmp/big.log" || rc=$?
if ! grep -q Sanitizer "$tmp/big.log"; then
  [ "$rc" -eq 1 ] || fail "16384 px in 2.5 GB: exit $rc: $(cat "$tmp/big.log")"
  grep -q "$tmp/big/figure.png: out of memory (.*); \[render\] width = 16384 sets the frames' size" \
    "$tmp/big.log" || fail "16384 px in 2.5 GB: $(cat "$tmp/big.log")"
fi
# a key reference that cannot be written names where it went and why
rc=0
"$G" keys >/dev/full 2>"$tmp/k.log" || rc=$?
[ "$rc" -eq 1 ] && grep -qx "granseg keys: stdout: cannot write the key reference: No space left on device" \
  "$tmp/k.log" || fail "keys > /dev/full: exit $rc: $(cat "$tmp/k.log")"
# a compacity far beyond any tray is a number of a few digits
rc=0
"$G" plan $P --set system.lx=1e-300 2>"$tmp/p.log" >/dev/null || rc=$?
[ "$rc" -eq 2 ] && grep -q "\[system\] compacity 2.414e+298 is beyond what fits" "$tmp/p.log" &&
  [ "$(wc -c <"$tmp/p.log")" -lt 200 ] || fail "compacity of lx = 1e-300: exit $rc: $(cat "$tmp/p.log")"
echo ok
