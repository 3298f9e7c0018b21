#!/bin/sh
# The figure-level trade of the integrators on figures 3-6's quarter-tray scan
# (presets/claims/claim_noise_reading.ini in the component reading, 28 simulations a setting):
# evaluates records V1-V4 of presets/claims/claims.ini from the run store at each setting and
# decides which settings keep the results of the paper's accuracy, exact at update_fraction
# 0.01. It runs nothing (`granseg claims --collect`); the runs of a setting I+F come from
#   granseg batch presets/claims/claim_noise_reading.ini --store STORE \
#       --set sweep.method.noise_reading=component \
#       --set method.integrator=I --set method.update_fraction=F
# The rule, fixed before the settings' numbers were compared: a setting keeps the results when
# each of V1-V4 has the verdict it has at exact/0.01 and its number lies within two combined
# standard errors of exact/0.01's, |a - b| <= 2 sqrt(se_a^2 + se_b^2). The CPU column is the
# plan's estimate of the 28 simulations in the reference host's seconds.
#
# usage: tools/integrator_trade.sh GRANSEG STORE OUT
# writes OUT/trade.md (the table) and OUT/<setting>/claims.{md,csv}; exits 1 when a setting's
# runs are not all stored.
set -eu
[ $# -eq 3 ] || { echo "usage: $0 GRANSEG STORE OUT" >&2; exit 2; }
granseg=$1 store=$2 out=$3
preset=presets/claims/claim_noise_reading.ini
settings="exact+0.01 sweep+0.05 strang+0.05"
mkdir -p "$out"
for s in $settings; do
  integrator=${s%+*} fraction=${s#*+}
  "$granseg" claims --collect --quiet --store "$store" --out "$out/$s" \
    --set method.integrator="$integrator" --set method.update_fraction="$fraction"
  GRANSEG_CALIBRATION=none "$granseg" plan "$preset" --set sweep.method.noise_reading=component \
    --set method.integrator="$integrator" --set method.update_fraction="$fraction" |
    sed -n 's/^estimated total = \([^ ]*\) s of one core$/\1/p' > "$out/$s/plan_cpu"
done
python3 - "$out" $settings <<'EOF'
import csv, math, sys
out, settings = sys.argv[1], sys.argv[2:]
ids = ["V1", "V2", "V3", "V4"]
rows = {}
for s in settings:
    with open(f"{out}/{s}/claims.csv", newline="") as f:
        rows[s] = {r["id"]: r for r in csv.DictReader(f) if r["id"] in ids}
    rows[s]["cpu"] = open(f"{out}/{s}/plan_cpu").read().strip()
missing = [s for s in settings for i in ids if rows[s][i]["verdict"] == "not evaluated"]
ref = settings[0]
def cell(r):
    if r["number"] == "-":
        return f'- ({r["verdict"]})'
    return f'{float(r["number"]):.4f} +- {float(r["uncertainty"]):.4f} ({r["verdict"]})'
lines = ["| record | the paper | " + " | ".join(s.replace("+", "/") for s in settings) + " |",
         "|---|---|" + "---|" * len(settings)]
keeps = {s: True for s in settings}
for i in ids:
    a = rows[ref][i]
    line = f'| {i} | {a["quote"][:60]} | ' + cell(a)
    for s in settings[1:]:
        b = rows[s][i]
        ok = b["verdict"] == a["verdict"]
        if ok and a["number"] != "-" and b["number"] != "-":
            d = abs(float(b["number"]) - float(a["number"]))
            lim = 2 * math.hypot(float(a["uncertainty"]), float(b["uncertainty"]))
            ok = d <= lim
        keeps[s] = keeps[s] and ok
        line += " | " + cell(b) + ("" if ok else " **changes**")
    lines.append(line + " |")
lines.append("| keeps exact/0.01's results | | reference | " +
             " | ".join("yes" if keeps[s] else "no" for s in settings[1:]) + " |")
lines.append("| plan, CPU s (28 simulations) | | " + " | ".join(rows[s]["cpu"] for s in settings) + " |")
with open(f"{out}/trade.md", "w") as f:
    f.write("\n".join(lines) + "\n")
print("\n".join(lines))
if missing:
    print(f"integrator_trade: not every run is stored ({', '.join(sorted(set(missing)))}): the table is incomplete", file=sys.stderr)
    sys.exit(1)
EOF
