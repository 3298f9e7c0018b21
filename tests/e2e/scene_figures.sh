#!/bin/sh
# A reduced version of every figure preset (a 100 + 300 particle tray, under a second of
# simulated time, sweeps cut to two values via --set) runs and makes its products: figures of
# the right size, movies, series with the figure's columns, plots as PNG, PDF and CSV.
set -eu
G=${GRANSEG:-build/granseg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# width and height from a PNG's IHDR
png_size() {
  head -c 8 "$1" | od -An -c | grep -q 'P   N   G' || fail "$1 is not a PNG"
  od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%d %d\n", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8 }'
}
is_pdf() { head -c 4 "$1" | grep -q '%PDF' || fail "$1 is not a PDF"; }
is_mp4() { [ "$(od -An -c -j4 -N4 "$1" | tr -d ' ')" = ftyp ] || fail "$1 is not an MP4"; }
rows() { echo $(($(wc -l < "$1") - 1)); }
has_columns() { head -n 1 "$1" | grep -q "^$2" || fail "$1: header $(head -n 1 "$1") lacks $2"; }

TINY="--set system.lx=0.045 --set system.ly=0.0225 --set system.n_c=100 --set system.n_p=300"
SHORT="--set run.duration=0.4 --set run.checkpoint_interval=0"
IMG="--set render.width=320 --set render.frame_interval=0.1"

# snapshot figures and movies: 1, 13, 14, 15
for f in fig01_coarsening fig13_no_drive_cold_c fig14_no_drive_end_walls fig15_temperature; do
  # shellcheck disable=SC2086
  "$G" run presets/$f.ini $TINY $SHORT $IMG --set output.figure_times=0.04,0.2,0.4 \
    --set output.figure_columns=3 --set run.sample_interval=0.05 \
    --set sample.msw_interval=0.05 --set sample.temperature_interval=0.05 \
    --out "$tmp/$f" --quiet || fail "$f did not run"
  set -- $(png_size "$tmp/$f/figure.png")
  # three 320 x 160 panels in one row, plus margins and captions
  [ "$1" -ge 960 ] && [ "$1" -le 1100 ] && [ "$2" -ge 160 ] && [ "$2" -le 300 ] ||
    fail "$f: figure is $1 x $2"
  is_mp4 "$tmp/$f/movie.mp4"
  has_columns "$tmp/$f/series.csv" "t,collisions,.*msw"
  [ "$(rows "$tmp/$f/series.csv")" -eq 9 ] || fail "$f: $(rows "$tmp/$f/series.csv") rows"
done
has_columns "$tmp/fig15_temperature/series.csv" "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,collisions_cc,collisions_cp,collisions_pp,collisions_cw,collisions_pw,msw,temp_c,temp_p,temp_c_x,temp_c_y,temp_p_x,temp_p_y$"
# the counts by species pair add up to the collisions; runs without the temperature measure lack them
awk -F, 'NR > 1 && $8 + $9 + $10 + $11 + $12 != $2 { exit 1 }' "$tmp/fig15_temperature/series.csv" ||
  fail "fig15: the collision counts by species pair do not add up"
has_columns "$tmp/fig01_coarsening/series.csv" "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,msw$"
set -- $(png_size "$tmp/fig01_coarsening/plot_msw.png")
[ "$1" -eq 800 ] && [ "$2" -eq 560 ] || fail "fig01 plot is $1 x $2"
is_pdf "$tmp/fig01_coarsening/plot_msw.pdf"
[ "$(rows "$tmp/fig01_coarsening/plot_msw.csv")" -eq 9 ]
# thumbnails (make gallery-full): the aspect ratio kept, narrower images copied, bad input named
"$G" thumbnail "$tmp/fig01_coarsening/plot_msw.png" "$tmp/thumb.png" --width 400 ||
  fail "thumbnail of the plot"
set -- $(png_size "$tmp/thumb.png")
[ "$1" -eq 400 ] && [ "$2" -eq 280 ] || fail "thumbnail is $1 x $2, not 400 x 280"
"$G" thumbnail "$tmp/thumb.png" "$tmp/same.png" --width 1000 2>/dev/null || fail "thumbnail copy"
set -- $(png_size "$tmp/same.png")
[ "$1" -eq 400 ] || fail "a narrower image was resized to $1"
if "$G" thumbnail "$tmp/none.png" "$tmp/x.png" 2>"$tmp/err"; then fail "missing input accepted"; fi
grep -q "none.png" "$tmp/err" || fail "thumbnail error does not name the file: $(cat "$tmp/err")"
[ ! -e "$tmp/x.png" ] || fail "a failed thumbnail left a file"

batch() {
  f=$1; shift
  # shellcheck disable=SC2086
  "$G" batch presets/$f.ini $TINY $SHORT "$@" --out "$tmp/$f" --store "$tmp/runs" -j 2 --quiet || fail "$f batch failed"
}
# figure 2: snapshot figures per compacity
batch fig02_snapshots $IMG --set sweep.system.n_p=300,400 --set output.figure_times=0.2,0.4
for m in m000 m001; do
  set -- $(png_size "$tmp/fig02_snapshots/$m/figure.png")
  [ "$1" -ge 640 ] && [ "$2" -ge 160 ] || fail "fig02 $m figure is $1 x $2"
  is_mp4 "$tmp/fig02_snapshots/$m/movie.mp4"
done
# figures 3 and 4: time series, one curve per compacity
batch fig03_msw_time --set sweep.system.n_p=300,400
[ "$(rows "$tmp/fig03_msw_time/figure_msw.csv")" -eq 40 ] || fail "fig03 plot data"
has_columns "$tmp/fig03_msw_time/m000/series.csv" "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,msw$"
batch fig04_area_time --set sweep.system.n_p=300,400 --set sample.area_interval=0.1 \
  --set run.sample_interval=0.1
has_columns "$tmp/fig04_area_time/m000/series.csv" "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,pressure,available_area$"
[ "$(rows "$tmp/fig04_area_time/figure_available_area.csv")" -eq 10 ] || fail "fig04 plot data"
for f in fig03_msw_time/figure_msw fig04_area_time/figure_available_area; do
  set -- $(png_size "$tmp/$f.png"); [ "$1" -eq 800 ] || fail "$f.png is $1 wide"
  is_pdf "$tmp/$f.pdf"
done
# late-time values against C with error bars: 5, 6, 9, 10, 11, 12
batch fig05_msw_vs_c --set sweep.system.n_p=300,400 --set sample.msw_interval=0.05 \
  --set run.sample_interval=0.05
[ "$(rows "$tmp/fig05_msw_vs_c/aggregate.csv")" -eq 2 ] || fail "fig05 aggregate"
awk -F, 'NR > 1 && !($4 >= 0 && $5 == 2) { exit 1 }' "$tmp/fig05_msw_vs_c/aggregate.csv" ||
  fail "fig05: every point needs two runs and an error bar"
# fit = sigmoid: two points are too few, so one row that says it did not converge
has_columns "$tmp/fig05_msw_vs_c/fit_sigmoid.csv" "curve,low,high,x_mid,width"
awk -F, 'NR == 2 && $11 == 2 && $12 == 0 { ok = 1 } END { exit !ok }' \
  "$tmp/fig05_msw_vs_c/fit_sigmoid.csv" || fail "fig05: fit_sigmoid.csv"
has_columns "$tmp/fig05_msw_vs_c/fit_sqrt.csv" "curve,b,d,x_t,rms,points,converged"
AREA="--set sample.area_interval=0.1 --set run.sample_interval=0.1 --set sweep.runs=1"
batch fig06_area_vs_c --set sweep.system.n_p=300,400 $AREA
batch fig09_low_noise --set sweep.system.n_p=300,400 $AREA
[ "$(rows "$tmp/fig09_low_noise/aggregate.csv")" -eq 4 ] || fail "fig09: two curves of two"
grep -q '^0 scale.sigma = 0.1$' "$tmp/fig09_low_noise/curves.txt" || fail "fig09 curve names"
batch fig10_driving_only --set sweep.system.n_p=300,400 $AREA
batch fig11_noise_scan --set sweep.system.n_p=300 --set sweep.scale.sigma=0.5,1 $AREA
awk -F, 'NR == 2 && $2 != 0.5 { exit 1 } NR == 3 && $2 != 1 { exit 1 }' \
  "$tmp/fig11_noise_scan/aggregate.csv" || fail "fig11: x is sigma / sigma_standard"
batch fig12_inelastic --set sweep.system.n_p=300,400 $AREA
for f in fig06_area_vs_c fig09_low_noise fig10_driving_only fig11_noise_scan fig12_inelastic; do
  set -- $(png_size "$tmp/$f/figure_available_area.png"); [ "$2" -eq 560 ] || fail "$f plot"
  is_pdf "$tmp/$f/figure_available_area.pdf"
done
# histograms and their peaks: 7 and 8
VOR="--set run.measure_start=0.2 --set sample.voronoi_interval=0.1 --set run.sample_interval=0.1"
batch fig07_voronoi_hist --set sweep.system.compacity=0.45,0.55 $VOR
batch fig08_voronoi_peaks --set sweep.system.compacity=0.45,0.5 --set sweep.runs=1 $VOR
for f in fig07_voronoi_hist fig08_voronoi_peaks; do
  [ "$(rows "$tmp/$f/peaks.csv")" -eq 2 ] || fail "$f peaks"
  [ "$(rows "$tmp/$f/m000/voronoi_hist.csv")" -eq 100 ] || fail "$f histogram bins"
  png_size "$tmp/$f/figure_histogram.png" > /dev/null
  is_pdf "$tmp/$f/figure_peaks.pdf"
done
# the Voronoi frames are the steady-state ones only: 0.2, 0.3, 0.4 s
[ "$(awk -F, 'NR > 1 && $NF != "" { n++ } END { print n }' "$tmp/fig07_voronoi_hist/m000/series.csv")" -eq 3 ] ||
  fail "fig07: Voronoi measured outside the steady-state window"
echo ok
