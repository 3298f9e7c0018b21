#!/usr/bin/env bash
# Collision rate of granseg's event loop beside the 2-D hard-disk code of EDMD (Smallenburg's
# event-driven algorithm, Cylinder2D/harddisks.c, started from a configuration that its
# Grow/mdgrow2D.c grows), on the same system, in alternating rounds on one core.
#
# usage: tests/bench/peer_edmd.sh EDMD_DIR [ROUNDS]
#   EDMD_DIR  a checkout of https://github.com/l09rin/EDMD (git clone it under /tmp; nothing of
#             it enters this repository: it is copied and built under $WORK)
#   ROUNDS    rounds per packing fraction (default 7); each round runs granseg, then EDMD
# environment (tests/bench/README.md lists every knob): GRANSEG_BENCH_WORK (default
#   /tmp/granseg-edmd), GRANSEG_BENCH_CORE (default 1, the core both run on), GRANSEG_BENCH_PHIS
#   (default "0.30 0.70"), GRANSEG_BENCH_N (default 10000), GRANSEG_BENCH_BINARY (default
#   build/bench/bench_sim); the elastic case takes the skin its system gives (`method.skin = 0`)
#
# The system: N elastic hard disks, half of diameter ratio 1.4 to the other half, equal masses,
# at packing fraction phi, no drive, no noise, no gravity, no thermostat. EDMD's box is
# periodic, granseg's has hard walls (bench_sim counts pair collisions only, so granseg's wall
# collisions cost it time without being counted). Both start from an equilibrated state: EDMD
# from its own grown configuration run for 20 time units, granseg from its initial condition
# after 20 pair collisions per disk. A round's rate is pair collisions per CPU second: granseg's
# as bench_sim measures it after its warm-up, EDMD's as its collision count over the process's
# CPU time less that of a run of length 0 (loading and list building). Each code is built the
# way its own Makefile builds it.
set -euo pipefail

edmd=${1:?usage: tests/bench/peer_edmd.sh EDMD_DIR [ROUNDS]}
rounds=${2:-7}
work=${GRANSEG_BENCH_WORK:-/tmp/granseg-edmd}
core=${GRANSEG_BENCH_CORE:-1}
phis=${GRANSEG_BENCH_PHIS:-0.30 0.70}
n=${GRANSEG_BENCH_N:-10000}
bench=$(realpath "${GRANSEG_BENCH_BINARY:-build/bench/bench_sim}")
if [ ! -f "$edmd/Cylinder2D/harddisks.c" ] || [ ! -f "$edmd/Grow/mdgrow2D.c" ]; then
    echo "peer_edmd: $edmd holds no Cylinder2D/harddisks.c and Grow/mdgrow2D.c" >&2
    exit 2
fi
[ -x "$bench" ] || { echo "peer_edmd: $bench missing (make benches-build)" >&2; exit 2; }
pin=(taskset -c "$core")
command -v taskset >/dev/null || pin=()

mkdir -p "$work"
rm -rf "$work/src" && cp -r "$edmd" "$work/src"
make -s -C "$work/src/Cylinder2D" mdhdd >/dev/null

# CPU seconds (user + system) of one command, from bash's own rusage-based timer.
cpu_of() {
    local TIMEFORMAT='%3U %3S' t
    t=$({ time "$@" >"$work/out.log" 2>&1; } 2>&1)
    awk '{ printf "%.3f", $1 + $2 }' <<<"$t"
}

median_range() { # numbers on stdin -> "median (min-max)"
    sort -g | awk '{ v[NR] = $1 } END {
        m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
        printf "%.3f (%.3f-%.3f)", m, v[1], v[NR] }'
}

for phi in $phis; do
    dir="$work/phi$phi"
    mkdir -p "$dir" && cd "$dir" && rm -f ./*.sph ./*.xyz
    # Grow's parameters are compile-time globals: N, target packing fraction, fraction of large
    # disks 0.5, small/large diameter 1/1.4, additive (nonadditivity 1), no movie.
    sed -e "s/^#define N [0-9]*/#define N $n/" \
        -e "s/^double targetpackfrac = [0-9.]*/double targetpackfrac = $phi/" \
        -e "s/^double composition = [0-9.]*/double composition = 0.5/" \
        -e "s/^double sizeratio = [0-9.]*/double sizeratio = 0.714285714285714/" \
        -e "s/^double nonadditivity = [-0-9.]*/double nonadditivity = 1.0/" \
        -e "s/^int makesnapshots = [0-9]*/int makesnapshots = 0/" \
        "$work/src/Grow/mdgrow2D.c" >"$work/src/Grow/grow_$phi.c"
    gcc -Wall -Ofast -funroll-loops -march=native -I"$work/src/Grow" \
        "$work/src/Grow/grow_$phi.c" -o grow -lm
    ./grow >grow.log
    printf 'N_particles %s\ninitial_configuration file last.sph\ntime 20\nwrite_interval 20\nsnapshots 20\nseed 1\n' \
        "$n" >eq.dat
    "$work/src/Cylinder2D/mdhdd" eq.dat >eq.log
    # the last frame of the movie and the velocities written with it, both with time 0
    awk -v n="$n" 'FNR == 1 { f = 0 } /^[0-9]+ / && NF == 2 { f++; c = 0 } { last[f, c++] = $0; k = f }
        END { print n; for (i = 1; i < c; i++) print last[k, i] }' mov.*.sph >eq.sph
    sed '2s/.*/# timestep 0/' vel.last.xyz >eq-vel.xyz
    rm -f mov.*.sph press.*.sph vel.last.xyz snapshot_end.sph
    # run lengths giving a few seconds per round on both sides (EDMD's time scaled to N)
    if awk -v p="$phi" 'BEGIN { exit !(p < 0.5) }'; then
        tmax=300 coll=4e6
    else
        tmax=40 coll=5e6
    fi
    tmax=$(awk -v t="$tmax" -v n="$n" 'BEGIN { printf "%d", t * 10000 / n }')
    for t in 0 "$tmax"; do
        printf 'N_particles %s\ninitial_configuration file eq.sph\ninitial_velocities file eq-vel.xyz\ntime %s\nwrite_interval %s\nsnapshots 1e9\nseed 1\n' \
            "$n" "$t" "${t/#0/1}" >"run$t.dat"
    done
    : >ratios
    echo "phi = $phi, N = $n, $rounds rounds (granseg $coll collisions, EDMD $tmax time units per round)"
    for r in $(seq "$rounds"); do
        g=$("${pin[@]}" "$bench" --case elastic --phi "$phi" --n "$n" --collisions "$coll" |
            sed -n 's/.*| \([0-9.]*\) M collisions\/CPU-s.*/\1/p')
        c0=$(cpu_of "${pin[@]}" "$work/src/Cylinder2D/mdhdd" run0.dat)
        c1=$(cpu_of "${pin[@]}" "$work/src/Cylinder2D/mdhdd" "run$tmax.dat")
        k=$(sed -n 's/^Simtime: [0-9.e+]*, Collisions: \([0-9]*\),.*/\1/p' "$work/out.log" | tail -1)
        rm -f mov.*.sph press.*.sph vel.last.xyz snapshot_end.sph
        e=$(awk -v k="$k" -v a="$c0" -v b="$c1" 'BEGIN { printf "%.3f", k / (b - a) / 1e6 }')
        ratio=$(awk -v g="$g" -v e="$e" 'BEGIN { printf "%.3f", g / e }')
        echo "$ratio" >>ratios
        echo "  round $r: granseg $g M/CPU-s, EDMD $e M/CPU-s ($k collisions in $c1 - $c0 CPU-s), ratio $ratio"
    done
    echo "phi = $phi: granseg / EDMD collisions per CPU second: $(median_range <ratios) over $rounds rounds"
done
