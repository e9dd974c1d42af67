#!/usr/bin/env python3
"""Pictures of a simulated run for docs/SIMULATOR.md: one LiDAR frame and one camera image.

    scripts/sim_pictures.py RUN OUT_PREFIX [--at-chainage M]

Reads RUN/ingest/ (the compact form, formats/README.md) and RUN/truth/ (labels, track), so run
metroloc-ingest first. Writes OUT_PREFIX-lidar.png (the frame seen from the sensor, coloured by
truth label, and from above) and OUT_PREFIX-camera.png.
"""
import argparse
import io
import json
import struct
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LABELS = ["other", "rail", "sleeper or bed", "wall", "cable or pipe", "platform"]
COLOURS = ["#999999", "#d62728", "#8c564b", "#1f77b4", "#ff7f0e", "#2ca02c"]


def records(path, dtype):
    raw = path.read_bytes()
    magic, version, rec_bytes, count = struct.unpack_from("<8sIIQ", raw, 0)
    arr = np.frombuffer(raw, dtype=dtype, count=count, offset=32)
    return arr, raw


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("out_prefix")
    ap.add_argument("--at-chainage", type=float, default=None, help="default: the middle of the longest tunnel section")
    a = ap.parse_args()
    run = a.run
    summary = json.loads((run / "truth" / "summary.json").read_text())
    if a.at_chainage is None:
        tunnels = [s for s in summary["sections"] if s["kind"] != "outdoor"] or summary["sections"]
        longest = max(tunnels, key=lambda s: s["end_m"] - s["start_m"])
        a.at_chainage = 0.5 * (longest["start_m"] + longest["end_m"])
    # Time at which the vehicle passes that chainage: from the truth trajectory and the track table.
    track = np.loadtxt(run / "truth" / "track.txt")
    traj = np.loadtxt(run / "truth" / "trajectory.tum")
    target = track[np.argmin(np.abs(track[:, 0] - a.at_chainage)), 1:4]
    t_pass = traj[np.argmin(np.linalg.norm(traj[:, 1:4] - target, axis=1)), 0]

    index_dt = np.dtype([("t_start_s", "<f8"), ("t_bag_s", "<f8"), ("first_point", "<u8"), ("point_count", "<u4"),
                         ("dropped", "<u4"), ("tmin", "<f4"), ("tmax", "<f4"), ("sweep", "<f4"), ("res", "<u4")])
    point_dt = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("i", "<f4"), ("t", "<f4")])
    index, _ = records(run / "ingest" / "lidar_index.bin", index_dt)
    k = int(np.argmin(np.abs(index["t_start_s"] - t_pass)))
    entry = index[k]
    pts_all = np.memmap(run / "ingest" / "lidar.bin", dtype=point_dt, mode="r", offset=32)
    pts = np.array(pts_all[int(entry["first_point"]):int(entry["first_point"]) + int(entry["point_count"])])
    # Truth labels of that frame (same order as the bag, which ingest keeps).
    labels = None
    raw = (run / "truth" / "lidar_labels.bin").read_bytes()
    pos = 0
    while pos < len(raw):
        t0, n = struct.unpack_from("<dI", raw, pos)
        if abs(t0 - entry["t_start_s"]) < 1e-6 and n == len(pts):
            labels = np.frombuffer(raw, dtype=np.uint8, count=n, offset=pos + 12)
            break
        pos += 12 + n
    if labels is None:
        sys.exit("sim_pictures.py: no truth labels for the chosen frame")

    rng = np.sqrt(pts["x"] ** 2 + pts["y"] ** 2 + pts["z"] ** 2)
    az = np.degrees(np.arctan2(pts["y"], pts["x"]))
    el = np.degrees(np.arcsin(pts["z"] / np.maximum(rng, 1e-6)))
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2), gridspec_kw={"width_ratios": [1.3, 1]})
    for lab in range(len(LABELS)):
        m = labels == lab
        if m.any():
            axes[0].scatter(-az[m], el[m], s=0.15, c=COLOURS[lab], label=f"{LABELS[lab]} ({m.sum()})", rasterized=True)
            axes[1].scatter(pts["x"][m], pts["y"][m], s=0.15, c=COLOURS[lab], rasterized=True)
    axes[0].set_xlabel("azimuth (deg, right positive)")
    axes[0].set_ylabel("elevation (deg)")
    axes[0].set_title(f"{summary['scenario']}: LiDAR frame at chainage {a.at_chainage:.0f} m, {len(pts)} points")
    axes[0].legend(markerscale=20, fontsize=7, loc="lower right")
    axes[1].set_xlabel("x forward (m)")
    axes[1].set_ylabel("y left (m)")
    axes[1].set_title("seen from above (LiDAR frame)")
    axes[1].set_xlim(0, 60)
    axes[1].set_ylim(-15, 15)
    axes[1].set_aspect("equal")
    fig.tight_layout()
    fig.savefig(f"{a.out_prefix}-lidar.png", dpi=110)

    cam_dt = np.dtype([("t_s", "<f8"), ("offset", "<u8"), ("bytes", "<u8"), ("w", "<u4"), ("h", "<u4"), ("step", "<u4"),
                       ("enc", "<u4")])
    cam_index_path = run / "ingest" / "camera_index.bin"
    if cam_index_path.exists():
        cidx, _ = records(cam_index_path, cam_dt)
        c = cidx[int(np.argmin(np.abs(cidx["t_s"] - t_pass)))]
        with open(run / "ingest" / "camera.bin", "rb") as f:
            f.seek(32 + int(c["offset"]))
            blob = f.read(int(c["bytes"]))
        if c["enc"] == 1:
            img = plt.imread(io.BytesIO(blob), format="jpeg")
        else:
            img = np.frombuffer(blob, dtype=np.uint8).reshape(int(c["h"]), int(c["step"]))[:, : int(c["w"])]
        plt.imsave(f"{a.out_prefix}-camera.png", img, cmap="gray", vmin=0, vmax=255)
    print(f"{a.out_prefix}-lidar.png, {a.out_prefix}-camera.png: frame at t={entry['t_start_s'] - traj[0, 0]:.1f} s")


if __name__ == "__main__":
    main()
