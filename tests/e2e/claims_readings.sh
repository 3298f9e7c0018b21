#!/bin/sh
# tools/claims_readings.sh on a small root whose claims presets are tiny runs (a sixteenth of
# the tray, 0.5 s, two seeds) with the real presets' sweeps: it prints the tables with a row
# per compacity (per damping in figure 15's scan, its bath from the definition), a cell is the
# mean +- standard error over the seeds of the members' late values of the curve it names
# (checked against members.csv, driven and undriven apart), the walls rows sit at each preset's
# highest compacity, and a store that lacks a preset's runs fails with the preset named and no
# table.
set -eu
GRANSEG=${GRANSEG:-build/granseg}
case $GRANSEG in /*) ;; *) GRANSEG=$(pwd)/$GRANSEG ;; esac
export GRANSEG
ROOT=$(pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

r="$T/root"
mkdir -p "$r/presets/claims" "$r/tools"
cp "$ROOT/tools/claims_readings.sh" "$r/tools/"
cp "$ROOT/presets/standard.ini" "$r/presets/"
: > "$r/presets/claims/claims.ini"
cat > "$r/presets/claims/tiny.ini" <<EOF
base = $ROOT/presets/standard.ini
[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 300
[run]
duration = 0.5
sample_interval = 0.05
[sample]
measures = msw, available_area, temperature, walls
msw_interval = 0.05
area_interval = 0.05
temperature_interval = 0.05
[output]
products = series
EOF
preset() { # NAME SWEEP-LINES...
    name=$1
    shift
    { echo "base = tiny.ini"; echo "[sweep]"; for l in "$@"; do echo "$l"; done
      echo "runs = 2"; echo "measure = available_area"; } > "$r/presets/claims/$name.ini"
}
preset claim_undriven "system.n_p = 250, 350" "scale.drive = 1, 0"
preset claim_restitution "system.n_p = 250, 350" "scale.restitution = 1, 1.5"
preset claim_noise_p10 "system.n_p = 250, 350"
preset claim_noise_p2_c01 "system.n_p = 250, 350"
preset claim_noise_c005 "system.n_p = 250, 350"
preset claim_end_walls "system.n_p = 350" "tray.amplitude = 0, 1.74e-3"
preset claim_fig14_tray_driven "system.n_p = 300" "tray.amplitude = 0, 1.74e-3"
preset claim_fig15_gamma "scale.gamma = 1, 10" "method.noise_reading = component, vector"
sed -i 's/^runs = 2$/runs = 1/' "$r/presets/claims/claim_fig15_gamma.ini"
preset claim_convergence "system.n_p = 200:450:50" "scale.drive = 1" "fit = sigmoid"
sed -i 's/^runs = 2$/runs = 1/; 1a [run]\nduration = 1' "$r/presets/claims/claim_convergence.ini"

cd "$r"
# every preset but one first: the store lacks the fig14 control's runs
for p in undriven restitution noise_p10 noise_p2_c01 noise_c005 end_walls convergence \
    fig15_gamma; do
    "$GRANSEG" batch presets/claims/claim_$p.ini --quiet --store "$T/store" --out "$T/b_$p" \
        > "$T/log" 2>&1 || { cat "$T/log"; fail "batch claim_$p"; }
done
if sh tools/claims_readings.sh "$T/store" > "$T/missing.md" 2> "$T/missing.err"; then
    fail "a store without claim_fig14_tray_driven's runs passed"
fi
grep -q 'claim_fig14_tray_driven' "$T/missing.err" ||
    fail "the error names no preset: $(cat "$T/missing.err")"
[ ! -s "$T/missing.md" ] || fail "a failed reading printed tables: $(head -n 3 "$T/missing.md")"
"$GRANSEG" batch presets/claims/claim_fig14_tray_driven.ini --quiet --store "$T/store" \
    --out "$T/b_f14" > "$T/log" 2>&1 || { cat "$T/log"; fail "batch fig14"; }
sh tools/claims_readings.sh "$T/store" > "$T/tables.md" 2> "$T/err" ||
    { cat "$T/err"; fail "tools/claims_readings.sh"; }
sh tools/claims_readings.sh "$T/store" > "$T/again.md"
cmp -s "$T/tables.md" "$T/again.md" || fail "two readings of the same store differ"
rc=0
sh tools/claims_readings.sh "$T/store" --set "sweep.fit=sigmoid, sqrt" > "$T/space.md" \
    2> "$T/space.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'a value with a space' "$T/space.err" && [ ! -s "$T/space.md" ] ||
    fail "a --set value with a space: exit $rc, $(cat "$T/space.err")"

[ "$(grep -c '^### ' "$T/tables.md")" = 3 ] || fail "not three titled tables"
rows=$(awk -F'|' '$2 ~ /^ 0\.[0-9]+ $/' "$T/tables.md" | wc -l)
[ "$rows" = 10 ] || fail "$rows compacity rows, not 2 + 2 + 6"
grep -q '^### Convergence: the same runs at 0.5 and 1 s' "$T/tables.md" ||
    fail "no convergence table at 0.5 and 1 s"
grep -q '^| sigmoid midpoint | ' "$T/tables.md" || fail "no sigmoid midpoint row"
# a cell of the cut runs is the late value of the rows up to 0.5 s: not the full run's
conv=$(awk -F'|' '/^### Convergence/ { on = 1 } on && $2 ~ /^ 0\.[0-9]+ $/ { print $3; exit }' \
    "$T/tables.md")
half=$(echo "$conv" | sed 's| / .*||; s/ //g')
whole=$(echo "$conv" | sed 's|.* / ||; s/ //g')
[ -n "$half" ] && [ "$half" != "$whole" ] || fail "the cut and the whole run agree: $conv"
[ "$(grep -c '^| sigma\|^| figure 14' "$T/tables.md")" = 8 ] || fail "not eight walls rows"

# the damping scan: a row per member, gamma x 1 first in both readings of the noise, with the
# standard c bath sigma_c^2 / gamma_c = (8.1819e-8)^2 / 4.3636e-6 = 1.53e-9 J in the
# component reading and half of it in the vector one
rows1=$(awk -F'|' '$2 == " 1 "' "$T/tables.md")
[ "$(echo "$rows1" | wc -l)" -eq 2 ] || fail "not two damping rows at gamma x 1: $rows1"
awk -F'|' '$2 == " 10 "' "$T/tables.md" | grep -q . || fail "no damping row at gamma x 10"
baths=$(echo "$rows1" | awk -F'|' '{ print $4 }' | tr -d ' ' | sort | tr '\n' ' ')
[ "$baths" = "1.5e-09 7.7e-10 " ] || fail "the c baths at gamma x 1 are $baths, not 1.5e-09 7.7e-10"
# the component row against its own series: T_c, T_p and the c-p collisions per c per s over
# the second half (collisions_cp counts from the start), kappa from the row's columns
row1=$(echo "$rows1" | awk -F'|' '$4 ~ /1.5e-09/')
m1=$(grep -l 'noise_reading = component' "$T"/b_fig15_gamma/m*/params.ini | head -n 1)
m1=$(dirname "$m1")
grep -q '^gamma = 1.0000000000000001e-05$' "$m1/params.ini" || {
    m1=$(grep -l 'noise_reading = component' "$T"/b_fig15_gamma/m*/params.ini | sed -n 2p)
    m1=$(dirname "$m1"); }
want=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) col[$k] = k; next }
    $col["t"] >= 0.25 { n++; tc += $col["temp_c"]; tp += $col["temp_p"]
        if (n == 1) { t0 = $col["t"]; c0 = $col["collisions_cp"] }
        t1 = $col["t"]; c1 = $col["collisions_cp"] }
    END { printf "%.3g %.3g %.3g", tc / n, tp / n, (c1 - c0) / (t1 - t0) / 100 }' "$m1/series.csv")
got=$(echo "$row1" | awk -F'|' '{ gsub(/ /, ""); print $5, $8, $10 }')
[ "$got" = "$want" ] || fail "T_c, T_p, nu_cp '$got', the series gives '$want'"
echo "$row1" | awk -F'|' '{ k = ($5 - $4) / ($11 * ($8 - $5)); d = k - $12
    if (d < -0.02 || d > 0.02) exit 1 }' || fail "kappa is not its columns': $row1"

# mean +- standard error over the two seeds of the late area, from members.csv and curves.txt
expect() { # CURVE-LABEL: the first compacity's cell of claim_undriven's area
    awk -F, -v want="$1" '
        FNR == NR { i = $0; sub(/ .*/, "", i); l = $0; sub(/^[0-9]+ /, "", l); if (l == want) g = i; next }
        FNR > 1 && $2 == g { if (n == 0 && !seen++) x0 = $4; if ($4 == x0) v[++n] = $5 }
        END { m = (v[1] + v[2]) / 2; se = (v[1] > v[2] ? v[1] - v[2] : v[2] - v[1]) / 2
              printf "%.3f +- %.3f", m, se }' \
        "$T/b_undriven/curves.txt" "$T/b_undriven/members.csv"
}
first=$(awk -F'|' '$2 ~ /^ 0\.[0-9]+ $/ { print; exit }' "$T/tables.md")
driven=$(echo "$first" | awk -F'|' '{ gsub(/^ | $/, "", $3); print $3 }')
undriven=$(echo "$first" | awk -F'|' '{ gsub(/^ | $/, "", $5); print $5 }')
want=$(expect 'scale.drive = 1')
[ "$driven" = "$want" ] || fail "driven area '$driven', members say '$want'"
want=$(expect 'scale.drive = 0')
[ "$undriven" = "$want" ] || fail "undriven area '$undriven', members say '$want'"
[ "$driven" != "$undriven" ] || fail "driven and undriven cells are the same: $driven"

# the walls rows: end walls at its one compacity, the sigma_c row below at the grid's second
ew=$(awk -F'|' '/end walls driven, tray still/ { print $3 }' "$T/tables.md" | tr -d ' ')
c005=$(awk -F'|' '/^\| sigma_c x 0.05, all still \|/ { print $3 }' "$T/tables.md" | tr -d ' ')
first_c=$(echo "$first" | awk -F'|' '{ print $2 }' | tr -d ' ')
if [ -z "$ew" ] || [ "$ew" = "$first_c" ]; then fail "the end walls row sits at '$ew'"; fi
[ "$c005" = "$first_c" ] || fail "the second sigma_c row sits at '$c005', not $first_c"
echo "ok: claims_readings.sh"
