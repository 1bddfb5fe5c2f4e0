#!/bin/sh
# End-to-end tests of the tubenet command line. Usage: cli_test.sh TUBENET CASE
# Each case asserts real results; exits non-zero with a message on failure, 77 when skipped.
set -u
TN="$1"
CASE="$2"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL [$CASE]: $*" >&2; exit 1; }
# json_get KEY < json: prints the number after "KEY":
json_get() { sed -n "s/.*\"$1\": \([-0-9.eE+]*\).*/\1/p"; }
# close A B TOL: |A - B| <= TOL
close() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

case "$CASE" in
energy)
    # Spec 1.4 checkpoints through the CLI: a 3-node (10,10) tube, psi = 0.05 rad and 0.2 rad.
    "$TN" build-tube --length 40A --segment-length 2nm --bend-angle 0.1rad --out "$W/a.sample" >/dev/null || fail "build-tube"
    out=$("$TN" energy "$W/a.sample" --json) || fail "energy exit code"
    close "$(echo "$out" | json_get bend_eV)" 1.08963 1e-5 || fail "bend_eV: $out"
    close "$(echo "$out" | json_get stretch_eV)" 0 1e-12 || fail "stretch_eV: $out"
    echo "$out" | grep -q '"missing_terms": \[\]' || fail "missing_terms: $out"
    echo "$out" | grep -q '"total_eV"' || fail "total_eV: $out"
    "$TN" build-tube --length 40A --segment-length 2nm --bend-angle 0.4rad --out "$W/b.sample" >/dev/null || fail "build-tube"
    out=$("$TN" energy "$W/b.sample" --json --forces "$W/f.csv") || fail "energy exit code"
    close "$(echo "$out" | json_get bend_eV)" 7.79019 1e-5 || fail "buckled bend_eV: $out"
    echo "$out" | grep -q '"buckled_nodes": 1' || fail "buckled_nodes: $out"
    [ "$(wc -l < "$W/f.csv")" -eq 4 ] || fail "forces file should have a header and 3 rows"
    out=$("$TN" energy "$W/b.sample" --json --no-buckling) || fail "energy --no-buckling"
    close "$(echo "$out" | json_get bend_eV)" 17.5437 1e-4 || fail "harmonic bend_eV: $out"
    # convert --replicate: 2 x 3 copies of the cross-linked film (periodic in x, y; CLs across its faces) have
    # 6 times its energy in every term, to round-off; z (not periodic) and bad counts are refused
    F="$(cd "$(dirname "$0")" && pwd)/data/vdw_film_cl.sample"
    rep=$("$TN" convert "$F" "$W/rep.sample" --replicate 2,3,1 --json) || fail "convert --replicate"
    [ "$(echo "$rep" | json_get nodes)" = 7056 ] && [ "$(echo "$rep" | json_get crosslinks)" = 6720 ] || fail "replicate counts: $rep"
    one=$("$TN" energy "$F" --json) six=$("$TN" energy "$W/rep.sample" --json) || fail "energy of the copies"
    for k in stretch_eV bend_eV vdw_eV crosslink_eV; do
        a=$(echo "$one" | json_get $k) b=$(echo "$six" | json_get $k)
        close "$(awk -v a="$a" 'BEGIN { printf "%.12g", 6 * a }')" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 6e-9 }')" ||
            fail "replicate: $k $b eV, 6 x $a eV expected"
    done
    "$TN" convert "$F" "$W/bad.sample" --replicate 1,1,2 2> "$W/err" && fail "replicate along z accepted"
    grep -q "not periodic along z" "$W/err" || fail "replicate z: $(cat "$W/err")"
    "$TN" convert "$F" "$W/bad.sample" --replicate 2,2 2> /dev/null && fail "--replicate 2,2 accepted"
    "$TN" convert "$F" "$W/bad.sample" --replicate 0,1,1 2> /dev/null && fail "--replicate 0,1,1 accepted"
    ;;
library)
    # The installed library is usable by a program of its own: cmake --install, pkg-config tubenet, and
    # examples/library/nve.c (a context and the run driver with its own observer) built against it; its
    # starting energy is `tubenet energy`'s, and its NVE drift is small.
    BUILD=$(dirname "$TN")
    SRC=$(cd "$(dirname "$0")/.." && pwd)
    command -v pkg-config > /dev/null && command -v cc > /dev/null || exit 77
    cmake --install "$BUILD" --prefix "$W/prefix" > /dev/null || fail "cmake --install"
    for f in bin/tubenet include/tubenet/tubenet.h include/tubenet/sim/context.h; do
        [ -f "$W/prefix/$f" ] || fail "not installed: $f"
    done
    PC=$(ls "$W"/prefix/lib*/pkgconfig/tubenet.pc "$W"/prefix/lib/*/pkgconfig/tubenet.pc 2> /dev/null | head -1)
    [ -n "$PC" ] || fail "no tubenet.pc installed"
    flags=$(PKG_CONFIG_PATH=$(dirname "$PC") pkg-config --cflags --libs tubenet) || fail "pkg-config tubenet"
    cc -std=c11 -Wall -Wextra -Wpedantic -Werror "$SRC/examples/library/nve.c" $flags -o "$W/nve" 2> "$W/err" ||
        fail "examples/library/nve.c does not build against the installed library: $(cat "$W/err")"
    S="$SRC/tests/data/hostile/small.sample"
    out=$("$W/nve" "$S" 400 --vdw) || fail "nve: $out"
    e0=$(echo "$out" | sed -n 's/.*E_pot0 \([-0-9.eE+]*\) eV.*/\1/p')
    drift=$(echo "$out" | sed -n 's/.*drift per node \([-0-9.eE+]*\) eV.*/\1/p')
    ref=$("$TN" energy "$S" --json | json_get total_eV)
    close "$e0" "$ref" 1e-9 || fail "library E_pot0 $e0 eV, tubenet energy $ref eV"
    close "$drift" 0 1e-5 || fail "NVE drift per node $drift eV over 400 steps"
    ;;
errors)
    printf 'tubenet_sample 1\nbox_lo 0 0 0\nbox_hi 10 10 10\nperiodic 0 0 0\ntubes 1\ntube 0 chirality 10 10 nodes 2\n0 0 0 0 0 0 0 0 0 -3\n1 0 0 0 0 0 0 0 0 0\nend\n' > "$W/bad.sample"
    "$TN" energy "$W/bad.sample" 2> "$W/err" && fail "bad sample accepted"
    grep -q "bad.sample:7:.*-3" "$W/err" || fail "message should name file, line and value: $(cat "$W/err")"
    "$TN" md "$W/bad.sample" 2> "$W/err"; [ $? -eq 2 ] || fail "missing --steps must be a usage error (exit 2)"
    "$TN" build-tube --length 5parsec --out "$W/x" 2> "$W/err" && fail "bad unit accepted"
    grep -q "parsec" "$W/err" || fail "unit message: $(cat "$W/err")"
    "$TN" md "$W/none.sample" --steps 1 2> "$W/err" && fail "missing file accepted"
    grep -q "none.sample" "$W/err" || fail "missing file message: $(cat "$W/err")"
    "$TN" energy "$W/bad.sample" --frobnicate 2> "$W/err"; [ $? -eq 2 ] || fail "unknown option must exit 2"
    "$TN" nosuchcommand 2> /dev/null; [ $? -eq 2 ] || fail "unknown command must exit 2"
    for c in energy md build-tube convert tpm-table crosslink; do "$TN" $c --help > /dev/null || fail "$c --help"; done
    ;;
hostile)
    # Issue 15, hangs and crashes: every case must stop within the timeout with exit 1 and a message naming
    # the file or the node and the value (before: hangs, SIGFPE, SIGSEGV, silent moves).
    D="$(dirname "$0")/data/hostile"
    t() { timeout 60 "$@"; }
    expect() { # expect PATTERN CMD...: exit 1 (not a crash, a hang or success) and PATTERN in stderr
        pat="$1"; shift
        t "$@" > /dev/null 2> "$W/err"; rc=$?
        [ $rc -eq 1 ] || fail "exit $rc (1 expected) for: $* ($(head -c 300 "$W/err"))"
        grep -q -- "$pat" "$W/err" || fail "message lacks '$pat' for: $*: $(head -c 300 "$W/err")"
    }
    expect "s_box_huge.sample:8: .*1e+300" "$TN" energy "$D/s_box_huge.sample"
    expect "s_far_outside_nonper.sample:.*beyond" "$TN" energy "$D/s_far_outside_nonper.sample"
    expect "s_far_outside_per2.sample:.*1e+200" "$TN" energy "$D/s_far_outside_per2.sample"
    expect "s_huge_image.sample:.*image" "$TN" energy "$D/s_huge_image.sample"
    expect "s_vel_huge.sample:.*velocity" "$TN" energy "$D/s_vel_huge.sample"
    for f in d_box_huge d_far_z d_image_huge; do
        expect "$f.data" "$TN" energy "$D/$f.data" --chirality 10,10 --periodic xy
    done
    # D7: the Bonds section defines the tubes; no section, column or velocity is dropped silently
    expect "atoms 3 and 4 have no bond" "$TN" energy "$D/d_missing_bond.data" --chirality 10,10 --periodic xy
    expect "atoms 2 and 3 have no bond" "$TN" energy "$D/d_bond_ring_bad.data" --chirality 10,10 --periodic xy
    expect "listed twice" "$TN" energy "$D/d_dup_bond.data" --chirality 10,10 --periodic xy
    expect "no bonds" "$TN" energy "$D/d_zero_bonds.data" --chirality 10,10 --periodic xy
    expect "d_vel_misspelled.data:43: unknown section 'Velocitys'" "$TN" energy "$D/d_vel_misspelled.data" --chirality 10,10 --periodic xy
    expect "d_vel_extra_cols.data:49: velocity line needs" "$TN" energy "$D/d_vel_extra_cols.data" --chirality 10,10 --periodic xy
    expect "no line for atom 5" "$TN" energy "$D/d_vel_missing_line.data" --chirality 10,10 --periodic xy
    expect "declares 100000000000000 atoms" "$TN" energy "$D/d_huge_atoms.data" --chirality 10,10 --periodic xy
    expect "d_id_min.data:21: atom id" "$TN" energy "$D/d_id_min.data" --chirality 10,10 --periodic xy
    expect "s_huge_nodes.sample:9: declares 2000000000 nodes" "$TN" energy "$D/s_huge_nodes.sample"
    expect "s_nul_in_line.sample:6: step '0?garbage'" "$TN" energy "$D/s_nul_in_line.sample"
    expect "s_step_huge.sample:.*step" "$TN" energy "$D/s_step_huge.sample"
    expect "s_l0_huge.sample:.*rest length" "$TN" energy "$D/s_l0_huge.sample"
    expect "c_param_huge.sample:.*eps0 1e+300" "$TN" energy "$D/c_param_huge.sample"
    expect "c_dup_cl.sample:129: cross-link 2 repeats cross-link 1" "$TN" energy "$D/c_dup_cl.sample"
    expect "blew up" "$TN" md "$D/tube.sample" --steps 10 --init-temp 1e30K --quiet
    grep -q "warning: a temperature of 1e+30 K" "$W/err" || fail "no warning for 1e30 K"
    expect "from node 12 (tube 1" "$TN" md "$D/small.sample" --steps 300 --dt 100fs --quiet
    expect "box length 1e+31 A" "$TN" build film --box 1e30nm,1e30nm,4nm --tubes 2 --length 5nm --out "$W/x.sample"
    expect "1e+31 A" "$TN" build-tube --length 1e30nm --out "$W/x.sample"
    expect "chiral indices above 1000" "$TN" build-tube --chirality 2000000000,2000000000 --out "$W/x.sample"
    expect "box: -5nm must be positive" "$TN" build-tube --box -5nm --out "$W/x.sample"
    expect "1e+06 /nm is beyond 20 /nm" "$TN" crosslink "$D/small.sample" --density 1e6/nm --preset SS_10_10 --out "$W/c.sample"
    expect "piston-stiffness" "$TN" md "$D/tube.sample" --steps 1 --pistons 0,10nm --piston-stiffness -5
    # D11: a run's checkpoint (and a finished recipe) is not replaced without --resume or --force
    t "$TN" md "$D/tube.sample" --steps 20 --checkpoint "$W/k.ckpt" --thermo "$W/k.csv" --thermo-every 10 --quiet > /dev/null || fail "md with a checkpoint"
    rows=$(wc -l < "$W/k.csv")
    expect "k.ckpt exists" "$TN" md "$D/tube.sample" --steps 10 --checkpoint "$W/k.ckpt" --thermo "$W/k.csv" --quiet
    [ "$(wc -l < "$W/k.csv")" -eq "$rows" ] || fail "a refused run touched the thermo log"
    t "$TN" md "$D/tube.sample" --steps 10 --checkpoint "$W/k.ckpt" --force --quiet > /dev/null || fail "md --force"
    expect "k.ckpt exists" "$TN" deform "$D/small.sample" --tension --max-strain 0.001 --checkpoint "$W/k.ckpt"
    printf '[build-tube t]\nout = %s\n' "$W/rt.sample" > "$W/rt.ini"
    t "$TN" run "$W/rt.ini" > /dev/null 2>&1 || fail "recipe"
    expect "stage 1 finished in an earlier run" "$TN" run "$W/rt.ini"
    t "$TN" run "$W/rt.ini" --resume > /dev/null 2>&1 || fail "recipe --resume"
    t "$TN" run "$W/rt.ini" --force > /dev/null 2>&1 || fail "recipe --force"
    # D13: a failed log write stops the run with the file and the reason (a full disk: /dev/full)
    expect "/dev/full: write failed: No space left" "$TN" md "$D/tube.sample" --steps 200 --thermo /dev/full --thermo-every 1 --quiet
    expect "/dev/full: write failed" "$TN" md "$D/tube.sample" --steps 200 --dump /dev/full --dump-every 10 --quiet
    # D16, D18: output paths checked before the run: a missing directory, the input as a log
    cp "$D/tube.sample" "$W/in.sample"
    expect "--thermo .*in.sample is the input file" "$TN" md "$W/in.sample" --steps 10 --thermo "$W/in.sample" --quiet
    cmp -s "$D/tube.sample" "$W/in.sample" || fail "the input sample was touched"
    expect "directory $W/none does not exist" "$TN" md "$W/in.sample" --steps 10 --out "$W/none/x.sample" --quiet
    expect "directory $W/none does not exist" "$TN" deform "$W/in.sample" --tension --max-strain 0.01 --csv "$W/none/d.csv"
    expect "directory $W/none does not exist" "$TN" crosslink "$D/small.sample" --density 0.1/nm --out "$W/none/c.sample"
    # D19, D20: bare stresses far out of range; a tilt the bundle grid cannot hold
    t "$TN" fit-cl --E-p 11 --S-p-max 6.4 --dz-max 3.45A --gbm ss --a 1.3/A --n0 0.49/A --n1 0.8/A 2> "$W/err"
    [ $? -eq 2 ] && grep -q "beyond 1000 GPa" "$W/err" || fail "bare stress targets (1762 GPa) accepted: $(cat "$W/err")"
    expect "a grid that holds b: --dZ 0.6478" "$TN" bundle-pullout --gbm ss --r0 2.4 --eps0 17.9 --a 1.9 --gamma 1 --tilt 1.3
    # D16: values that were silently ignored
    expect "theta-max: 200deg must lie in 0..90" "$TN" build fiber --box 100nm,100nm,100nm --tubes 2 --length 20nm --theta-max 200deg --out "$W/x.sample"
    expect "give one of --density or --tubes" "$TN" build film --box 100nm,100nm,10nm --tubes 2 --density 0.1g/cm3 --length 20nm --out "$W/x.sample"
    expect "is a tubenet sample: it carries its chirality" "$TN" energy "$D/small.sample" --chirality 26,0
    expect "option --json takes no value" "$TN" energy "$D/small.sample" --json=no
    expect "gap: -1A must be positive" "$TN" analyze "$D/small.sample" --gap -1A
    expect "map-cell: 0 must be positive" "$TN" analyze "$D/small.sample" --map-cell 0
    expect "gap: -3A must be positive" "$TN" crosslink "$D/small.sample" --density 0.1/nm --gap -3A --out "$W/c.sample"
    expect "r0: -2A must be positive" "$TN" crosslink "$D/small.sample" --density 0.1/nm --r0 -2A --out "$W/c.sample"
    # D10: deform killed after its first checkpoint and resumed reproduces the uninterrupted curve bit for bit
    A="--tension --affine --strain-rate 5/ns --max-strain 0.05 --clip 3nm --temperature 30K --checkpoint-every-strain 0.002 --quiet"
    t "$TN" deform "$D/small.sample" $A --csv "$W/da.csv" --checkpoint "$W/da.ckpt" > /dev/null 2>&1 || fail "deform"
    "$TN" deform "$D/small.sample" $A --csv "$W/db.csv" --checkpoint "$W/db.ckpt" > /dev/null 2>&1 &
    pid=$!
    k=0
    while [ ! -f "$W/db.ckpt" ] && [ $k -lt 600 ]; do sleep 0.02; k=$((k + 1)); done
    kill -9 $pid 2> /dev/null
    wait $pid 2> /dev/null
    t "$TN" deform "$D/small.sample" $A --csv "$W/db.csv" --checkpoint "$W/db.ckpt" --resume > /dev/null 2>&1 || fail "deform --resume"
    cmp -s "$W/da.csv" "$W/db.csv" || fail "resumed deform curve differs: $(diff "$W/da.csv" "$W/db.csv" | head -3)"
    # D12: identical results do not make a determined fit
    out=$(t "$TN" fit-scaling "$D/all_same.csv" --out "$W/fs" --json 2> /dev/null) || fail "fit-scaling"
    echo "$out" | grep -q '"eq41_determined": 0' || fail "Eq. 4.1 determined by 12 identical rows: $out"
    echo "$out" | grep -q '"eq42_determined": 0' || fail "Eq. 4.2 determined by 12 identical rows: $out"
    # the recipe reader against 60 seeded mutations of a real recipe: exit 0, 1 or 2 with no crash or hang
    R="$(dirname "$0")/../examples/recipes/film.ini"
    for k in $(seq 1 60); do
        awk -v seed=$k 'BEGIN { srand(seed); m = int(rand() * 5) } {
            r = rand()
            if (m == 0 && r < 0.1) next                                  # lines deleted
            if (m == 1 && r < 0.1) { print; print; next }                # lines duplicated
            if (m == 2 && r < 0.1) { print substr($0, 1, int(length($0) * rand())); next } # lines cut
            if (m == 3 && r < 0.1) { gsub(/[]=[]/, ""); print; next }    # brackets and = removed
            if (m == 4 && r < 0.05) { print "[" $0; next }               # headers broken
            print }' "$R" > "$W/m.ini"
        t "$TN" run "$W/m.ini" --dry-run > /dev/null 2> "$W/err"; rc=$?
        [ $rc -le 2 ] || fail "mutated recipe $k: exit $rc ($(head -c 200 "$W/err"))"
    done
    # recipes (D4, D8): stray keys, unclosed headers, long lines, merged sections, help, no stage
    printf 'x = 1\n[build-tube]\nout = a.sample\n' > "$W/r1.ini"
    expect "r1.ini:1: 'x = 1' comes before" "$TN" run "$W/r1.ini"
    printf '[build-tube\nout = a.sample\n' > "$W/r2.ini"
    expect "r2.ini:1: section header" "$TN" run "$W/r2.ini"
    awk 'BEGIN { s = "out = "; for (i = 0; i < 300; i++) s = s "a"; print "[build-tube]"; print s }' > "$W/r3.ini"
    expect "r3.ini:2: line longer" "$TN" run "$W/r3.ini"
    printf '[md]\nsample = a.sample\nrun = 10\n[md]\nsample = b.sample\nrun = 5\n' > "$W/r4.ini"
    expect "r4.ini:4: section \[md\] appears twice" "$TN" run "$W/r4.ini"
    printf '[build-tube]\nhelp = true\n' > "$W/r5.ini"
    expect "r5.ini:2: .*'help' is not a recipe key" "$TN" run "$W/r5.ini"
    printf '; nothing\n' > "$W/r6.ini"
    expect "r6.ini: no stage" "$TN" run "$W/r6.ini"
    # stages hand their samples on in memory: the result equals the same commands run one by one
    printf '[build-tube t]\nout = %s/h0.sample\nbend-angle = 60deg\nlength = 20nm\n[md a]\nsample = %s/h0.sample\ninit-temp = 300K\nrun = 50\nout = %s/h1.sample\nquiet = true\n[md b]\nsample = %s/h1.sample\nrun = 50\nout = %s/h2.sample\nquiet = true\n' "$W" "$W" "$W" "$W" "$W" > "$W/h.ini"
    "$TN" run "$W/h.ini" > /dev/null 2>&1 || fail "in-memory recipe"
    "$TN" build-tube --out "$W/m0.sample" --bend-angle 60deg --length 20nm > /dev/null || fail "build-tube"
    "$TN" md "$W/m0.sample" --init-temp 300K --run 50 --out "$W/m1.sample" --quiet --seed 1 > /dev/null || fail "md a"
    "$TN" md "$W/m1.sample" --run 50 --out "$W/m2.sample" --quiet --seed 1 > /dev/null || fail "md b"
    cmp -s "$W/h2.sample" "$W/m2.sample" || fail "a recipe's in-memory hand-over differs from the commands run one by one"
    # keys are checked against the stage command's option table before anything runs
    printf '[build-tube t]\nout = %s\n[md relax]\nsample = %s\nstepz = 10\n' "$W/r7.sample" "$W/r7.sample" > "$W/r7.ini"
    expect "r7.ini:5: section \[md relax\]: 'stepz' is not an option of tubenet md" "$TN" run "$W/r7.ini"
    [ -f "$W/r7.sample" ] && fail "a recipe with a bad key ran its first stage"
    printf '[md]\nsample = a.sample\nsteps = 10\njson = 3\n' > "$W/r8.ini"
    expect "r8.ini:4: .*--json is a flag" "$TN" run "$W/r8.ini"
    printf '[md]\nsample = a.sample\nsteps = true\n' > "$W/r9.ini"
    expect "r9.ini:3: .*--steps needs a value" "$TN" run "$W/r9.ini"
    ;;
resume)
    # A run killed at step 200 and resumed matches a straight run bit for bit (sample, log, dump).
    "$TN" build-tube --length 60nm --bend-angle 150deg --out "$W/t.sample" > /dev/null || fail "build-tube"
    common="--dt 5fs --temp 50K --tau 0.5ps --init-temp 20K --seed 7 --thermo-every 50 --dump-every 100 --quiet"
    "$TN" md "$W/t.sample" --steps 400 $common --thermo "$W/a.csv" --dump "$W/a.dump" --out "$W/a.sample" > /dev/null || fail "straight run"
    "$TN" md "$W/t.sample" --steps 200 $common --thermo "$W/b.csv" --dump "$W/b.dump" --checkpoint "$W/b.ckpt" --checkpoint-every 200 > /dev/null || fail "first half"
    echo "999,torn row from the killed run" >> "$W/b.csv"
    "$TN" md "$W/t.sample" --steps 400 $common --thermo "$W/b.csv" --dump "$W/b.dump" --checkpoint "$W/b.ckpt" --resume --out "$W/b.sample" > /dev/null || fail "resumed run"
    cmp -s "$W/a.sample" "$W/b.sample" || fail "final samples differ"
    cmp -s "$W/a.csv" "$W/b.csv" || fail "thermo logs differ: $(diff "$W/a.csv" "$W/b.csv" | head -5)"
    cmp -s "$W/a.dump" "$W/b.dump" || fail "dumps differ"
    [ "$(grep -c . "$W/a.csv")" -eq 10 ] || fail "thermo log should have header + 9 rows"
    # multiple time stepping: a checkpoint at step 100, between two slow steps of --vdw-every 3, resumes bit for bit
    F="$(cd "$(dirname "$0")" && pwd)/data/vdw_film_cl.sample"
    mts="--temp 300K --tau 0.2ps --init-temp 300K --seed 2 --vdw-every 3 --thermo-every 30 --quiet"
    "$TN" md "$F" --steps 210 $mts --thermo "$W/m1.csv" --out "$W/m1.sample" > /dev/null 2>&1 || fail "straight run, --vdw-every 3"
    "$TN" md "$F" --steps 100 $mts --thermo "$W/m2.csv" --checkpoint "$W/m2.ckpt" > /dev/null 2>&1 || fail "first part, --vdw-every 3"
    "$TN" md "$F" --steps 210 $mts --thermo "$W/m2.csv" --checkpoint "$W/m2.ckpt" --resume --out "$W/m2.sample" > /dev/null 2>&1 ||
        fail "resumed run, --vdw-every 3"
    cmp -s "$W/m1.sample" "$W/m2.sample" && cmp -s "$W/m1.csv" "$W/m2.csv" || fail "--vdw-every 3: the run resumed at step 100 differs"
    "$TN" md "$F" --steps 10 --vdw-every 17 --quiet > /dev/null 2> "$W/err" && fail "--vdw-every 17 accepted"
    grep -q "vdw-every 17: at most 16" "$W/err" || fail "--vdw-every 17: $(cat "$W/err")"
    out=$("$TN" md "$W/a.sample" --steps 10 --json --quiet) || fail "md --json"
    for k in steps wall_s node_steps_per_s stretch_eV bend_eV vdw_eV crosslink_eV total_eV; do
        echo "$out" | grep -q "\"$k\"" || fail "md --json lacks $k: $out"
    done
    # the build behind the figures: compiler, build type, instruction set, LTO, PGO (also in --version)
    echo "$out" | grep -q '"build": "[A-Za-z]* [0-9.]*, [A-Za-z]*, march [^,]*, LTO [a-z]*, PGO [a-z]*"' ||
        fail "md --json lacks the build: $out"
    "$TN" --version | grep -q "^tubenet [0-9.]* (.*, march .*, LTO .*, PGO .*)$" || fail "--version: $("$TN" --version)"
    ;;
lammps)
    # The benchmark film of shared/bench (LAMMPS MESOCNT layout), read with --chirality.
    gen="$(dirname "$0")/../../shared/bench/gen_film.py"
    command -v python3 > /dev/null && [ -f "$gen" ] || { echo "skipped: python3 or $gen missing"; exit 77; }
    python3 "$gen" "$W/film.data" --ntubes 40 --nodes 51 --box 1500 > /dev/null || fail "gen_film.py"
    out=$("$TN" energy "$W/film.data" --chirality 10,10 --periodic xy --json) || fail "energy on data file"
    echo "$out" | grep -q '"nodes": 2040' || fail "node count: $out"
    close "$(echo "$out" | json_get stretch_eV)" 0 1e-6 || fail "straight tubes at rest: stretch $out"
    # Tubes of one layer meet in T-junctions: segment-chain and segment-segment assemblies agree (0.5 %).
    vc=$(echo "$out" | json_get vdw_eV)
    vs=$("$TN" energy "$W/film.data" --chirality 10,10 --periodic xy --json --vdw-mode segment | json_get vdw_eV)
    awk -v a="$vc" -v b="$vs" 'BEGIN { exit !(a < -1 && (a - b) / b < 0.005 && (b - a) / b < 0.005) }' || fail "vdW chain $vc vs segment $vs"
    close "$(echo "$out" | json_get bend_eV)" 0 1e-6 || fail "straight tubes at rest: bend $out"
    out=$("$TN" energy "$W/film.data" --chirality 10,10 --periodic xy --segment-length 11A --json) || fail "energy --segment-length"
    # 2000 segments of 10 A with L0 = 11 A: U = 2000 * K_str * 11 * (1/11)^2 / 2 = 69901.545 eV
    close "$(echo "$out" | json_get stretch_eV)" 69901.545 1e-2 || fail "stretch with --segment-length 11A: $out"
    # Cross-link insertion at 0.5 /nm: target reached, deterministic by seed, bonded in the energy.
    "$TN" crosslink "$W/film.data" --chirality 10,10 --periodic xy --preset SS_10_10 --density 0.5/nm --seed 4 \
        --out "$W/cl1.sample" > /dev/null || fail "crosslink"
    "$TN" crosslink "$W/film.data" --chirality 10,10 --periodic xy --preset SS_10_10 --density 0.5/nm --seed 4 \
        --out "$W/cl2.sample" > /dev/null || fail "crosslink (again)"
    cmp -s "$W/cl1.sample" "$W/cl2.sample" || fail "crosslink insertion is not deterministic for a seed"
    # the CL network of the tubes: fractions in [0, 1], a warning exactly when no cluster spans x or y
    out=$("$TN" crosslink "$W/film.data" --chirality 10,10 --periodic xy --preset SS_10_10 --density 0.5/nm --seed 4 \
          --out "$W/cl3.sample" --json 2> "$W/err") || fail "crosslink --json: $out"
    for k in cl_partners_per_tube cl_linked_fraction cl_largest_cluster_fraction cl_spanning_fraction_x cl_spanning_fraction_y; do
        v=$(echo "$out" | json_get $k)
        awk -v v="$v" -v k=$k 'BEGIN { exit !(v == v + 0 && v >= 0 && (k == "cl_partners_per_tube" || v <= 1)) }' || fail "$k = '$v': $out"
    done
    awk -v p="$(echo "$out" | json_get cl_tube_pairs)" 'BEGIN { exit !(p >= 1) }' || fail "tube pairs: $out"
    # inserted at the vdW gap (3.4 A for (10,10)) above the S-S r0 = 2.904 A: between 0 and eps0 above -eps0
    awk -v x="$(echo "$out" | json_get cl_excess_energy_eV)" 'BEGIN { exit !(x > 0.1 && x < 10) }' || fail "excess: $out"
    awk -v x="$(echo "$out" | json_get cl_spanning_fraction_x)" -v y="$(echo "$out" | json_get cl_spanning_fraction_y)" \
        -v w="$(grep -c 'no CL-joined cluster' "$W/err")" 'BEGIN { exit !((x > 0 && y > 0) == (w == 0)) }' \
        || fail "warning iff a periodic axis is not spanned: $out / $(cat "$W/err")"
    out=$("$TN" energy "$W/cl1.sample" --json) || fail "energy of the cross-linked sample"
    echo "$out" | grep -q '"crosslinks": 500' || fail "N_CL = 40 tubes x 500 A x 0.05 /A / 2 = 500: $out"
    awk -v e="$(echo "$out" | json_get crosslink_eV)" 'BEGIN { exit !(e < -100) }' || fail "CLs must bind: $out"
    "$TN" convert "$W/film.data" "$W/film.sample" --chirality 10,10 --periodic xy > /dev/null || fail "convert to sample"
    "$TN" convert "$W/film.sample" "$W/film2.data" > /dev/null || fail "convert to data"
    out2=$("$TN" energy "$W/film2.data" --chirality 10,10 --periodic xy --json) || fail "energy on converted"
    echo "$out2" | grep -q '"nodes": 2040' || fail "converted node count: $out2"
    # LAMMPS input beside the data file: the MESOCNT styles of the sample, its CLs listed and warned about
    "$TN" convert "$W/cl1.sample" "$W/cl1.data" --lammps-input "$W/in.cl1" > /dev/null 2> "$W/err" || fail "convert --lammps-input"
    for line in "units metal" "bond_style mesocnt" "angle_style mesocnt" "special_bonds lj 1 1 1" "read_data cl1.data" \
                "bond_coeff \* C 10 10" "angle_coeff \* buckling C 10 10" "pair_coeff \* \* C_10_10.mesocnt 1" "run 0"; do
        grep -q "^$line" "$W/in.cl1" || fail "LAMMPS input lacks '$line': $(cat "$W/in.cl1")"
    done
    grep -q "WARNING: the sample has 500 cross-links" "$W/in.cl1" || fail "the input script must warn about the CLs"
    grep -q "no cross-link term" "$W/err" || fail "convert must warn about the CLs on stderr: $(cat "$W/err")"
    [ "$(wc -l < "$W/cl1.data.crosslinks.csv")" -eq 501 ] || fail "the CL list must have 500 rows and a header"
    "$TN" convert "$W/cl1.sample" "$W/cl1b.data" --lammps-input "$W/in.h" --no-buckling > /dev/null 2>&1 || fail "--no-buckling"
    grep -q "^angle_coeff \* harmonic C 10 10" "$W/in.h" || fail "--no-buckling must give angle_coeff harmonic"
    "$TN" convert "$W/cl1.sample" "$W/x.sample" --lammps-input "$W/in.x" > /dev/null 2>&1
    [ $? -eq 2 ] || fail "--lammps-input with a sample OUT must be a usage error"
    # LAMMPS dump frames back into samples (a trajectory analysed by tubenet): the last frame of a run is
    # its final state to the dump's 9 digits
    "$TN" md "$W/cl1.sample" --run 20 --dump "$W/t.dump" --dump-every 10 --out "$W/md.sample" --quiet > /dev/null || fail "md --dump"
    "$TN" convert "$W/cl1.sample" "$W/last.sample" --dump "$W/t.dump" > /dev/null || fail "convert --dump"
    e1=$("$TN" energy "$W/last.sample" --json | json_get total_eV) || fail "energy of the frame"
    e2=$("$TN" energy "$W/md.sample" --json | json_get total_eV) || fail "energy of the final sample"
    close "$e1" "$e2" 0.01 || fail "the last dump frame ($e1 eV) must be the final state ($e2 eV)"
    # the data file LAMMPS would run (no CLs) as the topology of the frame
    out=$("$TN" convert "$W/cl1.data" "$W/last2.sample" --chirality 10,10 --periodic xy --dump "$W/t.dump" --json) \
        || fail "convert DATA --dump"
    echo "$out" | grep -q '"nodes": 2040' || fail "the frame on the data file's tubes: $out"
    "$TN" convert "$W/cl1.sample" "$W/f0.sample" --dump "$W/t.dump" --frame 0 > /dev/null || fail "convert --frame 0"
    "$TN" convert "$W/cl1.sample" "$W/f9.sample" --dump "$W/t.dump" --frame 9 > /dev/null 2> "$W/err"
    [ $? -eq 1 ] && grep -q "frame 9 not found (the file has 3)" "$W/err" || fail "a missing frame: $(cat "$W/err")"
    "$TN" convert "$W/cl1.sample" "$W/f.sample" --frame 0 > /dev/null 2>&1
    [ $? -eq 2 ] || fail "--frame without --dump must be a usage error"
    # VTK PolyData for ParaView: tubes whole across the periodic faces, the 500 CLs as lines between axis points
    # (CL length + 2 R < 20 A)
    "$TN" convert "$W/cl1.sample" "$W/cl1.vtk" > /dev/null || fail "convert to VTK"
    n=$(python3 "$(dirname "$0")/check_vtk.py" "$W/cl1.vtk" 40 2040 15 20) || fail "the VTK file: $n"
    [ "$n" -eq 500 ] || fail "the VTK file must draw the 500 CLs, drew $n"
    ;;
tpm)
    # Tubular-potential tables of (26,0): the dissertation's numbers (Section 2.2.2) through the CLI;
    # the second call reads the cache.
    out=$("$TN" tpm-table --chirality 26,0 --cache-dir "$W/cache" --json --csv "$W/u.csv") || fail "tpm-table"
    close "$(echo "$out" | json_get well_depth_eV_per_A)" 0.123 1.5e-4 || fail "well depth: $out"
    close "$(echo "$out" | json_get equilibrium_gap_A)" 3.15 0.005 || fail "equilibrium gap: $out"
    close "$(echo "$out" | json_get zero_energy_gap_A)" 2.686 0.005 || fail "zero-energy gap: $out"
    close "$(echo "$out" | json_get stiffness_eV_per_A3)" 0.4585 0.0025 || fail "stiffness: $out"
    echo "$out" | grep -q '"from_cache": 0' || fail "first call should compute: $out"
    out=$("$TN" tpm-table --chirality 26,0 --cache-dir "$W/cache" --json) || fail "tpm-table (cached)"
    echo "$out" | grep -q '"from_cache": 1' || fail "second call should read the cache: $out"
    [ "$(wc -l < "$W/u.csv")" -gt 700 ] || fail "u_inf curve too short"
    ;;
pullout)
    # A short pull of the 12 nm regular bundle (2 nm segments) to past the CL breaking; JSON, CSV, PNG.
    out=$("$TN" pullout --length 12nm --segment-length 2nm --distance 4.6A --relax 10ps --csv "$W/p.csv" \
          --sample "$W/bundle.sample" --out "$W/final.sample" --json --quiet) || fail "pullout exit code"
    for k in E_p_GPa S_p_max_GPa dz_max_A relaxed_gap_A; do
        v=$(echo "$out" | json_get $k); [ -n "$v" ] || fail "no $k in $out"
    done
    awk -v e="$(echo "$out" | json_get E_p_GPa)" 'BEGIN { exit !(e > 3 && e < 6) }' || fail "E_p: $out"
    awk -v s="$(echo "$out" | json_get S_p_max_GPa)" 'BEGIN { exit !(s > 2 && s < 4) }' || fail "S_p_max: $out"
    close "$(echo "$out" | json_get broken_fraction)" 1 0 || fail "all centre CLs should break by 4.6 A: $out"
    [ "$(head -1 "$W/p.csv")" = "dz_A,stress_GPa,force_eV_per_A,broken_fraction,gap_A,time_ps,temperature_K,potential_eV" ] \
        || fail "csv header: $(head -1 "$W/p.csv")"
    [ "$(wc -l < "$W/p.csv")" -ge 400 ] || fail "csv should hold a row per 0.01 A"
    if command -v gnuplot > /dev/null; then
        [ -s "$W/p.png" ] || fail "no PNG plot"
        echo "$out" | grep -q '"png"' || fail "png not reported"
    fi
    "$TN" energy "$W/bundle.sample" --json > /dev/null || fail "the bundle sample must load"
    grep -q "^crosslinks 72" "$W/bundle.sample" || fail "72 CLs in the sample: $(grep crosslinks "$W/bundle.sample")"
    "$TN" pullout --distribution diagonal 2> "$W/err"; [ $? -eq 2 ] || fail "bad --distribution must be a usage error"
    "$TN" pullout --length 3nm 2> "$W/err" && fail "too short bundle accepted"
    grep -q "3 segments" "$W/err" || fail "short bundle message: $(cat "$W/err")"
    "$TN" pullout --r-star 4.5A 2> "$W/err" && fail "r_* above r_c accepted"
    grep -q "r_\* = 4.5 A" "$W/err" || fail "cutoff message: $(cat "$W/err")"
    ;;
bundle)
    # The bundle model with PH_2 at the high density of Table 2.1, and fit-cl's handling of bad input.
    out=$("$TN" bundle-pullout --preset PH_2 --n0 0.49/A --n1 0.8/A --csv "$W/b.csv" --json) || fail "bundle-pullout exit"
    close "$(echo "$out" | json_get S_p_max_GPa)" 6.4 0.192 || fail "S_p_max vs Table 2.1: $out"
    close "$(echo "$out" | json_get dz_max_A)" 3.45 0.1035 || fail "dz_max vs Table 2.1: $out"
    close "$(echo "$out" | json_get E_p_GPa)" 11 0.88 || fail "E_p vs Table 2.1: $out"
    [ "$(head -1 "$W/b.csv")" = "dz_A,stress_GPa,force_eV_per_A,broken_fraction,gap_A,time_ps,temperature_K,potential_eV" ] \
        || fail "csv header"
    if command -v gnuplot > /dev/null; then [ -s "$W/b.png" ] || fail "no PNG"; fi
    "$TN" fit-cl --gbm ss --a 1.3/A 2> "$W/err"; [ $? -eq 2 ] || fail "fit-cl without targets must be a usage error"
    grep -q "targets" "$W/err" || fail "message: $(cat "$W/err")"
    "$TN" fit-cl --E-p 11GPa --S-p-max 6.4GPa --dz-max 3.45A --sweep-a 1:2 2> "$W/err"; [ $? -eq 2 ] || fail "bad sweep"
    "$TN" bundle-pullout --chirality 10,10 --vdw paper 2> "$W/err" && fail "paper vdW for (10,10) accepted"
    grep -q "(26,0) only" "$W/err" || fail "message: $(cat "$W/err")"
    ;;
analyze)
    # A hexagonal 7-tube bundle (the pullout builder): N_B = 7 everywhere, HOF = 1 about z; a dispersed
    # film of straight tubes (gen_film.py): N_B ~ 1, HOF = -1/2 about z, straight tubes tau = 1.
    "$TN" pullout --length 12nm --segment-length 2nm --distance 0.06A --relax 0.01ps --sample "$W/b.sample" \
        --csv "$W/p.csv" --no-plot --quiet > /dev/null || fail "bundle sample"
    out=$("$TN" analyze "$W/b.sample" --json --out "$W/b") || fail "analyze exit: $out"
    close "$(echo "$out" | json_get mean_bundle_size)" 7 1e-12 || fail "N_B of the 7-tube bundle: $out"
    close "$(echo "$out" | json_get hof)" 1 1e-9 || fail "HOF: $out"
    echo "$out" | grep -q '"mean_tortuosity": null' || fail "rings have no tortuosity: $out"
    [ "$(sed -n 2p "$W/b_bundle_pdf.csv")" = "1,0,2.4697" ] && [ "$(sed -n 8p "$W/b_bundle_pdf.csv")" = "7,1,6.5343" ] || fail "PDF row: $(sed -n 2p "$W/b_bundle_pdf.csv")"
    grep -q "ITEM: ATOMS .* buckled radius N_B strain" "$W/b.dump" || fail "dump columns (radius for OVITO, N_B, strain)"
    gen="$(dirname "$0")/../../shared/bench/gen_film.py"
    [ -f "$gen" ] || { echo "SKIP: $gen not found"; exit 77; }
    python3 "$gen" "$W/film.data" --ntubes 40 --nodes 51 --box 1500 > /dev/null || fail "gen_film.py"
    out=$("$TN" analyze "$W/film.data" --chirality 10,10 --periodic xy --json --out "$W/f") || fail "film: $out"
    close "$(echo "$out" | json_get hof)" -0.5 1e-6 || fail "in-plane HOF: $out"
    close "$(echo "$out" | json_get mean_tortuosity)" 1 1e-9 || fail "straight tubes: $out"
    awk -v n="$(echo "$out" | json_get mean_bundle_size)" 'BEGIN { exit !(n >= 1 && n < 1.2) }' || fail "dispersed film N_B: $out"
    if command -v gnuplot > /dev/null; then [ -s "$W/f_top.png" ] && [ -s "$W/f_bundle_pdf.png" ] || fail "plots"; fi
    "$TN" analyze "$W/film.data" --chirality 10,10 --axis w 2> "$W/err"; [ $? -eq 2 ] || fail "bad axis must be a usage error"
    ;;
mpi)
    # Distributed md, deform and pullout under mpirun (issue 17): a cross-linked (10,10) film with buckled
    # nodes at 2 and 4 processes against the serial run; a killed 2-process run resumed bit for bit; resumed
    # on 1 process; the files written once; deform and pullout curves against serial, a deform run resumed
    # bit for bit; commands that do not run distributed refuse.
    command -v mpirun > /dev/null || exit 77
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1
    S="$(cd "$(dirname "$0")" && pwd)/data/vdw_film_cl.sample"
    M="timeout 300 mpirun -np"
    A="--temp 600K --tau 0.2ps --init-temp 600K --seed 3 --quiet"
    s1=$("$TN" md "$S" --run 300 $A --json) || fail "serial md"
    s2=$($M 2 "$TN" md "$S" --run 300 $A --json) || fail "md on 2 processes"
    [ "$(echo "$s2" | json_get processes)" = 2 ] || exit 77 # a build without MPI runs two serial copies
    for k in potential_eV total_eV temperature_K; do
        a=$(echo "$s1" | json_get $k) b=$(echo "$s2" | json_get $k)
        close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 }')" || fail "$k: serial $a, 2 processes $b"
    done
    [ "$(echo "$s2" | json_get crosslinks)" = 1120 ] || fail "CLs: $s2"
    [ "$(echo "$s2" | json_get buckled_nodes)" = "$(echo "$s1" | json_get buckled_nodes)" ] || fail "buckled: $s1 / $s2"
    # the barostat reads the whole sample's pressure and scales every process's nodes and the box alike
    b1=$("$TN" md "$S" --run 200 $A --barostat xy --tau-p 1ps --json) || fail "serial md with barostat"
    b2=$($M 2 "$TN" md "$S" --run 200 $A --barostat xy --tau-p 1ps --out "$W/bar.sample" --json) || fail "barostat on 2"
    a=$(echo "$b1" | json_get total_eV) b=$(echo "$b2" | json_get total_eV)
    close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 }')" || fail "barostat total: serial $a, 2 processes $b"
    "$TN" md "$S" --run 200 $A --barostat xy --tau-p 1ps --out "$W/bar1.sample" > /dev/null || fail "serial barostat"
    x2=$(sed -n 's/^box_hi \([^ ]*\) .*/\1/p' "$W/bar.sample") x1=$(sed -n 's/^box_hi \([^ ]*\) .*/\1/p' "$W/bar1.sample")
    awk -v a="$x1" -v b="$x2" 'BEGIN { exit !(a != 600 && (a - b) ^ 2 < 1e-18 * a * a) }' ||
        fail "barostat box length: serial $x1 A, 2 processes $x2 A"
    # multiple time stepping: the tubular term every 3rd step, distributed as serially (300 steps: a slow step ends it)
    v1=$("$TN" md "$S" --run 300 $A --vdw-every 3 --thermo-every 30 --json) || fail "serial md --vdw-every 3"
    v2=$($M 2 "$TN" md "$S" --run 300 $A --vdw-every 3 --thermo-every 30 --json) || fail "md --vdw-every 3 on 2 processes"
    for k in potential_eV total_eV temperature_K; do
        a=$(echo "$v1" | json_get $k) b=$(echo "$v2" | json_get $k)
        close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 }')" || fail "--vdw-every 3 $k: serial $a, 2 processes $b"
    done
    a=$(echo "$v1" | json_get total_eV) b=$(echo "$s1" | json_get total_eV)
    [ "$a" != "$b" ] || fail "--vdw-every 3 ran the plain integrator ($a eV)"
    s4=$($M 4 "$TN" md "$S" --run 300 $A --json) || fail "md on 4 processes"
    a=$(echo "$s1" | json_get total_eV) b=$(echo "$s4" | json_get total_eV)
    close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 }')" || fail "total: serial $a, 4 processes $b"
    # a run killed after its checkpoint at step 7700 resumes bit for bit (checkpoints every 100 steps)
    C="--checkpoint-every 100 --thermo-every 20 --dump-every 100"
    $M 2 "$TN" md "$S" --steps 7800 $A $C --checkpoint "$W/a.ck" --thermo "$W/a.csv" --dump "$W/a.dump" \
        --out "$W/a.sample" || fail "full run"
    $M 2 "$TN" md "$S" --steps 7700 $A $C --checkpoint "$W/b.ck" --thermo "$W/b.csv" --dump "$W/b.dump" > /dev/null ||
        fail "first part"
    cp "$W/b.ck" "$W/c.ck" && cp "$W/b.csv" "$W/c.csv"
    $M 2 "$TN" md "$S" --steps 7800 $A $C --checkpoint "$W/b.ck" --resume --thermo "$W/b.csv" --dump "$W/b.dump" \
        --out "$W/b.sample" 2> /dev/null || fail "resume on 2 processes"
    cmp -s "$W/a.sample" "$W/b.sample" || fail "resumed sample differs from the uninterrupted run's"
    cmp -s "$W/a.csv" "$W/b.csv" || fail "resumed thermo log differs"
    cmp -s "$W/a.dump" "$W/b.dump" || fail "resumed dump differs"
    [ "$(grep -c '^step' "$W/a.csv")" = 1 ] || fail "the thermo log has $(grep -c '^step' "$W/a.csv") headers"
    [ "$(wc -l < "$W/a.csv")" = 17 ] || fail "thermo rows: $(wc -l < "$W/a.csv") lines (header + 16)"
    [ "$(grep -c 'ITEM: TIMESTEP' "$W/a.dump")" = 4 ] || fail "dump frames: $(grep -c 'ITEM: TIMESTEP' "$W/a.dump")"
    # the 2-process checkpoint resumed on one process: the same run to round-off
    out=$("$TN" md "$S" --steps 7800 $A $C --checkpoint "$W/c.ck" --resume --thermo "$W/c.csv" --json 2> /dev/null) ||
        fail "resume on 1 process"
    b=$(echo "$out" | json_get total_eV)
    a=$(tail -1 "$W/a.csv" | cut -d, -f11)
    close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 }')" || fail "resumed on 1 process: $b eV, on 2: $a eV"
    # a recipe under mpirun: the builder and the analysis on rank 0, the md stage on both processes
    for k in 1 2; do
        mkdir -p "$W/r$k"
        printf '[recipe]\nseed = 5\n[build film]\nkind = film\nbox = 100nm,100nm,6nm\ndensity = 0.05g/cm3\nlength = 40nm\nout = %s\n[md warm]\nsample = %s\ninit-temp = 300K\ntemp = 300K\nrun = 300\nquiet = true\nout = %s\n[analyze]\nsample = %s\njson = true\n' \
            "$W/r$k/a.sample" "$W/r$k/a.sample" "$W/r$k/b.sample" "$W/r$k/b.sample" > "$W/r$k/tiny.ini"
    done
    "$TN" run "$W/r1/tiny.ini" > "$W/r1/out" 2> "$W/r1/err" || fail "serial recipe: $(tail -3 "$W/r1/err")"
    $M 2 "$TN" run "$W/r2/tiny.ini" > "$W/r2/out" 2> "$W/r2/err" || fail "recipe on 2 processes: $(tail -3 "$W/r2/err")"
    [ "$(grep -c '"mean_bundle_size"' "$W/r2/out")" = 1 ] || fail "the analysis should print once: $(cat "$W/r2/out")"
    cmp -s "$W/r1/a.sample" "$W/r2/a.sample" || fail "the builder on rank 0 made another film"
    grep -q "^step 300$" "$W/r2/b.sample" || fail "md stage: $(grep ^step "$W/r2/b.sample")"
    [ -f "$W/r2/tiny.ini.stage3.done" ] || fail "stage markers"
    a=$("$TN" energy "$W/r1/b.sample" --json | json_get total_eV) b=$("$TN" energy "$W/r2/b.sample" --json | json_get total_eV)
    close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 + 1e-9 }')" ||
        fail "recipe md stage: serial $a eV, 2 processes $b eV"
    # deform under mpirun: the curve, dump and maps of the serial run (tension with the affine approach,
    # compression by the driven clip layers), to round-off
    D="--clip 5nm --strain-rate 20/ns --max-strain 0.004 --temperature 30K --quiet --json"
    same_curve() { # max |difference| of the stress and energy columns over their largest magnitude
        paste -d, "$1" "$2" | awk -F, -v tol=1e-7 'NR > 1 { for (c = 2; c <= 6; c++) { d = $c - $(c + 17); s = $c < 0 ? -$c : $c;
            if (d < 0) d = -d; if (d > m[c]) m[c] = d; if (s > big[c]) big[c] = s } } END { for (c = 2; c <= 6; c++)
            if (m[c] > tol * big[c] + 1e-12) exit 1 }'
    }
    for mode in "--tension --affine" "--compression"; do
        "$TN" deform "$S" $mode $D --csv "$W/d1.csv" --dump "$W/d1.dump" --dump-every-strain 0.001 > "$W/d1.json" 2> /dev/null ||
            fail "serial deform $mode"
        $M 2 "$TN" deform "$S" $mode $D --csv "$W/d2.csv" --dump "$W/d2.dump" --dump-every-strain 0.001 > "$W/d2.json" \
            2> /dev/null || fail "deform $mode on 2 processes"
        same_curve "$W/d1.csv" "$W/d2.csv" || fail "deform $mode: 2 processes part from serial: $(diff "$W/d1.csv" "$W/d2.csv" | head -4)"
        [ "$(wc -l < "$W/d2.csv")" = "$(wc -l < "$W/d1.csv")" ] && [ "$(grep -c TIMESTEP "$W/d2.dump")" = 4 ] ||
            fail "deform $mode: curve or dump frames: $(wc -l < "$W/d2.csv") lines, $(grep -c TIMESTEP "$W/d2.dump") frames"
        cmp -s "$W/d1_poisson.csv" "$W/d2_poisson.csv" && [ "$(wc -l < "$W/d2.json")" = 1 ] || fail "deform $mode: maps or report"
        for k in cut_segments cut_crosslinks clip_connected_fraction area_nm2; do
            [ "$(json_get $k < "$W/d1.json")" = "$(json_get $k < "$W/d2.json")" ] || fail "deform $mode: $k differs"
        done
    done
    # a deform run stopped at strain 0.002 and resumed to 0.004 on 2 processes repeats the whole run bit for bit
    K="--tension --affine $D --sample-strain 0.0005 --bundle-every-strain 0.0005 --checkpoint-every-strain 0.001"
    $M 2 "$TN" deform "$S" $K --csv "$W/e1.csv" --dump "$W/e1.dump" --dump-every-strain 0.001 --checkpoint "$W/e1.ck" \
        --out "$W/e1.sample" > /dev/null 2>&1 || fail "deform with checkpoints on 2 processes"
    $M 2 "$TN" deform "$S" $K --max-strain 0.002 --csv "$W/e2.csv" --dump "$W/e2.dump" --dump-every-strain 0.001 \
        --checkpoint "$W/e2.ck" > /dev/null 2>&1 || fail "first part of the deform run"
    $M 2 "$TN" deform "$S" $K --csv "$W/e2.csv" --dump "$W/e2.dump" --dump-every-strain 0.001 --checkpoint "$W/e2.ck" \
        --resume --out "$W/e2.sample" > /dev/null 2> "$W/err" || fail "deform resume on 2 processes: $(cat "$W/err")"
    cmp -s "$W/e1.csv" "$W/e2.csv" && cmp -s "$W/e1.dump" "$W/e2.dump" && cmp -s "$W/e1.sample" "$W/e2.sample" ||
        fail "resumed deform differs from the uninterrupted run: $(diff "$W/e1.csv" "$W/e2.csv" | head -4)"
    # pullout under mpirun: the serial curve
    P="--length 12nm --segment-length 1nm --distance 0.1A --relax 0.2ps --no-plot --quiet --json"
    "$TN" pullout $P --csv "$W/p1.csv" > "$W/p1.json" || fail "serial pullout"
    $M 2 "$TN" pullout $P --csv "$W/p2.csv" > "$W/p2.json" || fail "pullout on 2 processes"
    for k in E_p_GPa S_p_max_GPa relaxed_gap_A; do
        a=$(json_get $k < "$W/p1.json") b=$(json_get $k < "$W/p2.json")
        close "$a" "$b" "$(awk -v a="$a" 'BEGIN { print (a < 0 ? -a : a) * 1e-7 + 1e-12 }')" || fail "pullout $k: serial $a, 2 processes $b"
    done
    [ "$(wc -l < "$W/p2.csv")" = "$(wc -l < "$W/p1.csv")" ] || fail "pullout curve points"
    $M 2 "$TN" energy "$S" > /dev/null 2> "$W/err" && fail "energy under mpirun should refuse"
    grep -q "under mpirun only the dynamics runs distributed" "$W/err" || fail "refusal message: $(cat "$W/err")"
    ;;
build)
    # fibre and film builders: targets met, minimum gap reported by the analysis of the result, bad input
    out=$("$TN" build fiber --box 100nm,100nm,100nm --density 0.02g/cm3 --length 50nm --theta-max 10deg \
          --out "$W/fib.sample" --data "$W/fib.data" --json) || fail "build fiber: $out"
    echo "$out" | grep -q '"reached": 1' || fail "fiber target: $out"
    awk -v d="$(echo "$out" | json_get density_g_cm3)" 'BEGIN { exit !(d >= 0.02 && d < 0.021) }' || fail "density: $out"
    an=$("$TN" analyze "$W/fib.sample" --json) || fail "analyze fiber"
    awk -v h="$(echo "$an" | json_get hof)" 'BEGIN { exit !(h > 0.97 && h < 0.995) }' || fail "fiber HOF (10 deg cone): $an"
    "$TN" energy "$W/fib.data" --chirality 10,10 --json > /dev/null || fail "LAMMPS data of the fiber must load"
    out=$("$TN" build film --box 100nm,100nm,10nm --tubes 30 --weibull --length-min 20nm --length-max 90nm \
          --weibull-scale 50nm --out "$W/film.sample" --json) || fail "build film: $out"
    echo "$out" | grep -q '"tubes": 30' || fail "film tube count: $out"
    # thickness map of the film: straight in-plane tubes with centres in [0, 10 nm]: 0 < h <= 10 nm + 2 R_T
    an=$("$TN" analyze "$W/film.sample" --map-cell 20nm --out "$W/fm" --json) || fail "analyze film: $an"
    awk -v h="$(echo "$an" | json_get mean_thickness_nm)" 'BEGIN { exit !(h > 1.4 && h <= 10 + 1.357) }' || fail "thickness: $an"
    awk -F, 'NR > 1 && $3 != "nan" && ($3 > 10 + 1.357 + 1e-6 || $3 < 1.356) { bad = 1 } END { exit bad }' "$W/fm_thickness.csv" \
        || fail "thickness map cells out of range"
    [ "$(wc -l < "$W/fm_thickness.csv")" -eq 26 ] || fail "5 x 5 cells of 20 nm expected"
    "$TN" build film --box 50nm,50nm,4nm --density 2g/cm3 --length 40nm --max-attempts 200 --out "$W/x.sample" 2> "$W/err"
    [ $? -eq 3 ] || fail "unreachable density must exit 3"
    grep -q "excluded-volume" "$W/err" || fail "message: $(cat "$W/err")"
    "$TN" build film --box 50nm,50nm --density 0.1g/cm3 --out "$W/x.sample" 2> "$W/err" && fail "two box lengths accepted"
    grep -q "three lengths" "$W/err" || fail "box message: $(cat "$W/err")"
    "$TN" build film --box 50nm,50nm,10nm --density 0.1g/cm3 --length 80nm --out "$W/x.sample" 2> "$W/err" && fail "long tubes"
    grep -q "periodic image" "$W/err" || fail "long tube message: $(cat "$W/err")"
    ;;
recipe)
    # A tiny film protocol from one seed: build -> hot md between pistons -> cross-links -> barostat -> analyze;
    # reproducible, and --resume skips finished stages.
    cat > "$W/tiny.ini" <<INI
; tiny film protocol
[recipe]
seed = 5
[build film]
kind = film
box = 100nm,100nm,6nm
density = 0.05g/cm3
length = 40nm
out = $W/a.sample
[md hot]
sample = $W/a.sample
init-temp = 10000K
temp = 10000K
run = 2000
pistons = 0,6nm
checkpoint = $W/hot.ckpt
checkpoint-every = 500
out = $W/b.sample
quiet = true
[crosslink]
sample = $W/b.sample
preset = SS_10_10
density = 0.25/nm
tolerance = 1A
out = $W/c.sample
[md free]
sample = $W/c.sample
temp = 300K
barostat = xy
run = 200
out = $W/d.sample
quiet = true
[analyze]
sample = $W/d.sample
json = true
INI
    "$TN" run "$W/tiny.ini" > "$W/out1" 2> "$W/err1" || fail "recipe: $(tail -3 "$W/err1")"
    grep -q '"mean_bundle_size"' "$W/out1" || fail "analyze output: $(cat "$W/out1")"
    grep -q "^step 2200$" "$W/d.sample" || fail "md stages chained (--run): $(grep ^step "$W/d.sample")"
    cp "$W/d.sample" "$W/d1.sample"
    [ -f "$W/tiny.ini.stage5.done" ] || fail "stage markers"
    rm "$W/tiny.ini.stage4.done" "$W/tiny.ini.stage5.done"
    "$TN" run "$W/tiny.ini" --resume > "$W/out2" 2> "$W/err2" || fail "resume: $(tail -3 "$W/err2")"
    [ "$(grep -c "skipped" "$W/err2")" -eq 3 ] || fail "three stages should be skipped: $(cat "$W/err2")"
    cmp -s "$W/d.sample" "$W/d1.sample" || fail "the rerun stage must reproduce the same sample"
    printf '[recipe]\nseed = 1\n[mdx]\nsteps = 1\n' > "$W/bad.ini"
    "$TN" run "$W/bad.ini" 2> "$W/err" && fail "unknown command accepted"
    grep -q "bad.ini.*mdx.*not a tubenet command" "$W/err" || fail "message: $(cat "$W/err")"
    ;;
deform)
    # The 7-tube bundle (rings along z) under tension along z: the rings are cut once each, the modulus is
    # about that of 7 parallel tubes (7 K_str / A = 302 GPa; CLs and vdW shift it by ~10 %); compression
    # gives negative stress.
    "$TN" pullout --length 12nm --segment-length 1nm --distance 0.06A --relax 0.01ps --sample "$W/b.sample" \
        --csv "$W/p.csv" --no-plot --quiet > /dev/null || fail "bundle sample"
    out=$("$TN" deform "$W/b.sample" --tension --axis z --clip 3nm --strain-rate 10/ns --max-strain 0.005 \
          --temperature 1K --affine --csv "$W/t.csv" --json --quiet) || fail "deform exit: $out"
    echo "$out" | grep -q '"cut_segments": 7' || fail "one cut per ring: $out"
    awk -v e="$(echo "$out" | json_get modulus_GPa)" 'BEGIN { exit !(e > 250 && e < 360) }' || fail "modulus: $out"
    [ "$(head -1 "$W/t.csv")" = "strain,stress_MPa,stretch_eV,bend_eV,vdw_eV,crosslink_eV,broken_fraction,time_ps,temperature_K,percolating_fraction,mean_bundle_size,poisson,relief_height_nm,stretch_deformable_eV,bend_deformable_eV,vdw_deformable_eV,crosslink_deformable_eV" ] \
        || fail "csv header"
    close "$(echo "$out" | json_get percolating_fraction)" 1 1e-9 || fail "all seven stretched tubes percolate: $out"
    [ "$(echo "$out" | wc -l)" -eq 1 ] && echo "$out" | grep -q '^{.*}$' || fail "--json must print exactly one JSON line: $out"
    out=$("$TN" deform "$W/b.sample" --compression --axis z --clip 3nm --strain-rate 10/ns --max-strain 0.003 \
          --temperature 1K --csv "$W/c.csv" --json --quiet) || fail "compression exit: $out"
    awk -F, 'END { exit !($1 < 0 && $2 < 0) }' "$W/c.csv" || fail "compression: negative strain and stress: $(tail -1 "$W/c.csv")"
    "$TN" deform "$W/b.sample" --axis z 2> "$W/err"; [ $? -eq 2 ] || fail "missing --tension/--compression must be a usage error"
    "$TN" deform "$W/b.sample" --tension --axis z --clip 7nm 2> "$W/err" && fail "clip layers longer than the sample accepted"
    grep -q "shorter than two clip layers" "$W/err" || fail "message: $(cat "$W/err")"
    # the seven tubes are one bundle: <N_B> = 7 recorded at the start and the end (nan in between)
    awk -F, 'NR == 2 { a = $11 } END { b = $11 } END { exit !(a == 7 && b == 7) }' "$W/t.csv" || fail "<N_B> column"
    awk -F, 'NR == 3 { exit !($11 == "nan") }' "$W/t.csv" || fail "<N_B> between records must be nan"
    # a small film (pistons as at assembly, then free): compression with film-plane maps and renderings
    "$TN" build film --chirality 26,0 --box 80nm,60nm,12nm --density 0.1g/cm3 --length 40nm --seed 2 \
        --out "$W/f0.sample" > /dev/null || fail "film build"
    "$TN" crosslink "$W/f0.sample" --density 0.05/nm --tolerance 2A --out "$W/f1.sample" > /dev/null || fail "film CLs"
    "$TN" md "$W/f1.sample" --temp 30K --init-temp 30K --run 400 --out "$W/f2.sample" --quiet > /dev/null || fail "film md"
    out=$("$TN" deform "$W/f2.sample" --compression --affine --clip 10nm --strain-rate 10/ns --max-strain 0.01 \
          --map-cell 10nm --csv "$W/fc.csv" --json --quiet) || fail "film compression: $out"
    for k in poisson_mean relief_height_nm relief_wavelength_nm relief_1d_fraction mean_bundle_size_final; do
        v=$(echo "$out" | json_get $k)
        awk -v v="$v" 'BEGIN { exit !(v == v + 0 && v > -100 && v < 1000) }' || fail "$k = '$v': $out"
    done
    awk -v h="$(echo "$out" | json_get relief_height_nm)" 'BEGIN { exit !(h > 0 && h < 30) }' || fail "relief: $out"
    awk -v f="$(echo "$out" | json_get clip_connected_fraction)" 'BEGIN { exit !(f == f + 0 && f >= 0 && f <= 1) }' \
        || fail "clip_connected_fraction: $out"
    for f in fc_poisson.csv fc_height.csv; do [ -s "$W/$f" ] || fail "missing $f"; done
    # checkpoint and resume: a finished run resumed from its last checkpoint reproduces its curve
    "$TN" deform "$W/f2.sample" --compression --affine --clip 10nm --strain-rate 10/ns --max-strain 0.004 \
        --map-cell 10nm --csv "$W/k1.csv" --checkpoint "$W/k.ckpt" --checkpoint-every-strain 0.001 --quiet > /dev/null \
        || fail "deform with checkpoints"
    "$TN" deform "$W/f2.sample" --compression --affine --clip 10nm --strain-rate 10/ns --max-strain 0.004 \
        --map-cell 10nm --csv "$W/k2.csv" --checkpoint "$W/k.ckpt" --resume > /dev/null 2> "$W/err" || fail "resume: $(cat "$W/err")"
    grep -q "resuming from" "$W/err" || fail "no resume message: $(cat "$W/err")"
    cmp -s "$W/k1.csv" "$W/k2.csv" || fail "resumed curve differs"
    "$TN" md "$W/f2.sample" --run 10 --checkpoint "$W/m.ckpt" --quiet > /dev/null || fail "md checkpoint"
    "$TN" deform "$W/f2.sample" --compression --affine --clip 10nm --max-strain 0.004 --checkpoint "$W/m.ckpt" --resume \
        --csv "$W/k3.csv" 2> "$W/err" && fail "an md checkpoint accepted by deform"
    grep -q "no deformation state" "$W/err" || fail "message: $(cat "$W/err")"
    # 6 x 6 cells of 10 nm over the 60 nm deformable part x 60 nm (header + 36 rows)
    [ "$(wc -l < "$W/fc_height.csv")" -eq 37 ] || fail "height map rows: $(wc -l < "$W/fc_height.csv")"
    if command -v gnuplot > /dev/null; then
        for f in fc_poisson.png fc_height.png fc_strain_top.png fc_height_side.png fc_network_top.png fc_energies.png; do
            [ -s "$W/$f" ] || fail "missing $f"
        done
    fi
    ;;
scaling)
    # fit-scaling on data made from Eqs. 4.3/4.4 with the dissertation's parameters and 3 % scatter:
    # the n_CL-resolved laws fit better than Eqs. 4.1/4.2, gamma comes back near 0.25, pristine rows skipped
    awk 'BEGIN { print "label,L_T_nm,n_CL_per_nm,E_GPa,S_max_MPa"; split("200 400 1000", L, " "); split("0.05 0.2 0.5 2.5", n, " ");
         k = 0; for (i = 1; i <= 3; i++) for (j = 1; j <= 4; j++) { N = L[i] * n[j]; f = 1 + 0.03 * ((k++ * 7) % 3 - 1);
         printf "cn,%s,%s,%.6g,%.6g\n", L[i], n[j], (-2.26 + 0.6 * (N / n[j] ^ 0.25) ^ 0.4) * f, (3.17 + 0.2 * (N / n[j] ^ 0.07) ^ 0.94) * f }
         print "pristine,200,0,0.01,0.2" }' > "$W/res.csv"
    out=$("$TN" fit-scaling "$W/res.csv" --out "$W/sc" --json) || fail "fit-scaling: $out"
    echo "$out" | grep -q '"skipped": 1' && echo "$out" | grep -q '"points": 12' || fail "points/skipped: $out"
    echo "$out" | grep -q '"eq43_determined": 1' && echo "$out" | grep -q '"eq44_determined": 1' || fail "determined: $out"
    awk -v a="$(echo "$out" | json_get eq43_rms_GPa)" -v b="$(echo "$out" | json_get eq41_rms_GPa)" \
        -v c="$(echo "$out" | json_get eq44_rms_MPa)" -v d="$(echo "$out" | json_get eq42_rms_MPa)" \
        -v g="$(echo "$out" | json_get eq43_gamma)" 'BEGIN { exit !(a < b && c < d && g > 0.1 && g < 0.4) }' || fail "fits: $out"
    [ -s "$W/sc_points.csv" ] && [ -s "$W/sc_curves.csv" ] || fail "fit-scaling CSV outputs"
    printf 'L_T_nm,n_CL_per_nm,E_GPa\n200,0.5,1\n' > "$W/bad.csv"
    "$TN" fit-scaling "$W/bad.csv" 2> "$W/err" && fail "a file without S_max_MPa accepted"
    grep -q "bad.csv:1:.*S_max_MPa" "$W/err" || fail "message: $(cat "$W/err")"
    printf 'L_T_nm,n_CL_per_nm,E_GPa,S_max_MPa\n200,0.5,1,x2\n' > "$W/bad.csv"
    "$TN" fit-scaling "$W/bad.csv" 2> "$W/err" && fail "a non-number accepted"
    grep -q "bad.csv:2:.*'x2'" "$W/err" || fail "message: $(cat "$W/err")"
    ;;
assembly)
    # Scaled-down Figure 3.5: fibres of 30 nm (10,10) tubes in a 40 nm box at 0.1 g/cm3, cones of 3 and 45
    # deg, 40 ps at 10,000 K + 20 ps at 300 K: bundles form (<N_B> well above 1 at 3 deg), HOF(3) > HOF(45),
    # <N_B>(3) > <N_B>(45), and the HOF of the aligned fibre drops on relaxation (10-17 % in Section 3.1.2).
    for th in 3 45; do
        "$TN" build fiber --box 40nm,40nm,40nm --density 0.1g/cm3 --length 30nm --theta-max ${th}deg \
            --out "$W/f$th.sample" --seed 4 > /dev/null || fail "build $th"
        "$TN" md "$W/f$th.sample" --init-temp 10000K --temp 10000K --run 8000 --out "$W/h$th.sample" --quiet \
            > /dev/null || fail "anneal $th"
        "$TN" md "$W/h$th.sample" --temp 300K --run 4000 --out "$W/r$th.sample" --quiet > /dev/null || fail "relax $th"
        "$TN" analyze "$W/f$th.sample" --json > "$W/a0_$th.json" || fail "analyze"
        "$TN" analyze "$W/r$th.sample" --json > "$W/a_$th.json" || fail "analyze"
    done
    nb3=$(json_get mean_bundle_size < "$W/a_3.json"); nb45=$(json_get mean_bundle_size < "$W/a_45.json")
    h3=$(json_get hof < "$W/a_3.json"); h45=$(json_get hof < "$W/a_45.json"); h30=$(json_get hof < "$W/a0_3.json")
    echo "fibre 3 deg: <N_B> $nb3, HOF $h30 -> $h3; 45 deg: <N_B> $nb45, HOF $h45"
    awk -v a="$nb3" -v b="$nb45" 'BEGIN { exit !(a > 1.5 && a > b) }' || fail "bundles: <N_B> $nb3 (3 deg), $nb45 (45 deg)"
    awk -v a="$h3" -v b="$h45" 'BEGIN { exit !(a > b) }' || fail "HOF(3 deg) $h3 should exceed HOF(45 deg) $h45"
    awk -v a="$h30" -v b="$h3" 'BEGIN { d = 1 - b / a; exit !(d > 0.05 && d < 0.25) }' || fail "HOF drop $h30 -> $h3"
    ;;
*)
    fail "unknown case"
    ;;
esac
echo "PASS [$CASE]"
