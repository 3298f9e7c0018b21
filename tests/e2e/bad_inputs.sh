#!/bin/sh
# Inputs are regular files of bounded size. A FIFO (which a reader would wait on for ever) or
# a device such as /dev/zero (which never ends), given as a preset, as a preset's base, as a
# run's params.ini or checkpoint.bin on --resume, or as a trajectory to analyze or render, is
# refused at once with exit 2 and a message naming the file; nothing is read from it.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "bad_inputs: $*"; exit 1; }
# refused CMD...: exits 2 within 5 s, naming $want, and leaves no process behind
refused() {
  rc=0
  timeout -k 1 5 "$@" >"$tmp/out.log" 2>&1 || rc=$?
  [ "$rc" -ne 124 ] && [ "$rc" -ne 137 ] || fail "$*: still reading after 5 s"
  [ "$rc" -eq 2 ] || fail "$*: exit $rc, not 2: $(cat "$tmp/out.log")"
  grep -qF -- "$want" "$tmp/out.log" || fail "$*: the message does not name $want: $(cat "$tmp/out.log")"
}
mkfifo "$tmp/fifo.ini" "$tmp/fifo.xyz"
printf 'base = /dev/zero\n[run]\nduration = 0.1\n' >"$tmp/base_zero.ini"
printf 'base = %s\n[run]\nduration = 0.1\n' "$tmp/fifo.ini" >"$tmp/base_fifo.ini"
for cmd in plan info run; do
  want="/dev/zero: a character device, not a regular file"
  refused "$G" $cmd /dev/zero --out "$tmp/o_$cmd"
  want="$tmp/fifo.ini: a FIFO, not a regular file"
  refused "$G" $cmd "$tmp/fifo.ini" --out "$tmp/o_$cmd"
  want="$tmp/base_zero.ini:1: base '/dev/zero': cannot open /dev/zero: a character device"
  refused "$G" $cmd "$tmp/base_zero.ini" --out "$tmp/o_$cmd"
  want="$tmp/base_fifo.ini:1: base '$tmp/fifo.ini': cannot open $tmp/fifo.ini: a FIFO"
  refused "$G" $cmd "$tmp/base_fifo.ini" --out "$tmp/o_$cmd"
done
[ ! -e "$tmp/o_run" ] || fail "a refused run created $tmp/o_run"
# a preset over the 16 MiB an INI file may hold is refused before it is read
dd if=/dev/zero of="$tmp/huge.ini" bs=1048576 seek=17 count=0 2>/dev/null
want="$tmp/huge.ini: 17825792 bytes, more than the 16777216 a preset may hold"
refused "$G" plan "$tmp/huge.ini"
# the inputs of --resume: an interrupted run, then its params.ini or checkpoint.bin replaced
"$G" run tests/data/small.ini --out "$tmp/a" --quiet --set run.duration=1000 2>/dev/null &
pid=$!
k=0
while [ ! -f "$tmp/a/checkpoint.bin" ] && [ $k -lt 500 ]; do sleep 0.02; k=$((k + 1)); done
kill -TERM "$pid"
wait "$pid" || true
[ -f "$tmp/a/checkpoint.bin" ] || fail "the interrupted run left no checkpoint"
for what in params_zero params_fifo checkpoint_zero checkpoint_fifo; do
  d="$tmp/$what"
  cp -r "$tmp/a" "$d"
  case $what in
  params_*) f="$d/params.ini" ;;
  *) f="$d/checkpoint.bin" ;;
  esac
  rm "$f"
  case $what in
  *_zero) ln -s /dev/zero "$f"; want="$f: a character device, not a regular file" ;;
  *) mkfifo "$f"; want="$f: a FIFO, not a regular file" ;;
  esac
  refused "$G" run --resume "$d" --quiet
done
# a trajectory to analyze or render
for cmd in analyze render; do
  want="cannot open trajectory $tmp/fifo.xyz: a FIFO, not a regular file"
  refused "$G" $cmd "$tmp/fifo.xyz" --out "$tmp/t_$cmd"
  want="cannot open trajectory /dev/zero: a character device, not a regular file"
  refused "$G" $cmd /dev/zero --out "$tmp/t_$cmd"
  want="$tmp/fifo.ini: a FIFO, not a regular file"
  refused "$G" $cmd "$tmp/a/traj.xyz" --preset "$tmp/fifo.ini" --out "$tmp/t_$cmd"
done
echo ok
