#!/bin/sh
# A checkpoint whose checksum holds but whose contents no run can reach is refused on resume,
# naming the file and what is impossible: a particle outside the tray, a c counted as a p (the
# counts then disagree with the definition), a velocity that is not finite, a last sample after
# the checkpoint's time. Each is an edit of the real file with its CRC-32 made right again (the
# CRC of gzip's trailer is zlib's).
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "impossible_checkpoint: $*"; exit 1; }
u32() { od -An -tu4 -j "$2" -N4 "$1" | tr -d ' '; }
u64() { od -An -tu8 -j "$2" -N8 "$1" | tr -d ' '; }
section() { # FILE NAME: the offset of the section's data
  n=$(u32 "$1" 12)
  at=16
  i=0
  while [ "$i" -lt "$n" ]; do
    name=$(dd if="$1" bs=1 skip="$at" count=16 2>/dev/null | tr -d '\000')
    [ "$name" != "$2" ] || { echo $((at + 24)); return 0; }
    at=$((at + 24 + $(u64 "$1" $((at + 16)))))
    i=$((i + 1))
  done
  fail "no section $2 in $1"
}
poke() { # FILE OFFSET BYTES...: writes the bytes (in hex) at the offset
  f=$1
  at=$2
  shift 2
  s=
  for b in "$@"; do s="$s$(printf '\\%03o' "0x$b")"; done
  # shellcheck disable=SC2059
  printf "$s" | dd of="$f" bs=1 seek="$at" conv=notrunc 2>/dev/null
}
fix_crc() {
  size=$(wc -c <"$1")
  head -c $((size - 4)) "$1" | gzip -c | tail -c 8 | head -c 4 >"$tmp/crc"
  dd if="$tmp/crc" of="$1" bs=1 seek=$((size - 4)) conv=notrunc 2>/dev/null
}
S="--set run.duration=0.8 --set run.checkpoint_interval=0.2"
# shellcheck disable=SC2086
"$G" run tests/data/small.ini --out "$tmp/base" --quiet $S 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/base/checkpoint.bin" ] && [ $k -lt 1000 ]; do sleep 0.005; k=$((k + 1)); done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$tmp/base/checkpoint.bin" ] || fail "no checkpoint"
sim=$(section "$tmp/base/checkpoint.bin" sim)
marks=$(section "$tmp/base/checkpoint.bin" marks)
n=$(u64 "$tmp/base/checkpoint.bin" $((sim + 8)))
[ "$n" -eq 500 ] || fail "the checkpoint holds $n particles"
p0=$((sim + 152)) # GSSMCHK4: magic, count, 136 bytes of scalars, then the particles (64 bytes)
refused() { # NAME WHAT OFFSET BYTES...: the edited checkpoint is refused saying WHAT
  case_name=$1
  d="$tmp/$1"
  what=$2
  shift 2
  cp -r "$tmp/base" "$d"
  poke "$d/checkpoint.bin" "$@"
  fix_crc "$d/checkpoint.bin"
  rc=0
  "$G" run --resume "$d" --quiet 2>"$d.log" || rc=$?
  [ "$rc" -eq 1 ] || fail "$case_name: exit $rc, not 1: $(cat "$d.log")"
  grep -q "$d/checkpoint.bin: .*$what" "$d.log" || fail "$case_name: $(cat "$d.log")"
  ! grep -q "fails its checksum" "$d.log" || fail "$case_name: the CRC was not made right"
}
# particle 0's x = 1 m, in a 0.045 m tray
refused outside "the simulation state is impossible: particle [0-9]* at (.*) is outside the tray" \
  "$p0" 00 00 00 00 00 00 f0 3f
# particle 0's vx = NaN
refused nan "the simulation state is impossible: particle [0-9]* has .* velocity (nan" \
  $((p0 + 16)) 00 00 00 00 00 00 f8 7f
# the species array follows the particles and five arrays of doubles: slot 0 becomes the other
# species
sp=$((sim + 152 + n * 104))
old=$(od -An -tu1 -j "$sp" -N1 "$tmp/base/checkpoint.bin" | tr -d ' ')
refused species "the simulation state is impossible: .* the definition has 100 and 400" \
  "$sp" "0$((1 - old))"
# the last sample at t = 1e9 s
refused sample "the last sample's time, 1000000000 s, is not at or before" \
  $((marks + 24)) 00 00 00 00 65 cd cd 41
# the same file unedited but for a rewritten CRC resumes
cp -r "$tmp/base" "$tmp/same"
fix_crc "$tmp/same/checkpoint.bin"
"$G" run --resume "$tmp/same" --quiet || fail "the unedited checkpoint does not resume"
echo ok
