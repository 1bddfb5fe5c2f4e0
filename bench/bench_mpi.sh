#!/bin/sh
# Distributed md (issue 17): the benchmark films at 1 process x 1 thread, 2 processes x 1 thread and
# 1 process x 2 threads, beside LAMMPS mesocnt's figures on the same films (../shared/bench/README.md:
# reference 1.24e6 node-steps/s on 1 rank, 2.37e6 on 2; bundled 5.46e5 and 9.79e5), with the strong
# scaling of 2 processes over 1, the halo (ghost nodes) and the bytes sent per step.
#   reference  79,596-node (10,10) film of ../shared/bench/gen_film.py, NVT 300 K, dt 10 fs
#   bundled    ../shared/bench/bundled_film.data (41,157 nodes, self-assembled at 5,000 K), NVT 300 K, 5 fs
#   26,0 10kK  the self-assembled (26,0) film of bench/film_26_0.ini at 10,000 K between pistons (when
#              bench_film.sh has built it)
# Each figure is the best of REPEAT runs (default 2), the configurations taking turns (the machines are
# noisy). Usage: bench_mpi.sh TUBENET [STEPS] [REPEAT]
set -e
TN="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
STEPS="${2:-200}"
REPEAT="${3:-2}"
DIR="$(cd "$(dirname "$TN")" && pwd)/bench-film"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SHARED="$ROOT/../shared/bench"
command -v mpirun > /dev/null || { echo "bench_mpi: needs mpirun (Open MPI)" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$DIR"
if [ ! -f "$DIR/film.data" ]; then
    python3 "$SHARED/gen_film.py" "$DIR/film.data" > /dev/null || { echo "bench_mpi: needs $SHARED/gen_film.py" >&2; exit 1; }
fi
"$TN" tpm-table --chirality 10,10 > /dev/null
"$TN" tpm-table --chirality 26,0 > /dev/null
get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p" "$2"; }
# one run: NP THREADS ARGS... -> the JSON in $DIR/mpi.json
one() {
    np=$1 t=$2
    shift 2
    if [ "$np" = 1 ]; then OMP_NUM_THREADS=$t "$TN" md "$@" --run "$STEPS" --quiet --json > "$DIR/mpi.json"
    else OMP_NUM_THREADS=$t mpirun -np "$np" --bind-to none "$TN" md "$@" --run "$STEPS" --quiet --json > "$DIR/mpi.json"; fi
}
printf "%-10s %-9s %12s %8s %8s %9s %10s\n" film "procs" node-steps/s LAMMPS scaling ghosts "kB/step"
film() { # NAME LAMMPS1 LAMMPS2 ARGS...
    name=$1 l1=$2 l2=$3
    shift 3
    b11=0 b21=0 b12=0 ghosts=0 bytes=0
    for r in $(seq "$REPEAT"); do
        one 1 1 "$@"; v=$(get node_steps_per_s "$DIR/mpi.json"); b11=$(awk -v a="$b11" -v b="$v" 'BEGIN { print (b > a ? b : a) }')
        one 2 1 "$@"; v=$(get node_steps_per_s "$DIR/mpi.json"); b21=$(awk -v a="$b21" -v b="$v" 'BEGIN { print (b > a ? b : a) }')
        ghosts=$(get ghosts "$DIR/mpi.json") bytes=$(get bytes_per_step "$DIR/mpi.json")
        one 1 2 "$@"; v=$(get node_steps_per_s "$DIR/mpi.json"); b12=$(awk -v a="$b12" -v b="$v" 'BEGIN { print (b > a ? b : a) }')
    done
    awk -v n="$name" -v a="$b11" -v b="$b21" -v c="$b12" -v l1="$l1" -v l2="$l2" -v g="$ghosts" -v by="$bytes" 'BEGIN {
        r1 = l1 > 0 ? sprintf("x%.2f", a / l1) : "-"; r2 = l2 > 0 ? sprintf("x%.2f", b / l2) : "-"
        r3 = l2 > 0 ? sprintf("x%.2f", c / l2) : "-"
        printf "%-10s %-9s %12.4g %8s %8s %9s %10s\n", n, "1 x 1", a, r1, "", "", ""
        printf "%-10s %-9s %12.4g %8s %8.2f %9d %10.1f\n", n, "2 x 1", b, r2, b / a, g, by / 1e3
        printf "%-10s %-9s %12.4g %8s %8.2f %9s %10s\n", n, "1 x 2", c, r3, c / a, "", "" }'
}
film reference 1.24e6 2.37e6 "$DIR/film.data" --chirality 10,10 --periodic xy --dt 10fs --temp 300K --tau 0.1ps --init-temp 300K
film bundled 5.46e5 9.79e5 "$SHARED/bundled_film.data" --chirality 10,10 --periodic xy --segment-length 2nm --dt 5fs \
    --temp 300K --tau 0.1ps --init-temp 300K
if [ -f "$DIR/film_26_0.sample" ]; then
    film "26,0 10kK" 0 0 "$DIR/film_26_0.sample" --temp 10000K --tau 0.1ps --init-temp 10000K --pistons 0,12nm
fi
