#!/bin/sh
# Runs every test binary and end-to-end script, then prints one closing line
# "N passed, N failed" summed over all of them.
build=${1:-build}
# Sanitized builds: third-party caches are not leaks of ours (see tests/lsan.supp).
LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export LSAN_OPTIONS
# The plan's estimates as the reference host's: no calibration is measured, nothing is written
# into the user's cache (tests/e2e/plan_calibration.sh sets its own files).
GRANSEG_CALIBRATION=${GRANSEG_CALIBRATION:-none}
export GRANSEG_CALIBRATION
passed=0
failed=0
log=$(mktemp)
for t in "$build"/tests/test_*; do
  [ -x "$t" ] || continue
  echo "== $t"
  "$t" >"$log" 2>&1
  rc=$?
  cat "$log"
  p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | tail -n 1)
  f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$log" | tail -n 1)
  p=${p:-0}; f=${f:-0}
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; echo "!! $t exited $rc"; fi
  passed=$((passed + p)); failed=$((failed + f))
done
for s in tests/e2e/*.sh; do
  [ -f "$s" ] || continue
  echo "== $s"
  if GRANSEG="$build/granseg" sh "$s" >"$log" 2>&1; then
    passed=$((passed + 1)); echo "ok: $s"
  else
    failed=$((failed + 1)); cat "$log"; echo "FAILED: $s"
  fi
done
# GRANSEG_FUZZ="BUILD SECONDS TARGET...": the fuzz targets' kept inputs, then a short run each.
if [ -n "${GRANSEG_FUZZ:-}" ]; then
  echo "== tests/fuzz/run.sh $GRANSEG_FUZZ"
  # shellcheck disable=SC2086
  if sh tests/fuzz/run.sh $GRANSEG_FUZZ >"$log" 2>&1; then
    passed=$((passed + 1)); cat "$log"; echo "ok: fuzz"
  else
    failed=$((failed + 1)); cat "$log"; echo "FAILED: fuzz"
  fi
fi
rm -f "$log"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
