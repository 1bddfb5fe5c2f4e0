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
echo "outputs in $OUT/: summary.json, stress_strain.csv + .png (and _energies, _percolation), renderings"
echo "  stress_strain_strain_top.png / _side.png (segments coloured by local strain), stress_strain_network_top.png"
echo "  (the load-transfer network), stress_strain_height_*.png, stress_strain_poisson.png (Poisson map),"
echo "  film_stretched_top.png / _side.png (coloured by bundle size), film_stretched.dump (OVITO: colour by N_B or"
echo "  strain), the samples of every stage"
