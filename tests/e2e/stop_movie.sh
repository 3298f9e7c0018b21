#!/bin/sh
# SIGTERM during a movie (AV1 and VP9, 640 px frames, a queue of 64 frames waiting for the
# encoder) exits 130 within a few seconds: the stop's checkpoint drops the frames not yet
# encoded rather than encoding them, and closes no encoder that has had no frame (svt-av1 waits
# forever in one). The movie kept decodes (with test_render_video's reader, as no ffprobe is at
# hand), and the resume completes, keeping that movie as movie_1 and writing a movie that
# decodes, with the series of an uninterrupted run.
set -eu
G=$(realpath "${GRANSEG:-build/granseg}")
reader="$(dirname "$G")/tests/test_render_video"
tmp=$(mktemp -d)
pid=
cleanup() { [ -z "$pid" ] || kill -KILL "$pid" 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "stop_movie: $*"; exit 1; }
now() { date +%s.%N; }
# frames MOVIE: the frames it decodes to (the EBML magic alone without the reader)
frames() {
  if [ -x "$reader" ]; then
    "$reader" --count-frames "$1" | awk '{ print $1 }'
  else
    [ "$(head -c 4 "$1" | od -An -tx1 | tr -d ' \n')" = 1a45dfa3 ] || fail "$1 is not WebM"
    echo 1
  fi
}
S="--set run.duration=0.4 --set run.checkpoint_interval=0 --set output.products=series,movie
   --set render.width=640 --set render.frame_interval=0.002 --set video.queue=64"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/ref" --quiet $S --set output.products=series
for codec in av1 vp9; do
  d="$tmp/$codec"
  # shellcheck disable=SC2086
  "$G" run tests/data/small.ini --out "$d" --quiet $S --set video.codec=$codec 2>"$d.log" &
  pid=$!
  k=0
  while { [ ! -f "$d/movie.webm.part" ] || [ "$(wc -l <"$d/series.csv" 2>/dev/null || echo 0)" -lt 3 ]; } &&
    [ $k -lt 1500 ]; do
    sleep 0.02
    k=$((k + 1))
  done
  sleep 1
  t0=$(now)
  kill -TERM "$pid" 2>/dev/null || fail "$codec: the run ended before the signal: $(cat "$d.log")"
  k=0
  while kill -0 "$pid" 2>/dev/null && [ $k -lt 300 ]; do sleep 0.05; k=$((k + 1)); done
  t1=$(now)
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"
    fail "$codec: still running 15 s after SIGTERM"
  fi
  rc=0
  wait "$pid" || rc=$?
  pid=
  [ "$rc" -eq 130 ] || fail "$codec: exit $rc, not 130: $(cat "$d.log")"
  took=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
  awk -v t="$took" 'BEGIN { exit !(t < 2.5) }' || fail "$codec: $took s to stop"
  [ -f "$d/checkpoint.bin" ] || fail "$codec: no checkpoint"
  [ ! -e "$d/movie.webm.part" ] || fail "$codec: movie.webm.part left after the stop"
  n=$(frames "$d/movie.webm")
  [ "$n" -ge 1 ] || fail "$codec: the movie kept decodes to $n frames"
  timeout -s KILL 300 "$G" run --resume "$d" --quiet 2>"$d.resume.log" ||
    fail "$codec: resume: $(cat "$d.resume.log")"
  grep -q "is kept as $d/movie_1.webm" "$d.resume.log" || fail "$codec: $(cat "$d.resume.log")"
  [ "$(frames "$d/movie_1.webm")" -eq "$n" ] || fail "$codec: movie_1.webm is not the movie kept"
  [ "$(frames "$d/movie.webm")" -ge 1 ] || fail "$codec: the resumed movie has no frame"
  cmp "$tmp/ref/series.csv" "$d/series.csv" || fail "$codec: the resumed series differs"
  echo "$codec: stopped in $took s, kept $n frames"
done
echo ok
