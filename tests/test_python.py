"""The Python package (python/tubenet over libtubenet.so) against the command line on the same files:
a sample's round trip, its energies and forces (and the forces against finite differences of the
energy), an NVE run with its callback and a stop from it, the builders, CL insertion, the analyses,
a tension test against `tubenet deform`, a pullout, bad input raising with the library's message, and
the package imported after `cmake --install`.
Usage: test_python.py TUBENET BUILD_DIR SOURCE_DIR PY_INSTALL_DIR (PYTHONPATH: BUILD_DIR/python; PY_INSTALL_DIR:
where `cmake --install` puts the package below the prefix)."""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

import tubenet

TN, BUILD, SOURCE, PY_INSTALL = sys.argv[1:5]
SAMPLE = os.path.join(SOURCE, "tests", "data", "vdw_film_cl.sample")
failures = 0


def check(ok, message):
    global failures
    if not ok:
        failures += 1
        print("FAIL:", message)


def cli_json(*args):
    out = subprocess.run([TN, *args, "--json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def close(a, b, rel, what):
    check(abs(a - b) <= rel * max(abs(a), abs(b), 1e-300), f"{what}: {a!r} vs {b!r} (relative tolerance {rel})")


tmp = tempfile.mkdtemp(prefix="tn_python_")

# ---- a sample: its contents and round trip ----
s = tubenet.load(SAMPLE)
check((s.n_nodes, s.n_tubes, s.n_crosslinks) == (1176, 56, 1120), f"counts {s!r}")
check(s.chirality == (10, 10) and abs(s.radius_A - 6.78478) < 1e-4, f"tube type {s.chirality} R {s.radius_A}")
box = s.box
check(box["periodic"] == [True, True, False] and box["hi_A"][0] == 600.0, f"box {box}")
path = os.path.join(tmp, "copy.sample")
s.save(path)
r = tubenet.load(path)
check(np.array_equal(r.positions, s.positions) and np.array_equal(r.velocities, s.velocities), "round trip of positions")
check(r.crosslinks()["segment1"].tolist() == s.crosslinks()["segment1"].tolist(), "round trip of the CLs")
nodes = s.nodes()
per_tube = np.bincount(nodes["tube"])
check(nodes["tube"].max() == 55 and per_tube.sum() == 1176 and (nodes["mass_amu"] > 0).all() and
      all(nodes["index_in_tube"][nodes["tube"] == t].max() == per_tube[t] - 1 for t in range(56)), "node arrays")

# ---- energies and forces: the command's, and finite differences ----
with tubenet.Simulation(s, buckling=True) as sim:
    e = sim.energy()
    ref = cli_json("energy", SAMPLE)
    for k in ("stretch_eV", "bend_eV", "vdw_eV", "crosslink_eV"):
        close(e[k], ref[k], 1e-10, f"energy {k} against `tubenet energy` (its 12 digits)")
    f = sim.forces()
    check(f.shape == (1176, 3) and np.isfinite(f).all(), "forces")
    fd_worst = 0.0
    for i, a in ((10, 0), (500, 1), (900, 2)):  # -dE/dx by central differences, h = 1e-4 A
        h, fd = 1e-4, 0.0
        for sign in (1, -1):
            probe = s.copy()
            x = probe.positions
            x[i, a] += sign * h
            probe.positions = x
            with tubenet.Simulation(probe) as p:
                fd -= sign * p.energy()["potential_eV"] / (2 * h)
        fd_worst = max(fd_worst, abs(fd - f[i, a]) / max(1.0, abs(f[i, a])))
    check(fd_worst < 1e-5, f"forces against finite differences of the energy: {fd_worst:.2g}")
print(f"energies equal to `tubenet energy`; forces against finite differences {fd_worst:.2g}")

# ---- NVE with a callback; a stop from it ----
with tubenet.Simulation(s, dt_fs=2.0) as sim:
    rows = []
    last = sim.run(300, every=50, callback=lambda row: rows.append(row))
    steps = [row["step"] for row in rows]
    check(steps == [7550, 7600, 7650, 7700, 7750, 7800] and last["step"] == 7800, f"callback steps {steps}")
    drift = abs(rows[-1]["total_eV"] - rows[0]["total_eV"]) / abs(rows[0]["kinetic_eV"])
    check(drift < 1e-3, f"NVE drift {drift:.2g} of the kinetic energy over 250 steps")
    stop = sim.run(300, every=20, callback=lambda row: row["step"] >= 7840)
    check(stop["step"] == 7840, f"stopped at {stop['step']} (7840 expected)")
    moved = sim.sample
    check(moved.box["step"] == 7840 and not np.array_equal(moved.positions, s.positions), "the state after the run")
print(f"NVE 2 fs: total energy drift {drift:.2g} of the kinetic energy over 250 steps")

# ---- multiple time stepping: the run of `tubenet md --vdw-every 2` ----
with tubenet.Simulation(s, dt_fs=4.0, vdw_every=2) as sim:
    last = sim.run(100, every=50)
ref = cli_json("md", SAMPLE, "--run", "100", "--dt", "4fs", "--vdw-every", "2", "--thermo-every", "50", "--quiet")
close(last["total_eV"], ref["total_eV"], 1e-9, "vdw_every=2 against `tubenet md --vdw-every 2`")
with tubenet.Simulation(s, dt_fs=4.0) as sim:
    plain = sim.run(100, every=50)
check(plain["total_eV"] != last["total_eV"], "vdw_every=2 ran the plain integrator")
try:
    tubenet.Simulation(s, vdw_every=17)
    check(False, "vdw_every=17 accepted")
except ValueError:
    pass

# ---- builders, CLs, analyses ----
tube = tubenet.build_tube((10, 10), length_nm=20, segment_nm=1.0)
check(tube.n_nodes == 21 and tube.n_tubes == 1, f"tube {tube!r}")
film = tubenet.build_film((10, 10), box_nm=(60, 60, 8), length_nm=30, density_g_cm3=0.15, seed=2)
check(film.report["reached"] and abs(film.report["density_g_cm3"] - 0.15) < 0.01, f"film {film.report}")
cl = film.crosslink(0.3, preset="SS_10_10", tolerance_A=2.0, seed=3)
check(cl["reached"] and cl["inserted"] == film.n_crosslinks > 100, f"CLs {cl}")
fiber = tubenet.build_fiber((10, 10), box_nm=(50, 50, 50), length_nm=30, n_tubes=20, theta_max_deg=5)
check(fiber.n_tubes == 20, f"fiber {fiber!r}")
a = s.analyze()
ref = cli_json("analyze", SAMPLE)
close(a["mean_bundle_size"], ref["mean_bundle_size"], 1e-10, "<N_B> against `tubenet analyze` (12 digits)")
close(a["hof"], ref["hof"], 1e-10, "HOF against `tubenet analyze` (12 digits)")
seg = s.segment_analysis()
close(float(seg["bundle_size"].mean()), a["mean_bundle_size"], 1e-12, "per-segment N_B")

# ---- a tension test: the curve of `tubenet deform` ----
args = dict(mode="tension", affine=True, strain_rate_per_ns=20, max_strain=0.002, clip_nm=5, temperature_K=30)
points = []
res = tubenet.deform(s, callback=points.append, **args)
csv = os.path.join(tmp, "t.csv")
subprocess.run([TN, "deform", SAMPLE, "--tension", "--affine", "--strain-rate", "20/ns", "--max-strain", "0.002",
                "--clip", "5nm", "--temperature", "30K", "--csv", csv, "--quiet", "--map-cell", "0"], check=True,
               capture_output=True)
table = np.genfromtxt(csv, delimiter=",", names=True)
curve = res["curve"]
check(len(points) == len(curve["strain"]) - 1 == len(table) - 1, f"{len(points)} callbacks, {len(table)} CSV rows")
worst = np.abs(curve["stress_GPa"] * 1e3 - table["stress_MPa"]).max() / np.abs(table["stress_MPa"]).max()
check(worst < 1e-6, f"deform stress against `tubenet deform`: {worst:.2g}")
check(res["summary"]["cut_segments"] == 17 and res["summary"]["modulus_GPa"] > 0, f"summary {res['summary']}")
print(f"deform: {len(points)} points, stress equal to the command's to {worst:.2g}, E = "
      f"{res['summary']['modulus_GPa']:.4g} GPa")

# ---- pullout ----
po = tubenet.pullout(chirality=(10, 10), length_nm=12, segment_nm=1, preset="SS_10_10", distance_A=0.1, relax_ps=0.2)
sm = po["summary"]
check(len(po["curve"]["dz_A"]) == 11 and 0 < sm["relaxed_gap_A"] < sm["delta_h0_A"] and sm["S_p_max_GPa"] > 0,
      f"pullout {sm}")

# ---- bad input: the library's message, no crash ----
try:
    tubenet.load(os.path.join(tmp, "missing.sample"))
    check(False, "a missing file must raise")
except tubenet.TubenetError as err:
    check("missing.sample" in str(err), f"message names the file: {err}")
try:
    s.positions = np.zeros((3, 3))
    check(False, "a wrong shape must raise")
except ValueError:
    pass
bad = s.positions
bad[0, 0] = np.nan
try:
    s.positions = bad
    check(False, "NaN positions must raise")
except tubenet.TubenetError as err:
    check("not finite" in str(err), f"NaN message: {err}")

# ---- installed: import from the installed tree ----
prefix = os.path.join(tmp, "prefix")
subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], check=True, capture_output=True)
env = dict(os.environ, PYTHONPATH=os.path.join(prefix, PY_INSTALL))
env.pop("TUBENET_LIBRARY", None)
out = subprocess.run([sys.executable, "-c", "import tubenet, sys; s = tubenet.load(sys.argv[1]); "
                      "print(tubenet.__file__, tubenet._lib._library_path(), s.n_nodes)", SAMPLE],
                     capture_output=True, text=True, env=env, cwd=tmp)
check(out.returncode == 0 and prefix in out.stdout and out.stdout.split()[-1] == "1176",
      f"installed package: {out.stdout} {out.stderr}")

print(f"test_python: {failures} failed")
sys.exit(1 if failures else 0)
