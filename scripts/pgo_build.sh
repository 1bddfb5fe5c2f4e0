#!/bin/sh
# Profile-guided build of the tubenet command (gcc): an instrumented build runs the training recipe
# bench/pgo_training.ini (a small (26,0) film self-assembling at 10,000 K, cross-linked, at 300 K and
# 10,000 K: the benchmark films' workload), then the same build directory is rebuilt with that profile.
# 6-11 % faster on the bench films than the plain release build (docs/architecture.md); the results are
# bitwise the same.
# Usage: scripts/pgo_build.sh [BUILD_DIR [JOBS]]      (default build-pgo, nproc jobs)
set -e
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${1:-build-pgo}"
JOBS="${2:-$(nproc 2>/dev/null || echo 2)}"
mkdir -p "$BUILD"
BUILD="$(cd "$BUILD" && pwd)"
PROFILE="$BUILD/pgo-profile"
TRAIN="$BUILD/pgo-training"
rm -rf "$PROFILE" "$TRAIN"
mkdir -p "$PROFILE" "$TRAIN"
echo "pgo: instrumented build in $BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DTUBENET_PGO=generate -DTUBENET_PGO_DIR="$PROFILE" > /dev/null
cmake --build "$BUILD" -j "$JOBS" --target tubenet > "$BUILD/pgo-generate.log" 2>&1 ||
    { echo "pgo: the instrumented build failed, see $BUILD/pgo-generate.log" >&2; exit 1; }
echo "pgo: training run (bench/pgo_training.ini)"
cp "$ROOT/bench/pgo_training.ini" "$TRAIN/"
# one thread: the counters are updated without atomics (two threads sharing atomic ones ran at half the rate)
(cd "$TRAIN" && OMP_NUM_THREADS=1 "$BUILD/tubenet" run pgo_training.ini --force > training.log 2>&1) ||
    { echo "pgo: the training run failed, see $TRAIN/training.log" >&2; exit 1; }
n=$(find "$PROFILE" -name '*.gcda' | wc -l)
[ "$n" -gt 0 ] || { echo "pgo: the training wrote no profile into $PROFILE" >&2; exit 1; }
echo "pgo: optimized build with the profile of $n files"
cmake -S "$ROOT" -B "$BUILD" -DTUBENET_PGO=use > /dev/null
cmake --build "$BUILD" -j "$JOBS" --target tubenet > "$BUILD/pgo-use.log" 2>&1 ||
    { echo "pgo: the optimized build failed, see $BUILD/pgo-use.log" >&2; exit 1; }
echo "pgo: $BUILD/tubenet"
