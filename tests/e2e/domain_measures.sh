#!/bin/sh
# The domains and end_walls measures in a run: their columns follow walls' in series.csv,
# domains on msw's schedule and end_walls in every row; naming them leaves the other columns'
# bytes as they are; `granseg analyze` computes the same values from the trajectory; a run
# interrupted and resumed writes the bytes of the uninterrupted one.
set -eu
G=${GRANSEG:-build/granseg}
. tests/support/interrupt_run.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "domain_measures: $*"; exit 1; }
S="--set run.trajectory_interval=0.02 --set run.checkpoint_interval=0"
"$G" run tests/data/small.ini --out "$tmp/plain" --quiet $S --set sample.measures=msw
"$G" run tests/data/small.ini --out "$tmp/both" --quiet $S \
  --set sample.measures=msw,walls,domains,end_walls --set sample.msw_interval=0.04
"$G" run tests/data/small.ini --out "$tmp/new" --quiet $S \
  --set sample.measures=domains,end_walls --set sample.msw_interval=0.04
want="t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,msw,c_x_walls,c_y_walls,domains_c,domain_area_c,largest_domain_fraction,end_gap_left,end_gap_right,bulk_area_fraction"
[ "$(head -n 1 "$tmp/both/series.csv")" = "$want" ] || fail "header $(head -n 1 "$tmp/both/series.csv")"
[ "$(head -n 1 "$tmp/plain/series.csv")" = "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,msw" ] ||
  fail "header without the measures $(head -n 1 "$tmp/plain/series.csv")"
# the base columns are the same bytes with or without the measures, and so is msw where due
cut -d, -f1-7 "$tmp/plain/series.csv" > "$tmp/a"
cut -d, -f1-7 "$tmp/both/series.csv" > "$tmp/b"
cmp -s "$tmp/a" "$tmp/b" || fail "the base columns differ with the measures"
awk -F, 'NR == FNR { m[$1] = $8; next } FNR > 1 && $8 != "" && $8 != m[$1] { print $1; exit 1 }' \
  "$tmp/plain/series.csv" "$tmp/both/series.csv" >/dev/null || fail "msw differs with the measures"
# domains where msw is due (t a multiple of 0.04 s), nowhere else, with or without msw; a count,
# a positive mean area, a share in (0, 1]; end_walls in every row, gaps within the tray, a bulk
# fraction in (0, 1)
for run in both new; do
  awk -F, -v run="$run" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { k = $1 / 0.04; on = (k - int(k + 0.5)) ^ 2 < 1e-12
      d = $c["domains_c"]; a = $c["domain_area_c"]; f = $c["largest_domain_fraction"]
      if (on != (d != "")) { print run ": t = " $1 ": domains_c = \"" d "\""; exit 1 }
      if (on && !(d ~ /^[0-9]+$/ && (d == 0 || (a > 0 && f > 0 && f <= 1)))) { print run ": row " NR ": " $0; exit 1 }
      l = $c["end_gap_left"]; r = $c["end_gap_right"]; b = $c["bulk_area_fraction"]
      if (!(l != "" && l >= 0 && l < 0.0225 && r >= 0 && r < 0.0225 && b > 0 && b < 1)) { print run ": row " NR ": " $0; exit 1 }
      n++ }
    END { if (n < 20) { print run ": " n " rows"; exit 1 } }' "$tmp/$run/series.csv" || fail "columns"
done
# the same numbers with and without msw named: one field, one schedule
pick() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { print $c["t"], $c["domains_c"], $c["domain_area_c"], $c["largest_domain_fraction"], $c["end_gap_left"], $c["end_gap_right"], $c["bulk_area_fraction"] }' "$1"; }
pick "$tmp/both/series.csv" > "$tmp/p_both"
pick "$tmp/new/series.csv" > "$tmp/p_new"
cmp -s "$tmp/p_both" "$tmp/p_new" || fail "domains or end_walls differ with msw named"
# granseg analyze: the same values from the trajectory, frame by frame
"$G" analyze "$tmp/new/traj.xyz" --preset "$tmp/new/params.ini" --out "$tmp/an" --quiet
pick "$tmp/an/series.csv" > "$tmp/p_an"
[ "$(wc -l < "$tmp/p_an")" -ge 20 ] || fail "analyze wrote $(wc -l < "$tmp/p_an") rows"
cmp -s "$tmp/p_an" "$tmp/p_new" || fail "analyze differs from the run: $(diff "$tmp/p_an" "$tmp/p_new" | head -4)"
# interrupted after its first checkpoint and resumed: the uninterrupted run's bytes; msw's
# interval (0.07 s) is no multiple of the sample interval, so domains' saved schedule matters
V="--set sample.measures=domains,end_walls --set sample.msw_interval=0.07 --set run.duration=4"
"$G" run tests/data/small.ini --out "$tmp/f" --quiet $V
interrupt_after_checkpoint "$tmp/g" tests/data/small.ini $V || fail "the run ended before it was interrupted"
"$G" run --resume "$tmp/g" --quiet
cmp "$tmp/g/series.csv" "$tmp/f/series.csv" || fail "the resumed series differs"
echo "ok (resumed from t = $(sed -n 's/.*interrupted at t = \([^ ]*\) s.*/\1/p' "$tmp/g.log") s)"
