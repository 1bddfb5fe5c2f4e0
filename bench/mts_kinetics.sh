#!/bin/sh
# Self-assembly kinetics with multiple time stepping (issue 14): a dispersed (26,0) film (200 nm x 200 nm x
# 12 nm, 0.1 g/cm3, 60 nm tubes, the bench film of bench/film_26_0.ini at four times its area) annealed at
# 10,000 K between pistons for 30 ps (CHUNKS=N in the environment: N x 2.5 ps), with the tubular term every step (k = 1) and every 2 and 3 steps
# (md --vdw-every), from SEEDS velocity draws each. Every 2.5 ps the structure analysis gives <N_B>; the
# script prints <N_B>(t) per k as the mean over the seeds with its standard error, and the largest
# difference of the k > 1 means from the k = 1 mean in units of their combined standard error, and the
# largest difference of one seed's k > 1 run from its k = 1 run (the same initial velocities).
# Writes DIR/kinetics.csv (k, seed, time_ps, mean_bundle_size, wall_s of the chunk).
# Usage: mts_kinetics.sh TUBENET [SEEDS] [DIR]       (SEEDS default 3; about 10 min on 2 cores)
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
SEEDS="${2:-3}"
DIR="${3:-$(dirname "$TN")/bench-mts}"
mkdir -p "$DIR"
cd "$DIR"
"$TN" tpm-table --chirality 26,0 > /dev/null
[ -f film.sample ] || "$TN" build film --chirality 26,0 --box 200nm,200nm,12nm --density 0.1g/cm3 --length 60nm \
    --seed 7 --out film.sample > /dev/null
CHUNK=500 CHUNKS=${CHUNKS:-12}   # 2.5 ps of 5 fs steps; 12 chunks: 30 ps
one() { # K SEED: the anneal in chunks, <N_B> after each
    k=$1 seed=$2 out="k${1}_s${2}"
    : > "$out.csv"
    cp film.sample "$out.sample"
    init="--init-temp 10000K --seed $seed"
    c=1
    while [ $c -le $CHUNKS ]; do
        OMP_NUM_THREADS=1 "$TN" md "$out.sample" --run $CHUNK --dt 5fs --temp 10000K --tau 0.1ps $init --pistons 0,12nm \
            --vdw-every "$k" --thermo-every 60 --out "$out.next" --quiet --json > "$out.md.json"
        mv "$out.next" "$out.sample"
        init=""
        nb=$("$TN" analyze "$out.sample" --json | sed -n 's/.*"mean_bundle_size": \([-0-9.eE+]*\).*/\1/p')
        wall=$(sed -n 's/.*"wall_s": \([-0-9.eE+]*\).*/\1/p' "$out.md.json")
        echo "$k,$seed,$(awk -v c=$c 'BEGIN { print c * 2.5 }'),$nb,$wall" >> "$out.csv"
        c=$((c + 1))
    done
}
for k in 1 2 3; do
    s=1
    while [ $s -le "$SEEDS" ]; do
        one $k $s &
        [ $((s % 2)) -eq 0 ] && wait
        s=$((s + 1))
    done
    wait
done
echo "k,seed,time_ps,mean_bundle_size,wall_s" > kinetics.csv
cat k*_s*.csv >> kinetics.csv
awk -F, 'NR > 1 { n[$1, $3]++; s[$1, $3] += $4; ss[$1, $3] += $4 * $4; w[$1] += $5; t[$3] = 1; last = $3; nb[$1, $2, $3] = $4; seeds[$2] = 1 }
END {
    printf "%8s", "t [ps]"
    for (k = 1; k <= 3; k++) printf "   <N_B> k=%d (+- s.e.)", k
    printf "\n"
    worst = 0
    paired = 0
    for (time = 2.5; time <= last + 0.01; time += 2.5) {
        key = sprintf("%g", time)
        printf "%8s", key
        for (k = 1; k <= 3; k++) {
            m = s[k, key] / n[k, key]; v = (ss[k, key] / n[k, key] - m * m) * n[k, key] / (n[k, key] - 1)
            if (v < 0) v = 0
            mean[k] = m; se[k] = sqrt(v / n[k, key])
            printf "   %8.4f (+- %.4f)     ", m, se[k]
        }
        for (k = 2; k <= 3; k++) {
            d = mean[k] - mean[1]; e = sqrt(se[k] ^ 2 + se[1] ^ 2)
            z = e > 0 ? (d < 0 ? -d : d) / e : 0
            if (z > worst) worst = z
            for (sd in seeds) {
                p = nb[k, sd, key] - nb[1, sd, key]
                if (p < 0) p = -p
                if (p > paired) paired = p
            }
        }
        printf "\n"
    }
    printf "largest |<N_B>(k) - <N_B>(1)| over the times: %.2f combined standard errors\n", worst
    printf "largest |<N_B>| difference of one seed at k > 1 from the same seed at k = 1: %.4f\n", paired
    runs = n[1, last]
    printf "wall time of the anneal per run: k=1 %.1f s, k=2 %.1f s, k=3 %.1f s\n", w[1] / runs, w[2] / runs, w[3] / runs
}' kinetics.csv
