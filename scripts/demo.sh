#!/bin/sh
# make demo: the whole pipeline on a small (26,0) film (examples/recipes/demo.ini): build, self-assembly,
# cross-links, relaxation, tension; prints E, S_max, eps_max, f_b and writes results/demo/.
set -e
TN="${1:-build/tubenet}"
OUT="${2:-results/demo}"
[ "$OUT" = results/demo ] || { echo "demo.sh: the recipe writes into results/demo" >&2; exit 2; }
mkdir -p "$OUT"
rm -f examples/recipes/demo.ini.stage*.done
echo "== tubenet demo: a cross-linked (26,0) CNT film from scratch, stretched to 5 % =="
echo "   (recipe examples/recipes/demo.ini; stages are listed as they run)"
"$TN" run examples/recipes/demo.ini > "$OUT/run.log"
rm -f examples/recipes/demo.ini.stage*.done
deform=$(grep '"modulus_GPa"' "$OUT/run.log")
structure=$(grep '"mean_bundle_size"' "$OUT/run.log")
printf '{"tension": %s, "structure": %s}\n' "$deform" "$structure" > "$OUT/summary.json"
get() { echo "$1" | sed -n "s/.*\"$2\": \([-0-9.eE+]*\).*/\1/p" | awk '{ printf "%.4g", $1 }'; }
echo
echo "results (toy size; see docs/model.md for the physics and examples/recipes/film.ini for full size):"
printf "  Young's modulus E          %s GPa (linear fit, strain 0.001 .. 0.004)\n" "$(get "$deform" modulus_GPa)"
printf "  strength S_max             %s MPa at strain %s\n" "$(get "$deform" strength_MPa)" "$(get "$deform" strain_at_strength)"
printf "  broken cross-links f_b     %s\n" "$(get "$deform" broken_fraction)"
printf "  percolating network f_p    %s of the mass at S_max\n" "$(get "$deform" percolating_fraction)"
printf "  bundle size <N_B>          %s, HOF about x %s\n" "$(get "$structure" mean_bundle_size)" "$(get "$structure" hof)"
printf "  mean Poisson coefficient   %s (local, film-plane cells), relief height %s nm\n" "$(get "$deform" poisson_mean)" \
    "$(get "$deform" relief_height_nm)"
# beside the dissertation: the scaling laws of Section 4.3 with its best-fit parameters (fitted to the
# 2.5 um CN200-CN1000 films, L_T 200-1000 nm) at this film's L_T and n_CL, and Table 3.2's <N_B>
LT=$(sed -n 's/^length = \([0-9.]*\)nm$/\1/p' examples/recipes/demo.ini | head -1)
NCL=$(sed -n 's/^density = \([0-9.]*\)\/nm$/\1/p' examples/recipes/demo.ini | head -1)
BOX=$(sed -n 's/^box = \([0-9.]*\)nm,.*/\1/p' examples/recipes/demo.ini | head -1)
awk -v L="$LT" -v n="$NCL" -v box="$BOX" -v E="$(get "$deform" modulus_GPa)" -v S="$(get "$deform" strength_MPa)" \
    -v nb="$(get "$structure" mean_bundle_size)" 'BEGIN {
    N = L * n
    e41 = N > 8 ? 0.23 * (N - 8) ^ 0.49 : 0; s42 = 0.34 * N ^ 0.86
    e43 = -2.26 + 0.6 * (N / n ^ 0.25) ^ 0.4; s44 = 3.17 + 0.2 * (N / n ^ 0.07) ^ 0.94
    printf "\nbeside the dissertation (L_T = %g nm, n_CL = %g /nm: N = L_T n_CL = %g CLs per tube):\n", L, n, N
    printf "  E      this film %s GPa;  Eq. 4.1 %.3g GPa, Eq. 4.3 %.3g GPa (Section 4.3 best fits)\n", E, e41, e43
    printf "  S_max  this film %s MPa;  Eq. 4.2 %.3g MPa, Eq. 4.4 %.3g MPa\n", S, s42, s44
    printf "  <N_B>  this film %s after 30 ps at 10,000 K;  Table 3.2: 9.48 (CN200, 1 ns)\n", nb
    printf "  caveat: a toy film, %.0f times narrower, with tubes %.1f times shorter than the smallest film the laws\n", 2500 / box, 200 / L
    printf "  were fitted to, self-assembled 30 times shorter: the laws are extrapolated here, not tested\n" }'
# one picture of the outputs (gnuplot reads the PNGs back)
SHEET="$OUT/contact_sheet.png"
set -- stress_strain "stress-strain, broken CLs" stress_strain_energies "energies of the deformable part" \
    stress_strain_percolation "percolating network f_p, <N_B>" stress_strain_strain_top "local strain at 5 %" \
    stress_strain_network_top "the load-transfer network" film_stretched_top "bundle size after tension" \
    stress_strain_poisson "local Poisson coefficient" stress_strain_height "top-surface height" \
    film_stretched_bundle_pdf "bundle-size distribution"
plots=""
while [ $# -ge 2 ]; do
    [ -f "$OUT/$1.png" ] && plots="$plots set title \"$2\" font \",14\"; plot \"$OUT/$1.png\" binary filetype=png with rgbimage;"
    shift 2
done
gnuplot -e "set terminal pngcairo size 1800,1500; set output \"$SHEET\"; set multiplot layout 3,3 title \"tubenet demo: a cross-linked (26,0) film stretched to 5 % (results/demo)\" font \",18\"; unset border; unset tics; unset key; set size ratio -1; $plots unset multiplot" 2> /dev/null \
    || echo "demo.sh: warning: no contact sheet (gnuplot could not read the PNGs back)" >&2
echo
echo "outputs in $OUT/: contact_sheet.png (the pictures below on one page), summary.json, stress_strain.csv + .png (and _energies, _percolation), renderings"
echo "  stress_strain_strain_top.png / _side.png (segments coloured by local strain), stress_strain_network_top.png"
echo "  (the load-transfer network), stress_strain_height_*.png, stress_strain_poisson.png (Poisson map),"
echo "  film_stretched_top.png / _side.png (coloured by bundle size), film_stretched.dump (OVITO: colour by N_B or"
echo "  strain), the samples of every stage"
