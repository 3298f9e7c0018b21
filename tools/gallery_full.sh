#!/bin/sh
# make gallery-full: 640 px copies of the full-size figure plots under output/gallery/full/
# (committed), taken from the full runs' output directories where those runs have been made
# (hours of CPU each: presets/README.md, "Results at full size"). Snapshot figures are left
# out: disk pictures hardly compress, about 2.5 bytes a pixel even shrunk, so the reduced-run
# gallery shows them.
set -eu
G=${1:-build/granseg}
sh tools/gallery_thumbs.sh "$G" output/gallery/full gallery-full \
  fig03:fig03_msw_time/figure_msw.png \
  fig04:fig04_area_time/figure_available_area.png \
  fig05:fig05_msw_vs_c/figure_msw.png \
  fig06:fig06_area_vs_c/figure_available_area.png \
  fig07:fig07_voronoi_hist/figure_histogram.png \
  fig07_peaks:fig07_voronoi_hist/figure_peaks.png \
  fig08:fig08_voronoi_peaks/figure_peaks.png \
  fig09:fig09_low_noise/figure_available_area.png \
  fig10:fig10_driving_only/figure_available_area.png \
  fig11:fig11_noise_scan/figure_available_area.png \
  fig12:fig12_inelastic/figure_available_area.png
