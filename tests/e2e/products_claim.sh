#!/bin/sh
# A directory's products are granseg's own files by name, and no command replaces another run's
# unasked. analyze and render refuse a directory with another run's products as run does,
# naming them, and --force removes them first (never the trajectory being read). Files that
# granseg does not write (notes, scripts, a README in frames/, a "temporary" of the user's)
# are not products: a plain run into their directory works, --force leaves them, and a notice
# names them.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "products_claim: $*"; exit 1; }
P=tests/data/small.ini
W="--set render.width=64"
# shellcheck disable=SC2086
"$G" run $P --out "$tmp/fin" --quiet --set output.products=series,movie $W
cp "$tmp/fin/series.csv" "$tmp/series.ref"
cp "$tmp/fin/movie.mp4" "$tmp/movie.ref"
refused() { # CMD...: exit 1, naming the products and --force; the finished run unchanged
  rc=0
  "$@" 2>"$tmp/r.log" || rc=$?
  [ "$rc" -eq 1 ] || fail "$*: exit $rc, not 1: $(cat "$tmp/r.log")"
  for word in "holds the products of another run" series.csv movie.mp4 params.ini --force; do
    grep -q -- "$word" "$tmp/r.log" || fail "$*: the refusal names no $word: $(cat "$tmp/r.log")"
  done
  cmp -s "$tmp/fin/series.csv" "$tmp/series.ref" || fail "$*: replaced the run's series.csv"
  cmp -s "$tmp/fin/movie.mp4" "$tmp/movie.ref" || fail "$*: replaced the run's movie.mp4"
}
refused "$G" analyze "$tmp/fin/traj.xyz" --preset $P --out "$tmp/fin" --quiet
refused "$G" analyze "$tmp/fin/traj.xyz" --preset $P --quiet # its directory, by default
# shellcheck disable=SC2086
refused "$G" render "$tmp/fin/traj.xyz" --preset $P $W --out "$tmp/fin" --quiet
# --force replaces them, and keeps the trajectory it reads
cp -r "$tmp/fin" "$tmp/fin2"
"$G" analyze "$tmp/fin/traj.xyz" --preset $P --out "$tmp/fin" --quiet --force ||
  fail "analyze --force failed"
[ -f "$tmp/fin/traj.xyz" ] || fail "analyze --force removed the trajectory it read"
head -n 1 "$tmp/fin/series.csv" | grep -q msw || fail "analyze --force wrote no series of its own"
[ ! -e "$tmp/fin/movie.mp4" ] && [ ! -e "$tmp/fin/params.ini" ] ||
  fail "analyze --force kept the other run's products: $(ls "$tmp/fin")"
# shellcheck disable=SC2086
"$G" render "$tmp/fin2/traj.xyz" --preset $P $W --out "$tmp/fin2" --quiet --force ||
  fail "render --force failed"
[ -f "$tmp/fin2/traj.xyz" ] && [ -s "$tmp/fin2/movie.mp4" ] && [ ! -e "$tmp/fin2/series.csv" ] ||
  fail "render --force: $(ls "$tmp/fin2")"
# a fresh directory takes them as before
"$G" analyze "$tmp/fin2/traj.xyz" --preset $P --out "$tmp/an" --quiet || fail "analyze into a new directory"
[ -s "$tmp/an/series.csv" ] || fail "analyze wrote no series.csv"

# files of the user's are no products
u="$tmp/user"
mkdir -p "$u/frames"
echo notes >"$u/movie_notes.txt"
echo 'print(1)' >"$u/plot_script.py"
echo readme >"$u/frames/README"
echo mine >"$u/data.tmp.42"
# shellcheck disable=SC2086
"$G" run $P --out "$u" --quiet --set run.duration=0.04 --set output.products=series,frames $W \
  --set render.frame_interval=0.02 2>"$tmp/u.log" || fail "a run beside the user's files: $(cat "$tmp/u.log")"
for f in movie_notes.txt plot_script.py frames/README data.tmp.42; do
  [ -f "$u/$f" ] || fail "the run removed the user's $f"
  grep -q "$f" "$tmp/u.log" || fail "the notice does not name $f: $(cat "$tmp/u.log")"
done
grep -q "files that granseg did not write, left as they are" "$tmp/u.log" || fail "no notice: $(cat "$tmp/u.log")"
[ -f "$u/frames/frame_000000.png" ] || fail "the run wrote no frames beside frames/README"
# shellcheck disable=SC2086
"$G" run $P --out "$u" --quiet --set run.duration=0.04 --force 2>"$tmp/f.log" ||
  fail "run --force beside the user's files: $(cat "$tmp/f.log")"
for f in movie_notes.txt plot_script.py frames/README data.tmp.42; do
  [ -f "$u/$f" ] || fail "run --force removed the user's $f"
done
[ ! -e "$u/frames/frame_000000.png" ] || fail "run --force kept the old run's frames"
[ "$(ls "$u/frames")" = README ] || fail "frames/ holds $(ls "$u/frames")"
echo ok
