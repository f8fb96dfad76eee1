#!/usr/bin/python3
"""The Python module (python/, docs/python.md), run by ctest with PYTHONPATH at <build>/python.

    /usr/bin/python3 tests/python_test.py FASTWAKE SOURCE_DIR SCRATCH_DIR

Checks, exit code 0 when all hold:
* direct summation on the axis of a 2000-sided vortex ring against the polygon's exact velocity;
* treecode, FMM and auto against direct summation at 1e-6 on 4000 targets (relative L2), the
  FMM's work count below direct summation's;
* a Vatistas core slows the flow inside it;
* a case given as a dict runs and gives the bits of the same case run by the fastwake command;
  loads.csv comes back as arrays; results.h5 and checkpoint.h5 read by h5py (python3-h5py);
* a bad case raises fastwake.InputError naming the key; bad arrays raise ValueError.
"""
import json
import math
import os
import subprocess
import sys

import numpy as np

import fastwake


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def ring(n=2000):
    t = np.arange(n) * 2 * np.pi / n
    a = np.c_[np.cos(t), np.sin(t), np.zeros(n)]
    return a, np.roll(a, -1, axis=0), np.ones(n)


def main():
    exe, source, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(scratch, exist_ok=True)
    a, b, g = ring()
    n = len(g)
    z = np.linspace(-2, 2, 101)
    axis = np.c_[0 * z, 0 * z, z]
    u, stats = fastwake.induced_velocity(a, b, g, axis)
    s, c = math.sin(math.pi / n), math.cos(math.pi / n)
    exact = n * s * c / (2 * math.pi * (c * c + z * z) * np.sqrt(1 + z * z))
    check(np.abs(u[:, 2] - exact).max() <= 1e-12 * exact.max(), "direct: not the polygon's exact axial velocity")
    check(np.abs(u[:, :2]).max() <= 1e-12, "direct: a swirl on the axis")
    check(stats == {}, "direct: stats %r" % stats)

    rng = np.random.default_rng(20261222)
    x = rng.uniform(-1.5, 1.5, size=(4000, 3))
    ref, _ = fastwake.induced_velocity(a, b, g, x)
    for ev in ("treecode", "fmm", "auto"):
        v, st = fastwake.induced_velocity(a, b, g, x, evaluator=ev, tolerance=1e-6)
        err = np.sqrt(((v - ref) ** 2).sum() / (ref ** 2).sum())
        check(err <= 1e-6, "%s: relative L2 error %.2e above 1e-6" % (ev, err))
        if ev == "fmm":
            check(0 < st["work"] < n * 4000, "fmm: work %r against %d direct pairs" % (st.get("work"), n * 4000))
    # A Vatistas core of radius 0.05: at 0.01 from the ring the flow is slower than the singular one.
    p = np.array([[1.01, 0.0, 0.0]])
    sing, _ = fastwake.induced_velocity(a, b, g, p)
    core, _ = fastwake.induced_velocity(a, b, g, p, core_model="vatistas", core_radius=0.05)
    check(np.linalg.norm(core) < 0.5 * np.linalg.norm(sing), "vatistas: the core does not slow the flow")

    case = {
        "simulation": {"name": "wing from a dict", "type": "steady"},
        "freestream": {"velocity": [1.0, 0.0, 0.0]},
        "reference": {"area": 4.0, "point": [0.25, 0.0, 0.0]},
        "output": {"vtk": False},
        "surface": [{"name": "wing", "generator": "flat-plate", "span": 4.0, "chord": 1.0, "alpha_deg": 5.0,
                     "spanwise_panels": 12}],
    }
    r = fastwake.run(case, os.path.join(scratch, "dict"))
    cli = os.path.join(scratch, "cli")
    subprocess.run([exe, "run", os.path.join(scratch, "dict", "case.toml"), "--quiet", "--out", cli], check=True)
    cl_cli = json.load(open(os.path.join(cli, "summary.json")))["coefficients"]["final"]["total"]["CL"]
    check(r["total"]["CL"] == cl_cli, "dict case: CL %r, the command's %r" % (r["total"]["CL"], cl_cli))
    check(0.25 < r["total"]["CL"] < 0.35, "dict case: CL %r of an AR-4 wing at 5 deg" % r["total"]["CL"])
    check(len(r["loads"]["step"]) == 1 and r["loads"]["CFz"][0] == r["loads"]["CFz"][0], "dict case: loads.csv")
    rotor_dir = os.path.join(scratch, "rotor")
    unsteady = fastwake.run(os.path.join(source, "cases/caradonna-tung/collective-8.toml"), rotor_dir,
                            set=["simulation.revolutions=0.5", "simulation.average_revolutions=0.25", "output.vtk=false",
                                 "output.hdf5=true", "output.checkpoint_every=10"])
    check(len(unsteady["loads"]["rotor.CT"]) == 19, "rotor: %d rows" % len(unsteady["loads"]["rotor.CT"]))
    check(unsteady["groups_average"]["rotor"]["CT"] > 0, "rotor: no thrust")
    # results.h5 and checkpoint.h5 read by h5py (Debian's python3-h5py), an HDF5 reader of its own.
    import h5py
    with h5py.File(os.path.join(rotor_dir, "results.h5"), "r") as f:
        check(f.attrs["format"] == b"fastwake-results", "results.h5: format %r" % f.attrs["format"])
        ct = f["loads.rotor.CT"][()]
        csv_ct = unsteady["loads"]["rotor.CT"]
        check(ct.shape == csv_ct.shape and np.abs(ct - csv_ct).max() <= 1e-11 * np.abs(ct).max(),
              "results.h5: rotor.CT is not loads.csv's")
        check(list(f["loads.step"][()]) == list(range(19)), "results.h5: steps")
    with h5py.File(os.path.join(rotor_dir, "checkpoint.h5"), "r") as f:
        check(f.attrs["format"] == b"fastwake-checkpoint" and f.attrs["step"] == 10, "checkpoint.h5: %r" % dict(f.attrs))
        check(f["wake.0.nodes"].shape[0] == 3 and f["solver.G"].shape == (180,), "checkpoint.h5: shapes")

    bad = dict(case, surface=[dict(case["surface"][0], banana=1)])
    try:
        fastwake.run(bad, os.path.join(scratch, "bad"))
        check(False, "a case with an unknown key ran")
    except fastwake.InputError as e:
        check("surface[0].banana" in str(e), "InputError without the key: %s" % e)
    try:
        fastwake.induced_velocity(a, b[:-1], g, axis)
        check(False, "segments of two lengths were taken")
    except ValueError as e:
        check("b: expected an (n, 3) array" in str(e), "ValueError: %s" % e)
    print("python_test: ok (FastWake %s)" % fastwake.version)


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print("python_test: FAILED: %s" % e, file=sys.stderr)
        sys.exit(1)
