#!/bin/sh
# Cost per node from 1e4 to 2.6e6 nodes (issue 14, item 3): initial (26,0) CN200 films of
# examples/chapter4/cn200.ini (200 nm tubes, 0.1 g/cm3, 40 nm thick, 2 nm segments) with lateral sizes
# 0.25, 0.8 and 2.5 um (about 26,000, 266,000 and 2,595,000 nodes), each built once into the build tree
# (the 2.5 um film takes about 14 minutes and 0.5 GB), then 100 steps at 10,000 K between pistons (the
# self-assembly workload) at 1 and 2 threads: node-steps/s, the time split and peak memory.
# Usage: bench_scale.sh TUBENET [SIZES]     (SIZES default "0.25um 0.8um 2.5um")
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
SIZES="${2:-0.25um 0.8um 2.5um}"
DIR="$(cd "$(dirname "$TN")" && pwd)/bench-scale"
mkdir -p "$DIR"
"$TN" tpm-table --chirality 26,0 > /dev/null # the tables into the cache before timing
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$2"; }
printf "%-7s %9s %3s %12s %8s  %s\n" size nodes thr node-steps/s "MiB" "time split: vdW, bonded, neighbour, integrator [s]"
for size in $SIZES; do
    sample="$DIR/film_$size.sample"
    if [ ! -f "$sample" ]; then
        echo "building the $size film (once)..."
        "$TN" build film --chirality 26,0 --box "$size,$size,40nm" --density 0.1g/cm3 --length 200nm \
            --segment-length 2nm --seed 200 --out "$sample" --json > "$DIR/build_$size.json"
    fi
    for t in 1 2; do
        OMP_NUM_THREADS=$t /usr/bin/time -v "$TN" md "$sample" --init-temp 10000K --temp 10000K --tau 0.1ps \
            --pistons 0,40nm --run 100 --quiet --json > "$DIR/md.json" 2> "$DIR/time.log"
        j="$DIR/md.json"
        rss=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$DIR/time.log")
        awk -v s="$size" -v n="$(get nodes "$j")" -v t="$t" -v r="$(get node_steps_per_s "$j")" -v m="$rss" \
            -v v="$(get seconds_vdw "$j")" -v st="$(get seconds_stretch "$j")" -v b="$(get seconds_bend "$j")" \
            -v nb="$(get seconds_neighbour "$j")" -v ig="$(get seconds_integrator "$j")" 'BEGIN {
            printf "%-7s %9d %3d %12.4g %8.0f  %.1f, %.1f, %.1f, %.1f\n", s, n, t, r, m / 1024, v, st + b, nb, ig }'
    done
done
