#!/bin/sh
# The bundle model of Section 2.2: Table 2.1 with the Table 2.2 presets, the Figure 2.10 density series,
# the fits of Table 2.2 from the Table 2.1 targets, and the a-sweep of Figure 2.8.
# Usage: examples/bundle/run.sh [OUTDIR] [quick|all]   (default results/bundle, all: about 10 min on 2 cores)
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
TN=${TUBENET:-$ROOT/build/tubenet}
OUT=${1:-results/bundle}
MODE=${2:-all}
mkdir -p "$OUT"
[ -x "$TN" ] || { echo "build first: make" >&2; exit 1; }
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p"; }

echo "== Table 2.1 (atomistic: low density 7.19 GPa, 2.98 GPa, 0.92 A; high density 11 GPa, 6.4 GPa, 3.45 A)"
for c in PL_1:0.12:0.55 PL_2:0.12:0.55 PH_1:0.49:0.8 PH_2:0.49:0.8; do
    p=${c%%:*}; r=${c#*:}; n0=${r%%:*}; n1=${r#*:}
    j=$("$TN" bundle-pullout --preset "$p" --n0 "$n0/A" --n1 "$n1/A" --csv "$OUT/table2_1_$p.csv" --json)
    printf "%s  n0 %s n1 %s: E_p %s GPa (slope at 0 %s), S_p,max %s GPa, dz_max %s A\n" "$p" "$n0" "$n1" \
        "$(echo "$j" | get E_p_GPa)" "$(echo "$j" | get E_p_at_zero_GPa)" "$(echo "$j" | get S_p_max_GPa)" "$(echo "$j" | get dz_max_A)"
done

echo "== Figure 2.10: PH_2 at n0 = 0.29, 0.49, 0.62, 0.84 /A (n1 = 0.8 /A assumed: the caption gives n0 only)"
for n0 in 0.29 0.49 0.62 0.84; do
    j=$("$TN" bundle-pullout --preset PH_2 --n0 "$n0/A" --n1 0.8/A --csv "$OUT/fig2_10_n0_$n0.csv" --no-plot --json)
    printf "n0 %s: S_p,max %s GPa at dz_max %s A, E_p %s GPa\n" "$n0" "$(echo "$j" | get S_p_max_GPa)" \
        "$(echo "$j" | get dz_max_A)" "$(echo "$j" | get E_p_GPa)"
done
if command -v gnuplot > /dev/null; then
    gnuplot <<GP
set terminal pngcairo size 900,600 font ",11"
set output "$OUT/fig2_10.png"
set datafile separator ","
set xlabel "pullout displacement dz (A)"; set ylabel "S_p (GPa)"; set grid
set title "Bundle model, PH_2, (26,0), L_T = 59.6 A (Figure 2.10)"
plot for [n in "0.29 0.49 0.62 0.84"] "$OUT/fig2_10_n0_".n.".csv" using 1:2 every ::1 with lines lw 2 title "n0 = ".n."/A"
GP
fi
[ "$MODE" = quick ] && exit 0

echo "== Table 2.2 from the Table 2.1 targets (start r0 2 A, eps0 10 eV, gamma 2)"
"$TN" fit-cl --E-p 11GPa --S-p-max 6.4GPa --dz-max 3.45A --gbm ss --a 1.3/A --n0 0.49/A --n1 0.8/A --r0 2A --eps0 10eV --gamma 2
"$TN" fit-cl --E-p 11GPa --S-p-max 6.4GPa --dz-max 3.45A --gbm cc --a 1.3/A --n0 0.49/A --n1 0.8/A --r0 2A --eps0 10eV --gamma 2
"$TN" fit-cl --E-p 7.19GPa --S-p-max 2.98GPa --dz-max 0.92A --gbm ss --a 5/A --n0 0.12/A --n1 0.55/A --r0 2A --eps0 10eV --gamma 2
"$TN" fit-cl --E-p 7.19GPa --S-p-max 2.98GPa --dz-max 0.92A --gbm cc --a 5/A --n0 0.12/A --n1 0.55/A --r0 2A --eps0 10eV --gamma 2

echo "== Figure 2.8: best-fit S-S parameters vs a, high density"
"$TN" fit-cl --E-p 11GPa --S-p-max 6.4GPa --dz-max 3.45A --gbm ss --n0 0.49/A --n1 0.8/A --sweep-a 1.0:2.0:6 \
    --csv "$OUT/fig2_8_ss_high.csv"
