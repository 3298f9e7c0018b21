#!/bin/sh
# A full disk (a small tmpfs where this machine allows mounting one, else a file-size limit):
# the run fails naming the file and the system's reason; series.csv and traj.xyz end on a
# complete row and a complete frame; no movie, figure or plot is left looking finished; a PNG
# frame that does not fit says why instead of libpng's "Write Error". Over several disk sizes,
# a run's plots and a batch's figure (PLplot, which reports no write error of its own) are each
# whole (a PNG ending in its IEND chunk, a PDF in %%EOF, an SVG in </svg>) or absent, and the exit is 0 only when
# all are whole; a movie that does not fit (FFV1, VP9) is removed and its message names it.
set -eu
G=$(realpath "${GRANSEG:-build/granseg}")
root=$(pwd)
tmp=$(mktemp -d)
disk="$tmp/disk"
mkdir "$disk"
mounted=0
cleanup() { [ "$mounted" -eq 0 ] || umount "$disk" 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "full_disk: $*"; exit 1; }
kb=200
fresh_disk() { # an empty disk of ${1:-200} kB at $disk (or the file-size limit on a plain directory)
  kb=${1:-200}
  if [ "$mounted" -eq 1 ]; then umount "$disk"; mounted=0; fi
  rm -rf "$disk"
  mkdir "$disk"
  if mount -t tmpfs -o size="${kb}k" tmpfs "$disk" 2>/dev/null; then
    mounted=1
    reason="No space left on device"
  else
    reason="File too large"
  fi
}
limited() { # runs "$@" under the file-size limit when no tmpfs could be mounted
  if [ "$mounted" -eq 1 ]; then "$@"; else (trap '' XFSZ; ulimit -f "$kb"; "$@"); fi
}
whole_png() { [ "$(tail -c 12 "$1" | od -An -tx1 | tr -d ' \n')" = 0000000049454e44ae426082 ]; }
whole_pdf() { tail -c 8 "$1" | grep -q '%%EOF'; }
whole_svg() { tail -c 8 "$1" | grep -q '</svg>'; }
# every plot file in $1 whole; no temporary left
plots_whole() {
  for f in "$1"/plot_*.png "$1"/figure_*.png; do [ ! -f "$f" ] || whole_png "$f" || fail "$f is cut short"; done
  for f in "$1"/plot_*.pdf "$1"/figure_*.pdf; do [ ! -f "$f" ] || whole_pdf "$f" || fail "$f is cut short"; done
  for f in "$1"/plot_*.svg "$1"/figure_*.svg; do [ ! -f "$f" ] || whole_svg "$f" || fail "$f is cut short"; done
  ! ls "$1" | grep -q '\.tmp\.' || fail "a temporary is left in $1: $(ls "$1")"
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
# Plots over several disk sizes: exit 0 with every plot whole, or exit 1 naming the file and the
# reason with every plot whole or absent.
for size in 12 16 20 28 40 52 60 80 100 120 160; do
  fresh_disk "$size"
  rc=0
  limited "$G" run tests/data/small.ini --out "$disk/p" --quiet --set run.duration=0.2 --set run.trajectory_interval=0 \
    --set run.checkpoint_interval=0 --set output.products=series,plot --set sample.measures=msw \
    2>"$tmp/plot.log" || rc=$?
  plots_whole "$disk/p"
  if [ "$rc" -eq 0 ]; then
    for f in png pdf svg csv; do [ -f "$disk/p/plot_msw.$f" ] || fail "$size kB: exit 0 without plot_msw.$f"; done
  else
    [ "$rc" -eq 1 ] || fail "plots, $size kB: exit $rc: $(cat "$tmp/plot.log")"
    grep -Eq "$disk/p/[^ :]+: $reason" "$tmp/plot.log" || fail "plots, $size kB: $(cat "$tmp/plot.log")"
  fi
done
[ "$rc" -eq 0 ] || fail "plots: even $size kB are too few: $(cat "$tmp/plot.log")"
# A batch drawing its figure into a small disk (its members already in a store elsewhere).
cat >"$tmp/s.ini" <<INI
base = $root/tests/data/small.ini
[run]
duration = 0.2
sample_interval = 0.05
checkpoint_interval = 0
trajectory_interval = 0
[sample]
measures = msw
msw_interval = 0.05
[sweep]
system.n_p = 300:400:100
runs = 1
INI
"$G" batch "$tmp/s.ini" --out "$tmp/b" --store "$tmp/store" -j 1 --quiet
for size in 40 52 60 72 80 100 140 200 260; do
  fresh_disk "$size"
  rc=0
  limited "$G" batch "$tmp/s.ini" --out "$disk/b" --store "$tmp/store" -j 1 --quiet \
    2>"$tmp/batch.log" || rc=$?
  plots_whole "$disk/b"
  if [ "$rc" -eq 0 ]; then
    for f in png pdf svg; do [ -f "$disk/b/figure_msw.$f" ] || fail "$size kB: exit 0 without figure_msw.$f"; done
  else
    grep -Eq "$disk/b/[^ :]+: $reason" "$tmp/batch.log" || fail "batch, $size kB: $(cat "$tmp/batch.log")"
  fi
done
[ "$rc" -eq 0 ] || fail "batch: even $size kB are too few: $(cat "$tmp/batch.log")"
# Movies that do not fit: each message names the file, and no movie is left.
for codec in ffv1 vp9; do
  for size in 150 400; do
    fresh_disk "$size"
    rc=0
    limited "$G" run tests/data/small.ini --out "$disk/m" --quiet --set run.duration=0.6 --set run.trajectory_interval=0 \
      --set output.products=series,movie --set video.codec=$codec --set render.width=200 \
      --set render.frame_interval=0.01 2>"$tmp/movie.log" || rc=$?
    [ "$rc" -eq 1 ] || fail "$codec, $size kB: exit $rc: $(cat "$tmp/movie.log")"
    grep -Eq "granseg run: .*$disk/m/[^ :]+: $reason" "$tmp/movie.log" ||
      fail "$codec, $size kB: the message names no file: $(cat "$tmp/movie.log")"
    ! ls "$disk/m" | grep -q '^movie' || fail "$codec, $size kB: a movie is left: $(ls "$disk/m")"
  done
done
echo "ok ($reason)"
