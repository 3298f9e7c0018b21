#!/bin/sh
# make gallery: small thumbnails of every figure under output/gallery/ (committed; each under
# 100 kB). The runs are reduced (quarter-size tray or smaller, seconds instead of minutes) so
# that the gallery regenerates in a few minutes; snapshot thumbnails have two or three
# 200 px panels, since disk images hardly compress (about 2 bytes a pixel): they show what each
# preset produces, not the paper's converged numbers (those need the full presets:
# presets/README.md, "Results at full size").
set -eu
G=${1:-build/granseg}
out=output/gallery
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
Q="--set system.lx=0.09 --set system.ly=0.045 --set system.n_c=400 --set run.checkpoint_interval=0"
T="--set system.lx=0.045 --set system.ly=0.0225 --set system.n_c=100 --set system.n_p=300 --set run.checkpoint_interval=0"
SNAP="--set render.width=200 --set render.frame_interval=0.25 --set video.crf=35"

snap() { # preset, extra args...: figure.png as figNN.png
  f=$1; shift
  # shellcheck disable=SC2086
  "$G" run presets/$f.ini "$@" --out "$work/$f" --quiet
  cp "$work/$f/figure.png" "$out/${f%%_*}.png"
}
batch() { # preset, product file, extra args...
  f=$1; p=$2; shift 2
  # shellcheck disable=SC2086
  "$G" batch presets/$f.ini "$@" --out "$work/$f" --store "$work/runs" --quiet
  cp "$work/$f/$p" "$out/${f%%_*}.png"
}
# three panels: 190 px each keeps the file under 100 kB
snap fig01_coarsening $Q --set system.n_p=2200 --set run.duration=8 $SNAP --set render.width=190 \
  --set output.figure_times=0.04,4,8 --set run.sample_interval=0.1 --set sample.msw_interval=0.1
# 13 and 14 are quarter-size presets already: their own compacity, a fifth of the run
snap fig13_no_drive_cold_c $Q --set run.duration=20 $SNAP \
  --set output.figure_times=0.04,20 --set output.figure_columns=2
snap fig14_no_drive_end_walls $Q --set run.duration=20 $SNAP \
  --set output.figure_times=0.04,20 --set output.figure_columns=2
# fig 15's gamma x 100 makes the update interval 100 times shorter: a short run
snap fig15_temperature $Q --set run.duration=1.5 $SNAP \
  --set output.figure_times=0.04,1.5 --set output.figure_columns=2 --set render.frame_interval=0.05
"$G" batch presets/fig02_snapshots.ini $Q --set system.n_p=1200 --set sweep.system.n_p=1200,2400 \
  --set run.duration=4 $SNAP --set output.figure_times=2,4 --out "$work/fig02" --store "$work/runs" --quiet
cp "$work/fig02/m001/figure.png" "$out/fig02.png"
batch fig03_msw_time figure_msw.png $Q --set system.n_p=1000 --set sweep.system.n_p=1000:2200:400 \
  --set run.duration=4 --set sample.msw_interval=0.05 --set run.sample_interval=0.05
batch fig04_area_time figure_available_area.png $Q --set system.n_p=1000 \
  --set sweep.system.n_p=1000:2200:400 --set run.duration=4 --set sample.area_interval=0.2 \
  --set run.sample_interval=0.2
batch fig05_msw_vs_c figure_msw.png $Q --set system.n_p=1000 --set sweep.system.n_p=1000:2200:600 \
  --set run.duration=3 --set sample.msw_interval=0.05 --set run.sample_interval=0.05
batch fig06_area_vs_c figure_available_area.png $Q --set system.n_p=1000 \
  --set sweep.system.n_p=1000:2200:600 --set run.duration=3 --set sample.area_interval=0.2 \
  --set run.sample_interval=0.2
VOR="--set run.duration=3 --set run.measure_start=1.5 --set sample.voronoi_interval=0.1 --set run.sample_interval=0.1"
batch fig07_voronoi_hist figure_histogram.png $Q --set system.n_p=1000 \
  --set sweep.system.compacity=0.45,0.6,0.74 $VOR
batch fig08_voronoi_peaks figure_peaks.png $Q --set system.n_p=1000 \
  --set sweep.system.compacity=0.45:0.73:0.07 --set sweep.runs=1 $VOR
AREA="--set run.duration=2 --set sample.area_interval=0.2 --set run.sample_interval=0.2"
batch fig09_low_noise figure_available_area.png $T --set sweep.system.n_p=300:600:150 $AREA
batch fig10_driving_only figure_available_area.png $T --set sweep.system.n_p=300:600:150 $AREA
batch fig11_noise_scan figure_available_area.png $T --set sweep.system.n_p=300 $AREA
batch fig12_inelastic figure_available_area.png $T --set sweep.system.n_p=300:600:150 $AREA
ls -l "$out"
