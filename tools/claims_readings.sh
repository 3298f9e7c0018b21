#!/bin/sh
# Prints the tables of presets/claims/README.md's "Readings of the claims runs" and of its
# figure 15 section from the claims presets' stored runs. Every cell is the late value (`sweep.aggregate = late`: the
# exponential limit, or the last quarter's mean where the fit has none) of the column named,
# as the mean over the seeds +- its standard error, from `granseg batch --collect`: nothing
# is simulated, and a preset whose runs the store lacks fails the script. The convergence
# table's shorter duration is the same runs cut, served from their stored rows (written to the
# store as runs of that duration). The tables come out only when every preset has been read.
#
# usage, from the repository's root (GRANSEG names the binary, build/granseg by default):
#   tools/claims_readings.sh STORE [--set section.key=value]...
# The sets go to every preset, as they went to the runs: `--set method.integrator=exact
# --set method.update_fraction=0.01` reads the integrator trade's runs.
set -eu
usage() { echo "usage: tools/claims_readings.sh STORE [--set section.key=value]..." >&2; exit 2; }
[ $# -ge 1 ] || usage
store=$1
shift
sets=""
while [ $# -gt 0 ]; do
    if [ "$1" != --set ] || [ $# -lt 2 ]; then usage; fi
    # the sets are passed on as words: a value with a space or a pattern character is refused
    case $2 in *[[:space:]*?[]*) echo "claims_readings.sh: --set $2: a value with a space or" \
        "a pattern character" >&2; exit 2 ;; esac
    sets="$sets --set $2"
    shift 2
done
gs=${GRANSEG:-build/granseg}
dir=presets/claims
[ -d "$store" ] || { echo "claims_readings.sh: $store: no such run store" >&2; exit 1; }
[ -x "$gs" ] || { echo "claims_readings.sh: $gs: not an executable" >&2; exit 1; }
if [ ! -f "$dir/claims.ini" ]; then
    echo "claims_readings.sh: run it from the repository's root" >&2
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' HUP INT TERM
tables="$tmp/tables.md"
: > "$tables"

# midpoint NAME: "x_mid +- err" of the sigmoid fitted to NAME's late values (its batch's
# fit_sigmoid.csv), "x_mid: not placed" where the error exceeds the grid's span (the rule and
# the words of the figure's legend), "not fitted" where the fit did not converge.
midpoint() {
    span=$(awk 'NR == 1 { lo = hi = $1 } { if ($1 < lo) lo = $1; if ($1 > hi) hi = $1 }
                END { printf "%.17g", hi - lo }' "$tmp/$1")
    awk -F, -v span="$span" '
        NR == 2 { if (!$12) print "not fitted"
                  else if (!($8 <= span + 0)) printf "%.3f: not placed\n", $4
                  else printf "%.3f +- %.3f\n", $4, $8 }' "$tmp/out_$1/fit_sigmoid.csv"
}

# about NAME: the system, duration and seeds NAME's runs rest on ("90 x 45 mm, 100 s, 2 seeds
# a point"), from its first member's params.ini and the runs its points average.
about() {
    awk -F' = ' '/^\[/ { s = $0; next }
                 s == "[system]" && $1 == "lx" { lx = $2 }
                 s == "[system]" && $1 == "ly" { ly = $2 }
                 s == "[run]" && $1 == "duration" { d = $2 }
                 END { printf "%g x %g mm, %g s", 1000 * lx, 1000 * ly, d }' \
        "$tmp/out_$1/m000/params.ini"
    awk '$4 > n { n = $4 } END { printf ", %s", n == 1 ? "one run a point" : n " seeds a point" }' \
        "$tmp/$1"
}

# series NAME PRESET MEASURE CURVE [SETS...]: the late values of MEASURE in the curve
# labelled CURVE ("all" for a preset with one curve), as lines "x mean err runs" in $tmp/NAME.
series() {
    name=$1 preset=$2 measure=$3 curve=$4
    shift 4
    out="$tmp/out_$name"
    # $sets splits into its --set words on purpose: a value holds no space
    if ! "$gs" batch "$dir/$preset" $collect --quiet --store "$store" \
        --set sweep.aggregate=late --set sweep.measure="$measure" $sets "$@" --out "$out" \
        > "$tmp/log" 2>&1; then
        echo "claims_readings.sh: $preset ($measure): $(tail -n 1 "$tmp/log")" >&2
        exit 1
    fi
    # "all" is the one curve of a preset whose swept keys other than N_p hold one value each
    # (claim_convergence's scale.drive = 1 labels it with that value)
    index=$(awk -v c="$curve" '{ i = $1; n++; $1 = ""; sub(/^ /, ""); if ($0 == c) print i; last = i }
        END { if (c == "all" && n == 1 && last != "") print last }' "$out/curves.txt" | head -n 1)
    if [ -z "$index" ]; then
        echo "claims_readings.sh: $preset has no curve '$curve'" >&2
        exit 1
    fi
    awk -F, -v c="$index" 'NR > 1 && $1 == c { print $2, $3, $4, $5 }' "$out/aggregate.csv" \
        > "$tmp/$name"
}

# cell NAME X SCALE DIGITS: "mean +- err" of NAME's point at X (matched to 1e-4), the two
# multiplied by SCALE; "-" where the point is missing, the mean alone for one seed.
cell() {
    awk -v x="$2" -v s="$3" -v d="$4" '
        function abs(v) { return v < 0 ? -v : v }
        abs($1 - x) < 1e-4 { found = 1
            if ($4 > 1) printf "%.*f +- %.*f", d, $2 * s, d, $3 * s
            else printf "%.*f", d, $2 * s }
        END { if (!found) printf "-" }' "$tmp/$1"
}

grid() { awk '{ print $1 }' "$tmp/$1"; }

collect=--collect

series drv_area claim_undriven.ini available_area "scale.drive = 1"
series drv_msw claim_undriven.ini msw "scale.drive = 1"
series und_area claim_undriven.ini available_area "scale.drive = 0"
series und_msw claim_undriven.ini msw "scale.drive = 0"
series res_area claim_restitution.ini available_area "scale.restitution = 1.5"
series res_msw claim_restitution.ini msw "scale.restitution = 1.5"
series std_tc claim_restitution.ini temp_c "scale.restitution = 1"
series res_tc claim_restitution.ini temp_c "scale.restitution = 1.5"

{
echo "### The controls ($(about drv_area))"
echo
echo "| C | driven: late area | late MSW [mm] | undriven: late area | late MSW [mm] | r x 1.5: late area | late MSW [mm] | late T_c, standard / r x 1.5 [1e-10 J] |"
echo "|---|---|---|---|---|---|---|---|"
for x in $(grid drv_area); do
    printf '| %.3f | %s | %s | %s | %s | %s | %s | %s / %s |\n' "$x" \
        "$(cell drv_area "$x" 1 3)" "$(cell drv_msw "$x" 1000 2)" \
        "$(cell und_area "$x" 1 3)" "$(cell und_msw "$x" 1000 2)" \
        "$(cell res_area "$x" 1 3)" "$(cell res_msw "$x" 1000 2)" \
        "$(cell std_tc "$x" 1e10 2)" "$(cell res_tc "$x" 1e10 2)"
done
} >> "$tables"

series p10_msw claim_noise_p10.ini msw all
series p10_area claim_noise_p10.ini available_area all
series p2_msw claim_noise_p2_c01.ini msw all
series p2_area claim_noise_p2_c01.ini available_area all
series c005_msw claim_noise_c005.ini msw all
series c005_area claim_noise_c005.ini available_area all

{
echo
echo "### Noise without driving (tray and end walls still; $(about c005_msw))"
echo
echo "| C | sigma_p x 10 ($(about p10_msw)): late MSW [mm], late area | sigma_p x 2, sigma_c x 0.1: MSW, area | sigma_c x 0.05: MSW, area | standard noise: MSW, area |"
echo "|---|---|---|---|---|"
for x in $(grid p10_msw); do
    printf '| %.3f | %s, %s | %s, %s | %s, %s | %s, %s |\n' "$x" \
        "$(cell p10_msw "$x" 1000 2)" "$(cell p10_area "$x" 1 3)" \
        "$(cell p2_msw "$x" 1000 2)" "$(cell p2_area "$x" 1 3)" \
        "$(cell c005_msw "$x" 1000 2)" "$(cell c005_area "$x" 1 3)" \
        "$(cell und_msw "$x" 1000 2)" "$(cell und_area "$x" 1 3)"
done
} >> "$tables"

# the walls: each run's at its preset's highest compacity, and sigma_c x 0.05 at the one below
for w in x y; do
    series c005_$w claim_noise_c005.ini c_${w}_walls all
    series p10_$w claim_noise_p10.ini c_${w}_walls all
    series p2_$w claim_noise_p2_c01.ini c_${w}_walls all
    series ew0_$w claim_end_walls.ini c_${w}_walls "tray.amplitude = 0"
    series ew1_$w claim_end_walls.ini c_${w}_walls "tray.amplitude = 1.74e-3"
    series f14a_$w claim_fig14_tray_driven.ini c_${w}_walls "tray.amplitude = 0"
    series f14b_$w claim_fig14_tray_driven.ini c_${w}_walls "tray.amplitude = 1.74e-3"
done

# secs NAME: the duration of NAME's runs ("50 s")
secs() { awk -F' = ' '$1 == "duration" { printf "%g s", $2; exit }' "$tmp/out_$1/m000/params.ini"; }

# row LABEL NAME K: NAME's x and y walls at its K-th highest compacity
row() {
    x=$(grid "$2"_x | sort -n | tail -n "$3" | head -n 1)
    printf '| %s | %.3f | %s | %s |\n' "$1" "$x" "$(cell "$2"_x "$x" 1 2)" "$(cell "$2"_y "$x" 1 2)"
}
{
echo
echo "c's within one diameter of the walls over a uniform placement's (1: no preference), late"
echo "values ($(about c005_x)):"
echo
echo "| run | C | x walls (end walls) | y walls |"
echo "|---|---|---|---|"
row "sigma_c x 0.05, all still (figure 13)" c005 1
row "sigma_c x 0.05, all still" c005 2
row "sigma_p x 10, all still, $(secs p10_x)" p10 1
row "sigma_p x 2, sigma_c x 0.1, all still" p2 1
row "sigma_c x 0.05, end walls driven, tray still" ew0 1
row "sigma_c x 0.05, end walls and tray driven" ew1 1
row "figure 14 (sigma_cx x 0.05, sigma_px x 2), end walls driven, tray still" f14a 1
row "figure 14, end walls and tray driven" f14b 1
} >> "$tables"

# Convergence: the 400 s runs, then the same runs cut at half their duration. The cut is served
# from the stored rows by a batch without --collect, which simulates nothing once the full runs
# are known to be stored (the --collect before it fails otherwise).
series conv_area claim_convergence.ini available_area all --set sweep.fit=sigmoid
full=$(awk -F' = ' '$1 == "duration" { print $2; exit }' "$tmp/out_conv_area/m000/params.ini")
series conv_msw claim_convergence.ini msw all --set sweep.fit=sigmoid
mid_area=$(midpoint conv_area)
mid_msw=$(midpoint conv_msw)
half=$(awk -v d="$full" 'BEGIN { printf "%.17g", d / 2 }')
collect=
series half_area claim_convergence.ini available_area all --set sweep.fit=sigmoid \
    --set run.duration="$half"
series half_msw claim_convergence.ini msw all --set sweep.fit=sigmoid --set run.duration="$half"
half_mid_area=$(midpoint half_area)
half_mid_msw=$(midpoint half_msw)
collect=--collect

{
echo
printf '### Convergence: the same runs at %g and %g s (%s)\n' "$half" "$full" "$(about conv_area)"
echo
printf '| C | late area, %g s / %g s | late MSW, %g s / %g s [mm] |\n' "$half" "$full" "$half" "$full"
echo "|---|---|---|"
for x in $(grid conv_area); do
    printf '| %.3f | %s / %s | %s / %s |\n' "$x" "$(cell half_area "$x" 1 3)" \
        "$(cell conv_area "$x" 1 3)" "$(cell half_msw "$x" 1000 2)" "$(cell conv_msw "$x" 1000 2)"
done
printf '| sigmoid midpoint | %s / %s | %s / %s |\n' "$half_mid_area" "$mid_area" "$half_mid_msw" \
    "$mid_msw"
} >> "$tables"

# Figure 15's damping scan: each member's temperatures, means over the second half of its
# series.csv, against the baths its params.ini gives (the fluctuation energy per particle,
# sigma_x^2 + sigma_y^2 over 2 gamma, halved in the vector reading of the noise), its c-p
# collisions per c per second over the same half, and kappa, the share of the temperature
# difference one c-p collision passes on: (T_c - T_c,bath) / (nu_cp tau (T_p - T_c)).
out="$tmp/out_gamma"
if ! "$gs" batch "$dir/claim_fig15_gamma.ini" --collect --quiet --store "$store" $sets \
    --out "$out" > "$tmp/log" 2>&1; then
    echo "claims_readings.sh: claim_fig15_gamma.ini: $(tail -n 1 "$tmp/log")" >&2
    exit 1
fi
gamma_std=$(awk -F' = ' '/^\[/ { s = $0 } s == "[p]" && $1 == "gamma" { print $2; exit }' \
    presets/standard.ini)
{
echo
echo "| gamma / gamma_p(standard) | tau = m / gamma [s] | c bath [J] | T_c [J] | T_c / bath | p bath [J] | T_p [J] | T_p / T_c | c-p collisions per c per s | nu_cp tau | kappa |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for m in "$out"/m[0-9]*; do
    awk -F' = ' -v std="$gamma_std" '
        /^\[/ { s = $0; next }
        { v[s " " $1] = $2 }
        END { split_ = v["[method] noise_reading"] == "vector" ? 2 : 1
              gc = v["[c] gamma"]; gp = v["[p] gamma"]
              printf "%.17g %.17g %.17g %.17g %.17g %.17g\n", gp / std, v["[c] mass"] / gc,
                  (v["[c] sigma_x"]^2 + v["[c] sigma_y"]^2) / (2 * gc * split_),
                  (v["[p] sigma_x"]^2 + v["[p] sigma_y"]^2) / (2 * gp * split_),
                  v["[system] n_c"], v["[run] duration"] }' "$m/params.ini" > "$tmp/member"
    read -r x tau bath_c bath_p n_c duration < "$tmp/member"
    awk -F, -v x="$x" -v tau="$tau" -v bc="$bath_c" -v bp="$bath_p" -v nc="$n_c" -v d="$duration" '
        NR == 1 { for (k = 1; k <= NF; k++) col[$k] = k; next }
        $col["t"] >= d / 2 && $col["temp_c"] != "" {
            n++; tc += $col["temp_c"]; tp += $col["temp_p"]
            if (n == 1) { t0 = $col["t"]; c0 = $col["collisions_cp"] }
            t1 = $col["t"]; c1 = $col["collisions_cp"] }
        END { if (n < 2) { print "claims_readings.sh: " FILENAME ": no temperatures in the " \
                  "second half" > "/dev/stderr"; exit 1 }
              tc /= n; tp /= n; nu = (c1 - c0) / (t1 - t0) / nc
              printf "| %g | %.1e | %.1e | %.3g | %.3g | %.1e | %.3g | %.3g | %.3g | %.3g | %.2f |\n",
                  x, tau, bc, tc, tc / bc, bp, tp, tp / tc, nu, nu * tau,
                  (tc - bc) / (nu * tau * (tp - tc)) }' "$m/series.csv"
done
} >> "$tables"
cat "$tables"
