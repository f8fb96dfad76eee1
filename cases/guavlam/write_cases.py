#!/usr/bin/python3
"""Writes the GUAVLAM input files of three cases from the thesis' description of the format
(appendix C; docs/guavlam.md): a flat plate started impulsively in a free stream, a
two-bladed rotor of R = 1 turning at Omega = 1 with a slow start, and a closed sphere in a
free stream (the thesis' test case 1, its LOCMAT walking the panels inward and its poles
degenerate quadrilaterals). Each folder also holds the
FastWake case of the same geometry built by FastWake's own generators (native.toml):
`fastwake import-guavlam plate/CaseControl` must give the loads of `fastwake run plate/native.toml`
(tests/import_test.cpp checks both cases step by step).

Run from anywhere: /usr/bin/python3 cases/guavlam/write_cases.py
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def fortran(v):
    """A real as GUAVLAM writes it: a D exponent."""
    return ("%.16E" % v).replace("E", "D")


def euler312(az, ax, ay):
    """Body -> inertial rotation: about z by az, then x' by ax, then y'' by ay (thesis eq. 4.6)."""
    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return [[c, -s, 0], [s, c, 0], [0, 0, 1]]

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return [[1, 0, 0], [0, c, -s], [0, s, c]]

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]

    def mul(a, b):
        return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

    return mul(mul(rz(az), rx(ax)), ry(ay))


def cosine(k, n):
    return 0.5 * (1 - math.cos(math.pi * k / n))


def write_body(folder, name, nodes, nc, ns, origin, angles, vel, wvel, core, group, slow):
    """nodes[js][jc]: spanwise node js (inboard to outboard), chordwise node jc (leading to trailing edge)."""
    node_id = lambda js, jc: js * (nc + 1) + jc + 1
    panel_id = lambda js, jc: js * nc + jc + 1  # (i_span - 1) nc + j_chord, leading to trailing edge
    C = euler312(*angles)
    flat = [nodes[js][jc] for js in range(ns + 1) for jc in range(nc + 1)]
    placed = [[origin[r] + sum(C[r][k] * p[k] for k in range(3)) for r in range(3)] for p in flat]
    np_, nn = nc * ns, len(flat)
    out = ["! GUAVLAM body %s, written by cases/guavlam/write_cases.py" % name, str(np_), str(nn), str(4 * np_)]
    out.append("COORDSYS")
    out += [fortran(C[r][c]) for c in range(3) for r in range(3)]
    for key, v in (("ORIGIN", origin), ("VEL", vel), ("WVEL", wvel), ("EANGLES", angles)):
        out.append(key)
        out += [fortran(x) for x in v]
    out.append("NODESLOC")
    out += [fortran(x) for p in flat for x in p]
    out.append("NODESXYZ")
    out += [fortran(x) for p in placed for x in p]
    out.append("LOCMAT")  # aft-inboard, aft-outboard, fore-outboard, fore-inboard
    for js in range(ns):
        for jc in range(nc):
            out.append("%d %d %d %d" % (node_id(js, jc + 1), node_id(js + 1, jc + 1), node_id(js + 1, jc), node_id(js, jc)))
    out.append("NBMAT")  # aft, outboard, fore, inboard; -1 trailing edge, -2 free edge
    for js in range(ns):
        for jc in range(nc):
            aft = panel_id(js, jc + 1) if jc + 1 < nc else -1
            outb = panel_id(js + 1, jc) if js + 1 < ns else -2
            fore = panel_id(js, jc - 1) if jc > 0 else -2
            inb = panel_id(js - 1, jc) if js > 0 else -2
            out.append("%d %d %d %d" % (aft, outb, fore, inb))
    out += ["BLUFF", "F", "CORE", fortran(core), "GROUP", str(group), "SLOW", str(slow)]
    out += ["ZONES", "2", name, name + "_wake", "WAKE", name + ".wake"]
    with open(os.path.join(folder, name + ".geom"), "w") as f:
        f.write("\n".join(out) + "\n")
    te_panels = [panel_id(js, nc - 1) for js in range(ns)]
    te_nodes = [node_id(js, nc) for js in range(ns + 1)]
    wake = ["0", str(ns + 1), str(ns), "-1", "1", "TEWAKEI"] + [str(k + 1) for k in range(ns)]
    wake += ["CORNERS", "1", "CORMAP", "1", "TELSSI"] + [str(p) for p in te_panels]
    wake += ["TELSNI"] + [str(n) for n in te_nodes] + ["ROOT", "T"]
    with open(os.path.join(folder, name + ".wake"), "w") as f:
        f.write("\n".join(wake) + "\n")


def write_control(folder, name, final, dt, core, vinf, geoms, groups):
    lines = [str(len(geoms)), str(2 * len(geoms)), str(groups), str(final), "0", fortran(dt), fortran(core)]
    lines += [fortran(v) for v in vinf] + [name] + geoms
    with open(os.path.join(folder, "CaseControl"), "w") as f:
        f.write("\n".join(lines) + "\n")


def plate():
    folder = os.path.join(HERE, "plate")
    os.makedirs(folder, exist_ok=True)
    span, chord, nc, ns = 4.0, 1.0, 4, 8
    nodes = [[(chord * jc / nc, span * (cosine(js, ns) - 0.5), 0.0) for jc in range(nc + 1)] for js in range(ns + 1)]
    # Pitched 5 degrees nose up by the third Euler angle (about y), raised 0.5 above the case origin.
    write_body(folder, "plate", nodes, nc, ns, (0.0, 0.0, 0.5), (0.0, 0.0, math.radians(5.0)), (0.0, 0.0, 0.0),
               (0.0, 0.0, 0.0), 0.01, 1, 0)
    write_control(folder, "plate", 19, 0.25, 0.01, (1.0, 0.0, 0.0), ["plate.geom"], 1)


def rotor():
    folder = os.path.join(HERE, "rotor")
    os.makedirs(folder, exist_ok=True)
    R, chord, cutout, theta, nc, ns = 1.0, 0.12, 0.2, math.radians(8.0), 4, 8
    nodes = []
    for js in range(ns + 1):
        r = R * (cutout + (1 - cutout) * cosine(js, ns))
        row = []
        for jc in range(nc + 1):
            y = 0.25 * chord - chord * jc / nc  # the pitch axis at the quarter chord, leading edge towards +y
            row.append((r, y * math.cos(theta), y * math.sin(theta)))  # nose up: the leading edge rises
        nodes.append(row)
    for b, psi in ((1, 0.0), (2, math.pi)):  # the second blade: the same nodes, turned half a turn by EANGLES
        write_body(folder, "blade%d" % b, nodes, nc, ns, (0.0, 0.0, 0.0), (psi, 0.0, 0.0), (0.0, 0.0, 0.0),
                   (0.0, 0.0, 1.0), 0.005, 1, 10)
    write_control(folder, "rotor", 35, math.pi / 18, 0.005, (0.0, 0.0, 0.0), ["blade1.geom", "blade2.geom"], 1)


def sphere():
    """The lat-long sphere of FastWake's generator (8 bands, 16 panels around, R = 1), its panels
    written clockwise seen from outside and the pole triangles as quadrilaterals with a repeated node."""
    folder = os.path.join(HERE, "sphere")
    os.makedirs(folder, exist_ok=True)
    nt, nph = 8, 16
    ring = lambda i, j: 1 + (i - 1) * nph + (j % nph)  # 0-based: node 0 the +z pole
    south = 1 + (nt - 1) * nph
    nodes = [(0.0, 0.0, 1.0)] + [None] * ((nt - 1) * nph) + [(0.0, 0.0, -1.0)]
    for i in range(1, nt):
        th = math.pi * i / nt
        for j in range(nph):
            ph = 2.0 * math.pi * j / nph
            nodes[ring(i, j)] = (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th))
    panels = [(0, ring(1, j), ring(1, j + 1), ring(1, j + 1)) for j in range(nph)]
    panels += [(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)) for i in range(1, nt - 1) for j in range(nph)]
    panels += [(ring(nt - 1, j + 1), ring(nt - 1, j), south, south) for j in range(nph)]
    panels = [tuple(reversed(q)) for q in panels]  # inward: GUAVLAM's order is not FastWake's
    edges = {}
    for p, q in enumerate(panels):
        for k in range(4):
            a, b = q[k], q[(k + 1) % 4]
            if a != b:
                edges.setdefault((min(a, b), max(a, b)), []).append(p)
    out = ["! GUAVLAM sphere, written by cases/guavlam/write_cases.py", str(len(panels)), str(len(nodes)), str(4 * len(panels))]
    out += ["COORDSYS"] + [fortran(v) for v in (1, 0, 0, 0, 1, 0, 0, 0, 1)]
    for key in ("ORIGIN", "VEL", "WVEL", "EANGLES"):
        out += [key] + [fortran(0.0)] * 3
    out += ["NODESLOC"] + [fortran(x) for n in nodes for x in n]
    out += ["LOCMAT"] + ["%d %d %d %d" % tuple(n + 1 for n in q) for q in panels]
    out.append("NBMAT")
    for p, q in enumerate(panels):
        nb = []
        for k in range(4):
            a, b = q[k], q[(k + 1) % 4]
            others = [o for o in edges.get((min(a, b), max(a, b)), []) if o != p] if a != b else []
            nb.append(others[0] + 1 if others else -2)
        out.append("%d %d %d %d" % tuple(nb))
    out += ["BLUFF", "T", "GROUP", "1", "ZONES", "1", "sphere"]
    with open(os.path.join(folder, "sphere.geom"), "w") as f:
        f.write("\n".join(out) + "\n")
    write_control(folder, "sphere", 1, 0.1, 0.0, (1.0, 0.0, 0.0), ["sphere.geom"], 1)


if __name__ == "__main__":
    plate()
    rotor()
    sphere()
