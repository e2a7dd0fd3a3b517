"""Fits a superellipsoid |x/a|^n + |y/b|^n + |z/c|^n = 1 to each segment surface of the OpenRadioss
Hybrid III meshes (ModelExchange, commit 86dbea3: HIII-95M rigid articulated, HIII-05F) and writes
assets/occupants/segment_shape_fits.csv.

Usage: python3 tools/fit_segment_shapes.py H395.rad H305.rad assets/occupants/segment_shape_fits.csv
(the .rad files: `git show 86dbea3:Safety/Hybrid_III_95th_RG_Articulated/RG_Articulated_Hybrid_III_95TH_0000.rad`
and `git show 86dbea3:Safety/Hybrid_III_05th_Percentile/Hybrid_III_05TH_0000.rad`). Needs numpy, scipy.

Method [D]: the nodes of every shell and solid element of a segment subset; their convex hull; 6000
points sampled on the hull by area (seed 0); a superellipsoid with free centre, orientation (from
the principal axes of the samples), semi-axes and one exponent n in [2, 12], least squares of the
radial residual F(p)^(1/n) - 1 over the samples; the same with n = 2 (an ellipsoid) beside it.
Semi-axes are listed largest first.
"""
import collections
import csv
import sys

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation


def parse(path):
    nodes, parts, subsets, elems = {}, {}, {}, collections.defaultdict(list)
    lines = open(path, errors="replace").read().split("\n")
    i, mode, cur = 0, None, None
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            i += 1
            continue
        if line.startswith("/"):
            key = line.strip().split("/")
            mode = None
            if key[1] == "NODE":
                mode = "node"
            elif key[1] in ("SHELL", "SH3N", "BRICK", "TETRA4") and len(key) > 2:
                mode, cur = "elem", int(key[2])
            elif key[1] == "PART":
                j = i + 2
                while lines[j].startswith("#"):
                    j += 1
                sub = lines[j][20:30].strip()
                parts[int(key[2])] = int(sub) if sub else 0
                i = j + 1
                continue
            elif key[1] == "SUBSET":
                subsets[int(key[2])] = lines[i + 1].strip()
            i += 1
            continue
        if mode == "node" and line.strip():
            nodes[int(line[0:10])] = (float(line[10:30]), float(line[30:50]), float(line[50:70]))
        elif mode == "elem" and line.strip():
            ids = [int(line[k:k + 10]) for k in range(0, len(line.rstrip()), 10) if line[k:k + 10].strip()]
            elems[cur].extend(ids[1:])
        i += 1
    by = collections.defaultdict(set)
    for pid, ns in elems.items():
        by[parts.get(pid, 0)].update(n for n in ns if n in nodes)
    return {s: (subsets.get(s, "?"), np.array([nodes[n] for n in sorted(ns)])) for s, ns in by.items() if s}


def samples(p, k=6000):
    h = ConvexHull(p)
    tri = p[h.simplices]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    rng = np.random.default_rng(0)
    idx = rng.choice(len(tri), size=k, p=area / area.sum())
    u, v = rng.random(k), rng.random(k)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tri[idx]
    return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0]), h.volume


def fit(s, fixed_n=None):
    c0 = s.mean(0)
    _, axes = np.linalg.eigh(np.cov((s - c0).T))
    axes = axes[:, ::-1]
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    a0 = np.abs((s - c0) @ axes).max(0)

    def unpack(x):
        r = axes @ Rotation.from_rotvec(x[3:6]).as_matrix()
        return c0 + x[0:3], r, np.exp(x[6:9]), fixed_n if fixed_n else x[9]

    def residual(x):
        c, r, a, n = unpack(x)
        q = np.abs((s - c) @ r) / a
        return (q ** n).sum(1) ** (1.0 / n) - 1.0

    free_n = [] if fixed_n else [3.0]
    x0 = np.r_[np.zeros(6), np.log(0.9 * a0), free_n]
    lo = np.r_[[-50.0] * 3, [-0.5] * 3, np.log(0.3 * a0), [] if fixed_n else [2.0]]
    hi = np.r_[[50.0] * 3, [0.5] * 3, np.log(1.5 * a0), [] if fixed_n else [12.0]]
    r = least_squares(residual, x0, bounds=(lo, hi))
    _, _, a, n = unpack(r.x)
    return n, np.sort(a)[::-1], float(np.sqrt(np.mean(r.fun ** 2)))


def main():
    h395, h305, out = sys.argv[1:4]
    rows = []
    for model, path in (("95M", h395), ("05F", h305)):
        for sid, (name, p) in sorted(parse(path).items()):
            if len(p) < 20:
                continue
            s, vol = samples(p)
            n, a, rms = fit(s)
            _, a2, rms2 = fit(s, 2.0)
            rows.append([model, sid, name, len(p), f"{n:.3f}", *(f"{x:.1f}" for x in a), f"{100 * rms:.2f}",
                         *(f"{x:.1f}" for x in a2), f"{100 * rms2:.2f}", f"{vol / 1e6:.3f}"])
            print(*rows[-1], flush=True)
    with open(out, "w", newline="") as f:
        f.write("# Superellipsoids fitted to the Hybrid III mesh surfaces by tools/fit_segment_shapes.py (method in its\n")
        f.write("# docstring) [D]. Source: OpenRadioss/ModelExchange commit 86dbea3, Safety/Hybrid_III_95th_RG_Articulated/\n")
        f.write("# RG_Articulated_Hybrid_III_95TH_0000.rad (95M) and Safety/Hybrid_III_05th_Percentile/Hybrid_III_05TH_0000.rad\n")
        f.write("# (05F). semi_k: semi-axes largest first; rms_pct: root mean square radial residual F^(1/n) - 1 over the\n")
        f.write("# hull samples; ellipsoid_*: the same fit with n = 2. The 05F arm subsets are rigid shells of 24-43 nodes.\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["model", "subset_id", "subset", "n_nodes", "exponent_n", "semi_1_mm", "semi_2_mm", "semi_3_mm",
                    "rms_pct", "ellipsoid_semi_1_mm", "ellipsoid_semi_2_mm", "ellipsoid_semi_3_mm",
                    "ellipsoid_rms_pct", "hull_volume_l"])
        w.writerows(rows)


if __name__ == "__main__":
    main()
