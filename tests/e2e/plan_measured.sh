#!/bin/sh
# The plan beside what the runs took: a batch on cores records each simulation process's CPU
# in its run's log.txt; `granseg plan PRESET --store DIR` lists every finished simulation with
# the CPU its records add up to and the estimate's error, and the totals. A simulation whose
# observers are not all finished is not listed; a resumed one adds its processes' records.
# Nothing is timed: the recorded numbers are only read back.
set -eu
. tests/support/e2e_setup.sh
mkdir -p "$tmp/presets"
{ tiny_tray_preset "$root/presets/fig05_msw_vs_c.ini" 300; cat <<INI
[run]
duration = 0.6
sample_interval = 0.05
checkpoint_interval = 0.2
[sample]
msw_interval = 0.05
[sweep]
system.n_p = 300, 400
runs = 1
INI
} > "$tmp/presets/tiny.ini"
cd "$tmp"
P=presets/tiny.ini
export GRANSEG_CALIBRATION=none

# Before any run: the section is there and lists nothing.
"$G" plan "$P" --store runs > plan0 || fail "plan --store on an empty store exits $?"
grep -qx '\[measured\]' plan0 || fail "no [measured] section: $(cat plan0)"
grep -qx 'measured = 0 of 2 simulations finished in runs with their CPU: 0 s, est. 0 s' plan0 ||
  fail "empty store: $(grep '^measured' plan0)"
grep -q '^sim [0-9]*: took' plan0 && fail "an empty store lists a simulation"

"$G" batch "$P" --store runs --out b -j 2 --quiet || fail "batch exits $?"
logs=$(ls runs/*/log.txt | wc -l)
[ "$logs" -eq 2 ] || fail "$logs logs, not 2"
for l in runs/*/log.txt; do
  grep -Eq '^granseg: this process took [0-9]+\.[0-9]{2} s of CPU \(user \+ system\) in [0-9]+\.[0-9]{2} s, exit 0$' "$l" ||
    fail "$l has no CPU record: $(cat "$l")"
done
"$G" plan "$P" --store runs > plan1 || fail "plan --store exits $?"
[ "$(grep -c '^sim [0-9]*: took [0-9.e+]* s, est\. [0-9.e+]* s ([+-][0-9]* %)$' plan1)" -eq 2 ] ||
  fail "not two measured simulations: $(sed -n '/\[measured\]/,$p' plan1)"
grep -q '^measured = 2 of 2 simulations finished in runs with their CPU: ' plan1 ||
  fail "totals: $(grep '^measured' plan1)"
# the rest of the plan does not depend on what the store holds, line for line
"$G" plan "$P" --store runs | sed '/^\[measured\]$/,/^measured = /d' | sed '/^$/N;/^\n$/D' > with_store
"$G" plan "$P" --store "$tmp/none" | sed '/^\[measured\]$/,/^measured = /d' | sed '/^$/N;/^\n$/D' > without
cmp -s with_store without || fail "the store changes the plan: $(diff with_store without)"

# Known records, hand-summed: two processes of 12.5 and 30 s make 42.5 s, and the error is the
# estimate's against 42.5; a line that is not a record is ignored.
key=$(sed -n 's/^sim 0: \([0-9a-f]*\),.*/\1/p' plan1)
[ -d "runs/$key" ] || fail "sim 0's key $key is not a run directory"
est=$(sed -n 's/^sim 0: .*, est\. \([0-9.e+]*\) s$/\1/p' plan1)
printf 'a note\ngranseg: this process took 12.50 s of CPU (user + system) in 20.00 s, exit 130\ngranseg: this process took 30.00 s of CPU (user + system) in 31.00 s, exit 0\n' > "runs/$key/log.txt"
"$G" plan "$P" --store runs > plan2
want=$(awk -v e="$est" 'BEGIN { printf "sim 0: took 42.5 s, est. %s s (%+.0f %%)", e, 100 * (e / 42.5 - 1) }')
grep -qxF "$want" plan2 || fail "hand-summed: want '$want', got $(grep '^sim 0: took' plan2)"

# An unfinished simulation is not listed: without an observer's .done, sim 0 drops out.
rm "runs/$key"/o-*/.done
"$G" plan "$P" --store runs > plan3
grep -q '^sim 0: took' plan3 && fail "an unfinished simulation is listed"
grep -q '^measured = 1 of 2 simulations' plan3 || fail "unfinished: $(grep '^measured' plan3)"
echo "plan_measured: ok"
