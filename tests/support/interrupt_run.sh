# Sourced by the end-to-end tests that interrupt a run and resume it.
# interrupt_after_checkpoint DIR ARGS... runs `$G run ARGS... --out DIR --quiet` in the
# background, waits up to 30 s for its first checkpoint, lets it run 0.3 s more so that the
# stop falls between checkpoints, and stops it with SIGTERM; its stderr goes to DIR.log. It
# fails when the run ended before it was interrupted (no checkpoint is left).
interrupt_after_checkpoint() {
  interrupt_dir=$1
  shift
  "$G" run "$@" --out "$interrupt_dir" --quiet 2>"$interrupt_dir.log" &
  interrupt_pid=$!
  interrupt_n=0
  while [ ! -f "$interrupt_dir/checkpoint.bin" ] && [ $interrupt_n -lt 600 ]; do
    sleep 0.05
    interrupt_n=$((interrupt_n + 1))
  done
  sleep 0.3
  kill -TERM "$interrupt_pid" 2>/dev/null || true
  wait "$interrupt_pid" || true
  [ -f "$interrupt_dir/checkpoint.bin" ]
}
