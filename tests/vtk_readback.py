#!/usr/bin/python3
"""Every VTK file FastWake writes, read back by the VTK library itself (Debian's python3-vtk9).

    /usr/bin/python3 tests/vtk_readback.py FASTWAKE SOURCE_DIR SCRATCH_DIR

Runs a short rotor case (wake files) and the sphere (a closed body), each with
output.vtk_format = "binary" (the default, appended raw) and "ascii", and reads every .vtp file
with vtkXMLPolyDataReader: it must parse without an error, hold as many points and polygons as
the solver had nodes and rings (summary.json, and the .pvd's list of files), carry the arrays
G, dCp and normal (surfaces) or G (wakes) with one value per cell, and the binary file must
hold the ASCII file's numbers to the ASCII file's 10 digits. The rotor also writes Tecplot ASCII
(output.tecplot), read with vtkTecplotReader: each zone has its .vtp's points, cells and G.
Exit code 0 when all holds.
"""
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import vtk  # python3-vtk9
from vtk.util.numpy_support import vtk_to_numpy


class ErrorObserver:
    """Collects the errors and warnings a VTK reader reports (it does not raise them)."""

    def __init__(self):
        self.messages = []

    def __call__(self, obj, event):
        self.messages.append(event)


def read(path):
    reader = vtk.vtkXMLPolyDataReader()
    errors = ErrorObserver()
    reader.AddObserver("ErrorEvent", errors)
    reader.AddObserver("WarningEvent", errors)
    reader.GetExecutive().AddObserver("ErrorEvent", errors)
    reader.SetFileName(path)
    reader.Update()
    if errors.messages:
        raise AssertionError("%s: VTK reported %s" % (path, errors.messages))
    return reader.GetOutput()


def read_tecplot(path):
    """The zones of a Tecplot ASCII file as {zone title: dataset}, through vtkTecplotReader (its
    warnings about SOLUTIONTIME and STRANDID, which it does not support, are not errors)."""
    reader = vtk.vtkTecplotReader()
    errors = ErrorObserver()
    reader.AddObserver("ErrorEvent", errors)
    reader.SetFileName(path)
    vtk.vtkObject.GlobalWarningDisplayOff()
    reader.Update()
    vtk.vtkObject.GlobalWarningDisplayOn()
    if errors.messages:
        raise AssertionError("%s: VTK reported %s" % (path, errors.messages))
    out = reader.GetOutput()
    return {out.GetMetaData(i).Get(vtk.vtkCompositeDataSet.NAME()): out.GetBlock(i) for i in range(out.GetNumberOfBlocks())}


def arrays(poly):
    cells = poly.GetCellData()
    return {cells.GetArrayName(i): vtk_to_numpy(cells.GetArray(i)) for i in range(cells.GetNumberOfArrays())}


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def run(fastwake, case, out, sets):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [fastwake, "run", case, "--quiet", "--out", out]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def main():
    fastwake, source, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(scratch, exist_ok=True)
    cases = {
        "rotor": (os.path.join(source, "cases/caradonna-tung/collective-8.toml"),
                  ["simulation.revolutions=0.5", "simulation.average_revolutions=0.25", "output.every=6",
                   "output.tecplot=true"]),
        "sphere": (os.path.join(source, "cases/sphere/sphere.toml"), []),
    }
    files = 0
    for name, (case, sets) in cases.items():
        data = {}
        for fmt in ("binary", "ascii"):
            out = os.path.join(scratch, "%s-%s" % (name, fmt))
            run(fastwake, case, out, sets + ['output.vtk_format="%s"' % fmt])
            summary = json.load(open(os.path.join(out, "summary.json")))
            vtkdir = os.path.join(out, "vtk")
            pvds = [f for f in os.listdir(vtkdir) if f.endswith(".pvd")]
            check(len(pvds) == 1, "%s: one .pvd expected, found %s" % (vtkdir, pvds))
            listed = [d.get("file") for d in ET.parse(os.path.join(vtkdir, pvds[0])).getroot().iter("DataSet")]
            on_disk = sorted(f for f in os.listdir(vtkdir) if f.endswith(".vtp"))
            check(sorted(listed) == on_disk, "%s: the .pvd lists %s, the folder holds %s" % (vtkdir, listed, on_disk))
            last_wake_nodes = 0
            for f in on_disk:
                poly = read(os.path.join(vtkdir, f))
                a = arrays(poly)
                cells = poly.GetNumberOfCells()
                check(poly.GetNumberOfPoints() > 0 and cells > 0, "%s: empty" % f)
                want = ["G"] if "_wake_" in f else ["dCp", "G", "normal"]
                for k in want:
                    check(k in a, "%s: no cell array %s (has %s)" % (f, k, sorted(a)))
                    check(a[k].shape[0] == cells, "%s: %s has %d values for %d cells" % (f, k, a[k].shape[0], cells))
                if "_wake_" in f and f.endswith("%06d.vtp" % summary["steps"]):
                    last_wake_nodes += poly.GetNumberOfPoints()
                data.setdefault(fmt, {})[f] = (vtk_to_numpy(poly.GetPoints().GetData()).copy(), a)
                files += 1
            tecdir = os.path.join(out, "tecplot")
            for f in sorted(os.listdir(tecdir)) if os.path.isdir(tecdir) else []:
                # surfaces_<step>.dat / wakes_<step>.dat: one zone per surface (wake), the .vtp's cells.
                kind, step = f[:-4].split("_")
                zones = read_tecplot(os.path.join(tecdir, f))
                check(len(zones) > 0, "%s: no zones" % f)
                for title, block in zones.items():
                    surface = title[:-5] if kind == "wakes" else title
                    vtp = "%s_%s_%s.vtp" % (surface, "wake" if kind == "wakes" else "surface", step)
                    xyz, a = data[fmt][vtp]
                    check(block.GetNumberOfPoints() == xyz.shape[0] and block.GetNumberOfCells() == a["G"].shape[0],
                          "%s, zone %s: not the cells of %s" % (f, title, vtp))
                    # vtkTecplotReader keeps single precision: agreement to float32's 6e-8, with a margin.
                    g = vtk_to_numpy(block.GetCellData().GetArray("G")).astype(float)
                    check(abs(g - a["G"]).max() <= 1e-6 * max(1e-30, float(abs(a["G"]).max())), "%s, zone %s: G" % (f, title))
                    pts = vtk_to_numpy(block.GetPoints().GetData()).astype(float)
                    check(abs(pts - xyz).max() <= 1e-6 * max(1.0, float(abs(xyz).max())), "%s, zone %s: points" % (f, title))
                files += 1
            if name == "rotor":
                check(os.path.isdir(tecdir), "%s: no tecplot/ folder" % out)
                check(last_wake_nodes == summary["wake_nodes"],
                      "%s: the last wake files hold %d points, summary.json %d wake nodes"
                      % (vtkdir, last_wake_nodes, summary["wake_nodes"]))
        check(sorted(data["binary"]) == sorted(data["ascii"]), "%s: the two formats wrote other files" % name)
        for f, (xyz, a) in data["binary"].items():
            axyz, aa = data["ascii"][f]
            scale = max(1.0, float(abs(xyz).max()))
            check(abs(xyz - axyz).max() <= 1e-9 * scale, "%s: binary and ASCII points differ" % f)
            for k in a:
                s = max(1e-30, float(abs(a[k]).max()))
                check(abs(a[k] - aa[k]).max() <= 1e-9 * s, "%s: binary and ASCII %s differ" % (f, k))
    print("vtk_readback: %d files read by VTK %s" % (files, vtk.vtkVersion.GetVTKVersion()))


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print("vtk_readback: FAILED: %s" % e, file=sys.stderr)
        sys.exit(1)
