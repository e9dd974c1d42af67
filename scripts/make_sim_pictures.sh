#!/usr/bin/env bash
# Makes the pictures of docs/SIMULATOR.md: a LiDAR frame and a camera image of each preset, at the
# default density. For each preset: a quick pass without LiDAR and camera finds when the vehicle
# passes the chainage; a second pass makes the sensors only around then (--window); ingest; plot.
# Usage: scripts/make_sim_pictures.sh [BUILD_BIN] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/bin}
OUT=${2:-docs/img}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$OUT"
# preset and chainage: the shield tunnel, the crossover, the straight tunnel, the 300 m curve
for pc in demo:112 exp1-crossover-station:160 exp2-structured-tunnel:435 exp3-long-run:1950; do
  preset=${pc%%:*}; s=${pc##*:}
  run=$WORK/$preset
  "$BIN/metroloc-simulate" --scenario "$preset" --out "$run" --quiet --set lidar.enabled=false --set camera.enabled=false
  t=$(/usr/bin/python3 - "$run" "$s" <<'PY'
import sys, numpy as np
run, s = sys.argv[1], float(sys.argv[2])
track = np.loadtxt(f"{run}/truth/track.txt"); traj = np.loadtxt(f"{run}/truth/trajectory.tum")
p = track[np.argmin(np.abs(track[:, 0] - s)), 1:4]
t = traj[np.argmin(np.linalg.norm(traj[:, 1:4] - p, axis=1)), 0] - traj[0, 0]
print(t - 0.6, t + 0.6)
PY
)
  # shellcheck disable=SC2086
  "$BIN/metroloc-simulate" --scenario "$preset" --out "$run" --quiet --window $t
  "$BIN/metroloc-ingest" --run "$run" --quiet
  /usr/bin/python3 scripts/sim_pictures.py "$run" "$OUT/$preset" --at-chainage "$s"
done
