"""Loading libfragsed.so and declaring its functions (ctypes).

The library is found, in this order, at $FRAGSED_LIBRARY (a path), by the
dynamic loader's search (ctypes.util.find_library: ldconfig's cache,
LD_LIBRARY_PATH), in pkg-config's libdir for fragsed (PKG_CONFIG_PATH), and
in the lib directories of sys.prefix, /usr/local and /usr.  It is loaded
on first use, so fragsed.read_run works without it.
"""

import ctypes
import ctypes.util
import os
import shutil
import subprocess
import sys

from ctypes import (POINTER, Structure, c_char, c_char_p, c_double, c_int, c_int64, c_size_t,
                    c_uint32, c_uint64, c_void_p)

SONAME = "libfragsed.so.0"


class fs_error(Structure):
    _fields_ = [("msg", c_char * 1024)]


class fs_row(Structure):
    _fields_ = [("t", c_int64), ("h", c_double), ("phi", c_double), ("fragments", c_int64),
                ("mean_mass", c_double), ("coordination", c_double),
                ("dust_removed", c_int64), ("chunks_duplicated", c_int64),
                ("redrops", c_int64), ("freezes", c_int64), ("seconds", c_double)]


class fs_summary(Structure):
    _fields_ = [("rows", c_int64), ("h_mean", c_double), ("h_sd", c_double),
                ("phi_mean", c_double), ("phi_sd", c_double), ("fragments_mean", c_double),
                ("coordination_mean", c_double), ("seconds", c_double), ("remedies", c_int64),
                ("redrops", c_int64), ("freezes", c_int64), ("mstar", c_uint32),
                ("dust_removed", c_int64), ("chunks_duplicated", c_int64),
                ("parallel_rounds", c_int64), ("parallel_computed", c_int64),
                ("parallel_recomputed", c_int64), ("deposit_cpu", c_double),
                ("deposit_critical", c_double)]


class fs_model_info(Structure):
    _fields_ = [("name", c_char_p), ("dim", c_int), ("lattice", c_int),
                ("particle_volume", c_double), ("rotation", c_char_p), ("settle", c_char_p),
                ("contact", c_char_p)]


class fs_resume_opts(Structure):
    _fields_ = [("threads", c_int64), ("check", c_int64)]


class fs_deposition_stats(Structure):
    _fields_ = [("n", c_int64), ("h", c_double), ("h0", c_double), ("phi", c_double),
                ("coordination", c_double), ("min_distance", c_double), ("events", c_int64),
                ("redrops", c_int64), ("freezes", c_int64), ("seconds", c_double)]


_MIRRORS = (fs_error, fs_row, fs_summary, fs_model_info, fs_resume_opts, fs_deposition_stats)
E = POINTER(fs_error)
P = c_void_p  # opaque pointers: fs_params *, fs_run *, fs_deposition *

# name: (restype, argtypes)
_SIGNATURES = {
    "fs_version": (c_char_p, []),
    "fs_api_sizeof": (c_size_t, [c_char_p]),
    "fs_params_new": (P, []),
    "fs_params_free": (None, [P]),
    "fs_params_set": (c_int, [P, c_char_p, c_char_p, E]),
    "fs_params_validate": (c_int, [P, E]),
    "fs_run_create": (c_int, [P, POINTER(P), E]),
    "fs_run_resume_with": (c_int, [c_char_p, POINTER(fs_resume_opts), POINTER(P), E]),
    "fs_run_step": (c_int, [P, E]),
    "fs_run_done": (c_int, [P]),
    "fs_run_finish": (c_int, [P, E]),
    "fs_run_checkpoint": (c_int, [P, E]),
    "fs_run_destroy": (None, [P]),
    "fs_run_cycle": (c_int64, [P]),
    "fs_run_rows": (POINTER(fs_row), [P, POINTER(c_int64)]),
    "fs_run_summary": (None, [P, POINTER(fs_summary)]),
    "fs_run_dir": (c_char_p, [P]),
    "fs_run_model": (POINTER(fs_model_info), [P]),
    "fs_run_dim": (c_int, [P]),
    "fs_run_particles": (c_int64, [P]),
    "fs_run_positions": (c_int, [P, POINTER(c_double), c_size_t, E]),
    "fs_run_fragment_count": (c_int64, [P]),
    "fs_run_fragments": (c_int, [P, POINTER(c_int64), c_size_t, POINTER(c_int64), c_size_t, E]),
    "fs_run_histogram": (c_size_t, [P, POINTER(c_uint64), c_size_t]),
    "fs_run_write_packing": (c_int, [P, c_char_p, E]),
    "fs_model_count": (c_size_t, []),
    "fs_model_info_at": (POINTER(fs_model_info), [c_size_t]),
    "fs_deposition_run": (c_int, [c_char_p, c_int, c_int64, c_double, c_uint64, c_double,
                                  POINTER(P), E]),
    "fs_deposition_particles": (c_int64, [P]),
    "fs_deposition_dim": (c_int, [P]),
    "fs_deposition_positions": (c_int, [P, POINTER(c_double), c_size_t, E]),
    "fs_deposition_stats_get": (None, [P, POINTER(fs_deposition_stats)]),
    "fs_deposition_write": (c_int, [P, c_char_p, E]),
    "fs_deposition_destroy": (None, [P]),
}


class LibraryNotFound(ImportError):
    """libfragsed.so could not be found or loaded."""


def _candidates():
    env = os.environ.get("FRAGSED_LIBRARY")
    if env:
        yield env
        return
    found = ctypes.util.find_library("fragsed")
    if found:
        yield found
    yield SONAME  # LD_LIBRARY_PATH and the loader's default directories
    if shutil.which("pkg-config"):
        try:
            libdir = subprocess.run(["pkg-config", "--variable=libdir", "fragsed"],
                                    capture_output=True, text=True, timeout=10).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            libdir = ""
        if libdir:
            yield os.path.join(libdir, SONAME)
    for prefix in (sys.prefix, "/usr/local", "/usr"):
        for lib in ("lib", "lib64", "lib/x86_64-linux-gnu"):
            yield os.path.join(prefix, lib, SONAME)


_lib = None


def lib():
    """The loaded library, with its functions declared (loaded once)."""
    global _lib
    if _lib is not None:
        return _lib
    tried = []
    for path in _candidates():
        try:
            handle = ctypes.CDLL(path)
        except OSError as exc:
            tried.append("%s (%s)" % (path, exc))
            continue
        _declare(handle, path)
        _lib = handle
        return handle
    raise LibraryNotFound(
        "fragsed: cannot load libfragsed.so; install the C library (cmake --install build "
        "--prefix P, then PKG_CONFIG_PATH=P/lib/pkgconfig or LD_LIBRARY_PATH=P/lib) or set "
        "FRAGSED_LIBRARY to its path.  Tried: " + "; ".join(tried))


def _declare(handle, path):
    for name, (res, args) in _SIGNATURES.items():
        try:
            f = getattr(handle, name)
        except AttributeError:
            raise LibraryNotFound("fragsed: %s has no %s: it is older than this module" %
                                  (path, name)) from None
        f.restype = res
        f.argtypes = args
    for m in _MIRRORS:
        size = handle.fs_api_sizeof(m.__name__.encode())
        if size != ctypes.sizeof(m):
            raise LibraryNotFound("fragsed: %s: struct %s is %d bytes, this module expects %d; "
                                  "the module and the library are of different versions" %
                                  (path, m.__name__, size, ctypes.sizeof(m)))
    handle.fragsed_path = path
