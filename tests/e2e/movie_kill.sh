#!/bin/sh
# SIGKILL during a movie keeps what was encoded before the last checkpoint: the resume cuts the
# killed movie.mp4.part to the checkpoint's length, keeps it as movie_1.mp4 (a fragmented MP4
# that plays), says so, and writes movie.mp4 from the checkpoint on. (The frame counts of such a
# cut file are checked by test_render_video's a_kill_after_a_checkpoint_keeps_its_frames.)
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "movie_kill: $*"; exit 1; }
is_mp4() { [ "$(dd if="$1" bs=1 skip=4 count=4 2>/dev/null)" = ftyp ] || fail "$1 is not an MP4"; }
# The run is long enough that no build finishes it before the kill, and the kill waits for
# the movie to grow past several checkpoints rather than for a fixed time, which a fast build
# outruns.
S="--set run.duration=10 --set run.checkpoint_interval=0.3 --set output.products=series,movie
   --set render.width=96 --set render.frame_interval=0.05"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/k" --quiet $S 2>/dev/null &
pid=$!
size() { if [ -f "$1" ]; then wc -c <"$1"; else echo 0; fi; }
k=0
while [ "$(size "$tmp/k/movie.mp4.part")" -lt 30000 ] && [ $k -lt 6000 ] &&
  kill -0 "$pid" 2>/dev/null; do
  sleep 0.01
  k=$((k + 1))
done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$tmp/k/checkpoint.bin" ] || fail "the run ended before the kill"
part=$(wc -c <"$tmp/k/movie.mp4.part")
[ "$part" -gt 1000 ] || fail "the killed movie.mp4.part holds only $part bytes"
"$G" run --resume "$tmp/k" --quiet 2>"$tmp/r.log" || fail "resume: $(cat "$tmp/r.log")"
grep -q "of a killed run) is kept as $tmp/k/movie_1.mp4" "$tmp/r.log" || fail "$(cat "$tmp/r.log")"
is_mp4 "$tmp/k/movie_1.mp4"
is_mp4 "$tmp/k/movie.mp4"
[ ! -e "$tmp/k/movie.mp4.part" ] || fail "movie.mp4.part left after the resume"
kept=$(wc -c <"$tmp/k/movie_1.mp4")
[ "$kept" -le "$part" ] && [ "$kept" -gt 1000 ] || fail "movie_1.mp4 holds $kept bytes of $part"
echo "ok (kept $kept of $part bytes)"
