#!/bin/sh
# granseg paper and plan on preset files named on the command line (the claims study's way):
# two presets that share a simulation (the same definition and seed, one with a sweep over a
# scale that leaves it unchanged) plan as one distinct simulation less than their members;
# each is drawn into DIR/<preset name>/, its series the bytes of the preset run alone; the
# undriven member (scale.drive = 0) has no tray term; preset files and --figures exclude each
# other; a missing file is named.
set -eu
. tests/support/e2e_setup.sh
{ tiny_tray_preset "$root/presets/standard.ini" 300; cat <<INI
[run]
duration = 0.6
sample_interval = 0.1
[sample]
measures = available_area
area_interval = 0.1
[output]
products = series
INI
} > "$tmp/driven.ini"
cat > "$tmp/control.ini" <<INI
base = driven.ini
[sweep]
scale.drive = 1, 0
runs = 1
aggregate = late
measure = available_area
x = scale.drive
INI
"$G" plan "$tmp/driven.ini" "$tmp/control.ini" > "$tmp/plan"
grep -q '^distinct simulations = 2 (of 3 members)$' "$tmp/plan" || { cat "$tmp/plan"; exit 1; }
"$G" paper "$tmp/driven.ini" "$tmp/control.ini" --store "$tmp/store" --out "$tmp/p" -j 2 --quiet
[ "$(ls "$tmp/store" | wc -l)" -eq 2 ]
"$G" run "$tmp/driven.ini" --out "$tmp/alone" --quiet
cmp "$tmp/alone/series.csv" "$tmp/p/driven/series.csv"
cmp "$tmp/alone/series.csv" "$tmp/p/control/m000/series.csv"
grep -q '^amplitude = 0$' "$tmp/p/control/m001/params.ini" || { cat "$tmp/p/control/m001/params.ini"; exit 1; }
grep -q '^end_wall_amplitude = 0$' "$tmp/p/control/m001/params.ini"
[ -f "$tmp/p/control/aggregate.csv" ]
rc=0
"$G" paper "$tmp/driven.ini" --figures 1 --out "$tmp/q" 2> "$tmp/err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'exclude each other' "$tmp/err" || { cat "$tmp/err"; exit 1; }
rc=0
"$G" paper "$tmp/nonesuch.ini" --out "$tmp/q" 2> "$tmp/err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'nonesuch.ini' "$tmp/err" || { cat "$tmp/err"; exit 1; }
echo "ok"
