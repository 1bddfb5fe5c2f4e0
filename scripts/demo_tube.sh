#!/bin/sh
# make demo-tube: a 100 nm (10,10) nanotube bent by 300 degrees (0.105 rad per node, past the
# buckling threshold psi_c = 0.0727 rad at every node) is released in NVE and springs open.
# Shows the bending/buckling model at work, energy conservation, and the outputs a user gets.
set -e
TN="${1:-build/tubenet}"
OUT="${2:-results/demo-tube}"
mkdir -p "$OUT"
echo "== tubenet demo: a buckled (10,10) nanotube released in NVE =="
"$TN" build-tube --chirality 10,10 --length 100nm --segment-length 2nm --bend-angle 300deg --out "$OUT/bent_tube.sample"
echo "-- energy of the bent tube"
"$TN" energy "$OUT/bent_tube.sample" --forces "$OUT/forces_initial.csv"
echo "-- 200 ps of NVE dynamics (dt = 5 fs)"
"$TN" md "$OUT/bent_tube.sample" --steps 40000 --dt 5fs --thermo "$OUT/thermo.csv" --thermo-every 100 \
    --dump "$OUT/tube.dump" --dump-every 400 --out "$OUT/final.sample" --checkpoint "$OUT/final.ckpt" \
    --checkpoint-every 10000 --json > "$OUT/md.json"
awk -F, 'NR == 2 { e0 = $11; b0 = $15 }
         NR > 1 { d = $11 - e0; if (d < 0) d = -d; if (d > m) m = d; if ($15 < bmin) bmin = $15 }
         NR == 2 { bmin = $15 }
         END { printf "buckled nodes: %d at start, %d at fewest; total energy %.4f eV, max deviation %.3g eV (%.2g %%)\n",
               b0, bmin, e0, m, 100 * m / e0 }' "$OUT/thermo.csv"
tr ',' '\n' < "$OUT/md.json" | sed 's/[{}"]//g; s/^ */  /'
if command -v gnuplot > /dev/null; then
    gnuplot <<GP
set terminal pngcairo size 900,600 font ",11"
set output "$OUT/energies.png"
set datafile separator ","
set key outside right
set xlabel "time (ps)"
set ylabel "energy (eV)"
set y2label "buckled nodes"
set y2tics
set ytics nomirror
set title "Bent (10,10) CNT, 100 nm, released in NVE"
plot "$OUT/thermo.csv" using 2:6 every ::1 with lines lw 2 title "bending", \
     "" using 2:5 every ::1 with lines lw 2 title "stretching", \
     "" using 2:4 every ::1 with lines lw 2 title "kinetic", \
     "" using 2:11 every ::1 with lines lw 2 dt 2 title "total", \
     "" using 2:15 every ::1 axes x1y2 with lines lw 1 lc rgb "gray" title "buckled nodes"
GP
    echo "plot:      $OUT/energies.png"
fi
echo "outputs:   $OUT/thermo.csv (energies vs time), $OUT/tube.dump (open in OVITO), $OUT/final.sample"
