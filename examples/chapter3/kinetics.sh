#!/bin/sh
# The self-assembly kinetics of a recipe's anneal: <N_B>(t) and <D>(t) from the frames of its dump.
# Each frame is read back into a sample with the tubes of TOPOLOGY (the stage's starting sample) and
# analysed (tubenet analyze); writes OUT.csv (step, time_ps, mean_bundle_size, mean_bundle_diameter_nm,
# max_bundle_size, hof) and OUT.png (gnuplot, where installed).
# Usage: kinetics.sh TUBENET TOPOLOGY DUMP OUT [DT_PS]        (DT_PS: the time step, default 0.005)
# e.g.   examples/chapter3/kinetics.sh build/tubenet half_initial.sample half_assembly.dump half_kinetics
set -e
TN=$1 TOPO=$2 DUMP=$3 OUT=$4 DT=${5:-0.005}
[ -f "$TOPO" ] && [ -f "$DUMP" ] || { echo "kinetics.sh: needs TOPOLOGY and DUMP (usage in the header)" >&2; exit 2; }
frames=$(grep -c '^ITEM: TIMESTEP' "$DUMP")
[ "$frames" -gt 0 ] || { echo "kinetics.sh: no frames in $DUMP" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p"; }
echo "step,time_ps,mean_bundle_size,mean_bundle_diameter_nm,max_bundle_size,hof" > "$tmp/k.csv"
f=0
while [ $f -lt "$frames" ]; do
    "$TN" convert "$TOPO" "$tmp/frame.sample" --dump "$DUMP" --frame $f > /dev/null
    step=$(sed -n 's/^step \([0-9]*\)$/\1/p' "$tmp/frame.sample")
    a=$("$TN" analyze "$tmp/frame.sample" --json)
    echo "$step,$(awk -v s="$step" -v dt="$DT" 'BEGIN { printf "%.6g", s * dt }'),$(echo "$a" | get mean_bundle_size),$(echo "$a" | get mean_bundle_diameter_nm),$(echo "$a" | get max_bundle_size),$(echo "$a" | get hof)" >> "$tmp/k.csv"
    f=$((f + 1))
done
mv "$tmp/k.csv" "$OUT.csv"
if command -v gnuplot > /dev/null; then
    gnuplot -e "set terminal pngcairo size 800,500; set output '$OUT.png'; set datafile separator ',';
        set xlabel 't [ps]'; set ylabel '<N_B>'; set y2label '<D> [nm]'; set y2tics; set ytics nomirror; set key left top;
        plot '$OUT.csv' using 2:3 every ::1 with linespoints title '<N_B>', '' using 2:4 every ::1 axes x1y2 with linespoints title '<D>'" \
        2> /dev/null || echo "kinetics.sh: gnuplot failed; $OUT.csv is written" >&2
fi
cat "$OUT.csv"
