#!/bin/sh
# The benchmark films (issues 3, 14) at 1 and 2 threads: node-steps/s, ns/day, peak memory, the time split
# by term (md --json seconds_*) and the shares of vdW chain visits that fall back to the pairwise form,
# that find the chain out of reach (the equivalent line beyond h_max: a visit that bought nothing) and
# that evaluate a tube end (semi-infinite quadratures),
# with the ratio to LAMMPS mesocnt (chain mode) where ../shared/bench/README.md has its figures:
#   reference  79,596-node (10,10) film of ../shared/bench/gen_film.py, NVT 300 K, dt 10 fs
#   bundled    ../shared/bench/bundled_film.data (41,157 nodes, self-assembled at 5,000 K), NVT 300 K, 5 fs
#   26,0 300K  the self-assembled (26,0) film with CLs of bench/film_26_0.ini (built once), 300 K, pistons
#   26,0 10kK  the same at 10,000 K between pistons (the self-assembly workload)
#   seed 300K, seed 10kK  the same at the seed's size, bench/film_26_0_seed.ini (25,957 nodes of 200 nm tubes
#              after 300 ps at 10,000 K, then CLs; built once, about 6 minutes; NO_SEED_FILM=1 leaves it out)
# and the last three again with multiple time stepping (md --vdw-every 2: the tubular term every second
# step with twice its impulse; rows marked "k2"; NVE and kinetics in docs/model.md). LAMMPS's figures are
# for the tubular term every step: a k2 row's ratio compares different integrators.
# and rows "k3" (every third step) where KS in the environment lists 3 (default KS="2 3").
# The machines of this kind differ by up to 2x between sessions, so LAMMPS's stored figures only compare
# within the session they were measured in. BASELINE=/path/to/tubenet, a build of commit 2a86935 (the
# code the issue 14 table measured beside LAMMPS: 1.89/1.68 times LAMMPS on the reference film at 1/2
# threads, 1.04/1.07 on the bundled film), runs those two films first; the "cal." column then gives the
# ratio to LAMMPS on today's machine, LAMMPS's figure scaled by the baseline's rate today over its rate then.
# ROUNDS=N runs every row (and the baseline) N times and shows the run of the median rate (the VM's two-thread
# rates change by up to 40 % within minutes: one run a row can mislead), with the largest peak memory.
# Usage: [KS="2 3"] [ROUNDS=1] [BASELINE=old/tubenet] bench_film.sh TUBENET [STEPS]     (STEPS per run, default 200; 15 x STEPS on the (26,0) film)
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
STEPS="${2:-200}"
DIR="$(cd "$(dirname "$TN")" && pwd)/bench-film"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SHARED="$ROOT/../shared/bench"
mkdir -p "$DIR"
if [ ! -f "$DIR/film.data" ]; then
    if ! command -v python3 > /dev/null || [ ! -f "$SHARED/gen_film.py" ]; then
        echo "bench_film: needs python3 and $SHARED/gen_film.py" >&2
        exit 1
    fi
    python3 "$SHARED/gen_film.py" "$DIR/film.data" > /dev/null
fi
"$TN" tpm-table --chirality 10,10 > /dev/null   # tables into the cache before timing
"$TN" tpm-table --chirality 26,0 > /dev/null
build_film() { # NAME: the recipe bench/NAME.ini into $DIR/NAME.sample, once
    if [ ! -f "$DIR/$1.sample" ]; then
        echo "building the (26,0) film of bench/$1.ini (once)..."
        cp "$ROOT/bench/$1.ini" "$DIR/$1.ini"
        (cd "$DIR" && "$TN" run "$1.ini" --force > "$1.log" 2>&1) || { echo "bench_film: the recipe failed, see $DIR/$1.log" >&2; exit 1; }
    fi
}
build_film film_26_0
[ -n "$NO_SEED_FILM" ] || build_film film_26_0_seed
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$2"; }
KS="${KS:-2 3}"
BIN="$TN"
ROUNDS="${ROUNDS:-1}"
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; } # of the numbers on stdin
rate_of() { # THREADS ARGS...: node-steps/s of BIN (the median of ROUNDS runs)
    t=$1
    shift
    for r in $(seq "$ROUNDS"); do
        OMP_NUM_THREADS=$t "$BIN" md "$@" --run "$STEPS" --quiet --json > "$DIR/md.json" 2> /dev/null
        get node_steps_per_s "$DIR/md.json"
    done | median
}
REF_ARGS="$DIR/film.data --chirality 10,10 --periodic xy --dt 10fs --temp 300K --tau 0.1ps --init-temp 300K"
BUN_ARGS="$SHARED/bundled_film.data --chirality 10,10 --periodic xy --segment-length 2nm --dt 5fs --temp 300K --tau 0.1ps --init-temp 300K"
# LAMMPS figures (../shared/bench/README.md) and the baseline's rates measured beside them (issue 14)
LREF1=1.24e6 LREF2=2.37e6 LBUN1=5.46e5 LBUN2=9.79e5
TREF1=2.35e6 TREF2=3.99e6 TBUN1=5.67e5 TBUN2=1.05e6
scaled() { awk -v l="$1" -v now="$2" -v then="$3" 'BEGIN { print l * now / then }'; } # LAMMPS x now / then
CREF1="" CREF2="" CBUN1="" CBUN2=""
if [ -n "$BASELINE" ]; then
    BIN="$BASELINE"
    b1=$(rate_of 1 $REF_ARGS) b2=$(rate_of 2 $REF_ARGS) c1=$(rate_of 1 $BUN_ARGS) c2=$(rate_of 2 $BUN_ARGS)
    BIN="$TN"
    CREF1=$(scaled $LREF1 "$b1" $TREF1) CREF2=$(scaled $LREF2 "$b2" $TREF2)
    CBUN1=$(scaled $LBUN1 "$c1" $TBUN1) CBUN2=$(scaled $LBUN2 "$c2" $TBUN2)
    printf "baseline (%s) today: reference %s / %s, bundled %s / %s node-steps/s at 1 / 2 threads\n" "$BASELINE" "$b1" "$b2" "$c1" "$c2"
    printf "(then, beside LAMMPS: %s / %s and %s / %s): LAMMPS today estimated at %.3g / %.3g and %.3g / %.3g\n" \
        $TREF1 $TREF2 $TBUN1 $TBUN2 "$CREF1" "$CREF2" "$CBUN1" "$CBUN2"
fi
echo "$("$TN" --version)$([ "$ROUNDS" -gt 1 ] && echo ", each row the median of $ROUNDS runs")"
printf "%-13s %3s %12s %9s %8s %8s %6s  %s\n" film thr node-steps/s ns/day "MiB" "LAMMPS" "cal." "time split (vdW, bonded, CLs, walls, neighbour, integrator); chain visits: fallback, out of reach, with ends"
run() { # NAME THREADS LAMMPS_FIGURE CALIBRATED_FIGURE ARGS...
    name=$1 t=$2 ref=$3 cal=$4
    shift 4
    n_steps=$STEPS
    case "$name" in 26,0*) n_steps=$((15 * STEPS)) ;; esac # 1,302 nodes: 200 steps are a tenth of a second
    for r in $(seq "$ROUNDS"); do # the row shows the run of the median rate, and the largest peak memory
        OMP_NUM_THREADS=$t /usr/bin/time -v "$TN" md "$@" --run "$n_steps" --quiet --json > "$DIR/md.$r.json" 2> "$DIR/time.log"
        m=$(sed -n 's/.*Maximum resident set size (kbytes): \([0-9]*\).*/\1/p' "$DIR/time.log")
        echo "$(get node_steps_per_s "$DIR/md.$r.json") $r ${m:-0}"
    done | sort -g > "$DIR/rounds.txt"
    mid=$(awk '{ r[NR] = $2 } END { print r[int((NR + 1) / 2)] }' "$DIR/rounds.txt")
    rss=$(awk '$3 > m { m = $3 } END { print m + 0 }' "$DIR/rounds.txt")
    j="$DIR/md.json"
    mv "$DIR/md.$mid.json" "$j"
    rm -f "$DIR"/md.[0-9]*.json
    rate=$(get node_steps_per_s "$j") nsd=$(get ns_per_day "$j")
    awk -v n="$name" -v t="$t" -v r="$rate" -v d="$nsd" -v m="$rss" -v ref="$ref" -v cal="${cal:-0}" -v w="$(get wall_s "$j")" \
        -v v="$(get seconds_vdw "$j")" -v s="$(get seconds_stretch "$j")" -v b="$(get seconds_bend "$j")" \
        -v c="$(get seconds_crosslink "$j")" -v p="$(get seconds_wall "$j")" -v nb="$(get seconds_neighbour "$j")" \
        -v ig="$(get seconds_integrator "$j")" -v fb="$(get vdw_chain_pairwise_fraction "$j")" \
        -v far="$(get vdw_chain_out_of_reach_fraction "$j")" -v ends="$(get vdw_chain_end_fraction "$j")" 'BEGIN {
        tot = v + s + b + c + p + nb + ig; if (tot <= 0) tot = 1
        ratio = ref > 0 ? sprintf("x%.2f", r / ref) : "-"
        calr = cal > 0 ? sprintf("x%.2f", r / cal) : "-"
        printf "%-13s %3d %12.4g %9.4g %8.0f %8s %6s  vdW %.0f %%, bonded %.0f %%, CLs %.0f %%, walls %.0f %%, neighbour %.1f %%, integrator %.1f %%; fallback %.2f %%, out of reach %.0f %%, ends %.0f %%\n",
               n, t, r, d, m / 1024, ratio, calr, 100 * v / tot, 100 * (s + b) / tot, 100 * c / tot, 100 * p / tot, 100 * nb / tot,
               100 * ig / tot, 100 * fb, 100 * far, 100 * ends }'
}
for t in 1 2; do
    if [ $t = 1 ]; then ref=$LREF1 cal=$CREF1; else ref=$LREF2 cal=$CREF2; fi
    run reference $t $ref "$cal" $REF_ARGS
done
for t in 1 2; do
    if [ $t = 1 ]; then ref=$LBUN1 cal=$CBUN1; else ref=$LBUN2 cal=$CBUN2; fi
    run bundled $t $ref "$cal" $BUN_ARGS
done
for t in 1 2; do
    run "26,0 300K" $t 0 "" "$DIR/film_26_0.sample" --temp 300K --tau 0.1ps --pistons 0,12nm
done
for t in 1 2; do
    run "26,0 10kK" $t 0 "" "$DIR/film_26_0.sample" --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,12nm
done
SEED_300="$DIR/film_26_0_seed.sample --temp 300K --tau 0.1ps --pistons 0,40nm"
SEED_10K="$DIR/film_26_0_seed.sample --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,40nm"
if [ -z "$NO_SEED_FILM" ]; then
    for t in 1 2; do run "seed 300K" $t 0 "" $SEED_300; done
    for t in 1 2; do run "seed 10kK" $t 0 "" $SEED_10K; done
fi
for k in $KS; do
    for t in 1 2; do
        if [ $t = 1 ]; then ref=$LBUN1 cal=$CBUN1; else ref=$LBUN2 cal=$CBUN2; fi
        run "bundled k$k" $t $ref "$cal" $BUN_ARGS --vdw-every $k --thermo-every $((100 * k))
    done
    for t in 1 2; do
        run "26,0 300K k$k" $t 0 "" "$DIR/film_26_0.sample" --temp 300K --tau 0.1ps --pistons 0,12nm --vdw-every $k \
            --thermo-every $((100 * k))
    done
    for t in 1 2; do
        run "26,0 10kK k$k" $t 0 "" "$DIR/film_26_0.sample" --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,12nm \
            --vdw-every $k --thermo-every $((100 * k))
    done
    [ -z "$NO_SEED_FILM" ] || continue
    for t in 1 2; do run "seed 300K k$k" $t 0 "" $SEED_300 --vdw-every $k --thermo-every $((100 * k)); done
    for t in 1 2; do run "seed 10kK k$k" $t 0 "" $SEED_10K --vdw-every $k --thermo-every $((100 * k)); done
done
