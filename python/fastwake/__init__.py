"""FastWake from Python: run cases (from a TOML file, or a dict) and call the velocity evaluators
on numpy arrays. docs/python.md; the compiled part is fastwake._core (pybind11).

    import fastwake
    r = fastwake.run("cases/caradonna-tung/collective-8.toml", "results/ct8",
                     set=["simulation.revolutions=2"])
    r["groups_average"]["rotor"]["CT"], r["loads"]["rotor.CT"]        # a number, an array per step
    u, stats = fastwake.induced_velocity(a, b, gamma, targets, evaluator="fmm", tolerance=1e-6)
"""
import csv
import math
import os
import tempfile

import numpy as np

from ._core import InputError, NumericalFault, version  # noqa: F401
from . import _core

__all__ = ["run", "induced_velocity", "read_loads", "read_csv", "to_toml", "InputError", "NumericalFault", "version"]


def read_csv(path):
    """A FastWake CSV file as a dict of numpy arrays, one per column (text columns as lists)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(header):
        column = [r[j] if j < len(r) else "" for r in body]
        try:
            out[name] = np.array([float(v) if v != "" else math.nan for v in column])
        except ValueError:
            out[name] = column
    return out


def read_loads(out_dir):
    """loads.csv of a run's output folder: {column: array over the steps}."""
    return read_csv(os.path.join(out_dir, "loads.csv"))


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError("to_toml: cannot write %r" % (v,))


def to_toml(case):
    """A case dict ({"simulation": {...}, "surface": [{...}, ...], ...}) as TOML text: tables for
    dicts, arrays of tables for lists of dicts, nested tables with dotted names."""
    lines = []

    def table(prefix, d):
        plain = {k: v for k, v in d.items() if not isinstance(v, dict) and not _tables(v)}
        for k, v in plain.items():
            lines.append("%s = %s" % (k, _value(v)))
        for k, v in d.items():
            name = "%s.%s" % (prefix, k) if prefix else k
            if isinstance(v, dict):
                lines.append("\n[%s]" % name)
                table(name, v)
            elif _tables(v):
                for item in v:
                    lines.append("\n[[%s]]" % name)
                    table(name, item)

    table("", case)
    return "\n".join(lines).lstrip("\n") + "\n"


def _tables(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def run(case, out_dir, set=(), quiet=True, threads=0):
    """Runs a case into out_dir as `fastwake run` does. `case` is a TOML file's path, or a dict
    (written to out_dir/case.toml; relative file keys then resolve against out_dir). `set` are
    --set overrides. Returns the coefficients (final and window-averaged, per group) and
    "loads", loads.csv as arrays. Raises fastwake.InputError for a bad case (the CLI's exit code
    2) and fastwake.NumericalFault when the run goes non-finite (exit code 3)."""
    os.makedirs(out_dir, exist_ok=True)
    if isinstance(case, dict):
        path = os.path.join(out_dir, "case.toml")
        with open(path, "w") as f:
            f.write(to_toml(case))
        case = path
    r = _core.run(os.fspath(case), os.fspath(out_dir), list(set), quiet, threads)
    r["loads"] = read_loads(out_dir)
    return r


def induced_velocity(a, b, gamma, targets, evaluator="direct", tolerance=1e-6, core_model="none", core_radius=0.0,
                     vatistas_n=2, theta=0.0, order=-1, leaf_size=0, segment_split=0.0):
    """The velocity at targets (m, 3) induced by straight segments a[i] -> b[i] (n, 3) of
    circulation gamma (n,), summed by `evaluator` ("direct", "treecode", "fmm", "auto") to
    `tolerance`. Returns (u, stats): u (m, 3), and for the FMM its work count, near pairs, M2L and
    M2P counts, order, theta and seconds (empty otherwise)."""
    return _core.induced_velocity(np.asarray(a, float), np.asarray(b, float), np.asarray(gamma, float),
                                  np.asarray(targets, float), evaluator, tolerance, core_model, core_radius,
                                  vatistas_n, theta, order, leaf_size, segment_split)
