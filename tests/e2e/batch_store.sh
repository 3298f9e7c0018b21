#!/bin/sh
# granseg batch on the run store (a temporary one, --store): a sweep that crosses N_p with the
# MSW interval (a key outside the simulation's definition) has 8 members in 4 distinct
# simulations, each run once with its two observers and its params.ini in STORE/<key>/; a
# member drawn from the store is the bytes of the member run alone (granseg run); a second
# batch of the preset writes nothing into the store and draws the same bytes; `granseg paper`
# over the preset as a figure reuses the batch's runs, simulating nothing; --collect draws
# from the store and keeps a member linked from another batch; method.threads = 0 with the
# workers' share of --cores keeps the store's keys and every byte but params.ini's threads line;
# --slurm writes one array task per distinct simulation; --sim names its range; a sweep that
# adds to stored runs counts them as done from its first progress line.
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
sample.msw_interval = 0.05, 0.1
INI
} > "$tmp/presets/fig05_t.ini"
cd "$tmp"
P=presets/fig05_t.ini
# the files of two directories, byte for byte, but the PDFs (their creation date), the
# provenance and the pages that show it (each command's own date, command line and CPU time)
# and, where the directories' names differ, the PNGs (the figure's title is the name)
same() { # a b [png]
  (cd "$1" && find . -type f ! -name '*.pdf' ! -name provenance.ini ! -name index.html \
    ${3:+! -name '*.png'} | sort) > list.a
  (cd "$2" && find . -type f ! -name '*.pdf' ! -name provenance.ini ! -name index.html \
    ${3:+! -name '*.png'} | sort) > list.b
  cmp -s list.a list.b || { diff list.a list.b; fail "$2: other files than $1"; }
  [ "$(wc -l < list.a)" -ge 20 ] || fail "$1: only $(wc -l < list.a) files"
  while read -r f; do cmp "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"; done < list.a
}

"$G" batch $P --list > list
[ "$(wc -l < list)" -eq 8 ] || { cat list; fail "not 8 members"; }
"$G" batch $P --store runs --out b -j 2 --quiet
[ "$(ls runs/*/params.ini | wc -l)" -eq 4 ] || fail "store: not 4 simulations"
[ "$(ls -d runs/*/o-* | wc -l)" -eq 8 ] || fail "store: not 8 observers"
[ "$(ls runs/*/o-*/.done | wc -l)" -eq 8 ] || fail "store: not 8 observers done"
for p in runs/*/params.ini; do
  echo "$(grep '^n_p = ' "$p") $(grep '^seed = ' "$p")"
done | sort -u > defs
[ "$(wc -l < defs)" -eq 4 ] || { cat defs; fail "store: the definitions are not the 4 (n_p, seed)"; }
for m in m000 m001 m002 m003 m004 m005 m006 m007; do
  [ -f "b/$m/.done" ] && [ -f "b/$m/series.csv" ] || fail "b/$m not drawn"
done
[ ! -e b/m000/checkpoint.bin ] && [ ! -e b/m000/final.bin ] || fail "the store's state was drawn"
[ "$(($(wc -l < b/members.csv) - 1))" -eq 8 ] || fail "members.csv"
# m006 (N_p = 400, the MSW every 0.1 s, seed 1) shared its run with m004: the bytes alone
"$G" run $P --set system.n_p=400 --set sample.msw_interval=0.1 --set run.seed=1 --out alone --quiet
cmp alone/series.csv b/m006/series.csv || fail "m006 differs from its run alone"
cmp alone/params.ini b/m006/params.ini || fail "m006's params.ini differs from its run alone"

# a second batch of the preset: nothing in the store is written, the same bytes drawn
touch stamp
mkdir again
(cd again && "$G" batch "../$P" --store ../runs --out b -j 2 --quiet)
[ -z "$(find runs -newer stamp)" ] || { find runs -newer stamp; fail "the second batch ran"; }
same b again/b
# the same command again on a finished batch directory: nothing runs, no member is redrawn
"$G" batch $P --store runs --out b -j 2 --quiet
[ -z "$(find runs b/m0* -newer stamp)" ] || { find runs b/m0* -newer stamp; fail "the finished batch ran again"; }

# granseg paper over the same preset as figure 5: the batch's runs, nothing simulated
"$G" paper --presets presets --store runs --out paper --figures 5 -j 2 --quiet
[ -z "$(find runs -newer stamp)" ] || { find runs -newer stamp; fail "paper simulated again"; }
same b paper/fig05 png

# --collect: what the store has finished, drawn; a member linked from another batch kept
"$G" batch $P --store runs --out c --collect --quiet
same b c png
mkdir l
ln -s "$tmp/b/m000" l/m000
cp b/m000/params.ini saved.ini
"$G" batch $P --store empty --out l --collect --quiet
[ -L l/m000 ] && cmp saved.ini b/m000/params.ini || fail "--collect replaced the linked member"
[ "$(($(wc -l < l/members.csv) - 1))" -eq 1 ] || fail "--collect of one finished member"
[ ! -e l/m001 ] || fail "--collect drew a member the store does not have"

# method.threads = 0, each worker given its share of --cores: the same store keys, and the same
# bytes but the threads line of the members' params.ini (results do not depend on the count)
"$G" batch $P --set method.threads=0 --store runs0 --out t0 -j 1 --cores 2 --quiet
(cd runs && ls -d ./*/o-* | sort) > keys.a
(cd runs0 && ls -d ./*/o-* | sort) > keys.b
cmp -s keys.a keys.b || { diff keys.a keys.b; fail "method.threads = 0 changed the store's keys"; }
for p in t0/m0*/params.ini; do
  grep -q '^threads = 0$' "$p" || fail "$p does not record threads = 0"
  sed 's/^threads = 0$/threads = 1/' "$p" > p.tmp && mv p.tmp "$p"
done
same b t0 png

# Slurm: one array task per distinct simulation, the store in the scripts
"$G" batch $P --store runs --out s --slurm --quiet
grep -q -- '--array=0-3$' s/batch.sbatch || fail "batch.sbatch: not 4 tasks"
grep -q -- "--store '[^']*/runs' .*--sim \"\$SLURM_ARRAY_TASK_ID\"" s/batch.sbatch ||
  { cat s/batch.sbatch; fail "batch.sbatch runs no --sim in the store"; }
grep -q -- "--store '[^']*/runs' .*--collect" s/aggregate.sbatch || fail "aggregate.sbatch"
rc=0
"$G" batch $P --store runs --out b --sim 4 2> err || rc=$?
[ "$rc" -eq 2 ] && grep -q -- "--sim 4: the sweep has 4 distinct simulations" err ||
  { cat err; fail "--sim 4: exit $rc"; }

# a sweep that adds N_p = 500 to the stored four: its first progress line counts the four as
# done (the ETA is the two new ones'), and only the two new simulations run
sed 's/^system.n_p = 300, 400$/system.n_p = 300, 400, 500/' $P > presets/fig05_more.ini
"$G" batch presets/fig05_more.ini --store runs --out more -j 2 2> err
first=$(tr '\r' '\n' < err | grep -m 1 'simulations done')
echo "$first" | grep -q '^granseg batch: 4/6 simulations done, 2 running, 0 failed' ||
  { cat err; fail "the first progress line: $first"; }
[ "$(ls runs/*/params.ini | wc -l)" -eq 6 ] || fail "store: not 6 simulations after N_p = 500"
echo "ok: 8 members in 4 simulations; a second batch and a paper ran nothing; stored runs count as done"
