#!/usr/bin/python3
"""The odometry of a run in overlapping segments (docs/ODOMETRY.md, "Segments").

    odometry_segments.py prepare RUN --segments N [--overlap-s S] --state-from DIR [--biases-from DIR]
    metroloc-odometry --run RUN/segments/<k>      (each k; independent of each other: in parallel)
    odometry_segments.py join RUN

`prepare` cuts the recording's time span into N equal pieces and makes, for each, a run folder
RUN/segments/<k>/ (input/ and ingest/ linked to RUN's, a config.yaml with RUN/config.yaml's overrides
and the odometry.segment keys) covering its piece and half the overlap on either side. Segment 0
starts at rest from the RTK fixes, as a whole run does; segment k > 0 starts from
RUN/segments/<k>/start_state.json, the state at its start taken from a trajectory of another pass
over the same run (--state-from: a folder with trajectory.tum and georef.json, e.g. a refine/ of an
earlier pass): the pose interpolated, the velocity by central differences over +-0.05 s, the biases
from --biases-from's diagnostics.json (an odometry/ of that pass; without it zero), the sigmas from
the options. RUN/segments/plan.json records the cuts.

`join` writes RUN/odometry/ from the segments' outputs, cut at the middle of each overlap (the plan's
cuts): frames.tum, diagnostics.json's columns, features.bin and rail_points.bin frame by frame,
trajectory.tum (IMU rate) between the kept frames, georef.json (the segments must share one ENU
frame: they do when the states come from a pass in the frame of the run's start, and the join checks
it), manifest.json, and segments.json: per joint, how far the two segments' poses differ at the
frames both solved. Into RUN/odometry.tmp/, swapped into place in one rename. Errors are one line,
`odometry_segments.py: error: <file>: <what>`, exit 3 (2 for bad arguments).
"""
import argparse
import ctypes
import hashlib
import json
import math
import os
import shutil
import socket
import struct
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml
from scipy.spatial.transform import Rotation, Slerp

TOOL = "odometry_segments.py"
FEATURE_MAGIC = b"MLFEAT2\0"
RAIL_MAGIC = b"MLRAIL1\0"
FEATURE_HEADER = struct.Struct("<dII3d3d")  # t_s, frame_index, count, deskew v, deskew gyro bias: 64 bytes
FEATURE_RECORD_BYTES = 152
RAIL_HEADER = struct.Struct("<dIIII")  # t_start_s, frame_index, n_left, n_right, reserved: 24 bytes
ODOMETRY_FILES = ("trajectory.tum", "frames.tum", "diagnostics.json", "georef.json", "features.bin", "rail_points.bin")


class Failure(Exception):
    def __init__(self, what, code=3):
        super().__init__(what)
        self.code = code


# ---- reading --------------------------------------------------------------------------------------

def imu_span(ingest: Path):
    """The first and last IMU reading's time (ingest/imu.bin: 32-byte header, 64-byte records)."""
    f = ingest / "imu.bin"
    try:
        with open(f, "rb") as h:
            head = h.read(32)
            if len(head) < 32 or head[:8] != b"MLIMU\0\0\0":
                raise Failure(f"{f}: not an ingest IMU file (magic)")
            rec, count = struct.unpack("<I", head[12:16])[0], struct.unpack("<Q", head[16:24])[0]
            if rec != 64 or count < 2:
                raise Failure(f"{f}: record_bytes {rec}, count {count}: expected 64-byte records, at least 2")
            t0 = struct.unpack("<d", h.read(8))[0]
            h.seek(32 + (count - 1) * 64)
            t1 = struct.unpack("<d", h.read(8))[0]
    except OSError as e:
        raise Failure(f"{f}: {e.strerror}")
    return t0, t1


def read_tum(f: Path):
    """Stamps (n), positions (n x 3), quaternions xyzw (n x 4) and the raw lines."""
    if not f.is_file():
        raise Failure(f"{f}: missing")
    lines = [l for l in f.read_text().splitlines() if l.strip() and not l.startswith("#")]
    if not lines:
        raise Failure(f"{f}: no poses")
    try:
        a = np.array([[float(x) for x in l.split()] for l in lines])
    except ValueError as e:
        raise Failure(f"{f}: not TUM rows ({e})")
    if a.ndim != 2 or a.shape[1] != 8:
        raise Failure(f"{f}: not 8 columns (t x y z qx qy qz qw)")
    if np.any(np.diff(a[:, 0]) <= 0):
        raise Failure(f"{f}: times not strictly increasing")
    return a[:, 0], a[:, 1:4], a[:, 4:8], lines


def read_json(f: Path):
    try:
        return json.loads(f.read_text())
    except OSError:
        raise Failure(f"{f}: missing")
    except json.JSONDecodeError as e:
        raise Failure(f"{f}: not JSON ({e})")


def feature_frames(f: Path):
    """Per frame of features.bin: (t_s, header bytes + records bytes)."""
    data = f.read_bytes() if f.is_file() else None
    if data is None:
        raise Failure(f"{f}: missing (the segment ran with odometry.write_features=false)")
    if data[:8] != FEATURE_MAGIC:
        raise Failure(f"{f}: magic: not {FEATURE_MAGIC!r}")
    out, pos = [], 8
    while pos < len(data):
        if pos + FEATURE_HEADER.size > len(data):
            raise Failure(f"{f}: frame {len(out)}: truncated header")
        h = FEATURE_HEADER.unpack_from(data, pos)
        end = pos + FEATURE_HEADER.size + h[2] * FEATURE_RECORD_BYTES
        if end > len(data):
            raise Failure(f"{f}: frame {len(out)}: truncated records")
        out.append((h[0], memoryview(data)[pos:end]))
        pos = end
    return out


def rail_frames(f: Path):
    """Per frame of rail_points.bin: (t_start_s, frame_index, bytes)."""
    if not f.is_file():
        raise Failure(f"{f}: missing")
    data = f.read_bytes()
    if data[:8] != RAIL_MAGIC:
        raise Failure(f"{f}: magic: not {RAIL_MAGIC!r}")
    out, pos = [], 8
    while pos < len(data):
        if pos + RAIL_HEADER.size > len(data):
            raise Failure(f"{f}: frame {len(out)}: truncated header")
        t, idx, nl, nr, _ = RAIL_HEADER.unpack_from(data, pos)
        end = pos + RAIL_HEADER.size + 4 * (nl + nr)
        if end > len(data):
            raise Failure(f"{f}: frame {len(out)}: truncated indices")
        out.append((t, idx, memoryview(data)[pos:end]))
        pos = end
    return out


# ---- prepare --------------------------------------------------------------------------------------

def state_at(t, stamps, p, q):
    """Pose at t (linear position, slerp rotation) and velocity by central differences (+-0.05 s)."""
    if t - 0.05 < stamps[0] or t + 0.05 > stamps[-1]:
        raise Failure(f"t {t:.3f} s: outside the state source's span {stamps[0]:.3f} .. {stamps[-1]:.3f} s")
    pos = lambda x: np.array([np.interp(x, stamps, p[:, i]) for i in range(3)])
    rot = Slerp(stamps, Rotation.from_quat(q))([t])[0]
    return pos(t), rot.as_quat(), (pos(t + 0.05) - pos(t - 0.05)) / 0.1


def biases_at(t, odo: Path):
    d = read_json(odo / "diagnostics.json")
    cols = d.get("columns", {})
    for k in ("t_s", "accel_bias_m_s2", "gyro_bias_rad_s"):
        if k not in cols or not cols[k]:
            raise Failure(f"{odo / 'diagnostics.json'}: columns.{k}: missing")
    i = int(np.argmin(np.abs(np.asarray(cols["t_s"]) - t)))
    if abs(cols["t_s"][i] - t) > 1.0:
        raise Failure(f"{odo / 'diagnostics.json'}: no frame within 1 s of {t:.3f}")
    return cols["accel_bias_m_s2"][i], cols["gyro_bias_rad_s"][i]


def prepare(a):
    run = a.run.resolve()
    if a.segments < 2:
        raise Failure("--segments: at least 2", 2)
    if not (a.overlap_s > 0):
        raise Failure("--overlap-s: must be > 0", 2)
    if not (run / "ingest" / "manifest.json").is_file():
        raise Failure(f"{run / 'ingest' / 'manifest.json'}: missing; run metroloc-ingest first")
    t0, t1 = imu_span(run / "ingest")
    span = t1 - t0
    piece = span / a.segments
    if piece <= a.overlap_s:
        raise Failure(f"--overlap-s: {a.overlap_s} s is not shorter than a piece ({piece:.1f} s)", 2)
    src = a.state_from.resolve()
    stamps, p, q, _ = read_tum(src / "trajectory.tum")
    georef = read_json(src / "georef.json")
    for k in ("lat_deg", "lon_deg", "h_m"):
        if not isinstance(georef.get(k), (int, float)):
            raise Failure(f"{src / 'georef.json'}: {k}: missing")
    keep = ("lat_deg", "lon_deg", "h_m", "georeferenced", "frame", "origin_source", "heading_source", "heading_deg",
            "heading_sigma_deg", "rest_fixes", "heading_fixes")
    georef = {k: georef[k] for k in keep if k in georef}
    georef.setdefault("georeferenced", True)
    overrides = {}
    if (run / "config.yaml").is_file():
        overrides = yaml.safe_load((run / "config.yaml").read_text()) or {}
    seg_dir = run / "segments"
    seg_dir.mkdir(exist_ok=True)
    plan = {"schema": "metroloc.odometry_segments_plan/1", "t_first_imu_s": t0, "t_last_imu_s": t1,
            "overlap_s": a.overlap_s,
            "state_source": {"trajectory": str(src / "trajectory.tum"),
                             "biases": str(a.biases_from.resolve() / "diagnostics.json") if a.biases_from else "zero"},
            "segments": []}
    for k in range(a.segments):
        start_s = 0.0 if k == 0 else k * piece - a.overlap_s / 2
        end_s = 0.0 if k == a.segments - 1 else (k + 1) * piece + a.overlap_s / 2
        d = seg_dir / str(k)
        d.mkdir(exist_ok=True)
        for name in ("input", "ingest"):
            link = d / name
            if link.is_symlink() or link.exists():
                link.unlink()
            link.symlink_to(Path("..") / ".." / name)
        seg = {"start_s": start_s, "end_s": end_s, "start_state": ""}
        if k > 0:
            t = t0 + start_s
            try:
                pos, quat, vel = state_at(t, stamps, p, q)
            except Failure as e:
                raise Failure(f"{src / 'trajectory.tum'}: {e}")
            ba, bg = biases_at(t, a.biases_from.resolve()) if a.biases_from else ([0.0] * 3, [0.0] * 3)
            state = {"schema": "metroloc.odometry_start_state/1", "t_s": t,
                     "p_world_imu_m": pos.tolist(), "q_world_imu_xyzw": quat.tolist(), "v_world_m_s": vel.tolist(),
                     "accel_bias_m_s2": list(ba), "gyro_bias_rad_s": list(bg),
                     "sigmas": {"position_m": a.sigma_position_m, "roll_pitch_rad": a.sigma_roll_pitch_rad,
                                "yaw_rad": a.sigma_yaw_rad, "velocity_m_s": a.sigma_velocity_m_s,
                                "accel_bias_m_s2": a.sigma_accel_bias_m_s2, "gyro_bias_rad_s": a.sigma_gyro_bias_rad_s},
                     "georef": georef,
                     "source": f"{plan['state_source']['trajectory']} at t_s (biases: {plan['state_source']['biases']})"}
            (d / "start_state.json").write_text(json.dumps(state, indent=1) + "\n")
            seg["start_state"] = "start_state.json"
        cfg = json.loads(json.dumps(overrides))
        cfg.setdefault("odometry", {})["segment"] = seg
        (d / "config.yaml").write_text("# Written by scripts/odometry_segments.py prepare: RUN/config.yaml and this segment's window.\n" +
                                       yaml.safe_dump(cfg, sort_keys=False))
        plan["segments"].append({"index": k, "folder": f"segments/{k}", "start_s": start_s, "end_s": end_s,
                                 "keep_from_s": 0.0 if k == 0 else k * piece,
                                 "keep_to_s": span if k == a.segments - 1 else (k + 1) * piece})
        print(f"segment {k}: {start_s:.1f} .. {end_s if end_s else span:.1f} s  (kept {plan['segments'][-1]['keep_from_s']:.1f} .. "
              f"{plan['segments'][-1]['keep_to_s']:.1f} s)")
    (seg_dir / "plan.json").write_text(json.dumps(plan, indent=1) + "\n")
    return 0


# ---- join -----------------------------------------------------------------------------------------

def sha256(f: Path):
    h = hashlib.sha256()
    with open(f, "rb") as x:
        for b in iter(lambda: x.read(1 << 22), b""):
            h.update(b)
    return h.hexdigest()


def file_entry(f: Path, base: Path):
    return {"path": str(f.relative_to(base)) if f.is_relative_to(base) else str(f), "bytes": f.stat().st_size,
            "sha256": sha256(f)}


def utc(t):
    return datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.") + f"{int(t * 1000) % 1000:03d}Z"


def rename_exchange(src: Path, dst: Path):
    """src into dst's place: atomically swapped with an existing dst (renameat2 RENAME_EXCHANGE)."""
    if not dst.exists():
        os.rename(src, dst)
        return None
    libc = ctypes.CDLL(None, use_errno=True)
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    if libc.renameat2(AT_FDCWD, os.fsencode(str(src)), AT_FDCWD, os.fsencode(str(dst)), RENAME_EXCHANGE) != 0:
        raise Failure(f"{dst}: rename exchange failed ({os.strerror(ctypes.get_errno())})", 1)
    return src  # now holds the old output


def pose_difference(pa, qa, pb, qb):
    """Position (m) and rotation (rad) differences per row."""
    dp = np.linalg.norm(pa - pb, axis=1)
    dr = (Rotation.from_quat(qa).inv() * Rotation.from_quat(qb)).magnitude()
    return dp, dr


def join(a):
    run = a.run.resolve()
    t_begin = time.time()
    cpu0 = time.process_time()
    plan_file = run / "segments" / "plan.json"
    plan = read_json(plan_file)
    t0 = plan["t_first_imu_s"]
    segs = []
    for s in plan["segments"]:
        odo = run / s["folder"] / "odometry"
        if not (odo / "manifest.json").is_file():
            raise Failure(f"{odo / 'manifest.json'}: missing; run metroloc-odometry --run {run / s['folder']} first")
        segs.append((s, odo))
    geo0 = read_json(segs[0][1] / "georef.json")
    for s, odo in segs[1:]:
        g = read_json(odo / "georef.json")
        for k in ("lat_deg", "lon_deg", "h_m"):
            if abs(g.get(k, math.nan) - geo0[k]) > (1e-9 if k != "h_m" else 1e-4):
                raise Failure(f"{odo / 'georef.json'}: {k}: {g.get(k)} differs from segment 0's {geo0[k]}: "
                              "the segments are not in one ENU frame")
        if g.get("georeferenced") != geo0.get("georeferenced"):
            raise Failure(f"{odo / 'georef.json'}: georeferenced: differs from segment 0's")

    out = run / "odometry.tmp"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    frames_lines, traj_lines, columns, joints = [], [], None, []
    counts = {"segments": float(len(segs))}
    feat_out = open(out / "features.bin", "wb")
    rail_out = open(out / "rail_points.bin", "wb")
    feat_out.write(FEATURE_MAGIC)
    rail_out.write(RAIL_MAGIC)
    prev = None  # the previous segment's frames (t, p, q) and its last kept frame time
    last_kept = -math.inf
    seg_walls = []
    for j, (s, odo) in enumerate(segs):
        lo = -math.inf if j == 0 else t0 + s["keep_from_s"]
        hi = math.inf if j == len(segs) - 1 else t0 + s["keep_to_s"]
        ft, fp, fq, flines = read_tum(odo / "frames.tum")
        if j > 0 and ft[0] >= lo:
            raise Failure(f"{odo / 'frames.tum'}: first frame {ft[0]:.3f} s is not before the cut {lo:.3f} s: no overlap")
        if j < len(segs) - 1 and ft[-1] <= hi:
            raise Failure(f"{odo / 'frames.tum'}: last frame {ft[-1]:.3f} s is not after the cut {hi:.3f} s: no overlap")
        keep = (ft > lo) & (ft <= hi)
        idx = np.nonzero(keep)[0]
        diag = read_json(odo / "diagnostics.json")
        cols = diag.get("columns", {})
        if diag.get("frames") != len(ft) or any(len(v) != len(ft) for v in cols.values()):
            raise Failure(f"{odo / 'diagnostics.json'}: {diag.get('frames')} frames, frames.tum has {len(ft)}")
        if np.any(np.abs(np.asarray(cols["t_s"]) - ft) > 1e-6):
            raise Failure(f"{odo / 'diagnostics.json'}: columns.t_s: does not match frames.tum")
        if columns is None:
            columns = {k: [] for k in cols}
        if set(cols) != set(columns):
            raise Failure(f"{odo / 'diagnostics.json'}: columns: not the same as segment 0's")
        for k, v in cols.items():
            columns[k].extend(v[i] for i in idx)
        ff = feature_frames(odo / "features.bin")
        rf = rail_frames(odo / "rail_points.bin")
        if len(ff) != len(ft) or len(rf) != len(ft):
            raise Failure(f"{odo}: features.bin {len(ff)} frames, rail_points.bin {len(rf)}, frames.tum {len(ft)}")
        for i in idx:
            if abs(ff[i][0] - ft[i]) > 1e-6:
                raise Failure(f"{odo / 'features.bin'}: frame {i}: t_s {ff[i][0]} is not frames.tum's {ft[i]}")
            feat_out.write(ff[i][1])
            rail_out.write(rf[i][2])
        frames_lines += [flines[i] for i in idx]
        # The IMU-rate trajectory from just after the previous segment's last kept frame to this one's.
        tt, _, _, tlines = read_tum(odo / "trajectory.tum")
        t_hi = ft[idx[-1]] if j < len(segs) - 1 else math.inf
        traj_lines += [l for t, l in zip(tt, tlines) if last_kept < t <= t_hi]
        if j > 0:
            # Where both solved the same frames: how far apart the two segments are.
            pt, pp, pq = prev
            common, ia, ib = np.intersect1d(np.round(pt, 6), np.round(ft, 6), return_indices=True)
            dp, dr = pose_difference(pp[ia], pq[ia], fp[ib], fq[ib])
            at = int(np.argmin(np.abs(common - lo)))
            joints.append({"t_cut_s": lo, "common_frames": int(len(common)),
                           "position_difference_m": {"at_cut": float(dp[at]), "rms": float(np.sqrt(np.mean(dp ** 2))),
                                                     "max": float(dp.max())},
                           "rotation_difference_rad": {"at_cut": float(dr[at]), "rms": float(np.sqrt(np.mean(dr ** 2))),
                                                       "max": float(dr.max())}})
        prev = (ft, fp, fq)
        last_kept = ft[idx[-1]]
        m = read_json(odo / "manifest.json")
        seg_walls.append(m.get("wall_s", 0.0))
        counts[f"segment_{j}_frames_kept"] = float(len(idx))
        counts[f"segment_{j}_wall_s"] = float(m.get("wall_s", 0.0))
    feat_out.close()
    rail_out.close()
    stamps = np.array([float(l.split()[0]) for l in frames_lines])
    if np.any(np.diff(stamps) <= 0):
        raise Failure(f"{run / 'segments'}: the joined frames are not strictly increasing")
    (out / "frames.tum").write_text("# timestamp tx ty tz qx qy qz qw\n" + "\n".join(frames_lines) + "\n")
    (out / "trajectory.tum").write_text("# timestamp tx ty tz qx qy qz qw\n" + "\n".join(traj_lines) + "\n")
    (out / "diagnostics.json").write_text(json.dumps({"frames": len(frames_lines), "columns": columns}, indent=1) + "\n")
    shutil.copyfile(segs[0][1] / "georef.json", out / "georef.json")
    (out / "segments.json").write_text(json.dumps(
        {"segments": len(segs), "overlap_s": plan["overlap_s"],
         "frames_kept": [int(counts[f"segment_{j}_frames_kept"]) for j in range(len(segs))],
         "segment_wall_s": seg_walls, "joints": joints}, indent=1) + "\n")

    m0 = read_json(segs[0][1] / "manifest.json")
    config = dict(m0["config"])
    config["segment"] = {"joined": len(segs), "overlap_s": plan["overlap_s"],
                         "cuts_s": [s["keep_from_s"] for s, _ in segs[1:]]}
    config_text = json.dumps(config, sort_keys=True)
    warnings = [f"joined from {len(segs)} segments (scripts/odometry_segments.py; RUN/segments/plan.json, odometry/segments.json)"]
    for j, (s, odo) in enumerate(segs):
        warnings += [f"segment {j}: {w}" for w in read_json(odo / "manifest.json").get("warnings", [])]
    counts["frames"] = float(len(frames_lines))
    counts["segment_wall_s_max"] = float(max(seg_walls))
    counts["segment_wall_s_sum"] = float(sum(seg_walls))
    for i, jn in enumerate(joints):
        counts[f"joint_{i + 1}_position_difference_at_cut_m"] = jn["position_difference_m"]["at_cut"]
    inputs = [file_entry(plan_file, run)] + [file_entry(odo / "manifest.json", run) for _, odo in segs]
    outputs = [file_entry(out / f, out) for f in ODOMETRY_FILES + ("segments.json",)]
    t_end = time.time()
    import resource
    manifest = {"schema": "metroloc.manifest/1", "stage": "odometry",
                "tool": {"name": "metroloc-odometry", "version": m0["tool"]["version"],
                         "git_revision": m0["tool"]["git_revision"] + f" (segments joined by scripts/{TOOL})"},
                "host": socket.gethostname(), "config": config,
                "config_sha256": hashlib.sha256(config_text.encode()).hexdigest(),
                "inputs": inputs, "outputs": outputs, "started_utc": utc(t_begin), "finished_utc": utc(t_end),
                "wall_s": t_end - t_begin, "cpu_s": time.process_time() - cpu0,
                "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, "threads": 1,
                "counts": counts, "warnings": warnings}
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    for f in out.iterdir():
        with open(f, "rb") as x:
            os.fsync(x.fileno())
    old = rename_exchange(out, run / "odometry")
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    for i, jn in enumerate(joints):
        print(f"joint {i + 1} at {jn['t_cut_s'] - t0:.1f} s: {jn['common_frames']} common frames, position difference "
              f"at the cut {jn['position_difference_m']['at_cut']:.4f} m (max {jn['position_difference_m']['max']:.4f}), "
              f"rotation {jn['rotation_difference_rad']['at_cut'] * 1e3:.3f} mrad")
    print(f"{run / 'odometry'}: {len(frames_lines)} frames from {len(segs)} segments")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("prepare", help="make RUN/segments/<k>/ and their start states")
    p.add_argument("run", type=Path)
    p.add_argument("--segments", type=int, required=True)
    p.add_argument("--overlap-s", type=float, default=20.0, help="overlap of consecutive segments, s (default 20)")
    p.add_argument("--state-from", type=Path, required=True,
                   help="folder with trajectory.tum and georef.json of another pass over the run (e.g. its refine/)")
    p.add_argument("--biases-from", type=Path, help="folder with that pass's odometry diagnostics.json (else zero biases)")
    # The start's sigmas: the LIO's defaults (odometry::StateSigmas).
    for name, default in (("position_m", 0.01), ("roll_pitch_rad", 0.003), ("yaw_rad", 0.003), ("velocity_m_s", 0.01),
                          ("accel_bias_m_s2", 0.003), ("gyro_bias_rad_s", 2e-5)):
        p.add_argument(f"--sigma-{name.replace('_', '-')}", dest=f"sigma_{name}", type=float, default=default)
    j = sub.add_parser("join", help="join RUN/segments/<k>/odometry into RUN/odometry")
    j.add_argument("run", type=Path)
    a = ap.parse_args()
    try:
        return prepare(a) if a.cmd == "prepare" else join(a)
    except Failure as e:
        print(f"{TOOL}: error: {e}", file=sys.stderr)
        return e.code


if __name__ == "__main__":
    sys.exit(main())
