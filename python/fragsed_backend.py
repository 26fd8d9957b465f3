"""A PEP 517 build backend for the fragsed module that needs nothing but the
standard library: it zips fragsed/*.py into a wheel.  pip then installs
offline, with its default build isolation, since there is nothing to fetch.
The metadata comes from pyproject.toml's [project] table."""

import base64
import hashlib
import os
import tarfile
import zipfile

try:
    import tomllib
except ImportError:  # Python < 3.11: the few keys are read by hand
    tomllib = None

HERE = os.path.dirname(os.path.abspath(__file__))


def _project():
    path = os.path.join(HERE, "pyproject.toml")
    if tomllib:
        with open(path, "rb") as f:
            return tomllib.load(f)["project"]
    proj, section = {}, None
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith("["):
                section = line
            elif section == "[project]" and "=" in line and line.split("=")[0].strip() in (
                    "name", "version", "description", "requires-python"):
                k, v = line.split("=", 1)
                proj[k.strip()] = v.strip().strip('"')
    proj.setdefault("dependencies", ["numpy"])
    return proj


def _metadata(p):
    lines = ["Metadata-Version: 2.1", "Name: " + p["name"], "Version: " + p["version"],
             "Summary: " + p.get("description", ""), "License: GPL-3.0-or-later"]
    if "requires-python" in p:
        lines.append("Requires-Python: " + p["requires-python"])
    lines += ["Requires-Dist: " + d for d in p.get("dependencies", [])]
    for extra, deps in p.get("optional-dependencies", {}).items():
        lines.append("Provides-Extra: " + extra)
        lines += ['Requires-Dist: %s; extra == "%s"' % (d, extra) for d in deps]
    return "\n".join(lines) + "\n"


def _files():
    pkg = os.path.join(HERE, "fragsed")
    for name in sorted(os.listdir(pkg)):
        if name.endswith(".py"):
            yield "fragsed/" + name, os.path.join(pkg, name)


def _record_line(arc, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (arc, digest, len(data))


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    p = _project()
    tag = "py3-none-any"
    dist = "%s-%s.dist-info" % (p["name"], p["version"])
    wheel = "%s-%s-%s.whl" % (p["name"], p["version"], tag)
    extra = {
        dist + "/METADATA": _metadata(p).encode(),
        dist + "/WHEEL": ("Wheel-Version: 1.0\nGenerator: fragsed_backend\n"
                          "Root-Is-Purelib: true\nTag: %s\n" % tag).encode(),
        dist + "/top_level.txt": b"fragsed\n",
    }
    record = []
    with zipfile.ZipFile(os.path.join(wheel_directory, wheel), "w", zipfile.ZIP_DEFLATED) as z:
        for arc, path in _files():
            with open(path, "rb") as f:
                data = f.read()
            z.writestr(arc, data)
            record.append(_record_line(arc, data))
        for arc, data in extra.items():
            z.writestr(arc, data)
            record.append(_record_line(arc, data))
        record.append(dist + "/RECORD,,")
        z.writestr(dist + "/RECORD", "\n".join(record) + "\n")
    return wheel


def build_sdist(sdist_directory, config_settings=None):
    p = _project()
    base = "%s-%s" % (p["name"], p["version"])
    with tarfile.open(os.path.join(sdist_directory, base + ".tar.gz"), "w:gz") as t:
        for name in ("pyproject.toml", "fragsed_backend.py", "README.md"):
            t.add(os.path.join(HERE, name), base + "/" + name)
        for arc, path in _files():
            t.add(path, base + "/" + arc)
        info = tarfile.TarInfo(base + "/PKG-INFO")
        data = _metadata(p).encode()
        info.size = len(data)
        import io
        t.addfile(info, io.BytesIO(data))
    return base + ".tar.gz"
