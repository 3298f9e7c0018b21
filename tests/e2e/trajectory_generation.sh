#!/bin/sh
# The core's trajectory generation (GS_SIM_TRAJECTORY_GENERATION, include/granseg/sim.h):
# within one generation a definition and seed give the same trajectory on every build, so a
# reference run's trajectory has the digest recorded for the generation `granseg info` names;
# and the run store names a run by its definition with the generation from the second on
# (`[core] trajectory_generation = N` in its params.ini), so that it never serves a run that
# another core made.
#
# When this fails after a change to src/sim/: the change moves particles differently. Start
# the next generation (the define), record its digest in the list below, and say so in
# src/sim/README.md; the runs of every store are then run again, not served.
. tests/support/e2e_setup.sh
digest_of() { # the reference digest of generation $1
  case $1 in
    1) echo 9b61f4f83789238bdd1d9a6516cc60c974c3a20a0757ea0adcf1b7c0a8ea9ce3 ;;
    2) echo 7615a9a68caa6dbdb0114635eb696f5298fa09d24460dfbbfd305cbd53aacecc ;;
    *) echo none ;;
  esac
}
generation=$("$G" info tests/data/small.ini | sed -n 's/^trajectory_generation = \([0-9]*\) .*/\1/p')
[ -n "$generation" ] || fail "granseg info names no trajectory generation"
"$G" run tests/data/small.ini --set output.products=trajectory --set run.duration=0.4 \
  --out "$tmp/ref" --quiet || fail "the reference run exits $?"
got=$(sha256sum < "$tmp/ref/traj.xyz" | cut -d' ' -f1)
want=$(digest_of "$generation")
[ "$got" = "$want" ] ||
  fail "the reference trajectory of generation $generation has digest $got, the list records $want: the core's trajectories changed within a generation (see this script's header)"

# The store's name of a run carries the generation from the second on.
cd "$tmp"
tiny_tray_preset "$root/presets/standard.ini" 300 > s.ini
printf '[run]\nduration = 0.1\n[output]\nproducts = series\n[sweep]\nsystem.n_p = 300\naggregate = none\n' >> s.ini
"$G" batch s.ini --store runs --out b --quiet || fail "batch exits $?"
params=$(ls runs/*/params.ini)
if [ "$generation" -gt 1 ]; then
  grep -qx "trajectory_generation = $generation" "$params" || fail "$params does not name generation $generation"
else
  grep -q '^\[core\]' "$params" && fail "$params names a generation, which the first one's runs do not"
fi
echo "trajectory_generation: ok (generation $generation, digest $got)"
