#!/bin/sh
# The domain_shape and mask_persistence measures in a run: their columns follow end_walls' in
# series.csv, on msw's schedule; mask_persistence is empty at its first evaluation and then
# gives a share in [0, 1] over msw's interval; naming them leaves the domains columns' bytes as
# they are; `granseg analyze` computes the same values from the trajectory; a run interrupted
# and resumed (its previous mask saved in the checkpoint) writes the bytes of the uninterrupted
# one.
set -eu
G=${GRANSEG:-build/granseg}
. tests/support/interrupt_run.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "domain_shape: $*"; exit 1; }
S="--set run.trajectory_interval=0.02 --set run.checkpoint_interval=0 --set sample.msw_interval=0.04"
"$G" run tests/data/small.ini --out "$tmp/plain" --quiet $S --set sample.measures=domains
"$G" run tests/data/small.ini --out "$tmp/new" --quiet $S \
  --set sample.measures=domains,end_walls,domain_shape,mask_persistence
want="t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,domains_c,domain_area_c,largest_domain_fraction,end_gap_left,end_gap_right,bulk_area_fraction,domain_anisotropy_c,domain_anisotropy_sum_c,mask_persistence_c,mask_persistence_dt"
[ "$(head -n 1 "$tmp/new/series.csv")" = "$want" ] || fail "header $(head -n 1 "$tmp/new/series.csv")"
# the domains columns are the same bytes with or without the new measures
cut -d, -f1-10 "$tmp/plain/series.csv" > "$tmp/a"
cut -d, -f1-10 "$tmp/new/series.csv" > "$tmp/b"
cmp -s "$tmp/a" "$tmp/b" || fail "the domains columns differ with domain_shape and mask_persistence"
# where msw is due (t a multiple of 0.04 s) and only there: an anisotropy > 0 where there is a
# domain (empty where there is none), a persistence in [0, 1] over 0.04 s after the first
# evaluation (empty at the first, and where the mask is empty)
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { k = $1 / 0.04; on = (k - int(k + 0.5)) ^ 2 < 1e-12
    d = $c["domains_c"]; a = $c["domain_anisotropy_c"]; s = $c["domain_anisotropy_sum_c"]
    p = $c["mask_persistence_c"]; dt = $c["mask_persistence_dt"]
    if (on != (d != "") || (!on && (a != "" || s != "" || p != "" || dt != ""))) { print "t = " $1 ": " $0; exit 1 }
    if (!on) next
    if ((d > 0) != (a != "" && s != "") || (d > 0 && !(a > 0 && s > 0))) { print "row " NR ": " $0; exit 1 }
    if (!seen) { if (p != "" || dt != "") { print "first: " $0; exit 1 }; seen = 1; next }
    if (!((dt - 0.04) ^ 2 < 1e-18)) { print "dt row " NR ": " $0; exit 1 }
    if ((d > 0) != (p != "") || (p != "" && !(p >= 0 && p <= 1))) { print "row " NR ": " $0; exit 1 }
    if (p != "") n++ }
  END { if (n < 5) { print n " persistence values"; exit 1 } }' "$tmp/new/series.csv" || fail "columns"
# granseg analyze: the same values from the trajectory, frame by frame
pick() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { print $c["t"], $c["domain_anisotropy_c"], $c["domain_anisotropy_sum_c"], $c["mask_persistence_c"], $c["mask_persistence_dt"] }' "$1"; }
pick "$tmp/new/series.csv" > "$tmp/p_new"
"$G" analyze "$tmp/new/traj.xyz" --preset "$tmp/new/params.ini" --out "$tmp/an" --quiet
pick "$tmp/an/series.csv" > "$tmp/p_an"
[ "$(wc -l < "$tmp/p_an")" -ge 10 ] || fail "analyze wrote $(wc -l < "$tmp/p_an") rows"
cmp -s "$tmp/p_an" "$tmp/p_new" || fail "analyze differs from the run: $(diff "$tmp/p_an" "$tmp/p_new" | head -4)"
# interrupted after its first checkpoint and resumed: the uninterrupted run's bytes; the
# persistence after the resume compares with the mask saved before it
V="--set sample.measures=domain_shape,mask_persistence --set sample.msw_interval=0.07 --set run.duration=4"
"$G" run tests/data/small.ini --out "$tmp/f" --quiet $V
interrupt_after_checkpoint "$tmp/g" tests/data/small.ini $V || fail "the run ended before it was interrupted"
"$G" run --resume "$tmp/g" --quiet
cmp "$tmp/g/series.csv" "$tmp/f/series.csv" || fail "the resumed series differs"
echo "ok (resumed from t = $(sed -n 's/.*interrupted at t = \([^ ]*\) s.*/\1/p' "$tmp/g.log") s)"
