"""Young's modulus of a (26,0) CNT film against its cross-link density, from Python (Section 4.3 studies
the same dependence at full size: E grows with n_CL as the CL network starts to carry load).

A toy film (that of `make demo`: 150 nm x 150 nm x 12 nm, 100 nm tubes) is built and self-assembled
once; then for each CL density it is cross-linked (PL_2), relaxed at 300 K at zero in-plane pressure,
cooled to 30 K and stretched by 1 % with the modified approach. E is the slope of the stress over
strain 0.001-0.004, S_max the peak stress. At this toy size the stress peaks early (near 0.25 % strain,
where tubes and bundles begin to slide) and E is small and noisy: the trend, not the values, is the
point; the dissertation's films are 17 times wider with 2-10 times longer tubes. Writes
DIR/modulus_vs_crosslinks.csv and, with matplotlib (Debian: python3-matplotlib),
DIR/modulus_vs_crosslinks.png. About 2.5 min on 2 cores; --quick: 2 densities and
half-length stages.

    PYTHONPATH=build/python python3 examples/python/modulus_vs_crosslinks.py results/python
"""
import argparse
import csv
import os
import time

import tubenet

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("out", nargs="?", default="results/python", help="output directory")
parser.add_argument("--densities", default="0,0.25,0.5,1.0", help="CL densities [1/nm], comma-separated")
parser.add_argument("--quick", action="store_true", help="two densities, shorter stages")
parser.add_argument("--seed", type=int, default=1)
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)
densities = [0.0, 0.5] if args.quick else [float(d) for d in args.densities.split(",")]
scale = 0.5 if args.quick else 1.0
start = time.time()


def stage(name):
    print(f"[{time.time() - start:6.1f} s] {name}", flush=True)


# ---- the film, built and self-assembled once (as examples/recipes/demo.ini) ----
stage("build: straight (26,0) tubes dispersed in a 150 nm x 150 nm x 12 nm film")
film = tubenet.build_film((26, 0), box_nm=(150, 150, 12), length_nm=100, density_g_cm3=0.1, seed=args.seed)
print(f"          {film.n_tubes} tubes, {film.n_nodes} nodes, {film.report['density_g_cm3']:.3f} g/cm^3")
stage("self-assembly at 10,000 K between pistons")
with tubenet.Simulation(film, temperature_K=10000, tau_ps=1.0, pistons_nm=(0, 12)) as sim:
    sim.set_velocities(10000, seed=args.seed)
    sim.run(int(6000 * scale), every=1000, callback=lambda r: print(f"          step {r['step']:6d}  "
                                                                        f"T {r['temperature_K']:7.0f} K  "
                                                                        f"U_vdW {r['vdw_eV']:9.1f} eV"))
    sim = tubenet.Simulation(sim.sample, temperature_K=300, pistons_nm=(0, 12))
    sim.run(int(2000 * scale))
    assembled = sim.sample
    sim.close()
structure = assembled.analyze(axis=(1, 0, 0))
print(f"          <N_B> = {structure['mean_bundle_size']:.2f}, <D> = {structure['mean_bundle_diameter_A'] / 10:.2f} nm")

# ---- the sweep ----
rows = []
for n_cl in densities:
    stage(f"n_CL = {n_cl:g} /nm")
    sample = assembled.copy()
    if n_cl > 0:
        report = sample.crosslink(n_cl, preset="PL_2", tolerance_A=1.0, seed=args.seed)
        print(f"          {report['inserted']} CLs ({report['linear_density_per_nm']:.3f} /nm"
              f"{'' if report['reached'] else ', target not reached'})")
    with tubenet.Simulation(sample, temperature_K=300, barostat="xy") as sim:  # as the demo: tau 1 ps, tau_p 10 ps
        sim.run(int(6000 * scale))
        sim2 = tubenet.Simulation(sim.sample, temperature_K=30, barostat="xy")
        sim2.run(int(4000 * scale))
        ready = sim2.sample
        sim2.close()
    network = ready.analyze(axis=(1, 0, 0))
    result = tubenet.deform(ready, "tension", affine=True, strain_rate_per_ns=1.0, max_strain=0.01, clip_nm=15,
                            temperature_K=30)  # E over strain 0.001-0.004, as the dissertation fits it
    s = result["summary"]
    print(f"          E = {s['modulus_GPa']:.4g} GPa, S_max = {s['strength_GPa'] * 1e3:.4g} MPa at strain "
          f"{s['strain_at_strength']:.4f}; CL cluster spanning x: {network['spanning_x']:.2f} of the mass")
    rows.append({"n_cl_per_nm": n_cl, "crosslinks": ready.n_crosslinks, "modulus_GPa": s["modulus_GPa"],
                 "strength_MPa": s["strength_GPa"] * 1e3, "strain_at_strength": s["strain_at_strength"],
                 "spanning_x_fraction": network["spanning_x"], "partners_per_tube": network["partners_per_tube"],
                 "mean_bundle_size": network["mean_bundle_size"]})

path = os.path.join(args.out, "modulus_vs_crosslinks.csv")
with open(path, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print(f"wrote {path}")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("no matplotlib: the plot is skipped (Debian: apt install python3-matplotlib)")
else:
    fig, ax = plt.subplots(figsize=(5.5, 3.8), dpi=120)
    n = [r["n_cl_per_nm"] for r in rows]
    ax.plot(n, [r["modulus_GPa"] for r in rows], "o-", color="tab:blue", label="E")
    ax.set_xlabel("CL density n_CL (1/nm)")
    ax.set_ylabel("Young's modulus E (GPa)", color="tab:blue")
    right = ax.twinx()
    right.plot(n, [r["strength_MPa"] for r in rows], "s--", color="tab:red", label="S_max")
    right.set_ylabel("strength S_max (MPa)", color="tab:red")
    ax.set_title("(26,0) film, 150 nm x 150 nm x 12 nm, 100 nm tubes (toy size)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png = os.path.join(args.out, "modulus_vs_crosslinks.png")
    fig.savefig(png)
    print(f"wrote {png}")
print(f"done in {time.time() - start:.0f} s")
