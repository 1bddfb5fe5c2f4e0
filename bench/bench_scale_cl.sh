#!/bin/sh
# The CN200 film at full size with its CLs (issue 14, item 3): a self-assembled half-size CN200 film
# (SAMPLE: e.g. the 0.5 um film of examples/chapter3/film_cn200_half.ini after part of its anneal, 103,828
# nodes) tiled 1 x 1, 2 x 2 and 5 x 5 (2.5 um x 2.5 um x 40 nm, 2,595,700 nodes: cn200.ini's size) by
# `convert --replicate`, PL_2 CLs inserted at 2.5 /nm (6.4 million in the largest), then the first 100
# steps of their bonding stage (2 fs, Berendsen at 300 K with tau 0.01 ps as examples/recipes/
# dispersed_network.ini: CLs inserted at the vdW gap release ~4.5 eV each) between pistons, at 1 and 2
# threads and at 2 threads with --vdw-every 2: insertion time, node-steps/s, the time split, peak memory.
# Usage: bench_scale_cl.sh TUBENET SAMPLE [TILES] [RUNS]  (TILES default "1 2 5"; RUNS default "1,1 2,1 2,2":
# threads,K; the 5 x 5 film needs ~1.3 GB and ~25 min for the three runs on 2 cores)
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
SAMPLE="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"
TILES="${3:-1 2 5}"
RUNS="${4:-1,1 2,1 2,2}"
DIR="$(cd "$(dirname "$TN")" && pwd)/bench-scale-cl"
mkdir -p "$DIR"
"$TN" tpm-table --chirality 26,0 > /dev/null
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$2"; }
rss() { sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$1"; }
wall() { sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): \(.*\)/\1/p' "$1"; }
printf "%-5s %9s %9s %-13s %3s %3s %12s %8s  %s\n" tiles nodes CLs "insert (MiB)" thr K node-steps/s "MiB" \
    "time split: vdW, CLs, bonded, neighbour, integrator [s]"
for n in $TILES; do
    big="$DIR/film_${n}x$n.sample"
    /usr/bin/time -v "$TN" convert "$SAMPLE" "$DIR/tiled.sample" --replicate "$n,$n,1" > /dev/null 2> "$DIR/rep.log"
    /usr/bin/time -v "$TN" crosslink "$DIR/tiled.sample" --preset PL_2 --density 2.5/nm --tolerance 1A --out "$big" \
        --json > "$DIR/cl.json" 2> "$DIR/cl.log"
    rm -f "$DIR/tiled.sample"
    ins="$(wall "$DIR/cl.log") ($(( $(rss "$DIR/cl.log") / 1024 )))"
    for run in $RUNS; do
        set -- $(echo "$run" | tr , ' ')
        OMP_NUM_THREADS=$1 /usr/bin/time -v "$TN" md "$big" --init-temp 300K --temp 300K --tau 0.01ps --dt 2fs \
            --pistons 0,40nm --run 100 --vdw-every "$2" --quiet --json > "$DIR/md.json" 2> "$DIR/time.log" ||
            { echo "bench_scale_cl: md failed on the ${n}x$n film: $(head -1 "$DIR/time.log")" >&2; exit 1; }
        j="$DIR/md.json"
        awk -v s="${n}x$n" -v nodes="$(get nodes "$j")" -v cls="$(get crosslinks "$j")" -v ins="$ins" -v t="$1" -v k="$2" \
            -v r="$(get node_steps_per_s "$j")" -v m="$(rss "$DIR/time.log")" -v v="$(get seconds_vdw "$j")" \
            -v c="$(get seconds_crosslink "$j")" -v st="$(get seconds_stretch "$j")" -v b="$(get seconds_bend "$j")" \
            -v nb="$(get seconds_neighbour "$j")" -v ig="$(get seconds_integrator "$j")" 'BEGIN {
            printf "%-5s %9d %9d %-13s %3d %3d %12.4g %8.0f  %.1f, %.1f, %.1f, %.1f, %.1f\n", s, nodes, cls, ins, t, k, r, m / 1024,
                   v, c, st + b, nb, ig }'
    done
    rm -f "$big"
done
