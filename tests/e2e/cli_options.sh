#!/bin/sh
# The command line of every command: --help prints that command's own usage, names every option
# the command's table parses (read from its source) and the common ones, and lists the exit
# codes; --quiet is accepted everywhere; numbers are checked; an option without its value is
# named; a batch checks its members, not the unswept base.
set -u
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
no() { echo "FAIL: $*"; fail=1; }

commands=$("$G" --help | sed -n '/^commands:/,/^$/p' | awk 'NF > 1 && $1 != "commands:" { print $1 }')
[ "$(echo "$commands" | wc -w)" -ge 9 ] || no "commands listed: $commands"
for want in run info analyze render plan batch tradeoff thumbnail keys; do
  echo "$commands" | grep -qx "$want" || no "granseg --help lacks $want"
done
# Every option of a command's table, from src/cli: the block "static const gs_cli_option
# NAME_options[]" up to "};", each "--x" or "-x" literal in it.
table_options() {
  for f in src/cli/*.c; do
    awk -v t="$1_options" '$0 ~ "gs_cli_option " t "\\[\\]" { on = 1 } on { print } on && /^};/ { exit }' "$f"
  done | grep -o '"--*[a-z][a-z-]*"' | tr -d '"'
}
for c in $commands; do
  "$G" "$c" --help > "$tmp/help.txt" 2> "$tmp/err.txt" || no "$c --help exits $?"
  [ -s "$tmp/err.txt" ] && no "$c --help writes to stderr: $(cat "$tmp/err.txt")"
  head -n 1 "$tmp/help.txt" | grep -q "^usage: granseg $c " || no "$c --help: $(head -n 1 "$tmp/help.txt")"
  own=$(table_options "$c")
  [ "$c" = plan ] || [ "$c" = report ] || [ -n "$own" ] || no "$c: no option table found in src/cli"
  for o in $own --set --out --quiet --help -h; do
    grep -qE -- "(^|[ ,])$o([ ,=]|$)" "$tmp/help.txt" || no "$c --help does not describe $o"
  done
  # an option's help fills its lines to the width: no line ends where the next one's first
  # word would still have fitted (92 columns)
  ragged=$(sed -n '/^options:/,/^exit codes:/p' "$tmp/help.txt" | awk '
    function at_help(l) { return substr(l, 28, 1) == " " && substr(l, 29, 1) != " " &&
                          length(l) > 28 }
    function continued(l) { return at_help(l) && substr(l, 1, 28) ~ /^ *$/ }
    continued($0) && has_help && length(prev) + 1 + length($1) <= 92 { print prev }
    { has_help = at_help($0); prev = $0 }')
  [ -z "$ragged" ] || no "$c --help breaks a line short: $ragged"
  grep -q "^exit codes:" "$tmp/help.txt" || no "$c --help lists no exit codes"
  grep -qE "^  0 +success" "$tmp/help.txt" || no "$c --help: no exit code 0"
  grep -qE "^  2 +bad command line" "$tmp/help.txt" || no "$c --help: no exit code 2"
  "$G" "$c" --frobnicate > /dev/null 2> "$tmp/err.txt"; rc=$?
  [ "$rc" -eq 2 ] && grep -q "unknown option '--frobnicate'" "$tmp/err.txt" || no "$c --frobnicate: exit $rc"
done
# no command reads argv by hand: every option goes through its table, hence into its help
if grep -n 'strcmp(argv\[\|strcmp(a, "-' src/cli/cmd_*.c; then no "hand-parsed options in src/cli"; fi
"$G" info --help | grep -q "^usage: granseg info PRESET" || no "info --help is not info's"

# --quiet everywhere (tradeoff's is in tests/e2e/tradeoff.sh: it runs simulations)
cat > "$tmp/tiny.ini" <<INI
base = $(pwd)/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 30
n_p = 100
[run]
duration = 0.1
sample_interval = 0.05
trajectory_interval = 0.05
checkpoint_interval = 0
[render]
width = 64
INI
quiet_ok() { # command line; expects exit 0 and nothing on stderr
  "$@" > /dev/null 2> "$tmp/err.txt"; rc=$?
  [ "$rc" -eq 0 ] && [ ! -s "$tmp/err.txt" ] || no "$* --quiet: exit $rc, stderr: $(cat "$tmp/err.txt")"
}
quiet_ok "$G" run "$tmp/tiny.ini" --out "$tmp/run" --quiet
quiet_ok "$G" info "$tmp/tiny.ini" --quiet --out "$tmp/elsewhere"
"$G" info "$tmp/tiny.ini" --out "$tmp/elsewhere" | head -n 1 | grep -qF "output $tmp/elsewhere/" || no "info --out is not reported"
quiet_ok "$G" analyze "$tmp/run/traj.xyz" --preset "$tmp/tiny.ini" --out "$tmp/an" --quiet
[ -s "$tmp/an/series.csv" ] || no "analyze --out wrote no series.csv"
quiet_ok "$G" render "$tmp/run/traj.xyz" --preset "$tmp/tiny.ini" --set output.products=figure \
  --set render.frame_times=0,0.05 --out "$tmp/rd" --quiet
[ -s "$tmp/rd/figure.png" ] || no "render --out wrote no figure.png"
quiet_ok "$G" plan "$tmp/tiny.ini" --quiet
quiet_ok "$G" batch "$tmp/tiny.ini" --list --quiet
quiet_ok "$G" thumbnail "$tmp/rd/figure.png" --out "$tmp/thumb.png" --width 10000 --quiet
png_width() { od -An -tu1 -j16 -N4 "$1" | awk '{ print (($1 * 256 + $2) * 256 + $3) * 256 + $4 }'; }
[ "$(png_width "$tmp/thumb.png")" = "$(png_width "$tmp/rd/figure.png")" ] ||
  no "thumbnail --out: width $(png_width "$tmp/thumb.png"), not the figure's $(png_width "$tmp/rd/figure.png")"
quiet_ok "$G" keys --quiet --out "$tmp/keys.txt"
"$G" keys | cmp -s - "$tmp/keys.txt" || no "keys --out differs from keys"

# refused common options say why; a thumbnail has no preset
"$G" thumbnail a.png b.png --set x.y=1 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q "thumbnail reads no preset" "$tmp/err.txt" || no "thumbnail --set: exit $rc"

# numbers (issue: -j abc, -j 1.5, -j 99999999999 were accepted)
for j in abc 1.5 99999999999 0 -3 ""; do
  "$G" batch "$tmp/tiny.ini" -j "$j" --list > /dev/null 2> "$tmp/err.txt"; rc=$?
  [ "$rc" -eq 2 ] && grep -qF -- "-j $j: not an integer from 1 to 4096" "$tmp/err.txt" ||
    no "-j '$j': exit $rc, $(cat "$tmp/err.txt")"
done
for c in abc 0 4097; do
  for args in "batch $tmp/tiny.ini --list" "paper $tmp/tiny.ini --draw"; do
    # shellcheck disable=SC2086
    "$G" $args --cores "$c" > /dev/null 2> "$tmp/err.txt"; rc=$?
    [ "$rc" -eq 2 ] && grep -qF -- "--cores $c: not an integer from 1 to 4096" "$tmp/err.txt" ||
      no "'$args --cores $c': exit $rc, $(cat "$tmp/err.txt")"
  done
done
"$G" batch "$tmp/tiny.ini" -j4 --list > /dev/null || no "-j4 refused"
"$G" batch "$tmp/tiny.ini" --jobs=2 --list > /dev/null || no "--jobs=2 refused"
"$G" run "$tmp/tiny.ini" --seed abc --out "$tmp/s" 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--seed abc: not an integer" "$tmp/err.txt" && ! grep -q -- "--set" "$tmp/err.txt" ||
  no "--seed abc: exit $rc, $(cat "$tmp/err.txt")"
[ -e "$tmp/s" ] && no "--seed abc left $tmp/s"
"$G" run "$tmp/tiny.ini" --seed 5 --out "$tmp/s5" --quiet && grep -q "^seed = 5$" "$tmp/s5/params.ini" ||
  no "--seed 5 is not the run's seed"
"$G" tradeoff "$tmp/tiny.ini" --seeds 2.5 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--seeds 2.5: not an integer" "$tmp/err.txt" || no "--seeds 2.5: exit $rc"
"$G" thumbnail a.png b.png --width 0 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--width 0: not an integer from 1 to 16384" "$tmp/err.txt" || no "--width 0: exit $rc"

# an option without its value is named (not "unexpected argument")
for args in "run $tmp/tiny.ini --out" "run $tmp/tiny.ini --seed" "run $tmp/tiny.ini --set" \
            "run --resume" "batch $tmp/tiny.ini -j" "batch $tmp/tiny.ini --member" \
            "analyze x.xyz --preset" "tradeoff $tmp/tiny.ini --knob" "thumbnail a.png --width" \
            "keys --out"; do
  opt=${args##* }
  # shellcheck disable=SC2086
  "$G" $args > /dev/null 2> "$tmp/err.txt"; rc=$?
  [ "$rc" -eq 2 ] && grep -q -- "$opt needs a value" "$tmp/err.txt" && ! grep -q "unexpected argument" "$tmp/err.txt" ||
    no "'$args': exit $rc, $(cat "$tmp/err.txt")"
done
"$G" run "$tmp/tiny.ini" --out --quiet 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--out needs a value" "$tmp/err.txt" || no "--out --quiet: exit $rc"
"$G" run "$tmp/tiny.ini" extra.ini 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q "unexpected argument 'extra.ini'" "$tmp/err.txt" || no "a second preset: exit $rc"
"$G" run --resume "$tmp/run" --out "$tmp/x" 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q "it takes no --out" "$tmp/err.txt" || no "--resume with --out: exit $rc"

# a batch validates its members, not the unswept base: the base's n_p = 4800 does not fit a
# 3 cm tray, the swept 100 and 300 do
sweep="--set system.lx=0.03 --set system.ly=0.015 --set system.n_c=30 --set sweep.system.n_p=100:300:200"
# shellcheck disable=SC2086
"$G" batch presets/fig05_msw_vs_c.ini $sweep --list > "$tmp/list.txt" 2> "$tmp/err.txt" ||
  no "batch of fitting members refused: $(cat "$tmp/err.txt")"
[ "$(grep -c 'system.n_p=' "$tmp/list.txt")" -eq 4 ] || no "members: $(cat "$tmp/list.txt")"
# shellcheck disable=SC2086
"$G" plan presets/fig05_msw_vs_c.ini $sweep > "$tmp/plan.txt" 2>&1 || no "plan of fitting members refused: $(cat "$tmp/plan.txt")"
grep -q "^m003: C = 0.72" "$tmp/plan.txt" || no "plan: $(cat "$tmp/plan.txt")"
# a member that does not fit is still refused, and named
# shellcheck disable=SC2086
"$G" batch presets/fig05_msw_vs_c.ini $sweep --set sweep.system.n_p=100,500 --list > /dev/null 2> "$tmp/err.txt"; rc=$?
[ "$rc" -eq 2 ] && grep -q "member m002: .*beyond what fits" "$tmp/err.txt" || no "a member that does not fit: exit $rc, $(cat "$tmp/err.txt")"
[ "$fail" -eq 0 ] && echo "ok: $(echo $commands | wc -w) commands"
exit $fail
