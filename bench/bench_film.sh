#!/bin/sh
# The benchmark films (issues 3, 14) at 1 and 2 threads: node-steps/s, ns/day, peak memory, the time split
# by term (md --json seconds_*) and the share of vdW chain visits that fall back to the pairwise form,
# with the ratio to LAMMPS mesocnt (chain mode) where ../shared/bench/README.md has its figures:
#   reference  79,596-node (10,10) film of ../shared/bench/gen_film.py, NVT 300 K, dt 10 fs
#   bundled    ../shared/bench/bundled_film.data (41,157 nodes, self-assembled at 5,000 K), NVT 300 K, 5 fs
#   26,0 300K  the self-assembled (26,0) film with CLs of bench/film_26_0.ini (built once), 300 K, pistons
#   26,0 10kK  the same at 10,000 K between pistons (the self-assembly workload)
# and the last three again with multiple time stepping (md --vdw-every 2: the tubular term every second
# step with twice its impulse; rows marked "k2"; NVE and kinetics in docs/model.md). LAMMPS's figures are
# for the tubular term every step: a k2 row's ratio compares different integrators.
# Usage: bench_film.sh TUBENET [STEPS]     (STEPS per run, default 200)
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
STEPS="${2:-200}"
DIR="$(cd "$(dirname "$TN")" && pwd)/bench-film"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SHARED="$ROOT/../shared/bench"
mkdir -p "$DIR"
if [ ! -f "$DIR/film.data" ]; then
    if ! command -v python3 > /dev/null || [ ! -f "$SHARED/gen_film.py" ]; then
        echo "bench_film: needs python3 and $SHARED/gen_film.py" >&2
        exit 1
    fi
    python3 "$SHARED/gen_film.py" "$DIR/film.data" > /dev/null
fi
"$TN" tpm-table --chirality 10,10 > /dev/null   # tables into the cache before timing
"$TN" tpm-table --chirality 26,0 > /dev/null
if [ ! -f "$DIR/film_26_0.sample" ]; then
    echo "building the (26,0) film (bench/film_26_0.ini, once)..."
    cp "$ROOT/bench/film_26_0.ini" "$DIR/film_26_0.ini"
    (cd "$DIR" && "$TN" run film_26_0.ini --force > film_26_0.log 2>&1) || { echo "bench_film: the recipe failed, see $DIR/film_26_0.log" >&2; exit 1; }
fi
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$2"; }
printf "%-13s %3s %12s %9s %8s %8s  %s\n" film thr node-steps/s ns/day "MiB" "LAMMPS" "time split (vdW, bonded, CLs, walls, neighbour, integrator) and chain fallback"
run() { # NAME THREADS LAMMPS_FIGURE ARGS...
    name=$1 t=$2 ref=$3
    shift 3
    OMP_NUM_THREADS=$t /usr/bin/time -v "$TN" md "$@" --run "$STEPS" --quiet --json > "$DIR/md.json" 2> "$DIR/time.log"
    j="$DIR/md.json"
    rate=$(get node_steps_per_s "$j") nsd=$(get ns_per_day "$j")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$DIR/time.log")
    awk -v n="$name" -v t="$t" -v r="$rate" -v d="$nsd" -v m="$rss" -v ref="$ref" -v w="$(get wall_s "$j")" \
        -v v="$(get seconds_vdw "$j")" -v s="$(get seconds_stretch "$j")" -v b="$(get seconds_bend "$j")" \
        -v c="$(get seconds_crosslink "$j")" -v p="$(get seconds_wall "$j")" -v nb="$(get seconds_neighbour "$j")" \
        -v ig="$(get seconds_integrator "$j")" -v fb="$(get vdw_chain_pairwise_fraction "$j")" 'BEGIN {
        tot = v + s + b + c + p + nb + ig; if (tot <= 0) tot = 1
        ratio = ref > 0 ? sprintf("x%.2f", r / ref) : "-"
        printf "%-13s %3d %12.4g %9.4g %8.0f %8s  vdW %.0f %%, bonded %.0f %%, CLs %.0f %%, walls %.0f %%, neighbour %.1f %%, integrator %.1f %%; fallback %.2f %%\n",
               n, t, r, d, m / 1024, ratio, 100 * v / tot, 100 * (s + b) / tot, 100 * c / tot, 100 * p / tot, 100 * nb / tot,
               100 * ig / tot, 100 * fb }'
}
for t in 1 2; do
    ref=$([ $t = 1 ] && echo 1.24e6 || echo 2.37e6)     # ../shared/bench/README.md
    run reference $t $ref "$DIR/film.data" --chirality 10,10 --periodic xy --dt 10fs --temp 300K --tau 0.1ps --init-temp 300K
done
for t in 1 2; do
    ref=$([ $t = 1 ] && echo 5.46e5 || echo 9.79e5)
    run bundled $t $ref "$SHARED/bundled_film.data" --chirality 10,10 --periodic xy --segment-length 2nm --dt 5fs \
        --temp 300K --tau 0.1ps --init-temp 300K
done
for t in 1 2; do
    run "26,0 300K" $t 0 "$DIR/film_26_0.sample" --temp 300K --tau 0.1ps --pistons 0,12nm
done
for t in 1 2; do
    run "26,0 10kK" $t 0 "$DIR/film_26_0.sample" --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,12nm
done
for t in 1 2; do
    ref=$([ $t = 1 ] && echo 5.46e5 || echo 9.79e5)
    run "bundled k2" $t $ref "$SHARED/bundled_film.data" --chirality 10,10 --periodic xy --segment-length 2nm --dt 5fs \
        --temp 300K --tau 0.1ps --init-temp 300K --vdw-every 2 --thermo-every 100
done
for t in 1 2; do
    run "26,0 300K k2" $t 0 "$DIR/film_26_0.sample" --temp 300K --tau 0.1ps --pistons 0,12nm --vdw-every 2
done
for t in 1 2; do
    run "26,0 10kK k2" $t 0 "$DIR/film_26_0.sample" --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,12nm \
        --vdw-every 2
done
