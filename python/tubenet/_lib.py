"""The shared library libtubenet.so through ctypes: where it is, and the signatures of its flat C interface
(src/api/bindings.h)."""
import ctypes
import os

from . import _config

_c_double_p = ctypes.POINTER(ctypes.c_double)
_c_long_p = ctypes.POINTER(ctypes.c_long)
_c_int_p = ctypes.POINTER(ctypes.c_int)

# int (*)(void *ctx, const double *values, int n_values): nonzero stops an md run
CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, _c_double_p, ctypes.c_int)


class SimParams(ctypes.Structure):
    """tn_api_sim_params"""
    _fields_ = [("vdw", ctypes.c_int), ("segment_segment", ctypes.c_int), ("buckling", ctypes.c_int),
                ("dt", ctypes.c_double), ("thermostat", ctypes.c_int), ("temperature", ctypes.c_double),
                ("tau", ctypes.c_double), ("pistons", ctypes.c_int), ("piston_lo", ctypes.c_double),
                ("piston_hi", ctypes.c_double), ("barostat_axes", ctypes.c_uint), ("tau_p", ctypes.c_double),
                ("vdw_every", ctypes.c_int)]


def _library_path():
    path = os.environ.get("TUBENET_LIBRARY") or _config.LIBRARY
    if not os.path.exists(path):
        raise ImportError(f"tubenet: the shared library {path} does not exist (build it with `make build`, or set "
                          "TUBENET_LIBRARY to libtubenet.so)")
    return path


lib = ctypes.CDLL(_library_path())

_SIGNATURES = {
    "tn_last_error": (ctypes.c_char_p, []),
    "tn_status_name": (ctypes.c_char_p, [ctypes.c_int]),
    "tn_api_system_new": (ctypes.c_void_p, []),
    "tn_api_system_free": (None, [ctypes.c_void_p]),
    "tn_api_read": (ctypes.c_int, [ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_double, _c_int_p,
                                   ctypes.c_void_p]),
    "tn_api_write": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]),
    "tn_api_copy": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_void_p]),
    "tn_api_counts": (None, [ctypes.c_void_p, _c_long_p]),
    "tn_api_box": (None, [ctypes.c_void_p, _c_double_p, _c_double_p, _c_int_p, _c_long_p, _c_double_p]),
    "tn_api_tube_type": (None, [ctypes.c_void_p, _c_int_p, _c_int_p, _c_double_p]),
    "tn_api_get_vectors": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, _c_double_p]),
    "tn_api_set_vectors": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_int, _c_double_p]),
    "tn_api_nodes": (None, [ctypes.c_void_p, _c_long_p, _c_long_p, _c_double_p, _c_double_p, _c_int_p]),
    "tn_api_crosslinks": (None, [ctypes.c_void_p, _c_long_p, _c_long_p, _c_double_p, _c_double_p, _c_int_p]),
    "tn_api_build_tube": (ctypes.c_int, [ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                         ctypes.c_double, ctypes.c_void_p]),
    "tn_api_build_dispersed": (ctypes.c_int, [ctypes.c_int, ctypes.c_int, ctypes.c_int, _c_double_p, ctypes.c_double,
                                              ctypes.c_long, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                              ctypes.c_double, ctypes.c_uint64, ctypes.c_void_p, _c_double_p]),
    "tn_api_crosslink": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_uint64, _c_double_p]),
    "tn_api_analysis_names": (ctypes.c_char_p, []),
    "tn_api_analyze": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_double, _c_double_p, _c_double_p]),
    "tn_api_segment_analysis": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_double, _c_int_p, _c_long_p, _c_int_p,
                                               _c_double_p, _c_double_p]),
    "tn_api_sim_default_params": (SimParams, []),
    "tn_api_sim_new": (ctypes.c_void_p, [ctypes.c_void_p, ctypes.POINTER(SimParams), _c_int_p]),
    "tn_api_sim_free": (None, [ctypes.c_void_p]),
    "tn_api_sim_system": (ctypes.c_void_p, [ctypes.c_void_p]),
    "tn_api_sim_velocities": (None, [ctypes.c_void_p, ctypes.c_double, ctypes.c_uint64]),
    "tn_api_thermo_names": (ctypes.c_char_p, []),
    "tn_api_sim_evaluate": (ctypes.c_int, [ctypes.c_void_p, _c_double_p]),
    "tn_api_sim_run": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, CALLBACK, ctypes.c_void_p,
                                      _c_double_p]),
    "tn_api_deform_names": (ctypes.c_char_p, []),
    "tn_api_deform": (ctypes.c_int, [ctypes.c_void_p, ctypes.POINTER(SimParams), ctypes.c_int, ctypes.c_int,
                                     ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                     ctypes.c_double, ctypes.c_double, CALLBACK, ctypes.c_void_p,
                                     ctypes.POINTER(_c_double_p), _c_int_p, _c_double_p]),
    "tn_api_pullout_names": (ctypes.c_char_p, []),
    "tn_api_pullout": (ctypes.c_int, [ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_char_p,
                                      ctypes.c_double, ctypes.c_double, ctypes.c_int, ctypes.c_uint64,
                                      ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                      ctypes.POINTER(SimParams), CALLBACK, ctypes.c_void_p,
                                      ctypes.POINTER(_c_double_p), _c_int_p, _c_double_p]),
    "tn_api_free": (None, [ctypes.c_void_p]),
    "tn_api_threads": (ctypes.c_int, []),
}
for _name, (_restype, _argtypes) in _SIGNATURES.items():
    _f = getattr(lib, _name)
    _f.restype = _restype
    _f.argtypes = _argtypes

# the counts of the value rows (bindings.h)
ANALYSIS_COUNT = 14
THERMO_COUNT = 17
DEFORM_COUNT = 15
DEFORM_SUMMARY_COUNT = 9
PULLOUT_COUNT = 8
PULLOUT_SUMMARY_COUNT = 8
POSITIONS, UNWRAPPED, VELOCITIES, FORCES = 0, 1, 2, 3


class TubenetError(RuntimeError):
    """A library call failed; the message is the library's (it names the file, line and value of bad input)."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


def check(status):
    if status != 0:
        name = lib.tn_status_name(status).decode()
        raise TubenetError(name, lib.tn_last_error().decode())


def names(function):
    return function().decode().split(",")
