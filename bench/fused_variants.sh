#!/bin/bash
# The fused odometry's accuracy in configurations of its settings, against the LIO alone, over many
# seeds of a short demo run with its camera (the runs of tests/scripts/test_odometry.py's fused
# test: duration_scale 0.6, 20k LiDAR points a frame). One run is chaotic (docs/BENCHMARKS.md,
# "initial trust region"), so only a count over seeds says whether one configuration is better.
# Prints one line a seed and a summary: frames.tum's ATE after SE(3) alignment (m) for lio and each
# variant, and how often each variant is worse than the LIO alone.
# VARIANTS: separated by ';', each a space-separated list of odometry settings (key=value) or
# `default`, for example "odometry.fused.initial_trust_region=1e4; default" (the default).
# Usage: bench/fused_variants.sh OUT BUILD "SEEDS" ["VARIANTS"]
set -euo pipefail
out=$(readlink -f "${1:?usage: bench/fused_variants.sh OUT BUILD \"SEEDS\" [\"VARIANTS\"]}")
build=$(readlink -f "${2:?BUILD}")
seeds=${3:?SEEDS}
IFS=';' read -r -a variants <<<"${4:-odometry.fused.initial_trust_region=1e4; default}"
bin=$build/bin
mkdir -p "$out"
ate() {  # ate RUN NAME: frames.tum against the truth, SE(3)-aligned RMSE
  cp "$1/odometry/frames.tum" "$1/frames_$2.tum"
  "$bin/metroloc-evaluate" --est "$1/frames_$2.tum" --ref "$1/truth/trajectory.tum" --align se3 |
    /usr/bin/python3 -c 'import json,sys; print("%.4f" % json.load(sys.stdin)["ape"]["rmse"])'
}
{ printf 'seed\tlio'; for v in "${variants[@]}"; do printf '\tfused %s' "$(echo $v)"; done; echo; } | tee "$out/table.txt"
for seed in $seeds; do
  run=$out/demo-$seed
  if [ ! -f "$run/ingest/manifest.json" ]; then
    rm -rf "$run"
    "$bin/metroloc-simulate" --scenario demo --seed "$seed" --run "$run" --set duration_scale=0.6 \
      --set lidar.points_per_frame=20000 --quiet --threads 2
    "$bin/metroloc-ingest" --run "$run" --quiet --threads 2
  fi
  line="$seed"
  "$bin/metroloc-odometry" --run "$run" --quiet --threads 1 --set odometry.mode=lio
  line="$line\t$(ate "$run" lio)"
  for i in "${!variants[@]}"; do
    args=()
    for kv in ${variants[$i]}; do [ "$kv" = default ] || args+=(--set "$kv"); done
    "$bin/metroloc-odometry" --run "$run" --quiet --threads 1 --set odometry.mode=fused "${args[@]}"
    line="$line\t$(ate "$run" "fused_$i")"
  done
  echo -e "$line" | tee -a "$out/table.txt"
  rm -f "$run/input/recording.bag"  # the ingest is kept for a rerun
done
/usr/bin/python3 - "$out/table.txt" <<'PY'
import statistics, sys
rows = [l.split("\t") for l in open(sys.argv[1]).read().splitlines()]
head, rows = rows[0], [[float(x) for x in r] for r in rows[1:]]
print(f"{len(rows)} seeds")
for j, name in enumerate(head[1:], start=1):
    v = [r[j] for r in rows]
    worse = sum(r[j] > r[1] for r in rows) if j > 1 else 0
    print(f"{name}: mean {statistics.mean(v):.4f} m, median {statistics.median(v):.4f} m, max {max(v):.4f} m"
          + (f", worse than lio on {worse} of {len(rows)}" if j > 1 else ""))
PY
