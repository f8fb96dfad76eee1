#!/usr/bin/python3
"""Mean induced inflow of the forward-flight study against Glauert's momentum theory.

    /usr/bin/python3 cases/forward-flight/inflow.py [results]

Reads results/forward-flight-mu/study.csv and each member's probes.csv (written by
`fastwake study cases/forward-flight/mu-study.toml`): rings of 72 probes at r/R = 0.3, 0.5, 0.7,
0.9 on the planes 0.05 R and 0.1 R below and above the disc, each velocity the mean over the
averaging window. Only the probes half a time step (5 deg) from the blades' positions at every
step are used: a probe the blades pass exactly at a sampled step sees them at their closest.

The axial velocity is continuous through the disc (the blades' vortex sheets jump in their
tangential velocity only), so the mean of the plane below and the one above at the same distance
estimates the disc's own value, to second order in the distance where the flow is smooth. The
inflow on a plane is the area-weighted mean of the downward velocity over its rings (each ring
standing for the annulus around it, weight r dr), less the free stream's component along the hub
axis (none here), on Omega R. Glauert: lambda_i = CT / (2 sqrt(mu^2 + lambda^2)), lambda =
lambda_i for an untilted disc, solved by fixed-point iteration (hover: sqrt(CT/2)).
"""
import csv
import math
import os
import sys

TIP_SPEED = 1250.0 * 2.0 * math.pi / 60.0 * 1.143  # Omega R of the Caradonna-Tung rotor, m/s
RADIUS = 1.143
# The rings' annuli: r/R 0.2-0.4, 0.4-0.6, 0.6-0.8, 0.8-1.0 (weights r dr at the ring).
RINGS = {0.3: (0.2, 0.4), 0.5: (0.4, 0.6), 0.7: (0.6, 0.8), 0.9: (0.8, 1.0)}
PLANES = (-0.1, -0.05, 0.05, 0.1)  # z / R
STEP_DEG = 10.0                    # the case's dpsi_deg


def glauert(ct, mu):
    lam = math.sqrt(max(ct, 0.0) / 2.0)
    for _ in range(200):
        lam = ct / (2.0 * math.sqrt(mu * mu + lam * lam))
    return lam


def plane_means(probes, label):
    """Area-weighted mean downwash on Omega R per plane, from the probes between the blades."""
    planes = {}
    for p in probes:
        x, y, z = float(p["x"]), float(p["y"]), float(p["z"])
        psi = math.degrees(math.atan2(y, x)) % 360.0
        if abs((psi / STEP_DEG) % 1.0 - 0.5) > 1e-6:
            continue  # where a blade is at some step
        ring = round(math.hypot(x, y) / RADIUS, 1)
        planes.setdefault(round(z / RADIUS, 2), {}).setdefault(ring, []).append(-float(p["w"]))
    means = {}
    for z in PLANES:
        rings = planes.get(z, {})
        if sorted(rings) != sorted(RINGS):
            sys.exit("%s: expected rings at r/R %s on the plane z/R = %g" % (label, sorted(RINGS), z))
        num = den = 0.0
        for r, w in rings.items():
            lo, hi = RINGS[r]
            num += (hi * hi - lo * lo) * sum(w) / len(w)
            den += hi * hi - lo * lo
        means[z] = num / den / TIP_SPEED
    return means


def main():
    results = sys.argv[1] if len(sys.argv) > 1 else "results"
    folder = os.path.join(results, "forward-flight-mu")
    with open(os.path.join(folder, "study.csv")) as f:
        members = list(csv.DictReader(f))
    print("| mu | CT | Glauert | 0.1 R below | 0.05 R below | 0.05 R above | 0.1 R above "
          "| disc, from ±0.05 R | ratio | disc, from ±0.1 R | ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for m in members:
        mu = float(m["mu"])
        ct = float(m["rotor.CT"])
        with open(os.path.join(folder, "mu-" + m["mu"], "probes.csv")) as f:
            z = plane_means(list(csv.DictReader(f)), m["mu"])
        g = glauert(ct, mu)
        near = 0.5 * (z[-0.05] + z[0.05])
        far = 0.5 * (z[-0.1] + z[0.1])
        print("| %g | %.6f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.2f | %.4f | %.2f |"
              % (mu, ct, g, z[-0.1], z[-0.05], z[0.05], z[0.1], near, near / g, far, far / g))


if __name__ == "__main__":
    main()
