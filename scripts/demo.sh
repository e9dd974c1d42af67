#!/usr/bin/env bash
# The main job on the built-in demo scenario: set up, build, simulate the 'demo' line, and run every
# stage through scripts/metroloc.mk (up to the report), then print where the map tiles and the report
# are and the run's key figures. A second call rebuilds and reruns nothing.
# Usage: scripts/demo.sh [RUN_DIR]   (default runs/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=${1:-runs/demo}
BUILD_DIR=${METROLOC_BUILD_DIR:-build}
BIN=$PWD/$BUILD_DIR/bin

bash scripts/setup.sh
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
# Only what the demo runs (scripts/test.sh builds the tests and benchmarks too).
cmake --build "$BUILD_DIR" -j "$(nproc)" --target metroloc-config metroloc-simulate \
  metroloc-ingest metroloc-odometry metroloc-refine metroloc-export metroloc-evaluate metroloc-report

if [ ! -f "$RUN/input/recording.bag" ]; then
  "$BIN/metroloc-simulate" --scenario demo --out "$RUN"
fi

# Every stage, through the Makefile: what is up to date is not rerun (a second call reruns nothing).
if make --no-print-directory -q -f scripts/metroloc.mk RUN="$RUN" BIN="$BIN" all 2>/dev/null; then
  echo "demo: every stage of $RUN is up to date; nothing rerun"
else
  make --no-print-directory -f scripts/metroloc.mk RUN="$RUN" BIN="$BIN" all
fi
# Where the map and the report are, and the key figures (evaluate/report.json and the manifests).
/usr/bin/python3 scripts/report.py --summary --run "$RUN" | sed 's/^/demo: /'
