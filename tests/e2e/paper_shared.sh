#!/bin/sh
# granseg paper on four reduced figure presets that share members (figures 3, 4, 5 and 7 on a
# small tray, 1 to 1.5 s, msw every 0.0209 s, the area every 0.0838 s, Voronoi every 0.1 s
# from 0.5 s): the plan merges them into 6 distinct simulations of 14 members; the CSV outputs
# drawn from the shared runs (every member's series.csv and voronoi_hist.csv, aggregate.csv,
# members.csv, the fits, the figures' plot data) are the bytes of `granseg batch` of each
# preset alone (each in a store of its own). Then the run store: a second paper runs nothing; a shorter request is served
# from the stored rows, a longer one continues from the stored final states, both the bytes of
# separate batches; an edited run params.ini is refused with its file and key, an observer's
# edited after its run is repaired (it runs again) and one its manifest records is refused;
# an interrupted paper resumes and ends with the same bytes.
set -eu
. tests/support/e2e_setup.sh
mkdir -p "$tmp/presets"
sys="[system]
lx = 0.045
ly = 0.0225
n_c = 100
n_p = 200"
cat > "$tmp/presets/fig03_t.ini" <<INI
base = $root/presets/fig03_msw_time.ini
$sys
[run]
duration = 1.5
checkpoint_interval = 0.5
[sweep]
system.n_p = 200, 250, 300
INI
cat > "$tmp/presets/fig04_t.ini" <<INI
base = $root/presets/fig04_area_time.ini
$sys
[run]
duration = 1.0
checkpoint_interval = 0.5
sample_interval = 0.0838
[sample]
area_interval = 0.0838
[sweep]
system.n_p = 200, 250, 300
INI
cat > "$tmp/presets/fig05_t.ini" <<INI
base = $root/presets/fig05_msw_vs_c.ini
$sys
[run]
duration = 1.5
checkpoint_interval = 0.5
[sweep]
system.n_p = 200, 250, 300
INI
cat > "$tmp/presets/fig07_t.ini" <<INI
base = $root/presets/fig07_voronoi_hist.ini
$sys
[run]
duration = 1.5
measure_start = 0.5
sample_interval = 0.1
[sample]
voronoi_interval = 0.1
[sweep]
system.n_p = 200, 300
INI
cd "$tmp"
fail() { echo "FAIL: $*"; exit 1; }
# every CSV and aggregate PNG of a separate batch is in the paper's figure, byte for byte,
# and no other
same_csv() { # separate-dir paper-dir (the CSVs and the aggregate figures' PNGs, titled by
  # their preset's name in both)
  (cd "$1" && find . -name '*.csv' -o -name 'figure_*.png' | sort) > list.a
  (cd "$2" && find . -name '*.csv' -o -name 'figure_*.png' | sort) > list.b
  cmp -s list.a list.b || { diff list.a list.b; fail "$2: other CSV files than $1"; }
  [ "$(wc -l < list.a)" -ge 4 ] || fail "$1: only $(wc -l < list.a) CSV files"
  while read -r f; do cmp "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"; done < list.a
}

"$G" plan presets/fig*.ini > plan.txt
grep -qx 'distinct simulations = 6 (of 14 members)' plan.txt || { cat plan.txt; fail "plan"; }
grep -Eq '^estimated cost = [0-9]\.[0-9]e[+-][0-9]{2} s shared, [0-9]\.[0-9]e[+-][0-9]{2} s separately$' plan.txt ||
  fail "plan: no cost line"
grep -q '^  m000: C = 0.3555, sim 0, shared with fig04/m000 fig05/m000 fig07/m000$' plan.txt ||
  { grep m000 plan.txt; fail "plan: fig03's m000 is not shared"; }

"$G" paper --presets presets --store runs --out paper -j 2 --quiet
for f in fig03_t fig04_t fig05_t fig07_t; do
  "$G" batch "presets/$f.ini" --out "sep/${f%_t}" --store "sep_runs/$f" -j 2 --quiet
done
same_csv sep paper
[ "$(ls -d runs/*/ | wc -l)" -eq 6 ] || fail "store: not 6 runs"
[ "$(ls runs/*/o-*/.done | wc -l)" -eq 11 ] || fail "store: not 11 observers"
grep -q '^seed = 1$' runs/*/params.ini
if grep -q '^threads' runs/*/params.ini; then fail "store: threads in the definition"; fi

# a second paper runs nothing: nothing in the store is written
touch stamp
"$G" paper --presets presets --store runs --out paper2 -j 2 --quiet
[ -z "$(find runs -newer stamp)" ] || { find runs -newer stamp; fail "second paper ran simulations again"; }
same_csv sep paper2

# shorter: served from the stored rows (no final state of its own: nothing ran)
"$G" paper --presets presets --store runs --out short --figures 3 --set run.duration=1.2 --quiet
"$G" batch presets/fig03_t.ini --set run.duration=1.2 --out sep_short/fig03 --store sep_short_runs -j 2 --quiet
same_csv sep_short short
n_short=$(grep -l '^duration = 1.2$' runs/*/o-*/params.ini | wc -l)
[ "$n_short" -eq 3 ] || fail "store: $n_short observers of 1.2 s"
for p in $(grep -l '^duration = 1.2$' runs/*/o-*/params.ini); do
  [ ! -f "$(dirname "$p")/final.bin" ] || fail "the 1.2 s request was simulated, not served"
done
# longer: continued from the stored final states
"$G" paper --presets presets --store runs --out long --figures 3,5 --set run.duration=2.5 --quiet
for f in fig03_t fig05_t; do
  "$G" batch "presets/$f.ini" --set run.duration=2.5 --out "sep_long/${f%_t}" --store "sep_long_runs/$f" -j 2 --quiet
done
same_csv sep_long long

# an edited definition is refused, naming the file and the key
# (seed 1: figure 3's run; seed 2 is figure 5's alone, which figure 3 does not read)
run=$(dirname "$(grep -l '^n_p = 250$' runs/*/params.ini | xargs grep -l '^seed = 1$' | head -n 1)")
cp "$run/params.ini" saved.ini
sed -i 's/^cp = 0.20000000000000001$/cp = 0.25/' "$run/params.ini"
rc=0
"$G" paper --presets presets --store runs --out edited --figures 3 --quiet 2> err || rc=$?
[ "$rc" -ne 0 ] || fail "an edited params.ini was accepted"
grep -q "$run/params.ini: the stored run has another definition (\[restitution\] cp = 0.25, the request has 0.20000000000000001)" err ||
  { cat err; fail "refusal message"; }
cp saved.ini "$run/params.ini"
# an observer's params.ini edited after its run differs from its manifest: the observer runs
# again; one that its manifest records (another scene's keys whose digest starts alike) is
# refused, naming the file and the key
# (one the figures' own request reads: fig03_t's 1.5 s, not the shorter or longer ones)
obs=$(dirname "$(grep -l '^duration = 1.5$' "$run"/o-*/params.ini | head -n 1)")
sed -i 's/^seed = 1$/seed = 7/' "$obs/params.ini"
"$G" paper --presets presets --store runs --out edited --quiet 2> err || { cat err; fail "an edited observer params.ini was not repaired"; }
grep -q '^seed = 1$' "$obs/params.ini" || fail "the edited observer params.ini is still there"
same_csv sep edited
sed -i 's/^seed = 1$/seed = 7/' "$obs/params.ini"
sz=$(wc -c < "$obs/params.ini" | tr -d ' ')
h=$(sha256sum "$obs/params.ini" | cut -d' ' -f1)
awk -v l="params.ini $sz $h" '$1 == "params.ini" { print l; next } $1 != "end" { print }' "$obs/.done" > body
{ cat body; printf 'end %s %s\n' "$(($(wc -l < body) - 1))" "$(sha256sum < body | cut -d' ' -f1)"; } > "$obs/.done"
rc=0
"$G" paper --presets presets --store runs --out edited2 --quiet 2> err || rc=$?
[ "$rc" -ne 0 ] || fail "an observer params.ini of other keys was accepted"
grep -q "$obs/params.ini: the stored products belong to other keys (\[run\] seed = 7, the request has 1)" err ||
  { cat err; fail "observer refusal message"; }

# interrupted at a random moment, then the same command again: the same bytes
delay=$(awk 'BEGIN { srand(); printf "%.2f", 0.8 + rand() * 1.5 }')
"$G" paper --presets presets --store runs_i --out paper_i -j 2 --quiet --set run.checkpoint_interval=0.25 &
pid=$!
sleep "$delay"
kill -TERM "$pid" 2>/dev/null || true
krc=0
wait "$pid" || krc=$?
ckpt=$(ls runs_i/*/o-*/checkpoint.bin 2>/dev/null | wc -l)
"$G" paper --presets presets --store runs_i --out paper_i -j 2 --quiet --set run.checkpoint_interval=0.25
for f in fig03_t fig04_t fig05_t fig07_t; do
  "$G" batch "presets/$f.ini" --set run.checkpoint_interval=0.25 --out "sep_i/${f%_t}" --store "sep_i_runs/$f" -j 2 --quiet
done
same_csv sep_i paper_i
echo "ok (interrupted after ${delay}s with exit $krc: $ckpt observer checkpoints)"
