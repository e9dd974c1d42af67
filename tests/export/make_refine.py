#!/usr/bin/python3
"""Writes a stand-in RUN/refine/ for testing the export until (or besides) metroloc-refine: the
trajectory and georef.json of the odometry (--from odometry) or of the truth (--from truth: the
true IMU poses in the truth's ENU, an upper bound on what the pipeline can reach), and a minimal
manifest.json (what StageContext::requireStage checks is that it exists; it is schema-valid).

    make_refine.py RUN --from odometry|truth
"""
import argparse
import json
import shutil
import sys
from pathlib import Path


def manifest(source):
    return {
        "schema": "metroloc.manifest/1", "stage": "refine",
        "tool": {"name": "make_refine.py", "version": "0.0.0", "git_revision": f"stand-in from {source}"},
        "host": "test", "config": {}, "config_sha256": "0" * 64, "inputs": [], "outputs": [],
        "started_utc": "2026-01-01T00:00:00.000Z", "finished_utc": "2026-01-01T00:00:00.000Z",
        "wall_s": 0.0, "cpu_s": 0.0, "peak_rss_bytes": 0, "threads": 1, "counts": {},
        "warnings": [f"not refined: a stand-in made from {source}/ by tests/export/make_refine.py"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--from", dest="source", choices=["odometry", "truth"], required=True)
    a = ap.parse_args()
    out = a.run / "refine"
    if out.is_symlink():
        out.unlink()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    src = a.run / a.source
    shutil.copyfile(src / "trajectory.tum", out / "trajectory.tum")
    if a.source == "odometry":
        shutil.copyfile(src / "georef.json", out / "georef.json")
    else:
        o = json.loads((src / "origin.json").read_text())
        g = {"lat_deg": o["lat_deg"], "lon_deg": o["lon_deg"], "h_m": o["h_m"], "frame": "ENU",
             "georeferenced": True, "origin_source": "truth"}
        (out / "georef.json").write_text(json.dumps(g, indent=1) + "\n")
    (out / "manifest.json").write_text(json.dumps(manifest(a.source), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
