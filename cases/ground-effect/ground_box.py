#!/usr/bin/python3
"""A panelled ground for wing-panelled.toml: a thin closed box whose top face is the ground z = 0.

    /usr/bin/python3 cases/ground-effect/ground_box.py [--spacing 0.2] [--thickness 0.05] OUT.obj

The box spans x in [-10, 30] and y in [-12, 12] (the wing of wing-ground.toml has its leading
edge at x = 0, its tips at y = +-2 and its flat wake 20 long) and z in [-thickness, 0]. Its top
and bottom faces share one tensor grid: cells of `spacing` over x in [-0.5, 1.5] and y in
[-2.5, 2.5] (under the wing and its tips), growing by 1.2 per cell outwards; the four sides are one
cell high. The box must be thin: a thick one displaces the free stream and speeds up the flow
over its top (0.5 thick, it raises the wing's CL by 4 %). Faces go counter-clockwise seen from
outside, as FastWake's OBJ reader expects; shared nodes are written once.
"""
import argparse


def graded(lo, core_lo, core_hi, hi, spacing, growth):
    """Nodes from lo to hi: uniform cells of about `spacing` on [core_lo, core_hi], growing outwards."""
    n = max(1, round((core_hi - core_lo) / spacing))
    step = (core_hi - core_lo) / n
    core = [core_lo + i * step for i in range(n + 1)]

    def outwards(start, end, sign):
        nodes, x, cell = [], start, step
        while True:
            cell *= growth
            if sign * (end - (x + sign * cell)) < 0.5 * cell:  # the last cell takes the rest
                nodes.append(end)
                return nodes
            x += sign * cell
            nodes.append(x)

    return outwards(core_lo, lo, -1)[::-1] + core + outwards(core_hi, hi, 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the OBJ file to write")
    parser.add_argument("--spacing", type=float, default=0.2, help="cell size under the wing (default 0.2)")
    parser.add_argument("--thickness", type=float, default=0.05, help="the box's thickness (default 0.05)")
    a = parser.parse_args()
    if not (a.spacing > 0 and a.thickness > 0):
        parser.error("--spacing and --thickness must be positive")
    xs = graded(-10.0, -0.5, 1.5, 30.0, a.spacing, 1.2)
    ys = graded(-12.0, -2.5, 2.5, 12.0, a.spacing, 1.2)
    zs = (-a.thickness, 0.0)

    index, nodes, faces = {}, [], []

    def node(p):
        key = tuple(round(c, 9) for c in p)
        if key not in index:
            nodes.append(key)
            index[key] = len(nodes)
        return index[key]

    def quad(*corners):
        faces.append(tuple(node(c) for c in corners))

    z0, z1 = zs
    for i in range(len(xs) - 1):
        x0, x1 = xs[i], xs[i + 1]
        for j in range(len(ys) - 1):
            y0, y1 = ys[j], ys[j + 1]
            quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))  # top, +z
            quad((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0))  # bottom, -z
        quad((x0, ys[0], z0), (x1, ys[0], z0), (x1, ys[0], z1), (x0, ys[0], z1))      # -y side
        quad((x0, ys[-1], z0), (x0, ys[-1], z1), (x1, ys[-1], z1), (x1, ys[-1], z0))  # +y side
    for j in range(len(ys) - 1):
        y0, y1 = ys[j], ys[j + 1]
        quad((xs[0], y0, z0), (xs[0], y0, z1), (xs[0], y1, z1), (xs[0], y1, z0))      # -x side
        quad((xs[-1], y0, z0), (xs[-1], y1, z0), (xs[-1], y1, z1), (xs[-1], y0, z1))  # +x side

    with open(a.out, "w") as f:
        f.write("# ground_box.py --spacing %g --thickness %g: %d panels\n" % (a.spacing, a.thickness, len(faces)))
        for p in nodes:
            f.write("v %.9g %.9g %.9g\n" % p)
        for q in faces:
            f.write("f %d %d %d %d\n" % q)
    print("%s: %d panels (%d x %d on the top face)" % (a.out, len(faces), len(xs) - 1, len(ys) - 1))


if __name__ == "__main__":
    main()
