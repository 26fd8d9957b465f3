"""Tests of the fragsed Python module (pytest).

They load the library named by $FRAGSED_LIBRARY (ctest sets it to the build's
libfragsed.so) and compare with the command at $FRAGSED_BIN (skipped without
it).  Every comparison with the command is exact: same parameters and seed,
same numbers."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import fragsed

BIN = os.environ.get("FRAGSED_BIN")
needs_bin = pytest.mark.skipif(not BIN, reason="FRAGSED_BIN (the fragsed command) not set")

JOB = dict(model="lattice2d", L=128, ell=8, N=20000, cycles=8, seed=1, knife_shift=1)
OFF = dict(model="offlattice2d", L=24, ell=6, N=300, cycles=4, seed=2)


def command(out, **params):
    args = [BIN, "run", "--quiet", "--out", str(out), "--threads", "1"]
    for k, v in params.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def without_seconds(path):
    with open(path) as f:
        return [line.rsplit(",", 1)[0] for line in f]


@needs_bin
@pytest.mark.parametrize("job", [JOB, OFF], ids=["lattice2d", "offlattice2d"])
def test_same_numbers_as_the_command(tmp_path, job):
    command(tmp_path / "cmd", **job)
    with fragsed.Run(out=tmp_path / "py", threads=1, **job) as r:
        r.run()
        rows = r.rows
    for name in ("fragments.csv", "packing.xyz"):
        assert (tmp_path / "cmd" / name).read_bytes() == (tmp_path / "py" / name).read_bytes()
    a = without_seconds(tmp_path / "cmd" / "cycles.csv")
    assert a == without_seconds(tmp_path / "py" / "cycles.csv")
    # the rows in memory print as the command's cycles.csv (%.12g)
    for line, t in zip(a[1:], range(job["cycles"] + 1)):
        v = line.split(",")
        assert int(v[0]) == rows["t"][t]
        assert v[1] == "%.12g" % rows["h"][t] and v[2] == "%.12g" % rows["phi"][t]
        assert int(v[3]) == rows["fragments"][t]


def test_rows_positions_fragments_histogram():
    with fragsed.Run(**JOB) as r:
        assert r.N == JOB["N"] and r.dim == 2 and r.model["name"] == "lattice2d"
        for t in range(JOB["cycles"] + 1):
            q = r.positions
            assert q.shape == (JOB["N"], 2)
            assert abs(2 * q[:, 1].mean() - r.rows["h"][t]) <= 1e-9 * r.rows["h"][t]
            f = r.fragments()
            assert len(f) == r.rows["fragments"][t]
            assert f.sizes.sum() == JOB["N"] and f.sizes.min() >= 1
            assert np.array_equal(np.sort(f.members), np.arange(JOB["N"]))
            # one fragment lies in one box: less than ell apart along x and z
            big = f[int(np.argmax(f.sizes))]
            assert np.ptp(q[big, 1]) < JOB["ell"]
            if t < JOB["cycles"]:
                r.step()
        h = r.histogram()
        steady = JOB["cycles"] + 1 - JOB["cycles"] // 2  # cuts t = T/2 .. T
        assert int((np.arange(len(h)) * h).sum()) == steady * JOB["N"]
        assert int(h.sum()) == int(r.rows["fragments"][JOB["cycles"] // 2:].sum())
        with pytest.raises(ValueError, match="step"):
            r.step()


def test_checkpoint_and_resume(tmp_path):
    with fragsed.Run(out=tmp_path / "whole", **JOB) as r:
        r.run()
    r = fragsed.Run(out=tmp_path / "part", **JOB)
    r.step(3)
    saved = r.checkpoint(tmp_path / "copy")
    before = r.positions
    r.close()
    for d in (tmp_path / "part", pathlib.Path(saved)):
        with fragsed.Run.resume(d) as s:
            assert s.cycle == 3
            assert np.array_equal(s.positions, before)
            s.run()
        for name in ("fragments.csv", "packing.xyz"):
            assert (tmp_path / "whole" / name).read_bytes() == (d / name).read_bytes()
        assert without_seconds(tmp_path / "whole" / "cycles.csv") == \
            without_seconds(d / "cycles.csv")


def test_snapshot_and_temporary_directory(tmp_path):
    r = fragsed.Run(**JOB)
    d = r.dir
    r.step(2)
    r.snapshot(tmp_path / "s.xyz")
    p = fragsed.Packing(tmp_path / "s.xyz")
    assert "cycle=2" in p.comment
    assert np.array_equal(p.positions[:, [0, 2]], r.positions)
    r.close()
    assert not os.path.exists(d)  # a temporary run directory goes with the run


def test_integral_floats_are_integers():
    # N=2e4, as a physicist writes it, is the run of N=20000; 1.5 is refused
    job = dict(JOB, N=2e4, L=128.0)
    with fragsed.Run(**job) as a, fragsed.Run(**JOB) as b:
        assert a.N == 20000 and a.params["N"] == "20000" and a.params["L"] == "128"
        a.step(2)
        b.step(2)
        assert np.array_equal(a.rows["h"], b.rows["h"])
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.Run(**dict(JOB, N=1.5))
    assert e.value.param == "N" and "'1.5'" in e.value.message


def test_errors_carry_message_and_parameter(tmp_path):
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.Run(model="lattice2d", L=100, ell=16)
    assert e.value.param == "L" and "multiple of ell" in e.value.message and e.value.status == 2
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.Run(model="lattice2d", N=-3)
    assert e.value.param == "N" and "[1, 1000000000]" in str(e.value)
    with pytest.raises(ValueError) as e:
        fragsed.Run(model="lattice2d", checkpoint_every=0)
    assert e.value.param == "checkpoint-every"
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.Run(model="lattice3", L=16)
    assert e.value.param == "model" and "lattice3d" in e.value.message
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.Run(out=tmp_path / "full", model="lattice2d", L=16, ell=4, N=100)
    assert e.value.param == "out" and "not empty" in e.value.message
    assert os.listdir(tmp_path / "full") == ["x"]  # nothing written
    with pytest.raises(fragsed.ParameterError, match="resume"):
        fragsed.Run.resume(tmp_path / "nothing")


@needs_bin
def test_read_run(tmp_path):
    command(tmp_path / "cmd", **JOB)
    d = fragsed.read_run(tmp_path / "cmd")
    assert d.params["model"] == "lattice2d" and int(d.params["N"]) == JOB["N"]
    assert d.dim == 2 and d.positions.shape == (JOB["N"], 2)
    rows = d.rows
    assert list(rows["t"]) == list(range(JOB["cycles"] + 1))
    with fragsed.Run(**JOB) as r:
        r.run()
        assert np.array_equal(d.histogram, r.histogram())
        assert np.array_equal(d.positions, r.positions)
        assert np.allclose(np.asarray(rows["h"]), np.asarray(r.rows["h"]), rtol=1e-11, atol=0)
    with pytest.raises(FileNotFoundError):
        fragsed.read_run(tmp_path)


@needs_bin
def test_deposit_is_the_command(tmp_path):
    subprocess.run([BIN, "deposit", "--shape", "hexapod:2", "--count", "60", "--L", "12",
                    "--seed", "3", "--out", str(tmp_path / "cmd")], check=True,
                   stdout=subprocess.DEVNULL)
    d = fragsed.deposit("hexapod:2", count=60, L=12, seed=3)
    assert d.N == 420 and d.dim == 3
    assert d.stats["phi"] == pytest.approx(d.stats["h0"] / d.stats["h"], rel=1e-12)
    p = fragsed.Packing(tmp_path / "cmd" / "packing.xyz")
    assert np.array_equal(p.positions, d.positions)
    assert np.all(p.columns["radius"] == 0.5)
    d.write(tmp_path / "api.xyz")
    assert (tmp_path / "api.xyz").read_bytes() == (tmp_path / "cmd" / "packing.xyz").read_bytes()
    with pytest.raises(fragsed.ParameterError) as e:
        fragsed.deposit(dim=4)
    assert e.value.param == "dim"
    # integers are checked before ctypes, which would wrap or cut them
    assert fragsed.deposit("hexapod:2", count=6e1, L=12, seed=3).N == 420
    for kw, param in ((dict(seed=-1), "seed"), (dict(seed=2**64), "seed"),
                      (dict(count=1.5), "count"), (dict(count="7"), "count"),
                      (dict(dim=2**32 + 3), "dim")):
        with pytest.raises(fragsed.ParameterError) as e:
            fragsed.deposit(**dict(dict(count=10, L=10), **kw))
        assert e.value.param == param and "must be an integer" in e.value.message


def test_booleans_only_for_switches():
    # Python's True is the integer 1: cycles=True must not be a run of one cycle
    for kw in (dict(cycles=True), dict(N=False), dict(seed=True), dict(eps_c=True),
               dict(save_at=[True, 3])):
        key = next(iter(kw)).replace("_", "-")
        with pytest.raises(fragsed.ParameterError) as e:
            fragsed.Run(**dict(JOB, **kw))
        assert e.value.param == key and "must not be a boolean" in e.value.message
        assert e.value.status == 2
    # the 0/1 switches take them as 1 and 0
    with fragsed.Run(**dict(JOB, knife_shift=False, check=True, cycles=1)) as r:
        assert r.params["knife-shift"] == "0" and r.params["check"] == "1"
        keys = list(r.params)
    for kw, param in ((dict(count=True), "count"), (dict(seed=False), "seed"),
                      (dict(dim=True), "dim")):
        with pytest.raises(fragsed.ParameterError) as e:
            fragsed.deposit(**dict(dict(count=10, L=10), **kw))
        assert e.value.param == param and "not a boolean" in e.value.message
    # the module's switches are the library's: the keys that take only 0 or 1
    L = fragsed._lib.lib()
    p = L.fs_params_new()
    try:
        only01 = set()
        for k in keys:
            err = fragsed._lib.fs_error()
            if L.fs_params_set(p, k.encode(), b"2", err) and b"in [0, 1]" in err.msg:
                only01.add(k)
    finally:
        L.fs_params_free(p)
    assert only01 == fragsed._SWITCHES


def test_save_at_as_a_list(tmp_path):
    with fragsed.Run(out=tmp_path / "r", save_at=[3, 1], **dict(JOB, cycles=3)) as r:
        assert r.params["save-at"] == "1,3"
        r.run()
    assert sorted(os.listdir(tmp_path / "r")).count("packing-1.xyz") == 1
    assert (tmp_path / "r" / "packing-3.xyz").exists()


def test_pandas_frame_when_installed():
    pandas = pytest.importorskip("pandas", reason="pandas not installed: rows are a dict")
    with fragsed.Run(**dict(JOB, cycles=2)) as r:
        r.run()
        assert isinstance(r.rows, pandas.DataFrame) and list(r.rows["t"]) == [0, 1, 2]


def test_version_matches_library():
    assert fragsed.library_version() == fragsed.__version__
