#!/bin/sh
# Reference-film benchmark (issue 3): the 79,596-node (10,10) film of ../shared/bench/gen_film.py
# (396 straight tubes x 201 nodes, 10 A segments, x-y periodic), NVT 300 K, dt = 10 fs, stretch +
# bend/buckle + segment-chain tubular potential + neighbour maintenance, at 1 and 2 threads.
# Usage: bench_film.sh TUBENET [STEPS]
set -e
TN="$1"
STEPS="${2:-200}"
DIR="$(dirname "$TN")/bench-film"
GEN="$(cd "$(dirname "$0")/.." && pwd)/../shared/bench/gen_film.py"
mkdir -p "$DIR"
if [ ! -f "$DIR/film.data" ]; then
    if ! command -v python3 > /dev/null || [ ! -f "$GEN" ]; then
        echo "bench_film: needs python3 and $GEN" >&2
        exit 1
    fi
    python3 "$GEN" "$DIR/film.data" > /dev/null
fi
"$TN" tpm-table --chirality 10,10 > /dev/null   # tables into the cache before timing
echo "reference film: $(grep -m1 atoms "$DIR/film.data" | cut -d' ' -f1) nodes, NVT 300 K, dt 10 fs, $STEPS steps"
for t in 1 2; do
    OMP_NUM_THREADS=$t /usr/bin/time -v "$TN" md "$DIR/film.data" --chirality 10,10 --periodic xy --steps "$STEPS" \
        --dt 10fs --temp 300K --tau 0.1ps --init-temp 300K --quiet --json > "$DIR/md_$t.json" 2> "$DIR/time_$t.log"
    rate=$(sed -n 's/.*"node_steps_per_s": \([0-9.eE+-]*\).*/\1/p' "$DIR/md_$t.json")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$DIR/time_$t.log")
    ref=$([ $t = 1 ] && echo 1.24e6 || echo 2.37e6)  # ../shared/bench/README.md
    awk -v t=$t -v r="$rate" -v m="$rss" -v ref="$ref" 'BEGIN {
        printf "threads %d: %.3g node-steps/s, peak memory %.0f MiB; LAMMPS mesocnt (chain mode) %s on %d core(s): ratio %.2f\n",
               t, r, m / 1024, ref, t, r / ref }'
done
