#!/bin/sh
# A run with a figure and a movie, interrupted after its first panel and resumed, ends with the
# figure.png bytes of the uninterrupted run (the panels drawn before the checkpoint come back
# from figure_panels/, which is gone once the figure is written), and the movie from before
# the interruption is kept as movie_1.mp4 beside the new movie.mp4; the frames/ sequence goes
# on with the next number, so it ends as the uninterrupted run's, file for file (one frame per
# frame time: 61 for 6 s at 0.1 s).
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "resume_images: $*"; exit 1; }
is_mp4() { [ "$(dd if="$1" bs=1 skip=4 count=4 2>/dev/null)" = ftyp ] || fail "$1 is not an MP4"; }
S="--set run.duration=6 --set run.checkpoint_interval=0.25 --set output.products=series,figure,movie,frames
   --set output.figure_times=0.05,5.5 --set render.width=160 --set render.frame_interval=0.1"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/a" --quiet $S
[ ! -e "$tmp/a/figure_panels" ] || fail "figure_panels left after a complete run"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/b" $S --quiet 2>"$tmp/b.log" &
pid=$!
n=0
while [ ! -f "$tmp/b/checkpoint.bin" ] && [ $n -lt 600 ]; do sleep 0.02; n=$((n + 1)); done
kill -TERM "$pid" 2>/dev/null || true
wait "$pid" || true
[ -f "$tmp/b/checkpoint.bin" ] || fail "the run ended before it was interrupted"
t=$(sed -n 's/.*interrupted at t = \([^ ]*\) s.*/\1/p' "$tmp/b.log")
[ -f "$tmp/b/figure_panels/panel_000.png" ] || fail "no kept panel at the interruption (t = $t s)"
is_mp4 "$tmp/b/movie.mp4"
"$G" run --resume "$tmp/b" --quiet 2>"$tmp/b2.log"
cmp "$tmp/a/figure.png" "$tmp/b/figure.png" || fail "the resumed figure differs (interrupted at t = $t s)"
[ ! -e "$tmp/b/figure_panels" ] || fail "figure_panels left after the resumed run"
is_mp4 "$tmp/b/movie_1.mp4"
[ "$(ls "$tmp/a/frames" | wc -l)" -eq 61 ] || fail "$(ls "$tmp/a/frames" | wc -l) frames, not 61"
[ "$(ls "$tmp/a/frames")" = "$(ls "$tmp/b/frames")" ] ||
  fail "the resumed frames are not named as the uninterrupted run's (interrupted at t = $t s)"
for f in "$tmp"/a/frames/*.png; do
  cmp "$f" "$tmp/b/frames/${f##*/}" || fail "frame ${f##*/} differs after the resume"
done
is_mp4 "$tmp/b/movie.mp4"
grep -q "kept as .*movie_1.mp4" "$tmp/b2.log" || fail "the resume did not say where the movie went"
echo "ok (interrupted at t = $t s)"
