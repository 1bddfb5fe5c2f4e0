#!/usr/bin/env bash
# Scaled-down acceptance runs of Chapter 4 (issue 7): (26,0) films 200 nm x 200 nm x 40 nm at 0.1 g/cm3
# (the dissertation's are 2.5 um wide), PL_2 cross-links, S-S bond model, tension at 30 K with the
# modified (affine) approach, clip layers of 25 nm.
#   1. strain rate: one relaxed CN100 sample (0.5 /nm) stretched to 5 % at 1 /ns and 0.5 /ns (40-20x the
#      quasi-static limit of Section 4.1: E differs by 5x), and to 0.5 % at 0.1, 0.05 and 0.025 /ns (the
#      dissertation's rate) for the modulus: the quasi-static check is E at 0.05 vs 0.025 /ns;
#   2. pristine vs cross-linked (CN100 with no CLs, same relaxation);
#   3. dispersed vs continuous network at equal L_T = 150 nm and n_CL = 0.2 /nm, at 1 /ns and 0.1 /ns
#      (to 3 %), with the CL network of each sample (DN: a 30 ps contact stage before the insertion);
#   4. length effect at n_CL = 0.5 /nm: L_T = 60, 100, 150 nm.
# Writes OUT/results.csv (label, L_T_nm, n_CL_per_nm, N_B, E_GPa, S_max_MPa, eps_max, f_b, f_p),
# OUT/scaling.csv (its cross-linked continuous networks at 1 /ns) with `tubenet fit-scaling` of it in
# OUT/scaling.txt, OUT/rate_check.txt and OUT/dn_check.txt. About 4.5 hours on one core of this 2-core
# machine ((26,0) bundles run at ~7e5 node-steps/s); PARTS="rate pristine" and PARTS="dn length" side by
# side take ~2.5 h.
# Usage: examples/chapter4/acceptance_small.sh [OUT (default results/chapter4_small)] [threads (default 1)]
# PARTS="rate pristine dn length" (default: all) selects the parts, e.g. to run two parts side by side.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
tn=${TUBENET:-$here/build/tubenet}
out=${1:-results/chapter4_small}
export OMP_NUM_THREADS=${2:-1}
mkdir -p "$out"
cd "$out"
box=200nm,200nm,40nm
H=40nm
log() { printf '[%s] %s\n' "$(date +%H:%M:%S)" "$*" >&2; }
json_field() { sed -n "s/.*\"$2\": *\([^,}]*\).*/\1/p" "$1" | tr -d '"'; }

# assemble NAME L_T: build, 100 ps at 10,000 K between pistons, 50 ps at 300 K (Section 3.2, Figure 3.6)
assemble() {
    local name=$1 len=$2
    [ -f "$name.assembled.sample" ] && return 0
    log "$name: build ($len tubes) and self-assembly"
    "$tn" build film --chirality 26,0 --box $box --density 0.1g/cm3 --length "$len" --seed 5 --out "$name.initial.sample" --json > "$name.build.json"
    "$tn" md "$name.initial.sample" --init-temp 10000K --temp 10000K --run 20000 --pistons 0,$H --seed 5 \
        --checkpoint "$name.anneal.ckpt" --resume --out "$name.annealed.sample" --quiet --json > "$name.anneal.json"
    "$tn" md "$name.annealed.sample" --temp 300K --run 10000 --pistons 0,$H --out "$name.assembled.sample" --quiet --json > "$name.relax.json"
}

# prepare NAME SAMPLE DENSITY: CLs (or none), 100 ps at 300 K and zero in-plane pressure, 50 ps at 30 K
prepare() {
    local name=$1 in=$2 dens=$3
    [ -f "$name.ready.sample" ] && return 0
    log "$name: cross-links ($dens) and relaxation"
    if [ "$dens" = none ]; then cp "$in" "$name.cl.sample"
    else "$tn" crosslink "$in" --preset PL_2 --density "$dens" --tolerance 1A --seed 3 --out "$name.cl.sample" --json > "$name.cl.json"; fi
    "$tn" md "$name.cl.sample" --temp 300K --barostat xy --run 20000 --out "$name.relaxed.sample" --quiet --json > "$name.relaxcl.json"
    "$tn" md "$name.relaxed.sample" --temp 30K --barostat xy --run 10000 --out "$name.ready.sample" --quiet --json > "$name.cool.json"
}

# stretch NAME RATE TAG L_T n_CL: tension to 5 %, row in results.csv
stretch() {
    local name=$1 rate=$2 tag=$3 len=$4 ncl=$5
    log "$tag: tension at $rate"
    "$tn" deform "$name.ready.sample" --tension --affine --clip 25nm --strain-rate "$rate" --max-strain 0.05 \
        --temperature 30K --csv "$tag.csv" --out "$tag.stretched.sample" --quiet --json > "$tag.json"
    "$tn" analyze "$name.ready.sample" --axis x --out "$tag.structure" --json > "$tag.structure.json"
    printf '%s,%s,%s,%s,%s,%s,%s,%s,%s\n' "$tag" "$len" "$ncl" "$(json_field "$tag.structure.json" mean_bundle_size)" \
        "$(json_field "$tag.json" modulus_GPa)" "$(json_field "$tag.json" strength_MPa)" \
        "$(json_field "$tag.json" strain_at_strength)" "$(json_field "$tag.json" broken_fraction)" \
        "$(json_field "$tag.json" percolating_fraction)" >> results.csv
}

# slow NAME RATE MAX TAG [SAMPLE_STRAIN]: a slow tension (checkpointed, resumable) for the quasi-static modulus
slow() {
    local name=$1 rate=$2 max=$3 tag=$4 every=${5:-1e-4}
    [ -f "$tag.json" ] && [ -s "$tag.json" ] && return 0
    log "$tag: tension at $rate to $max"
    "$tn" deform "$name.ready.sample" --tension --affine --clip 25nm --strain-rate "$rate" --max-strain "$max" \
        --sample-strain "$every" --temperature 30K --csv "$tag.csv" --checkpoint "$tag.ckpt" \
        --checkpoint-every-strain "$(awk -v m="$max" 'BEGIN { print m / 5 }')" --resume --quiet --json > "$tag.json"
}

parts=${PARTS:-rate pristine dn length}
has() { case " $parts " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
[ -f results.csv ] || echo "label,L_T_nm,n_CL_per_nm,N_B,E_GPa,S_max_MPa,eps_max,broken_fraction,percolating_fraction" > results.csv
if has rate || has pristine; then
    assemble cn100 100nm
fi
if has rate; then
    prepare cn100_cl05 cn100.assembled.sample 0.5/nm
    stretch cn100_cl05 1/ns cn100_cl05_rate1 100 0.5
    stretch cn100_cl05 0.5/ns cn100_cl05_rate05 100 0.5
    for r in 0.1 0.05 0.025; do slow cn100_cl05 $r/ns 0.005 cn100_cl05_slow$r; done
    # the control: the same sample held at strain < 0.0002 for 400 ps (its unloaded stress drift)
    slow cn100_cl05 0.0005/ns 0.0002 cn100_cl05_control 1e-5
    { for r in 0.1 0.05 0.025; do printf '%s /ns: E = %s GPa\n' $r "$(json_field "cn100_cl05_slow$r.json" modulus_GPa)"; done
      awk -F, 'NR > 1 { n++; s += $2; q += $2 * $2 } END { printf "control (400 ps at strain < 0.0002): stress %.3f +- %.3f MPa\n", s / n, sqrt(q / n - (s / n)^2) }' \
          cn100_cl05_control.csv; } > rate_check.txt
fi
if has pristine; then
    prepare cn100_pristine cn100.assembled.sample none
    stretch cn100_pristine 1/ns cn100_pristine 100 0
fi
# 3. DN vs CN (Section 4.6) at L_T = 150 nm, n_CL = 0.2 /nm, both from the same initial sample (cn150,
#    seed 5). 100 nm tubes in this 200 nm film cannot make a spanning CL network when dispersed (0.3 contacts
#    within the CL range per tube as built, 1.2 CL partners per tube after the contact stage, no cluster
#    spanning the box); 150 nm tubes after the contact stage: 1.8 partners, 36 % of the mass in clusters
#    spanning x. `tubenet crosslink` / `analyze` print the CL network of each sample (partners per tube,
#    spanning fractions): the numbers that explain the DN-CN difference at this size.
if has dn; then
    assemble cn150 150nm
    prepare cn150_cl02 cn150.assembled.sample 0.2/nm
    stretch cn150_cl02 1/ns cn150_cl02 150 0.2
    slow cn150_cl02 0.1/ns 0.03 cn150_cl02_slow
fi
# DN: CLs into the dispersed sample after a 30 ps contact stage (300 K, pistons: crossing tubes pulled into
# contact, still straight and dispersed), 3 ps bonding stage, 100 ps with pistons, 20 ps free, 50 ps at 30 K
if has dn && [ ! -f dn150_cl02.ready.sample ]; then
    log "dn150: dispersed network"
    "$tn" md cn150.initial.sample --init-temp 300K --temp 300K --run 6000 --pistons 0,$H --seed 5 \
        --out dn150.contact.sample --quiet --json > dn150.contact.json
    "$tn" crosslink dn150.contact.sample --preset PL_2 --density 0.2/nm --tolerance 1A --seed 3 --out dn150.cl.sample --json > dn150.cl.json
    # the CLs between crossing straight tubes release ~5 eV each at first: 3 ps at 2 fs with tau 0.01 ps
    # (without: 1,900 K and 25 % of the CLs broken, or a blow-up at 5 fs)
    "$tn" md dn150.cl.sample --init-temp 300K --temp 300K --tau 0.01ps --dt 2fs --run 1500 --pistons 0,$H --seed 5 \
        --out dn150.bonded.sample --quiet --json > dn150.bonded.json
    "$tn" md dn150.bonded.sample --temp 300K --run 20000 --pistons 0,$H --out dn150.pistons.sample --quiet --json > dn150.pistons.json
    "$tn" md dn150.pistons.sample --temp 300K --barostat xy --run 4000 --out dn150.free.sample --quiet --json > dn150.free.json
    "$tn" md dn150.free.sample --temp 30K --barostat xy --run 10000 --out dn150_cl02.ready.sample --quiet --json > dn150.cool.json
fi
if has dn; then
    stretch dn150_cl02 1/ns dn150_cl02 150 0.2
    slow dn150_cl02 0.1/ns 0.03 dn150_cl02_slow
    for n in cn150_cl02 dn150_cl02; do
        printf '%s at 0.1 /ns: E = %s GPa, S_max = %s MPa at %s\n' $n "$(json_field ${n}_slow.json modulus_GPa)" \
            "$(json_field ${n}_slow.json strength_MPa)" "$(json_field ${n}_slow.json strain_at_strength)"
        "$tn" analyze $n.ready.sample --axis x 2> /dev/null | grep "CL network"
    done > dn_check.txt
fi
if has length; then
    assemble cn60 60nm
    prepare cn60_cl05 cn60.assembled.sample 0.5/nm
    stretch cn60_cl05 1/ns cn60_cl05 60 0.5
    assemble cn150 150nm
    prepare cn150_cl05 cn150.assembled.sample 0.5/nm
    stretch cn150_cl05 1/ns cn150_cl05 150 0.5
fi
# the continuous networks at 1 /ns with CLs: the input of the scaling laws (Eqs. 4.1-4.4; with these few
# rows the four-parameter fits are nearly determined: a check of the pipeline, not of the exponents)
awk -F, 'NR == 1 || ($1 ~ /^cn/ && $3 > 0 && $1 !~ /rate05/)' results.csv > scaling.csv
"$tn" fit-scaling scaling.csv --out scaling > scaling.txt 2>&1 || true
log "done: $out/results.csv, $out/scaling.csv ($out/scaling.txt), $out/rate_check.txt"
cat results.csv
