"""fragsed: fragmentation-sedimentation cycles of cohesive powder packings.

The Python interface to libfragsed (the C library of the fragsed command):

    import fragsed
    r = fragsed.Run(model="lattice2d", L=512, ell=16, N=500000, cycles=100, seed=1)
    r.step(10)                  # ten cycles
    r.rows["h"]                 # cycles.csv so far (a pandas DataFrame with pandas)
    r.positions                 # N x D array of the current packing
    r.fragments()               # the fragments of its cut (particle indices)
    r.histogram()               # fragment sizes accumulated in the steady state
    r.run()                     # the remaining cycles, then the final files

Same parameters and seed give the same numbers as `fragsed run`, bit for bit:
both are the same library writing the same run directory.  fragsed.read_run
reads any run directory; fragsed.deposit runs a sequential deposition.
"""

import ctypes
import operator
import os
import shutil
import tempfile

import numpy as np

from . import _lib
from ._errors import Error, ParameterError, raise_for
from ._io import Packing, RunDirectory, read_params, read_run, table
from ._lib import LibraryNotFound

__version__ = "0.1.0"
__all__ = ["Run", "Fragments", "Deposition", "deposit", "read_run", "models", "library_version",
           "Error", "ParameterError", "LibraryNotFound", "RunDirectory", "Packing"]


def _err():
    return _lib.fs_error()


def library_version():
    """The version of the loaded libfragsed."""
    return _lib.lib().fs_version().decode()


def _info(p):
    i = p.contents
    return {"name": i.name.decode(), "dim": i.dim, "lattice": bool(i.lattice),
            "particle_volume": i.particle_volume, "rotation": i.rotation.decode(),
            "settle": i.settle.decode(), "contact": i.contact.decode()}


def models():
    """The models of the library: a list of dicts (name, dim, lattice, ...)."""
    L = _lib.lib()
    return [_info(L.fs_model_info_at(i)) for i in range(L.fs_model_count())]


def _text(value):
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, (list, tuple, range)):
        # save_at=[0, 1, 2, 3, 50, 100]: the list the command takes
        return ",".join(_text(v) for v in value)
    if isinstance(value, float):
        # N=1e6 is a float in Python: an integral value is written as the
        # integer, which every key reads (repr gives '1000000.0', which an
        # integer key refuses)
        if value.is_integer():
            return str(int(value))
        return repr(value)
    return os.fspath(value) if isinstance(value, os.PathLike) else str(value)


# The 0/1 switches of the parameter table (FS_OPT_BOOL in src/params.c): the
# only parameters for which True and False stand for 1 and 0.
_SWITCHES = frozenset(("check", "dust-free", "knife-shift", "save-initial", "vtk"))


def _param_text(key, value):
    """The text of parameter key's value.  A bool is refused except for a
    switch: Python's True is the integer 1, so cycles=True would silently be
    one cycle."""
    items = value if isinstance(value, (list, tuple)) else (value,)
    if key not in _SWITCHES and any(isinstance(v, bool) for v in items):
        raise ParameterError(2, "%s must not be a boolean, got %r (True and False are for the "
                             "0/1 switches: %s)" % (key, value, ", ".join(sorted(_SWITCHES))),
                             key)
    return _text(value)


class Fragments:
    """The fragments of one cut: fragment f holds the particles
    members[start[f]:start[f+1]] (indices into Run.positions).  len(), [f]
    and iteration give one index array per fragment; .sizes their masses."""

    def __init__(self, start, members):
        self.start = start
        self.members = members

    @property
    def sizes(self):
        return np.diff(self.start)

    def __len__(self):
        return len(self.start) - 1

    def __getitem__(self, f):
        if not -len(self) <= f < len(self):
            raise IndexError("fragment %d of %d" % (f, len(self)))
        f %= len(self)
        return self.members[self.start[f]:self.start[f + 1]]

    def __iter__(self):
        for f in range(len(self)):
            yield self[f]

    def __repr__(self):
        return "Fragments(%d fragments, %d particles)" % (len(self), len(self.members))


class Run:
    """A run: Run(model=..., L=..., ell=..., N=..., seed=..., **parameters).

    Every parameter of `fragsed run --help` is a keyword (dashes as
    underscores: checkpoint_every=5, knife_shift=1).  out is the run
    directory; without it the run goes into a temporary directory that is
    removed by close() (or when the object is collected).  Creating the run
    writes params, cycles.csv and the initial packing, as the command does.
    Errors raise ParameterError (bad input; .param names the parameter) or
    Error, with the library's message."""

    def __init__(self, out=None, **params):
        self._run = None
        self._tmp = None
        L = _lib.lib()
        if out is None:
            self._tmp = tempfile.mkdtemp(prefix="fragsed-")
            out = os.path.join(self._tmp, "run")
        p = L.fs_params_new()
        if not p:
            raise MemoryError("fs_params_new")
        try:
            e = _err()
            for key, value in [("out", out)] + list(params.items()):
                k = key.replace("_", "-")
                raise_for(L.fs_params_set(p, k.encode(), _param_text(k, value).encode(), e), e,
                          k)
            run = ctypes.c_void_p()
            raise_for(L.fs_run_create(p, ctypes.byref(run), e), e)
        except BaseException:
            self._cleanup()
            raise
        finally:
            L.fs_params_free(p)
        self._run = run

    @classmethod
    def resume(cls, path, threads=0, check=None):
        """Continue the run in directory path from its last checkpoint (the
        same bytes as a run that never stopped); threads and check may be
        changed, as with `fragsed run --resume`."""
        L = _lib.lib()
        self = cls.__new__(cls)
        self._run = None
        self._tmp = None
        o = _lib.fs_resume_opts(int(threads), -1 if check is None else int(bool(check)))
        e = _err()
        run = ctypes.c_void_p()
        raise_for(L.fs_run_resume_with(os.fspath(path).encode(), ctypes.byref(o),
                                       ctypes.byref(run), e), e)
        self._run = run
        return self

    # ------------------------------------------------------------- life
    def _handle(self):
        if not self._run:
            raise ValueError("the run is closed")
        return self._run

    def _call(self, name, *args):
        e = _err()
        raise_for(getattr(_lib.lib(), name)(self._handle(), *args, e), e)

    def step(self, n=1):
        """Run n more cycles (ValueError when fewer are left); returns self."""
        left = self.cycles - self.cycle
        if n < 0 or n > left:
            raise ValueError("step: n must be in [0, %d] (cycles = %d, %d done)" %
                             (left, self.cycles, self.cycle))
        for _ in range(n):
            self._call("fs_run_step")
        return self

    def finish(self):
        """Write the final outputs (fragments.csv, packing.xyz, checkpoint)."""
        self._call("fs_run_finish")
        return self

    def run(self):
        """The remaining cycles, then finish(): what `fragsed run` does."""
        self.step(self.cycles - self.cycle)
        return self.finish()

    def checkpoint(self, path=None):
        """Write a checkpoint into the run directory now; with path, also copy
        the resumable run (params, cycles.csv, checkpoint, packings) to the
        new directory path, from which Run.resume(path) continues.  Returns
        the directory holding the checkpoint."""
        self._call("fs_run_checkpoint")
        if path is None:
            return self.dir
        path = os.fspath(path)
        if os.path.exists(path) and os.listdir(path):
            raise ParameterError(2, "checkpoint: %s exists and is not empty" % path, "path")
        os.makedirs(path, exist_ok=True)
        for name in os.listdir(self.dir):
            src = os.path.join(self.dir, name)
            if name != "lock" and not name.endswith(".tmp") and os.path.isfile(src):
                shutil.copy2(src, os.path.join(path, name))
        return path

    def snapshot(self, path):
        """Write the current packing to path (extended XYZ, packing.xyz's format)."""
        self._call("fs_run_write_packing", os.fspath(path).encode())
        return os.fspath(path)

    def close(self):
        """Release the run (its directory lock); a temporary directory is removed."""
        if self._run:
            _lib.lib().fs_run_destroy(self._run)
            self._run = None
        self._cleanup()

    def _cleanup(self):
        if self._tmp:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------- state
    @property
    def dir(self):
        return _lib.lib().fs_run_dir(self._handle()).decode()

    @property
    def params(self):
        """The run's parameters as its params file states them (strings)."""
        return read_params(os.path.join(self.dir, "params"))

    @property
    def cycle(self):
        """Cycles done: the current packing is that of row t = cycle."""
        return _lib.lib().fs_run_cycle(self._handle())

    @property
    def cycles(self):
        return int(self.params["cycles"])

    @property
    def done(self):
        return bool(_lib.lib().fs_run_done(self._handle()))

    @property
    def N(self):
        return _lib.lib().fs_run_particles(self._handle())

    @property
    def dim(self):
        return _lib.lib().fs_run_dim(self._handle())

    @property
    def model(self):
        return _info(_lib.lib().fs_run_model(self._handle()))

    def _columns(self):
        with open(os.path.join(self.dir, "cycles.csv"), encoding="utf-8") as f:
            return f.readline().strip().split(",")

    @property
    def rows(self):
        """The rows of cycles.csv (t = 0 .. cycle) at full precision: a dict of
        numpy arrays, or a pandas DataFrame when pandas is installed."""
        n = ctypes.c_int64()
        p = _lib.lib().fs_run_rows(self._handle(), ctypes.byref(n))
        raw = ctypes.string_at(p, n.value * ctypes.sizeof(_lib.fs_row))
        dt = np.dtype([(name, np.int64 if typ is ctypes.c_int64 else np.float64)
                       for name, typ in _lib.fs_row._fields_])
        rec = np.frombuffer(raw, dtype=dt)
        return table({c: rec[c].copy() for c in self._columns()})

    @property
    def positions(self):
        """The centres of the current packing, an N x D array (D = 3: x, y, z;
        D = 2: x, z), in packing.xyz's order; units of the particle diameter."""
        q = np.empty((self.N, self.dim), dtype=np.float64)
        self._call("fs_run_positions", q.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), q.size)
        return q

    def fragments(self):
        """The fragments of the cut of the current packing (Fragments)."""
        nf = _lib.lib().fs_run_fragment_count(self._handle())
        if nf < 0:
            e = _err()
            raise_for(_lib.lib().fs_run_fragments(self._handle(), None, 0, None, 0, e), e)
        start = np.empty(nf + 1, dtype=np.int64)
        members = np.empty(self.N, dtype=np.int64)
        i64 = ctypes.POINTER(ctypes.c_int64)
        self._call("fs_run_fragments", start.ctypes.data_as(i64), start.size,
                   members.ctypes.data_as(i64), members.size)
        return Fragments(start, members)

    def histogram(self):
        """Fragment counts by mass (index m: fragments of m particles) over the
        cuts t >= steady-from so far: what fragments.csv holds at the end."""
        L = _lib.lib()
        n = L.fs_run_histogram(self._handle(), None, 0)
        h = np.zeros(n, dtype=np.uint64)
        L.fs_run_histogram(self._handle(), h.ctypes.data_as(ctypes.POINTER(ctypes.c_uint64)), n)
        return h

    def summary(self):
        """The steady-state summary (fs_run_summary) as a dict."""
        s = _lib.fs_summary()
        _lib.lib().fs_run_summary(self._handle(), ctypes.byref(s))
        return {name: getattr(s, name) for name, _ in s._fields_}

    def __repr__(self):
        if not self._run:
            return "Run(closed)"
        return "Run(%s, N=%d, cycle %d of %d, %r)" % (self.model["name"], self.N, self.cycle,
                                                      self.cycles, self.dir)


class Deposition:
    """The result of fragsed.deposit: .positions (N x D), .stats (dict: h, h0,
    phi, coordination, min_distance, events, redrops, freezes, seconds),
    .write(path) (the packing.xyz of `fragsed deposit`)."""

    def __init__(self, handle):
        self._d = handle

    @property
    def N(self):
        return _lib.lib().fs_deposition_particles(self._d)

    @property
    def dim(self):
        return _lib.lib().fs_deposition_dim(self._d)

    @property
    def positions(self):
        q = np.empty((self.N, self.dim), dtype=np.float64)
        e = _err()
        raise_for(_lib.lib().fs_deposition_positions(
            self._d, q.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), q.size, e), e)
        return q

    @property
    def stats(self):
        s = _lib.fs_deposition_stats()
        _lib.lib().fs_deposition_stats_get(self._d, ctypes.byref(s))
        return {name: getattr(s, name) for name, _ in s._fields_}

    def write(self, path):
        e = _err()
        raise_for(_lib.lib().fs_deposition_write(self._d, os.fspath(path).encode(), e), e)
        return os.fspath(path)

    def __del__(self):
        if getattr(self, "_d", None):
            _lib.lib().fs_deposition_destroy(self._d)
            self._d = None


def _whole(name, value, lo, hi):
    """value as an int in [lo, hi] (the C type's range: the library checks the
    parameter's own); an integral float (1e3) is its integer.  ctypes would
    wrap seed=-1 or 2**64 and cut count=1.5 to 1 without a word; a bool is
    not taken for 0 or 1."""
    if isinstance(value, bool):
        raise ParameterError(2, "%s must be an integer in [%d, %d], not a boolean, got %r"
                             % (name, lo, hi, value), name)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    try:
        v = operator.index(value)
    except TypeError:
        v = None
    if v is None or not lo <= v <= hi:
        raise ParameterError(2, "%s must be an integer in [%d, %d], got %r" % (name, lo, hi, value),
                             name)
    return v


def deposit(shape=None, count=1000, L=30.0, seed=1, dim=3, dphi=0.01):
    """Sequential deposition, as `fragsed deposit`: count copies of the
    cluster shape (sphere, hexapod:n, shell:n, a path; 2D: disk, chain:n),
    each randomly rotated and placed, dropped onto the floor of period L.
    Returns a Deposition; the same arguments give the command's bits."""
    h = ctypes.c_void_p()
    e = _err()
    raise_for(_lib.lib().fs_deposition_run(None if shape is None else str(shape).encode(),
                                           _whole("dim", dim, -2**31, 2**31 - 1),
                                           _whole("count", count, -2**63, 2**63 - 1), float(L),
                                           _whole("seed", seed, 0, 2**64 - 1),
                                           float(dphi), ctypes.byref(h), e), e)
    return Deposition(h)
