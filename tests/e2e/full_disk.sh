#!/bin/sh
# A full disk (a 200 kB tmpfs where this machine allows mounting one, else a 200 kB file-size
# limit): the run fails naming the file and the system's reason; series.csv and traj.xyz end on
# a complete row and a complete frame; no movie, figure or plot is left looking finished; a PNG
# frame that does not fit says why instead of libpng's "Write Error".
set -eu
G=$(realpath "${GRANSEG:-build/granseg}")
tmp=$(mktemp -d)
disk="$tmp/disk"
mkdir "$disk"
mounted=0
cleanup() { [ "$mounted" -eq 0 ] || umount "$disk" 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "full_disk: $*"; exit 1; }
fresh_disk() { # an empty 200 kB disk at $disk (or the file-size limit on a plain directory)
  if [ "$mounted" -eq 1 ]; then umount "$disk"; mounted=0; fi
  rm -rf "$disk"
  mkdir "$disk"
  if mount -t tmpfs -o size=200k tmpfs "$disk" 2>/dev/null; then
    mounted=1
    reason="No space left on device"
  else
    reason="File too large"
  fi
}
limited() { # runs "$@" under the file-size limit when no tmpfs could be mounted
  if [ "$mounted" -eq 1 ]; then "$@"; else (trap '' XFSZ; ulimit -f 200; "$@"); fi
}
fresh_disk
rc=0
limited "$G" run tests/data/small.ini --out "$disk/run" --quiet --set run.duration=2 \
  --set output.products=series,trajectory,movie --set render.width=64 \
  --set render.frame_interval=0.05 2>"$tmp/run.log" || rc=$?
[ "$rc" -eq 1 ] || fail "exit $rc on a full disk: $(cat "$tmp/run.log")"
grep -q "$reason" "$tmp/run.log" || fail "no system reason: $(cat "$tmp/run.log")"
grep -Eq "cannot write (to )?$disk/run/(traj.xyz|series.csv|checkpoint.bin|movie)" "$tmp/run.log" ||
  fail "the message names no file: $(cat "$tmp/run.log")"
d="$disk/run"
if [ -f "$d/series.csv" ]; then
  [ -z "$(tail -c 1 "$d/series.csv")" ] || fail "series.csv ends inside a row"
  cols=$(head -n 1 "$d/series.csv" | awk -F, '{ print NF }')
  awk -F, -v c="$cols" 'NF != c { exit 1 }' "$d/series.csv" || fail "series.csv has a partial row"
fi
if [ -f "$d/traj.xyz" ]; then
  [ -z "$(tail -c 1 "$d/traj.xyz")" ] || fail "traj.xyz ends inside a line"
  lines=$(wc -l <"$d/traj.xyz")
  [ $((lines % 502)) -eq 0 ] || fail "traj.xyz ends inside a frame ($lines lines)"
  awk 'NR % 502 == 1 && $0 != "500" { exit 1 }' "$d/traj.xyz" || fail "traj.xyz is not whole frames"
fi
[ ! -e "$d/movie.mp4" ] || fail "a movie.mp4 is left after the failure"
[ ! -e "$d/movie.mp4.part" ] || fail "a movie.mp4.part is left after the failure"
# PNG frames
fresh_disk
rc=0
limited "$G" run tests/data/small.ini --out "$disk/png" --quiet --set run.duration=2 \
  --set output.products=frames --set render.width=400 --set render.frame_interval=0.01 \
  2>"$tmp/png.log" || rc=$?
[ "$rc" -eq 1 ] || fail "frames: exit $rc on a full disk: $(cat "$tmp/png.log")"
grep -Eq "frame_[0-9]+\.png: $reason" "$tmp/png.log" || fail "frames: $(cat "$tmp/png.log")"
for f in "$disk"/png/frames/*.png; do
  [ -f "$f" ] || continue
  [ "$(dd if="$f" bs=1 skip=1 count=3 2>/dev/null)" = PNG ] || fail "$f is not a PNG"
  [ "$(tail -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 49454e44ae426082 ] || fail "$f is cut short"
done
echo "ok ($reason)"
