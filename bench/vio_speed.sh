#!/bin/bash
# VIO speed on a run: runs metroloc-odometry in mode vio on RUN (an ingested run with a camera;
# simulate one with
#   build/bin/metroloc-simulate --scenario exp1-crossover-station --seed 102 --run runs/exp1 \
#       && build/bin/metroloc-ingest --run runs/exp1)
# and prints the time per image (median, p95; wall clock and CPU of the stage's thread, from
# odometry/vio_diagnostics.json), the CPU per step, the stage's wall time and how much faster than
# real time it ran. Usage: bench/vio_speed.sh RUN [BUILD]
set -euo pipefail
run=${1:?usage: bench/vio_speed.sh RUN [BUILD]}
build=${2:-build}
rm -rf "$run/odometry"
"$build/bin/metroloc-odometry" --run "$run" --quiet --threads 1 --set odometry.mode=vio
/usr/bin/python3 - "$run" <<'PY'
import json, statistics, sys
run = sys.argv[1]
d = json.load(open(f"{run}/odometry/vio_diagnostics.json"))["columns"]
m = json.load(open(f"{run}/odometry/manifest.json"))
span = d["t_s"][-1] - d["t_s"][0]
def stats(k):
    t = sorted(d[k])
    return f"median {statistics.median(t):.1f} ms, p95 {t[int(0.95 * len(t))]:.1f} ms"
print(f"images {len(d['t_s'])}")
print(f"time per image, CPU:  {stats('cpu_total_ms')}")
print(f"time per image, wall: {stats('time_total_ms')}")
for k in ("cpu_track_ms", "cpu_depth_ms", "cpu_solve_ms"):
    print(f"  {k}: {stats(k)}")
wall = m["wall_s"] if "wall_s" in m else m["timing"]["wall_s"]
print(f"stage wall {wall:.1f} s for {span:.1f} s of recording: {span / wall:.1f}x real time")
PY
