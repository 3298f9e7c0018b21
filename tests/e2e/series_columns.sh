#!/bin/sh
# series.csv: each column means one thing, with or without the temperature measure. A small run
# writes traj.xyz at every sample; from each frame's velocities and masses this script computes
# ke_c, ke_p (total kinetic energy of the species), ke_mean_c, ke_mean_p (per particle) and
# temp_c, temp_p, temp_c_x, ... (fluctuation kinetic energy about the species' mass-weighted
# mean velocity, per particle) and compares them with the row written at the same time.
set -u
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
cat > "$tmp/small.ini" <<INI
base = $(pwd)/presets/standard.ini
[system]
lx = 0.03
ly = 0.015
n_c = 30
n_p = 100
[run]
duration = 0.2
sample_interval = 0.05
trajectory_interval = 0.05
checkpoint_interval = 0
[sample]
measures = temperature
temperature_interval = 0
INI
"$G" run "$tmp/small.ini" --out "$tmp/with" --quiet || { echo "FAIL: run"; exit 1; }
sed '/^\[sample\]/,$d' "$tmp/small.ini" > "$tmp/plain.ini"
"$G" run "$tmp/plain.ini" --out "$tmp/without" --quiet || { echo "FAIL: run without measures"; exit 1; }
want="t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,temp_c,temp_p,temp_c_x,temp_c_y,temp_p_x,temp_p_y"
[ "$(head -n 1 "$tmp/with/series.csv")" = "$want" ] ||
  { echo "FAIL: header $(head -n 1 "$tmp/with/series.csv")"; fail=1; }
# the base columns are the same names, in the same place, without the measure
[ "$(head -n 1 "$tmp/without/series.csv")" = "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure" ] ||
  { echo "FAIL: base header $(head -n 1 "$tmp/without/series.csv")"; fail=1; }
# per frame: t kec kep kemc kemp tc tp tcx tcy tpx tpy, from the trajectory
awk '
function flush() {
  if (!have) return
  for (s = 0; s < 2; s++) {
    ke[s] = 0; fx[s] = 0; fy[s] = 0
    mvx = sm[s] > 0 ? px[s] / sm[s] : 0; mvy = sm[s] > 0 ? py[s] / sm[s] : 0
    for (i = 0; i < cnt[s]; i++) {
      m = M[s, i]; ux = VX[s, i]; uy = VY[s, i]
      ke[s] += 0.5 * m * (ux * ux + uy * uy)
      fx[s] += 0.5 * m * (ux - mvx) ^ 2; fy[s] += 0.5 * m * (uy - mvy) ^ 2
    }
  }
  printf "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", time, ke[0], ke[1],
    ke[0] / cnt[0], ke[1] / cnt[1], (fx[0] + fy[0]) / cnt[0], (fx[1] + fy[1]) / cnt[1],
    fx[0] / cnt[0], fy[0] / cnt[0], fx[1] / cnt[1], fy[1] / cnt[1]
}
/^[0-9]+$/ { flush(); have = 1; cnt[0] = cnt[1] = 0; sm[0] = sm[1] = px[0] = px[1] = py[0] = py[1] = 0; next }
/Time=/ { match($0, /Time=[^ ]+/); time = substr($0, RSTART + 5, RLENGTH - 5); next }
{ s = $1 == "c" ? 0 : 1; k = cnt[s]++; M[s, k] = $9; VX[s, k] = $5; VY[s, k] = $6
  sm[s] += $9; px[s] += $9 * $5; py[s] += $9 * $6 }
END { flush() }' "$tmp/with/traj.xyz" > "$tmp/direct.txt"
frames=$(wc -l < "$tmp/direct.txt")
[ "$frames" -ge 4 ] || { echo "FAIL: $frames trajectory frames"; fail=1; }
# series.csv columns t,ke_c,ke_p,ke_mean_c,ke_mean_p,temp_c,temp_p,temp_c_x,temp_c_y,temp_p_x,temp_p_y
awk -F, 'NR > 1 { print $1, $3, $4, $5, $6, $8, $9, $10, $11, $12, $13 }' "$tmp/with/series.csv" > "$tmp/series.txt"
names="t ke_c ke_p ke_mean_c ke_mean_p temp_c temp_p temp_c_x temp_c_y temp_p_x temp_p_y"
bad=$(awk -v names="$names" '
  NR == FNR { for (i = 1; i <= NF; i++) d[$1, i] = $i; next }
  ($1, 1) in d {
    matched++
    split(names, nm, " ")
    for (i = 2; i <= NF; i++) {
      a = $i; b = d[$1, i]; diff = a - b; if (diff < 0) diff = -diff
      scale = b < 0 ? -b : b
      if (diff > 1e-9 * scale + 1e-300) printf "t=%s %s: series %s, from traj.xyz %s\n", $1, nm[i], a, b
    }
  }
  END { if (matched < 4) print "only " matched " rows matched a frame" }' "$tmp/direct.txt" "$tmp/series.txt")
[ -z "$bad" ] || { echo "FAIL: $bad"; fail=1; }
# the drift is in ke_mean but not in temp: per particle, ke_mean >= temp, and both are > 0
awk -F, 'NR > 1 && !($5 >= $8 && $6 >= $9 && $8 > 0 && $9 > 0) { print "FAIL: row " NR ": " $0; exit 1 }' \
  "$tmp/with/series.csv" || fail=1
# with and without the measure the base columns are the same numbers (same seed, same run)
cut -d, -f1-7 "$tmp/with/series.csv" > "$tmp/a.csv"
cut -d, -f1-7 "$tmp/without/series.csv" > "$tmp/b.csv"
cmp -s "$tmp/a.csv" "$tmp/b.csv" || { echo "FAIL: base columns differ with the measure"; fail=1; }
[ "$fail" -eq 0 ] && echo "ok: $frames frames, every column as documented"
exit $fail
