"""tubenet from Python: mesoscopic simulation of carbon-nanotube films, fibres and bundles with the
tubular vdW potential and the cross-link effective bond model.

The package drives the shared library libtubenet.so (the same code as the `tubenet` command) through
ctypes. Arrays are numpy arrays in the library's units, those of LAMMPS "metal": positions in A,
velocities in A/ps, forces in eV/A, masses in amu. Arguments carry their unit in their name
(length_nm, temperature_K, strain_rate_per_ns, ...), and so do the keys of the dicts returned
(stress_GPa, vdw_eV, dz_A, ...).

    import tubenet
    film = tubenet.build_film((10, 10), box_nm=(100, 100, 10), density_g_cm3=0.2, length_nm=50, seed=2)
    film.crosslink(density_per_nm=0.5, preset="SS_10_10")
    print(film.analyze()["mean_bundle_size"])
    sim = tubenet.Simulation(film, temperature_K=300)
    sim.run(1000, every=100, callback=lambda row: print(row["step"], row["total_eV"]))
    result = tubenet.deform(sim.sample, "tension", affine=True, max_strain=0.01, clip_nm=10)
"""
import ctypes

import numpy as np

from . import _lib
from ._lib import TubenetError, check, lib

__all__ = ["Sample", "Simulation", "TubenetError", "build_tube", "build_film", "build_fiber", "load", "deform",
           "pullout", "threads"]
__version__ = "0.1.0"

_ANALYSIS_NAMES = _lib.names(lib.tn_api_analysis_names)
_THERMO_NAMES = _lib.names(lib.tn_api_thermo_names)
_DEFORM_NAMES = _lib.names(lib.tn_api_deform_names)
_PULLOUT_NAMES = _lib.names(lib.tn_api_pullout_names)
_AXES = {"x": 0, "y": 1, "z": 2, 0: 0, 1: 1, 2: 2}


def _doubles(array):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _row_dict(names, values):
    return {name: (int(v) if name in ("step", "buckled_nodes", "broken_crosslinks", "crosslinks") else float(v))
            for name, v in zip(names, values)}


def _vectors(handle, which):
    """(n_nodes, 3) node vectors of a system handle"""
    counts = (ctypes.c_long * 6)()
    lib.tn_api_counts(handle, counts)
    out = np.zeros((counts[0], 3))
    check(lib.tn_api_get_vectors(handle, which, _doubles(out)))
    return out


def threads():
    """The number of OpenMP threads the library uses (OMP_NUM_THREADS)."""
    return lib.tn_api_threads()


class Sample:
    """A sample: tubes as chains of nodes, their cross-links, the box. Made by load() or the builders."""

    def __init__(self, handle=None):
        self._h = handle if handle is not None else lib.tn_api_system_new()
        if not self._h:
            raise MemoryError("tubenet: no memory for a sample")

    def __del__(self):
        if getattr(self, "_h", None):
            lib.tn_api_system_free(self._h)
            self._h = None

    # ---- files ----
    @classmethod
    def load(cls, path, chirality=None, segment_length_nm=None, periodic=""):
        """A tubenet sample file, or a LAMMPS data file with chirality=(n, m) (periodic: e.g. "xy")."""
        s = cls()
        n1, n2 = chirality if chirality else (0, 0)
        flags = (ctypes.c_int * 3)(*[int(a in periodic) for a in "xyz"])
        seg = segment_length_nm * 10.0 if segment_length_nm else 0.0
        check(lib.tn_api_read(str(path).encode(), n1, n2, seg, flags, s._h))
        return s

    def save(self, path):
        """Writes a tubenet sample (atomically, full precision)."""
        check(lib.tn_api_write(self._h, str(path).encode(), 0, None))

    def save_lammps(self, path, input_script=None):
        """Writes a LAMMPS data file (and, with input_script, a LAMMPS input with the mesocnt styles)."""
        check(lib.tn_api_write(self._h, str(path).encode(), 1, str(input_script).encode() if input_script else None))

    def copy(self):
        c = Sample()
        check(lib.tn_api_copy(self._h, c._h))
        return c

    # ---- what it holds ----
    def _counts(self):
        c = (ctypes.c_long * 6)()
        lib.tn_api_counts(self._h, c)
        return list(c)

    def _count(index, doc):  # noqa: N805 -- a property factory used in the class body
        return property(lambda self: self._counts()[index], doc=doc)

    n_nodes = _count(0, "nodes")
    n_tubes = _count(1, "tubes")
    n_crosslinks = _count(2, "CLs, intact and broken")
    n_broken_crosslinks = _count(3, "broken CLs")
    n_buckled = _count(4, "buckled nodes")
    del _count

    @property
    def box(self):
        """dict: lo_A, hi_A (corners), periodic (3 flags), step, time_ps"""
        lo, hi, per = (ctypes.c_double * 3)(), (ctypes.c_double * 3)(), (ctypes.c_int * 3)()
        step, time = ctypes.c_long(), ctypes.c_double()
        lib.tn_api_box(self._h, lo, hi, per, ctypes.byref(step), ctypes.byref(time))
        return {"lo_A": np.array(lo[:]), "hi_A": np.array(hi[:]), "periodic": [bool(p) for p in per],
                "step": step.value, "time_ps": time.value}

    @property
    def chirality(self):
        n1, n2, r = ctypes.c_int(), ctypes.c_int(), ctypes.c_double()
        lib.tn_api_tube_type(self._h, ctypes.byref(n1), ctypes.byref(n2), ctypes.byref(r))
        return (n1.value, n2.value)

    @property
    def radius_A(self):
        n1, n2, r = ctypes.c_int(), ctypes.c_int(), ctypes.c_double()
        lib.tn_api_tube_type(self._h, ctypes.byref(n1), ctypes.byref(n2), ctypes.byref(r))
        return r.value

    def _set_vectors(self, which, values):
        v = np.ascontiguousarray(values, dtype=np.float64)
        if v.shape != (self.n_nodes, 3):
            raise ValueError(f"tubenet: expected an array of shape ({self.n_nodes}, 3), got {v.shape}")
        check(lib.tn_api_set_vectors(self._h, which, _doubles(v)))

    def _vector(which, doc, settable=False):  # noqa: N805 -- a property factory used in the class body
        def set_(self, values):
            self._set_vectors(which, values)
        return property(lambda self: _vectors(self._h, which), set_ if settable else None, doc=doc)

    positions = _vector(_lib.POSITIONS, "(n_nodes, 3) positions in the box [A] (a copy; assign to move the nodes)", True)
    unwrapped_positions = _vector(_lib.UNWRAPPED, "(n_nodes, 3) positions with the periodic images undone [A]")
    velocities = _vector(_lib.VELOCITIES, "(n_nodes, 3) velocities [A/ps] (a copy; assignable)", True)
    forces = _vector(_lib.FORCES, "(n_nodes, 3) forces of the last evaluation [eV/A] (Simulation.forces evaluates them)")
    del _vector

    def nodes(self):
        """dict of per-node arrays: tube, index_in_tube, mass_amu, rest_length_A (of the segment starting
        there; 0 at an open tube's end), buckled"""
        n = self.n_nodes
        tube, k = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        mass, l0, buckled = np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int32)
        lp = ctypes.POINTER(ctypes.c_long)
        lib.tn_api_nodes(self._h, tube.ctypes.data_as(lp), k.ctypes.data_as(lp), _doubles(mass), _doubles(l0),
                         buckled.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return {"tube": tube, "index_in_tube": k, "mass_amu": mass, "rest_length_A": l0, "buckled": buckled.astype(bool)}

    def crosslinks(self):
        """dict of per-CL arrays: segment1, segment2 (first node of each segment), t1, t2, broken"""
        m = self.n_crosslinks
        s1, s2 = np.zeros(m, dtype=np.int64), np.zeros(m, dtype=np.int64)
        t1, t2, broken = np.zeros(m), np.zeros(m), np.zeros(m, dtype=np.int32)
        lp = ctypes.POINTER(ctypes.c_long)
        if m:
            lib.tn_api_crosslinks(self._h, s1.ctypes.data_as(lp), s2.ctypes.data_as(lp), _doubles(t1), _doubles(t2),
                                  broken.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return {"segment1": s1, "segment2": s2, "t1": t1, "t2": t2, "broken": broken.astype(bool)}

    # ---- cross-links and analyses ----
    def crosslink(self, density_per_nm, preset="SS_10_10", tolerance_A=0.5, seed=1):
        """Inserts CLs of a parameter preset at the vdW gap (within tolerance) at density_per_nm CL ends per
        nm of tube. Returns target, inserted, linear_density_per_nm, reached."""
        r = (ctypes.c_double * 4)()
        check(lib.tn_api_crosslink(self._h, preset.encode(), density_per_nm / 10.0, tolerance_A, seed, r))
        return {"target": int(r[0]), "inserted": int(r[1]), "linear_density_per_nm": r[2] * 10.0, "reached": bool(r[3])}

    def analyze(self, axis=(0.0, 0.0, 1.0), gap_A=None):
        """The structure (Chapter 3: <N_B>, <D>, HOF about axis, tilt, tortuosity, density) and the CL
        network (partners per tube, linked fraction, largest cluster, spanning fractions)."""
        out = np.zeros(_lib.ANALYSIS_COUNT)
        ax = (ctypes.c_double * 3)(*axis)
        check(lib.tn_api_analyze(self._h, gap_A or 0.0, ax, _doubles(out)))
        return {name: float(v) for name, v in zip(_ANALYSIS_NAMES, out)}

    def segment_analysis(self, gap_A=None):
        """Per segment: node (its first node), bundle_size N_B, tilt_deg, strain"""
        n = ctypes.c_int(0)
        check(lib.tn_api_segment_analysis(self._h, gap_A or 0.0, ctypes.byref(n), None, None, None, None))
        node, nb = np.zeros(n.value, dtype=np.int64), np.zeros(n.value, dtype=np.int32)
        tilt, strain = np.zeros(n.value), np.zeros(n.value)
        check(lib.tn_api_segment_analysis(self._h, gap_A or 0.0, ctypes.byref(n),
                                          node.ctypes.data_as(ctypes.POINTER(ctypes.c_long)),
                                          nb.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), _doubles(tilt),
                                          _doubles(strain)))
        return {"node": node, "bundle_size": nb, "tilt_deg": tilt, "strain": strain}

    def __repr__(self):
        return (f"<tubenet.Sample {self.chirality} tubes: {self.n_tubes} tubes, {self.n_nodes} nodes, "
                f"{self.n_crosslinks} CLs>")


def load(path, chirality=None, segment_length_nm=None, periodic=""):
    """Sample.load"""
    return Sample.load(path, chirality, segment_length_nm, periodic)


def build_tube(chirality, length_nm, segment_nm=2.0, bend_deg=0.0):
    """One tube, straight or bent along an arc by bend_deg in all."""
    s = Sample()
    check(lib.tn_api_build_tube(chirality[0], chirality[1], length_nm * 10.0, segment_nm * 10.0,
                                np.radians(bend_deg), s._h))
    return s


def _dispersed(film, chirality, box_nm, density_g_cm3, n_tubes, length_nm, segment_nm, theta_max_deg, min_gap_A, seed):
    if (density_g_cm3 is None) == (n_tubes is None):
        raise ValueError("tubenet: give one of density_g_cm3 or n_tubes")
    s = Sample()
    box = (ctypes.c_double * 3)(*[10.0 * b for b in box_nm])
    r = (ctypes.c_double * 4)()
    check(lib.tn_api_build_dispersed(film, chirality[0], chirality[1], box, density_g_cm3 or 0.0, n_tubes or 0,
                                     length_nm * 10.0, segment_nm * 10.0, np.radians(theta_max_deg), min_gap_A, seed,
                                     s._h, r))
    s.report = {"tubes": int(r[0]), "density_g_cm3": r[1], "mean_length_nm": r[2] / 10.0, "reached": bool(r[3])}
    return s


def build_film(chirality, box_nm, length_nm, density_g_cm3=None, n_tubes=None, segment_nm=2.0, min_gap_A=3.0, seed=1):
    """Straight tubes dispersed in the x-y plane of a film (periodic x-y, box_nm[2] thick), Section 3.2.
    The builder's report is in .report."""
    return _dispersed(1, chirality, box_nm, density_g_cm3, n_tubes, length_nm, segment_nm, 0.0, min_gap_A, seed)


def build_fiber(chirality, box_nm, length_nm, density_g_cm3=None, n_tubes=None, theta_max_deg=10.0, segment_nm=2.0,
                min_gap_A=3.0, seed=1):
    """Straight tubes in a cone of half-angle theta_max_deg about z, periodic (Section 3.1.1)."""
    return _dispersed(0, chirality, box_nm, density_g_cm3, n_tubes, length_nm, segment_nm, theta_max_deg, min_gap_A,
                      seed)


def _params(vdw=True, vdw_mode="chain", buckling=True, dt_fs=None, temperature_K=None, tau_ps=1.0, pistons_nm=None,
            barostat="", tau_p_ps=10.0, vdw_every=1):
    if vdw_mode not in ("chain", "segment"):
        raise ValueError("tubenet: vdw_mode is 'chain' or 'segment'")
    if any(a not in "xyz" for a in barostat):
        raise ValueError("tubenet: barostat axes are a subset of 'xyz'")
    p = lib.tn_api_sim_default_params()
    p.vdw, p.segment_segment, p.buckling = int(bool(vdw)), int(vdw_mode == "segment"), int(bool(buckling))
    p.dt = dt_fs * 1e-3 if dt_fs else 0.0
    p.thermostat = int(temperature_K is not None)
    p.temperature = temperature_K if temperature_K is not None else 0.0
    p.tau = tau_ps
    if pistons_nm is not None:
        p.pistons, p.piston_lo, p.piston_hi = 1, pistons_nm[0] * 10.0, pistons_nm[1] * 10.0
    p.barostat_axes = sum(1 << "xyz".index(a) for a in set(barostat))
    p.tau_p = tau_p_ps
    if int(vdw_every) != vdw_every or not 1 <= vdw_every <= 16:
        raise ValueError("tubenet: vdw_every is an integer from 1 to 16")
    p.vdw_every = int(vdw_every)
    return p


class _Callback:
    """A Python function behind a C callback; an exception in it stops what can stop and is raised after."""

    def __init__(self, function, names):
        self.function, self.names, self.error = function, names, None
        self.c = _lib.CALLBACK(self._call) if function else _lib.CALLBACK()

    def _call(self, ctx, values, n):
        try:
            return 1 if self.function(_row_dict(self.names, values[:n])) else 0
        except BaseException as e:  # noqa: B902 -- handed to the caller after the C call returns
            self.error = e
            return 1

    def reraise(self):
        if self.error is not None:
            raise self.error


class Simulation:
    """A sample with its force field, neighbour list and integrator (the library's simulation context).
    temperature_K: a Berendsen thermostat at that temperature (coupling tau_ps); None: NVE. dt_fs None:
    the recommended step for the segment length. vdw_mode: 'chain' (segment-chain form) or 'segment'.
    pistons_nm=(lo, hi): walls bounding a film in z (its self-assembly); barostat: the axes ('xy') of a
    Berendsen barostat to zero pressure (coupling tau_p_ps). vdw_every=K: the tubular term every K steps with
    K times its impulse (multiple time stepping, docs/model.md; log at multiples of K)."""

    def __init__(self, sample, vdw=True, vdw_mode="chain", buckling=True, dt_fs=None, temperature_K=None, tau_ps=1.0,
                 pistons_nm=None, barostat="", tau_p_ps=10.0, vdw_every=1):
        status = ctypes.c_int(0)
        p = _params(vdw, vdw_mode, buckling, dt_fs, temperature_K, tau_ps, pistons_nm, barostat, tau_p_ps, vdw_every)
        self._h = lib.tn_api_sim_new(sample._h, ctypes.byref(p), ctypes.byref(status))
        check(status.value)

    def close(self):
        if getattr(self, "_h", None):
            lib.tn_api_sim_free(self._h)
            self._h = None

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def sample(self):
        """A copy of the current state as a Sample."""
        c = Sample()
        check(lib.tn_api_copy(lib.tn_api_sim_system(self._h), c._h))
        return c

    def set_velocities(self, temperature_K, seed=1):
        """Maxwell-Boltzmann velocities at temperature_K, zero total momentum."""
        lib.tn_api_sim_velocities(self._h, temperature_K, seed)

    def evaluate(self):
        """Forces and energies of the current state: the thermo dict (step, time_ps, temperature_K,
        kinetic_eV, stretch_eV, bend_eV, vdw_eV, crosslink_eV, wall_eV, potential_eV, total_eV,
        pxx/pyy/pzz_GPa, buckled_nodes, broken_crosslinks, crosslinks)."""
        v = np.zeros(_lib.THERMO_COUNT)
        check(lib.tn_api_sim_evaluate(self._h, _doubles(v)))
        return _row_dict(_THERMO_NAMES, v)

    def energy(self):
        """The energies by term and their sum [eV] of the current state."""
        row = self.evaluate()
        return {k: row[k] for k in ("stretch_eV", "bend_eV", "vdw_eV", "crosslink_eV", "wall_eV", "potential_eV")}

    def forces(self):
        """(n_nodes, 3) forces of the current state [eV/A] (evaluated here)."""
        self.evaluate()
        return _vectors(lib.tn_api_sim_system(self._h), _lib.FORCES)

    @property
    def positions(self):
        """(n_nodes, 3) current positions in the box [A]."""
        return _vectors(lib.tn_api_sim_system(self._h), _lib.POSITIONS)

    def run(self, steps, every=100, callback=None):
        """steps of velocity Verlet. callback(thermo dict) after every `every` steps and the last; a true
        return value stops the run there. Returns the thermo dict of the last step."""
        cb = _Callback(callback, _THERMO_NAMES)
        v = np.zeros(_lib.THERMO_COUNT)
        status = lib.tn_api_sim_run(self._h, steps, every, cb.c, None, _doubles(v))
        cb.reraise()
        check(status)
        return _row_dict(_THERMO_NAMES, v)


def _curve(names, pointer, n, count):
    data = np.ctypeslib.as_array(pointer, shape=(n, count)).copy() if n else np.zeros((0, count))
    lib.tn_api_free(pointer)
    return {name: data[:, k] for k, name in enumerate(names)}


def deform(sample, mode="tension", axis="x", affine=False, strain_rate_per_ns=0.025, max_strain=0.05, clip_nm=50.0,
           sample_strain=1e-4, temperature_K=30.0, tau_ps=1.0, dt_fs=None, fit=(0.001, 0.004), callback=None,
           vdw=True, vdw_mode="chain", buckling=True):
    """Quasi-static tension or compression with clip layers (Section 4.1); periodicity along the axis is
    released first. callback(point dict) after each curve point. Returns {"curve": dict of arrays
    (strain, stress_GPa, energies, broken_fraction, percolating_fraction, mean_bundle_size, ...),
    "summary": modulus_GPa, strength_GPa, strain_at_strength, elastic_limit, broken_fraction,
    percolating_fraction, cut_segments, area_nm2, length_nm}."""
    if mode not in ("tension", "compression"):
        raise ValueError("tubenet: mode is 'tension' or 'compression'")
    p = _params(vdw, vdw_mode, buckling, dt_fs, temperature_K, tau_ps)
    cb = _Callback(callback, _DEFORM_NAMES)
    pointer, n = ctypes.POINTER(ctypes.c_double)(), ctypes.c_int(0)
    summary = np.zeros(_lib.DEFORM_SUMMARY_COUNT)
    status = lib.tn_api_deform(sample._h, ctypes.byref(p), _AXES[axis], int(mode == "compression"), int(bool(affine)),
                               strain_rate_per_ns * 1e-3, max_strain, clip_nm * 10.0, sample_strain, fit[0], fit[1],
                               cb.c, None, ctypes.byref(pointer), ctypes.byref(n), _doubles(summary))
    cb.reraise()
    check(status)
    s = summary
    return {"curve": _curve(_DEFORM_NAMES, pointer, n.value, _lib.DEFORM_COUNT),
            "summary": {"modulus_GPa": s[0], "strength_GPa": s[1], "strain_at_strength": s[2], "elastic_limit": s[3],
                        "broken_fraction": s[4], "percolating_fraction": s[5], "cut_segments": int(s[6]),
                        "area_nm2": s[7] / 100.0, "length_nm": s[8] / 10.0}}


def pullout(chirality=(26, 0), length_nm=12.0, segment_nm=2.0, preset="PH_2", n0_per_A=0.3, n1_per_A=0.3,
            random=False, seed=1, velocity_m_s=1.0, distance_A=8.0, relax_ps=20.0, sample_dz_A=0.01,
            temperature_K=1.0, dt_fs=None, callback=None):
    """The pullout test of the central tube of a cross-linked seven-tube bundle (Sections 2.2.1, 2.2.5).
    callback(point dict) after each point. Returns {"curve": dz_A, stress_GPa, force_eV_A,
    broken_fraction, gap_A, time_ps, temperature_K, potential_eV; "summary": E_p_GPa, E_p_at_zero_GPa,
    S_p_max_GPa, dz_max_A, broken_fraction, relaxed_gap_A, delta_h0_A, A_p_A2}."""
    p = _params(True, "chain", True, dt_fs, temperature_K, 1.0)
    cb = _Callback(callback, _PULLOUT_NAMES)
    pointer, n = ctypes.POINTER(ctypes.c_double)(), ctypes.c_int(0)
    summary = np.zeros(_lib.PULLOUT_SUMMARY_COUNT)
    status = lib.tn_api_pullout(chirality[0], chirality[1], length_nm * 10.0, segment_nm * 10.0, preset.encode(),
                                n0_per_A, n1_per_A, int(bool(random)), seed, velocity_m_s * 0.01, distance_A, relax_ps,
                                sample_dz_A, ctypes.byref(p), cb.c, None, ctypes.byref(pointer), ctypes.byref(n),
                                _doubles(summary))
    cb.reraise()
    check(status)
    s = summary
    return {"curve": _curve(_PULLOUT_NAMES, pointer, n.value, _lib.PULLOUT_COUNT),
            "summary": {"E_p_GPa": s[0], "E_p_at_zero_GPa": s[1], "S_p_max_GPa": s[2], "dz_max_A": s[3],
                        "broken_fraction": s[4], "relaxed_gap_A": s[5], "delta_h0_A": s[6], "A_p_A2": s[7]}}
