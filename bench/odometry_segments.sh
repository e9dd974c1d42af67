#!/bin/bash
# The odometry in N overlapping segments against one piece (docs/BENCHMARKS.md, "Odometry in
# segments"). RUN holds the one-piece pass: odometry/ and refine/ (the pass the segments' start
# states come from: refine/trajectory.tum, biases from odometry/diagnostics.json). Makes OUT
# (input/, ingest/, truth/ linked to RUN's), runs the N segments JOBS at a time, joins them, refines
# OUT and evaluates it, and prints each segment's wall time (its manifest), the schedule's wall time,
# and the ATEs of RUN and OUT (evaluate/report.json; RUN is evaluated first if it has no report).
# Usage: bench/odometry_segments.sh RUN OUT BUILD [N=4] [OVERLAP_S=20] [JOBS=2]
set -euo pipefail
run=$(readlink -f "${1:?usage: bench/odometry_segments.sh RUN OUT BUILD [N] [OVERLAP_S] [JOBS]}")
out=$(readlink -f "${2:?OUT}"); build=$(readlink -f "${3:?BUILD}")
n=${4:-4}; overlap=${5:-20}; jobs=${6:-2}
src=$(dirname "$(readlink -f "$0")")/..
py=/usr/bin/python3
mkdir -p "$out"
for x in input ingest truth; do [ -e "$run/$x" ] && ln -sfn "$(readlink -f "$run/$x")" "$out/$x"; done
"$py" "$src/scripts/odometry_segments.py" prepare "$out" --segments "$n" --overlap-s "$overlap" \
  --state-from "$run/refine" --biases-from "$run/odometry"
t0=$(date +%s.%N)
seq 0 $((n - 1)) | xargs -P "$jobs" -I{} sh -c \
  "'$build/bin/metroloc-odometry' --run '$out/segments/{}' --quiet --threads 1 && echo 'segment {} done'"
t1=$(date +%s.%N)
"$py" "$src/scripts/odometry_segments.py" join "$out"
t2=$(date +%s.%N)
echo "segments: $(echo "$t1 - $t0" | bc) s wall for $n segments, $jobs at a time; join $(echo "$t2 - $t1" | bc) s"
"$build/bin/metroloc-refine" --run "$out" --quiet
[ -f "$run/evaluate/report.json" ] || "$build/bin/metroloc-evaluate" --run "$run" --quiet --threads 2
"$build/bin/metroloc-evaluate" --run "$out" --quiet --threads 2
"$py" - "$run" "$out" <<'PY'
import json, sys
for r in sys.argv[1:]:
    rep = json.load(open(f"{r}/evaluate/report.json"))["trajectories"]
    m = json.load(open(f"{r}/odometry/manifest.json"))
    line = [r]
    for name in ("odometry_frames", "refine"):
        a = rep[name]["against_truth"]
        line.append(f"{name}: georeferenced {a['georeferenced']['ape']['rmse']:.3f} m, SE(3)-aligned {a['se3_aligned']['ape']['rmse']:.3f} m")
    c = m["counts"]
    walls = [c[k] for k in sorted(c) if k.startswith("segment_") and k.endswith("_wall_s") and k[8:-7].isdigit()]
    line.append(f"odometry wall {m['wall_s']:.1f} s" if not walls else "segment walls " + ", ".join(f"{w:.1f}" for w in walls) + " s")
    print(" | ".join(line))
PY
