#!/bin/sh
# The mesoscopic pullout tests of Figures 2.12 and 2.13 (Section 2.2.5): seven-tube (26,0) bundles of
# L_T = 12 nm and 60 nm, n0 = n1 = 0.3 /A, S-S GBM with PH_2, Berendsen 1 K, V_p = 1 m/s, regular and
# random CL distributions at Delta l_S = 2, 1 and 0.5 nm (and 300 K for one 12 nm case).
# Usage: examples/pullout/run.sh [OUTDIR] [fig2.12|fig2.13|all]   (default results/pullout, all)
# Writes per case CASE.csv, CASE.png, CASE.json; summary.csv; fig2_12.png, fig2_13.png overlays.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
TN=${TUBENET:-$ROOT/build/tubenet}
OUT=${1:-results/pullout}
WHICH=${2:-all}
mkdir -p "$OUT"
[ -x "$TN" ] || { echo "build first: make" >&2; exit 1; }
COMMON="--preset PH_2 --n0 0.3/A --n1 0.3/A --velocity 1m/s --quiet --json"

run() { # NAME LENGTH SEGMENT DISTRIBUTION SEED TEMPERATURE DISTANCE
    echo "== $1: L_T $2, segments $3, $4 (seed $5), $6, to $7" >&2
    "$TN" pullout $COMMON --length "$2" --segment-length "$3" --distribution "$4" --seed "$5" \
        --temperature "$6" --distance "$7" --csv "$OUT/$1.csv" > "$OUT/$1.json"
    cat "$OUT/$1.json" >&2
}

if [ "$WHICH" = all ] || [ "$WHICH" = fig2.12 ]; then
    run f212_reg_2nm 12nm 2nm regular 1 1K 6A
    run f212_reg_0.5nm 12nm 0.5nm regular 1 1K 6A
    run f212_reg_0.5nm_300K 12nm 0.5nm regular 1 300K 6A
    for s in 1 2 3; do run f212_rnd_2nm_s$s 12nm 2nm random $s 1K 6A; done
    run f212_rnd_0.5nm 12nm 0.5nm random 1 1K 6A
fi
if [ "$WHICH" = all ] || [ "$WHICH" = fig2.13 ]; then
    for d in 2 1 0.5; do run f213_reg_${d}nm 60nm ${d}nm regular 1 1K 10A; done
    for d in 2 1 0.5; do run f213_rnd_${d}nm 60nm ${d}nm random 1 1K 10A; done
fi

# summary.csv: case, E_p, E_p secant, S_p,max, dz_max, relaxed gap, wall time
{
    echo "case,E_p_GPa,E_p_at_zero_GPa,S_p_max_GPa,dz_max_A,relaxed_gap_A,wall_s"
    for j in "$OUT"/*.json; do
        c=$(basename "$j" .json)
        get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$j"; }
        echo "$c,$(get E_p_GPa),$(get E_p_at_zero_GPa),$(get S_p_max_GPa),$(get dz_max_A),$(get relaxed_gap_A),$(get wall_s)"
    done
} > "$OUT/summary.csv"
column -s, -t < "$OUT/summary.csv" >&2 || cat "$OUT/summary.csv" >&2

if command -v gnuplot > /dev/null; then
    for fig in 212 213; do
        ls "$OUT"/f${fig}_*.csv > /dev/null 2>&1 || continue
        plot=""
        for f in "$OUT"/f${fig}_*.csv; do
            t=$(basename "$f" .csv | sed 's/^f[0-9]*_//; s/_/ /g')
            plot="$plot${plot:+, }\"$f\" using 1:2 every ::1 with lines lw 2 title \"$t\""
        done
        gnuplot <<GP
set terminal pngcairo size 1000,650 font ",11"
set output "$OUT/fig2_${fig#2}.png"
set datafile separator ","
set xlabel "pullout displacement dz (A)"
set ylabel "pullout stress S_p (GPa)"
set title "Mesoscopic pullout, (26,0) 7-tube bundle, PH_2, n0 = n1 = 0.3/A (Figure 2.${fig#2})"
set grid
set key top right
plot $plot
GP
    done
fi
