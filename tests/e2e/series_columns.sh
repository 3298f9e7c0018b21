#!/bin/sh
# series.csv: each column means one thing, with or without the temperature and walls measures.
# A small run writes traj.xyz at every sample; from each frame's velocities and masses this
# script computes ke_c, ke_p (total kinetic energy of the species), ke_mean_c, ke_mean_p (per
# particle) and temp_c, temp_p, temp_c_x, ... (fluctuation kinetic energy about the species'
# mass-weighted mean velocity, per particle), from its positions and radii c_x_walls, c_y_walls
# (c's within 2 R of the x walls, of the y walls, over the count uniform placement gives), and
# compares them with the row written at the same time. The collision counts by species pair
# (temperature runs only) are integers that add up to `collisions` in every row.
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
measures = temperature, walls
temperature_interval = 0
INI
"$G" run "$tmp/small.ini" --out "$tmp/with" --quiet || { echo "FAIL: run"; exit 1; }
sed '/^\[sample\]/,$d' "$tmp/small.ini" > "$tmp/plain.ini"
"$G" run "$tmp/plain.ini" --out "$tmp/without" --quiet || { echo "FAIL: run without measures"; exit 1; }
want="t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,collisions_cc,collisions_cp,collisions_pp,collisions_cw,collisions_pw,temp_c,temp_p,temp_c_x,temp_c_y,temp_p_x,temp_p_y,c_x_walls,c_y_walls"
[ "$(head -n 1 "$tmp/with/series.csv")" = "$want" ] ||
  { echo "FAIL: header $(head -n 1 "$tmp/with/series.csv")"; fail=1; }
# the base columns are the same names, in the same place, without the measure
[ "$(head -n 1 "$tmp/without/series.csv")" = "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure" ] ||
  { echo "FAIL: base header $(head -n 1 "$tmp/without/series.csv")"; fail=1; }
# per frame: t kec kep kemc kemp tc tp tcx tcy tpx tpy cxw cyw, from the trajectory
awk '
function flush() {
  if (!have) return
  nx = ny = ex = ey = 0
  for (i = 0; i < cnt[0]; i++) {
    r = R[0, i]; x = X[0, i]; y = Y[0, i]
    nx += x <= 2 * r || x >= lx - 2 * r; ny += y <= 2 * r || y >= ly - 2 * r
    ex += 2 * r / (lx - 2 * r); ey += 2 * r / (ly - 2 * r)
  }
  for (s = 0; s < 2; s++) {
    ke[s] = 0; fx[s] = 0; fy[s] = 0
    mvx = sm[s] > 0 ? px[s] / sm[s] : 0; mvy = sm[s] > 0 ? py[s] / sm[s] : 0
    for (i = 0; i < cnt[s]; i++) {
      m = M[s, i]; ux = VX[s, i]; uy = VY[s, i]
      ke[s] += 0.5 * m * (ux * ux + uy * uy)
      fx[s] += 0.5 * m * (ux - mvx) ^ 2; fy[s] += 0.5 * m * (uy - mvy) ^ 2
    }
  }
  printf "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", time,
    ke[0], ke[1], ke[0] / cnt[0], ke[1] / cnt[1], (fx[0] + fy[0]) / cnt[0], (fx[1] + fy[1]) / cnt[1],
    fx[0] / cnt[0], fy[0] / cnt[0], fx[1] / cnt[1], fy[1] / cnt[1], nx / ex, ny / ey
}
/^[0-9]+$/ { flush(); have = 1; cnt[0] = cnt[1] = 0; sm[0] = sm[1] = px[0] = px[1] = py[0] = py[1] = 0; next }
/Time=/ { match($0, /Time=[^ ]+/); time = substr($0, RSTART + 5, RLENGTH - 5)
  match($0, /Lattice="[^"]+"/); split(substr($0, RSTART + 9, RLENGTH - 10), box, " ")
  lx = box[1]; ly = box[5]; next }
{ s = $1 == "c" ? 0 : 1; k = cnt[s]++; M[s, k] = $9; VX[s, k] = $5; VY[s, k] = $6
  X[s, k] = $2; Y[s, k] = $3; R[s, k] = $8
  sm[s] += $9; px[s] += $9 * $5; py[s] += $9 * $6 }
END { flush() }' "$tmp/with/traj.xyz" > "$tmp/direct.txt"
frames=$(wc -l < "$tmp/direct.txt")
[ "$frames" -ge 4 ] || { echo "FAIL: $frames trajectory frames"; fail=1; }
# series.csv columns t,ke_c,ke_p,ke_mean_c,ke_mean_p,temp_c,...,temp_p_y,c_x_walls,c_y_walls
awk -F, 'NR > 1 { print $1, $3, $4, $5, $6, $13, $14, $15, $16, $17, $18, $19, $20 }' "$tmp/with/series.csv" > "$tmp/series.txt"
names="t ke_c ke_p ke_mean_c ke_mean_p temp_c temp_p temp_c_x temp_c_y temp_p_x temp_p_y c_x_walls c_y_walls"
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
awk -F, 'NR > 1 && !($5 >= $13 && $6 >= $14 && $13 > 0 && $14 > 0) { print "FAIL: row " NR ": " $0; exit 1 }' \
  "$tmp/with/series.csv" || fail=1
# c-c + c-p + p-p + c-wall + p-wall = collisions in every row, as integers, none decreasing, and
# every kind present after the first row of this mixture
awk -F, 'NR > 1 {
    for (i = 8; i <= 12; i++) if ($i !~ /^[0-9]+$/ || $i < last[i]) { print "FAIL: row " NR " column " i ": " $i; exit 1 }
    if ($8 + $9 + $10 + $11 + $12 != $2) { print "FAIL: row " NR ": the counts sum to " $8 + $9 + $10 + $11 + $12 ", collisions " $2; exit 1 }
    for (i = 8; i <= 12; i++) last[i] = $i
  }
  END { for (i = 8; i <= 12; i++) if (!(last[i] > 0)) { print "FAIL: column " i " stays 0"; exit 1 } }' \
  "$tmp/with/series.csv" || fail=1
# granseg analyze computes the same walls values from the trajectory as the run did
"$G" analyze "$tmp/with/traj.xyz" --preset "$tmp/small.ini" --out "$tmp/analyze" --quiet ||
  { echo "FAIL: analyze"; fail=1; }
pick() { # $1: file; prints t, c_x_walls, c_y_walls of each row
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { print $c["t"], $c["c_x_walls"], $c["c_y_walls"] }' "$1"
}
pick "$tmp/analyze/series.csv" > "$tmp/walls_analyze.txt"
pick "$tmp/with/series.csv" > "$tmp/walls_run.txt"
if [ "$(wc -l < "$tmp/walls_analyze.txt")" -lt 4 ] || ! cmp -s "$tmp/walls_analyze.txt" "$tmp/walls_run.txt"; then
  echo "FAIL: analyze's walls columns differ from the run's"; fail=1
fi
# with and without the measure the base columns are the same numbers (same seed, same run)
cut -d, -f1-7 "$tmp/with/series.csv" > "$tmp/a.csv"
cut -d, -f1-7 "$tmp/without/series.csv" > "$tmp/b.csv"
cmp -s "$tmp/a.csv" "$tmp/b.csv" || { echo "FAIL: base columns differ with the measure"; fail=1; }
[ "$fail" -eq 0 ] && echo "ok: $frames frames, every column as documented"
exit $fail
