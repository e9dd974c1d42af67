#!/usr/bin/python3
"""Position ATE of a run's trajectories against its truth, as metroloc-evaluate computes it
(docs/EVALUATION.md): the truth interpolated (linear) at each estimated pose's time, poses outside
its span left out; `georeferenced`: no alignment, the estimate taken from the ENU frame of its
georef.json to the truth's (origin.json) through ECEF (WGS 84); `se3_aligned`: after a Umeyama
SE(3) fit (no scale) onto the truth. Positions only (the stage also reports rotations).

    bench/trajectory_ate.py RUN [STAGE/FILE ...]   (default: odometry/frames.tum refine/trajectory.tum)
"""
import json
import sys
from pathlib import Path

import numpy as np

A, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)


def ecef(lat_deg, lon_deg, h):
    la, lo = np.radians(lat_deg), np.radians(lon_deg)
    n = A / np.sqrt(1 - E2 * np.sin(la) ** 2)
    return np.array([(n + h) * np.cos(la) * np.cos(lo), (n + h) * np.cos(la) * np.sin(lo), (n * (1 - E2) + h) * np.sin(la)])


def enu_axes(lat_deg, lon_deg):
    """Rows: east, north, up in ECEF."""
    la, lo = np.radians(lat_deg), np.radians(lon_deg)
    return np.array([[-np.sin(lo), np.cos(lo), 0.0],
                     [-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)],
                     [np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)]])


def origin(path):
    j = json.loads(Path(path).read_text())
    return j["lat_deg"], j["lon_deg"], j["h_m"]


def tum(path):
    return np.loadtxt(path, comments="#", ndmin=2)


def umeyama_se3(src, dst):
    ms, md = src.mean(0), dst.mean(0)
    U, _, Vt = np.linalg.svd((dst - md).T @ (src - ms))
    S = np.eye(3)
    S[2, 2] = np.sign(np.linalg.det(U @ Vt))
    R = U @ S @ Vt
    return R, md - R @ ms


def ate(run, rel):
    run = Path(run)
    est = tum(run / rel)
    truth = tum(run / "truth" / "trajectory.tum")
    t = est[:, 0]
    keep = (t >= truth[0, 0]) & (t <= truth[-1, 0])
    t, p = t[keep], est[keep, 1:4]
    ref = np.stack([np.interp(t, truth[:, 0], truth[:, 1 + i]) for i in range(3)], 1)
    oe, ot = origin(run / rel.split("/")[0] / "georef.json"), origin(run / "truth" / "origin.json")
    # ENU of the estimate -> ECEF -> ENU of the truth.
    p_ecef = ecef(*oe) + p @ enu_axes(oe[0], oe[1])
    p_geo = (p_ecef - ecef(*ot)) @ enu_axes(ot[0], ot[1]).T
    geo = np.sqrt(np.mean(np.sum((p_geo - ref) ** 2, 1)))
    R, tr = umeyama_se3(p, ref)
    al = np.sqrt(np.mean(np.sum((p @ R.T + tr - ref) ** 2, 1)))
    return len(t), geo, al


def main():
    run = sys.argv[1]
    for rel in sys.argv[2:] or ["odometry/frames.tum", "refine/trajectory.tum"]:
        n, geo, al = ate(run, rel)
        print(f"{run} {rel}: {n} poses, ATE georeferenced {geo:.3f} m, SE(3)-aligned {al:.3f} m")


if __name__ == "__main__":
    main()
