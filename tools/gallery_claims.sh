#!/bin/sh
# make gallery-claims: 640 px copies of the claims runs' plots and of the snapshot panels that
# show the qualitative claims (wall layers, patches, domains) under output/gallery/claims/
# (committed), from the runs of `granseg paper presets/claims/claim_*.ini --out output/claims`
# (presets/claims/README.md). The 200 s cut of the convergence runs is read from
# output/claims-200/ (`granseg paper presets/claims/claim_convergence.ini --set
# run.duration=200 --out output/claims-200`, served from the stored rows), and figure 15's
# temperatures against time from `--set sweep.measure=temp_c --out output/claims-temp_c --draw`
# (and temp_p).
set -eu
G=${1:-build/granseg}
sh tools/gallery_thumbs.sh "$G" output/gallery/claims gallery-claims \
  undriven:claims/claim_undriven/figure_available_area.png \
  restitution:claims/claim_restitution/figure_available_area.png \
  polydisperse:claims/claim_polydisperse/figure_available_area.png \
  convergence_400s:claims/claim_convergence/figure_available_area.png \
  convergence_200s:claims-200/claim_convergence/figure_available_area.png \
  noise_p10:claims/claim_noise_p10/figure_msw.png \
  noise_p2_c01:claims/claim_noise_p2_c01/figure_msw.png \
  noise_c005:claims/claim_noise_c005/figure_msw.png \
  fig10_readings:claims/claim_fig10_readings/figure_available_area.png \
  fig11_readings:claims/claim_fig11_readings/figure_available_area.png \
  fig12_readings:claims/claim_fig12_readings/figure_available_area.png \
  fig15_readings:claims/claim_fig15_readings/figure_msw.png \
  fig15_readings_temp_c:claims-temp_c/claim_fig15_readings/figure_temp_c.png \
  fig15_readings_temp_p:claims-temp_p/claim_fig15_readings/figure_temp_p.png \
  fig15_gamma:claims/claim_fig15_gamma/figure_temp_p_over_temp_c.png \
  panels_noise_p10:claims/claim_noise_p10/m006/figure.png \
  panels_noise_p2_c01:claims/claim_noise_p2_c01/m006/figure.png \
  panels_noise_c005:claims/claim_noise_c005/m006/figure.png \
  panels_noise_c005_dilute:claims/claim_noise_c005/m000/figure.png \
  panels_end_walls_tray_still:claims/claim_end_walls/m000/figure.png \
  panels_end_walls_tray_driven:claims/claim_end_walls/m002/figure.png \
  panels_fig14:claims/claim_fig14_tray_driven/m000/figure.png \
  panels_fig14_tray_driven:claims/claim_fig14_tray_driven/m002/figure.png
