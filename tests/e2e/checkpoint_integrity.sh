#!/bin/sh
# Checkpoints prove themselves. A checkpoint cut short (8 bytes off its end) is refused with a
# message, not an abort; each of 100 random single-byte changes is refused or resumes to the
# bytes of the uninterrupted run; a checkpoint of another run (same particle count, another c
# radius) and a params.ini edited after the interruption are refused naming the differing keys;
# a checkpoint in the older format without a checksum is refused as such; --resume takes no
# --seed, --out or --set; a resume leaves no stale checkpoint.bin.tmp.<pid> behind.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "checkpoint_integrity: $*"; exit 1; }
S="--set run.duration=0.8 --set run.checkpoint_interval=0.2"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/ref" --quiet $S
# a run killed after its first checkpoint (t = 0.2 s): the checkpoint's bytes do not depend on
# when the kill comes
interrupted() { # $1: directory, then more options
  d=$1
  shift
  # shellcheck disable=SC2086
  "$G" run tests/data/small.ini --out "$d" --quiet $S "$@" 2>/dev/null &
  pid=$!
  k=0
  while [ ! -f "$d/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.005; k=$((k + 1)); done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  [ -f "$d/checkpoint.bin" ] || fail "no checkpoint in $d"
}
interrupted "$tmp/base"
# the same run resumed from its unchanged checkpoint ends as the reference
cp -r "$tmp/base" "$tmp/same"
"$G" run --resume "$tmp/same" --quiet || fail "an intact checkpoint does not resume"
cmp "$tmp/ref/series.csv" "$tmp/same/series.csv" || fail "series.csv differs after a resume"
cmp "$tmp/ref/traj.xyz" "$tmp/same/traj.xyz" || fail "traj.xyz differs after a resume"

expect_refusal() { # $1: directory, $2: what the message must contain
  rc=0
  "$G" run --resume "$1" --quiet 2>"$1.log" || rc=$?
  [ "$rc" -eq 1 ] || fail "resume of $1 exited $rc, not 1: $(cat "$1.log")"
  grep -q -- "$2" "$1.log" || fail "resume of $1 does not say '$2': $(cat "$1.log")"
}

cp -r "$tmp/base" "$tmp/cut"
truncate -s -8 "$tmp/cut/checkpoint.bin"
expect_refusal "$tmp/cut" "fails its checksum"

size=$(wc -c <"$tmp/base/checkpoint.bin")
awk -v n=100 -v size="$size" 'BEGIN { srand(17); for (i = 0; i < n; i++)
  printf "%d %d\n", int(rand() * size), 1 + int(rand() * 255) }' >"$tmp/flips"
refused=0
resumed=0
d="$tmp/flip"
cp -r "$tmp/base" "$d"
while read -r at xor; do
  # a refused resume changes nothing but the checkpoint put back here; one that ran, all
  [ -f "$d/checkpoint.bin" ] || { rm -rf "$d"; cp -r "$tmp/base" "$d"; }
  cp "$tmp/base/checkpoint.bin" "$d/checkpoint.bin"
  old=$(od -An -tu1 -j "$at" -N1 "$d/checkpoint.bin" | tr -d ' ')
  new=$(((old ^ xor) & 255))
  printf "$(printf '\\%03o' "$new")" | dd of="$d/checkpoint.bin" bs=1 seek="$at" conv=notrunc 2>/dev/null
  rc=0
  "$G" run --resume "$d" --quiet 2>"$d.log" || rc=$?
  if [ "$rc" -eq 0 ]; then
    cmp -s "$tmp/ref/series.csv" "$d/series.csv" && cmp -s "$tmp/ref/traj.xyz" "$d/traj.xyz" ||
      fail "byte $at ^ $xor resumed with exit 0 to other products"
    resumed=$((resumed + 1))
  else
    [ "$rc" -eq 1 ] && [ -s "$d.log" ] || fail "byte $at ^ $xor: exit $rc: $(cat "$d.log")"
    refused=$((refused + 1))
  fi
done <"$tmp/flips"
[ $((refused + resumed)) -eq 100 ] || fail "only $((refused + resumed)) flips tried"
cmp -s "$tmp/base/series.csv" "$d/series.csv" || [ "$resumed" -gt 0 ] ||
  fail "a refused resume changed series.csv"

# another run's checkpoint: same particle count, another c radius
interrupted "$tmp/other" --set c.radius=7e-4
cp -r "$tmp/base" "$tmp/swap"
cp "$tmp/other/checkpoint.bin" "$tmp/swap/checkpoint.bin"
expect_refusal "$tmp/swap" "\[c\] radius = 0.00069.* (checkpoint) vs 0.00075.* (params.ini)"

# params.ini edited between the interruption and the resume
cp -r "$tmp/base" "$tmp/edit"
sed -i 's/^seed = .*/seed = 99/' "$tmp/edit/params.ini"
expect_refusal "$tmp/edit" "\[run\] seed = 1 (checkpoint) vs 99 (params.ini)"

# the format before this one: the runner's marks first, no checksum
cp -r "$tmp/base" "$tmp/old"
printf '\062\125\122\123\107\000\000\000' >"$tmp/old/checkpoint.bin"
head -c 4000 /dev/zero >>"$tmp/old/checkpoint.bin"
expect_refusal "$tmp/old" "older granseg"

# what --resume refuses rather than ignores
for opt in "--seed 5" "--out $tmp/x" "--set run.duration=2"; do
  rc=0
  # shellcheck disable=SC2086
  "$G" run --resume "$tmp/base" $opt --quiet 2>"$tmp/opt.log" || rc=$?
  [ "$rc" -eq 2 ] || fail "--resume with $opt exited $rc: $(cat "$tmp/opt.log")"
  grep -q "takes no ${opt%% *}" "$tmp/opt.log" || fail "--resume with $opt: $(cat "$tmp/opt.log")"
done

# a temporary that a kill during a checkpoint's write left behind goes with the resume
cp -r "$tmp/base" "$tmp/stale"
echo partial >"$tmp/stale/checkpoint.bin.tmp.4194000"
"$G" run --resume "$tmp/stale" --quiet || fail "resume with a stale temporary failed"
[ -z "$(ls "$tmp/stale" | grep '\.tmp\.')" ] || fail "stale temporaries left: $(ls "$tmp/stale")"
echo "ok ($refused refused, $resumed resumed to the same bytes)"
