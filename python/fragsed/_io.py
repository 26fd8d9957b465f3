"""Reading what fragsed writes, without the library: cycles.csv, params,
fragments.csv and extended XYZ packings (also with extra per-particle
columns such as fragment or cycle)."""

import os
import re

import numpy as np

INT_COLUMNS = {"t", "fragments", "dust_removed", "chunks_duplicated", "redrops", "freezes"}


def table(columns):
    """A dict of numpy arrays as a pandas DataFrame when pandas is installed."""
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)


def read_csv(path):
    """A CSV of numbers with a header line as a dict of numpy arrays."""
    with open(path, encoding="utf-8") as f:
        names = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    cols = {}
    for k, name in enumerate(names):
        values = [r[k] for r in rows]
        if name in INT_COLUMNS or name in ("m", "count"):
            cols[name] = np.array(values, dtype=np.int64)
        else:
            cols[name] = np.array(values, dtype=np.float64)
    return cols


def read_params(path):
    """`key = value` lines (and the `# key = value` provenance lines) as a dict
    of strings; numbers stay text, as the run wrote them."""
    out = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith("#"):
                line = line[1:].strip()
            if "=" in line:
                k, v = line.split("=", 1)
                out[k.strip()] = v.strip()
    return out


_PROPS = re.compile(r'Properties=([^ ]+)')


class Packing:
    """An extended XYZ file: .positions (n x 3), .columns (every other
    per-particle column by name: radius, fragment, cycle, ...), .lattice (the
    cell diagonal), .comment."""

    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            n = int(f.readline())
            self.comment = f.readline().rstrip("\n")
            rows = [f.readline().split() for _ in range(n)]
        spec = _PROPS.search(self.comment)
        fields = (spec.group(1) if spec else "species:S:1:pos:R:3").split(":")
        props = [(fields[i], fields[i + 1], int(fields[i + 2])) for i in range(0, len(fields), 3)]
        self.columns = {}
        self.positions = None
        at = 0
        for name, kind, count in props:
            block = [r[at:at + count] for r in rows]
            at += count
            if kind == "S":
                self.columns[name] = np.array([b[0] for b in block]) if count == 1 else block
                continue
            arr = np.array(block, dtype=np.int64 if kind == "I" else np.float64).reshape(n, count)
            if name == "pos":
                self.positions = arr
            else:
                self.columns[name] = arr[:, 0] if count == 1 else arr
        m = re.search(r'Lattice="([^"]*)"', self.comment)
        cell = [float(v) for v in m.group(1).split()] if m else []
        self.lattice = np.array(cell[0::4]) if len(cell) == 9 else None


class RunDirectory:
    """A run directory as fragsed wrote it: .params (dict), .rows (cycles.csv:
    a dict of numpy arrays, or a pandas DataFrame when pandas is installed),
    .histogram (counts by mass from fragments.csv, or None), .packing (the
    Packing of packing.xyz, or None), .positions (n x D, D = 2 for the models
    in the x-z plane), .dim."""

    def __init__(self, path):
        self.path = os.fspath(path)
        if not os.path.isfile(os.path.join(self.path, "cycles.csv")):
            raise FileNotFoundError("%s is not a fragsed run directory (no cycles.csv)" %
                                    self.path)
        p = os.path.join(self.path, "params")
        self.params = read_params(p) if os.path.exists(p) else {}
        self.dim = 2 if self.params.get("model", "").endswith("2d") else 3
        self.rows = table(read_csv(os.path.join(self.path, "cycles.csv")))
        f = os.path.join(self.path, "fragments.csv")
        self.histogram = None
        if os.path.exists(f):
            c = read_csv(f)
            h = np.zeros(int(c["m"].max()) + 1 if len(c["m"]) else 0, dtype=np.uint64)
            h[c["m"]] = c["count"]
            self.histogram = h
        x = os.path.join(self.path, "packing.xyz")
        self.packing = Packing(x) if os.path.exists(x) else None

    @property
    def positions(self):
        if self.packing is None:
            return None
        q = self.packing.positions
        return q if self.dim == 3 else q[:, [0, 2]]

    def __repr__(self):
        return "RunDirectory(%r)" % self.path


def read_run(path):
    """Read an existing run directory (made by `fragsed run` or fragsed.Run)."""
    return RunDirectory(path)
