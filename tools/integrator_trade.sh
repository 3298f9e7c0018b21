#!/bin/sh
# The figure-level trade of the integrators: evaluates records of presets/claims/claims.ini
# from the run store at each setting and decides which settings keep the results of the
# paper's accuracy, exact at update_fraction 0.01. It runs nothing (`granseg claims --collect`).
# By default it reads records V1-V4 on figures 3-6's quarter-tray scan
# (presets/claims/claim_noise_reading.ini in the component reading, 28 simulations a
# setting), whose runs of a setting I+F come from
#   granseg batch presets/claims/claim_noise_reading.ini --store STORE \
#       --set sweep.method.noise_reading=component \
#       --set method.integrator=I --set method.update_fraction=F
# and, given IDS and PRESETS, any records and the presets whose runs they read (as
# `granseg claims --set method.integrator=I --set method.update_fraction=F` makes them).
# The rule, fixed before the settings' numbers were compared: a setting keeps the results when
# each record has the verdict it has at exact/0.01 and its number lies within two combined
# standard errors of exact/0.01's, |a - b| <= 2 sqrt(se_a^2 + se_b^2). The CPU rows are the
# plan's estimate of the presets' simulations in the reference host's seconds, and the CPU
# that those of them the store holds finished took (`granseg plan --store`: this host's
# seconds, from the records the process pool keeps; '-' where it holds none).
#
# usage: tools/integrator_trade.sh GRANSEG STORE OUT [IDS PRESET...]
#   IDS: record ids separated by commas (default V1,V2,V3,V4)
# writes OUT/trade.md (the table) and OUT/<setting>/claims.{md,csv}; exits 1 when a setting's
# runs are not all stored.
set -eu
[ $# -eq 3 ] || [ $# -ge 5 ] || { echo "usage: $0 GRANSEG STORE OUT [IDS PRESET...]" >&2; exit 2; }
granseg=$1 store=$2 out=$3
shift 3
if [ $# -gt 0 ]; then
  ids=$1
  shift
  plan_sets=
else
  ids=V1,V2,V3,V4
  set -- presets/claims/claim_noise_reading.ini
  plan_sets=--set=sweep.method.noise_reading=component
fi
settings="exact+0.01 sweep+0.05 strang+0.05"
mkdir -p "$out"
for s in $settings; do
  integrator=${s%+*} fraction=${s#*+}
  "$granseg" claims --collect --quiet --store "$store" --out "$out/$s" \
    --set method.integrator="$integrator" --set method.update_fraction="$fraction"
  # one preset is planned as several are with --store: the shared simulations, counted once
  GRANSEG_CALIBRATION=none "$granseg" plan "$@" $plan_sets --store "$store" \
    --set method.integrator="$integrator" --set method.update_fraction="$fraction" > "$out/$s/plan"
  sed -n 's/^distinct simulations = \([0-9]*\) .*/\1/p' "$out/$s/plan" > "$out/$s/plan_sims"
  sed -n 's/^sim [0-9]*: .*, est\. \([^ ]*\) s$/\1/p' "$out/$s/plan" |
    awk '{ t += $1 } END { printf "%.0f\n", t }' > "$out/$s/plan_cpu"
  sed -n 's/^measured = \([0-9]*\) of [0-9]* simulations finished in .* with their CPU: \([^ ]*\) s, .*/\1 \2/p' \
    "$out/$s/plan" > "$out/$s/took_cpu"
done
python3 - "$out" "$ids" $settings <<'PY'
import csv, math, sys
out, ids, settings = sys.argv[1], sys.argv[2].split(","), sys.argv[3:]
rows, cpu = {}, {}
for s in settings:
    with open(f"{out}/{s}/claims.csv", newline="") as f:
        rows[s] = {r["id"]: r for r in csv.DictReader(f) if r["id"] in ids}
    unknown = [i for i in ids if i not in rows[s]]
    if unknown:
        sys.exit(f"integrator_trade: no record {', '.join(unknown)} in the claims table")
    sims = open(f"{out}/{s}/plan_sims").read().strip()
    took = open(f"{out}/{s}/took_cpu").read().split()
    cpu[s] = (sims, float(open(f"{out}/{s}/plan_cpu").read()),
              f"{float(took[1]):.0f} ({took[0]} of {sims})" if took and took[0] != "0" else "-")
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
        if "not evaluated" in (a["verdict"], b["verdict"]):
            if keeps[s]:
                keeps[s] = None  # not known, unless another record says no
            line += " | " + cell(b)
            continue
        ok = b["verdict"] == a["verdict"]
        if ok and a["number"] != "-" and b["number"] != "-":
            d = abs(float(b["number"]) - float(a["number"]))
            lim = 2 * math.hypot(float(a["uncertainty"]), float(b["uncertainty"]))
            ok = d <= lim
        if not ok:
            keeps[s] = False
        line += " | " + cell(b) + ("" if ok else " **changes**")
    lines.append(line + " |")
lines.append("| keeps exact/0.01's results | | reference | " +
             " | ".join({True: "yes", False: "no", None: "not known"}[keeps[s]]
                        for s in settings[1:]) + " |")
lines.append(f"| plan, CPU s ({cpu[ref][0]} simulations) | | " +
             " | ".join(f"{cpu[s][1]:.0f}" for s in settings) + " |")
lines.append("| measured, CPU s (finished simulations) | | " +
             " | ".join(cpu[s][2] for s in settings) + " |")
with open(f"{out}/trade.md", "w") as f:
    f.write("\n".join(lines) + "\n")
print("\n".join(lines))
if missing:
    print(f"integrator_trade: not every run is stored ({', '.join(sorted(set(missing)))}): the table is incomplete", file=sys.stderr)
    sys.exit(1)
PY
