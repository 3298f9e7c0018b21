#!/bin/sh
# The plan's host calibration end to end: a missing cache is measured once and written, then
# read without measuring; a fixed calibration file scales every estimate of `granseg plan` (one
# preset, a sweep, the figure set) by exactly its factor; a cache for another CPU model or
# commit or build flags, or a damaged one, is named, not used, measured again and replaced; the default cache
# is $XDG_CACHE_HOME/granseg/calibration.ini, else ~/.cache/granseg/calibration.ini; a batch
# prints the calibration its ETA uses. Nothing is timed.
set -u
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
no() { echo "FAIL: $*"; fail=1; }
preset=presets/fig05_msw_vs_c.ini
cal=$tmp/cal.ini

plan() { # plan OUT ERR ARGS...: granseg plan with GRANSEG_CALIBRATION as set by the caller
  out=$1; err=$2; shift 2
  "$G" plan "$@" > "$out" 2> "$err" || no "granseg plan $* exits $?: $(cat "$err")"
}

# A first plan measures and caches; the line names the file.
GRANSEG_CALIBRATION=$cal plan "$tmp/p1" "$tmp/e1" "$preset"
grep -q "calibrating the cost model on this host" "$tmp/e1" || no "no measurement announced: $(cat "$tmp/e1")"
[ -f "$cal" ] || no "no calibration file written"
ls "$tmp" | grep -q '\.tmp\.' && no "a temporary is left: $(ls "$tmp")"
tail -n 1 "$tmp/p1" | grep -Eq "^calibration: 1\.00 = reference host; this host [0-9]+\.[0-9]{2}, measured [0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:]{8}Z \(.* CPU s against .* planned\) by this command, cached in $cal$" ||
  no "calibration line: $(tail -n 1 "$tmp/p1")"
model=$(sed -n 's/^cpu_model = //p' "$cal")
commit=$(sed -n 's/^commit = //p' "$cal")
build=$(sed -n 's/^build = //p' "$cal")
[ -n "$build" ] || no "no build flags in the calibration file"
host_model=$(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -n 1 | sed 's/[[:space:]]*$//')
[ "$model" = "${host_model:-unknown}" ] || no "cpu_model '$model', /proc/cpuinfo says '$host_model'"
[ -n "$commit" ] || no "no commit in the calibration file"
if git rev-parse --git-dir > /dev/null 2>&1; then
  head_commit=$(git rev-parse --short=12 HEAD)
  case $commit in "$head_commit"*) ;; *) no "commit '$commit' is not HEAD $head_commit";; esac
fi

# The second plan reads it: nothing measured, the same factor.
GRANSEG_CALIBRATION=$cal plan "$tmp/p2" "$tmp/e2" "$preset"
[ -s "$tmp/e2" ] && no "a cached calibration still says: $(cat "$tmp/e2")"
tail -n 1 "$tmp/p2" | grep -q "by this command" && no "measured again: $(tail -n 1 "$tmp/p2")"
[ "$(tail -n 1 "$tmp/p1" | sed 's/ by this command//')" = "$(tail -n 1 "$tmp/p2")" ] ||
  no "cached line differs: $(tail -n 1 "$tmp/p2")"

# A fixed calibration of factor 10: every estimate is 10 times the reference host's, digit for
# digit (%.3g of a power of ten times a number keeps its digits).
fixed() { # fixed FILE MODEL COMMIT FACTOR MEASURED PLANNED [BUILD]
  printf 'format = granseg-calibration 1\ncpu_model = %s\ncommit = %s\nbuild = %s\nfactor = %s\nmeasured_cpu_s = %s\nplanned_cpu_s = %s\nmeasured_at = 2026-01-01T00:00:00Z\n' \
    "$2" "$3" "${7:-$build}" "$4" "$5" "$6" > "$1"
}
fixed "$tmp/ten.ini" "$model" "$commit" 10 20 2
numbers() { grep -E 'est\.|estimated' "$1" | grep -Eo '[0-9.]+(e[+-][0-9]+)? s([ :,)]|$)' | sed 's/ s.*$//'; }
GRANSEG_CALIBRATION=none plan "$tmp/ref" "$tmp/eref" "$preset"
GRANSEG_CALIBRATION=$tmp/ten.ini plan "$tmp/x10" "$tmp/ex10" "$preset"
[ -s "$tmp/ex10" ] && no "the fixed file is not used as it is: $(cat "$tmp/ex10")"
grep -q "this host taken as 1.00 (GRANSEG_CALIBRATION=none), not measured" "$tmp/ref" || no "none: $(tail -n 1 "$tmp/ref")"
tail -n 1 "$tmp/x10" | grep -q "this host 10.00, measured 2026-01-01T00:00:00Z (20 CPU s against 2 planned), cached in $tmp/ten.ini$" ||
  no "fixed line: $(tail -n 1 "$tmp/x10")"
numbers "$tmp/ref" > "$tmp/nref"; numbers "$tmp/x10" > "$tmp/n10"
[ "$(wc -l < "$tmp/nref")" -ge 18 ] || no "estimates found: $(wc -l < "$tmp/nref")" # plan, 16 members, total
paste "$tmp/nref" "$tmp/n10" | awk '{ d = $2 - 10 * $1; if (d * d > 1e-18 * $2 * $2) { print "FAIL: " $1 " x 10 is not " $2; bad = 1 } } END { exit bad }' || fail=1
# the figure set's totals (a study) by the same factor
GRANSEG_CALIBRATION=none plan "$tmp/sref" "$tmp/esref" presets/fig03_msw_time.ini presets/fig05_msw_vs_c.ini
GRANSEG_CALIBRATION=$tmp/ten.ini plan "$tmp/s10" "$tmp/es10" presets/fig03_msw_time.ini presets/fig05_msw_vs_c.ini
numbers "$tmp/sref" > "$tmp/nsref"; numbers "$tmp/s10" > "$tmp/ns10"
[ "$(wc -l < "$tmp/nsref")" -ge 3 ] || no "study estimates found: $(cat "$tmp/nsref")"
paste "$tmp/nsref" "$tmp/ns10" | awk '{ d = $2 - 10 * $1; if (d * d > 1e-18 * $2 * $2) { print "FAIL: study " $1 " x 10 is not " $2; bad = 1 } } END { exit bad }' || fail=1
tail -n 1 "$tmp/s10" | grep -q "this host 10.00" || no "study calibration line: $(tail -n 1 "$tmp/s10")"

# Another CPU model, another commit, a damaged file: named, measured again, replaced.
check_redone() { # check_redone WHAT WORD: the plan names WORD, measures, and the cache is this host's
  GRANSEG_CALIBRATION=$cal plan "$tmp/pr" "$tmp/er" "$preset"
  grep -q "ignoring the calibration: .*$2" "$tmp/er" || no "$1: not refused by name: $(cat "$tmp/er")"
  grep -q "calibrating the cost model" "$tmp/er" || no "$1: not measured again"
  grep -q "this host 10.00" "$tmp/pr" && no "$1: the foreign factor is used"
  [ "$(sed -n 's/^cpu_model = //p' "$cal")" = "$model" ] || no "$1: cache not replaced"
  [ "$(sed -n 's/^commit = //p' "$cal")" = "$commit" ] || no "$1: cache commit not replaced"
}
fixed "$cal" "Another CPU 9000" "$commit" 10 20 2
check_redone "another CPU" "measured on CPU 'Another CPU 9000', this host is '$model'"
fixed "$cal" "$model" "0000000deadbeef" 10 20 2
check_redone "another commit" "measured by commit 0000000deadbeef, this binary is $commit"
fixed "$cal" "$model" "$commit" 10 20 2 "-O0 -fsanitize=thread"
check_redone "another build" "measured by a build with '-O0 -fsanitize=thread', this binary's is '$build'"
fixed "$cal" "$model" "$commit" 10 20 3
check_redone "an inconsistent factor" "not a calibration file (factor 10 is not measured_cpu_s / planned_cpu_s"
printf '\177ELF\002\001\001' > "$cal"
check_redone "a binary" "not a calibration file"
head -c 60 "$tmp/ten.ini" > "$cal"
check_redone "a truncated file" "not a calibration file"

# The default place: XDG_CACHE_HOME, else HOME/.cache (copied, not measured again).
mkdir -p "$tmp/xdg/granseg" "$tmp/home/.cache/granseg"
cp "$tmp/ten.ini" "$tmp/xdg/granseg/calibration.ini"
cp "$tmp/ten.ini" "$tmp/home/.cache/granseg/calibration.ini"
(unset GRANSEG_CALIBRATION; XDG_CACHE_HOME=$tmp/xdg HOME=$tmp/nohome "$G" plan "$preset") > "$tmp/px" 2>&1 ||
  no "plan with XDG_CACHE_HOME exits $?"
tail -n 1 "$tmp/px" | grep -q "this host 10.00, .*cached in $tmp/xdg/granseg/calibration.ini$" || no "XDG: $(tail -n 1 "$tmp/px")"
(unset GRANSEG_CALIBRATION XDG_CACHE_HOME; HOME=$tmp/home "$G" plan "$preset") > "$tmp/ph" 2>&1 || no "plan with HOME exits $?"
tail -n 1 "$tmp/ph" | grep -q "this host 10.00, .*cached in $tmp/home/.cache/granseg/calibration.ini$" || no "HOME: $(tail -n 1 "$tmp/ph")"
# a cache directory that cannot be written: measured, used, and said to be uncached
mkdir -p "$tmp/ro" && chmod 500 "$tmp/ro"
if [ ! -w "$tmp/ro" ]; then
  GRANSEG_CALIBRATION=$tmp/ro/sub/cal.ini plan "$tmp/pro" "$tmp/ero" "$preset"
  grep -q "the calibration is not cached: " "$tmp/ero" || no "unwritable cache: $(cat "$tmp/ero")"
  tail -n 1 "$tmp/pro" | grep -q "by this command, not cached (" || no "unwritable line: $(tail -n 1 "$tmp/pro")"
fi
chmod 700 "$tmp/ro"

# A batch prints the calibration its ETA uses.
"$G" batch presets/quick/fig05_msw_vs_c.ini --list > /dev/null 2>&1 || no "quick fig05 does not list"
GRANSEG_CALIBRATION=$tmp/ten.ini "$G" batch presets/quick/fig05_msw_vs_c.ini -j 2 --set run.duration=0.2 \
  --store "$tmp/store" --out "$tmp/b" > "$tmp/bo" 2> "$tmp/be" || no "batch exits $?: $(tail -n 5 "$tmp/be")"
grep -q "^granseg batch: calibration: 1.00 = reference host; this host 10.00, .*cached in $tmp/ten.ini$" "$tmp/be" ||
  no "batch calibration line: $(head -n 3 "$tmp/be")"

[ "$fail" -eq 0 ] && echo "plan_calibration: ok"
exit "$fail"
