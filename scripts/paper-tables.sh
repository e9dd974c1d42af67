#!/usr/bin/env bash
# The paper's Table II (ATE per sequence and method) and Table III (mean time per submodule) on the
# simulator: the three presets on three seeds, the odometry in every mode (lio, vio, fused) and the
# refinement after each, evaluated against the truth; writes docs/RESULTS.md (scripts/paper_tables.py)
# with the paper's published figures beside ours, the commands and the machine.
#
# Usage: scripts/paper-tables.sh [--runs DIR] [--seeds "102 103 104"] [--presets "exp1-... ..."]
#                                [--modes "lio vio fused"] [--out docs/RESULTS.md] [--records DIR]
#                                [--no-build] [--prune]
#                                [-- extra metroloc-simulate --set flags, e.g. --set duration_scale=0.1]
# A full run takes hours (exp3-long-run is 5.2 km). It resumes: a stage whose manifest.json exists is
# not rerun. A mode the odometry does not have (or that fails) is skipped with a note in the tables.
# --prune: once every mode of a seed has run, its recording (input/recording.bag) and ingested LiDAR
# (ingest/lidar.bin) are deleted, manifests kept: exp3-long-run takes 24 GB a seed while it runs.
# A pruned seed is not run again (its results stay); delete its folder to redo it.
# --records DIR (default: results/ beside --out, so docs/results/): each run's figures are kept there
# as one small JSON record (scripts/paper_tables.py), and a run whose folder is gone is taken from its
# record, so the tables can be completed over several sessions; commit the records with the tables.
# Relative --runs, --out, --records and METROLOC_BUILD_DIR are taken from the directory it is called
# from; the defaults are in the source tree.
set -euo pipefail
CALLER_DIR=$PWD
cd "$(dirname "$0")/.."
# A path from the caller's directory; relative to the source tree when inside it (shorter logs).
fromCaller() { case "$1" in /*) realpath -m --relative-base=. "$1" ;; *) realpath -m --relative-base=. "$CALLER_DIR/$1" ;; esac; }
INVOCATION="scripts/paper-tables.sh $*"
RUNS=runs/paper
SEEDS="102 103 104"
PRESETS="exp1-crossover-station exp2-structured-tunnel exp3-long-run"
MODES="lio vio fused"
OUT=docs/RESULTS.md
RECORDS=
BUILD=1
PRUNE=0
SIM_EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) RUNS=$(fromCaller "$2"); shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --presets) PRESETS=$2; shift 2 ;;
    --modes) MODES=$2; shift 2 ;;
    --out) OUT=$(fromCaller "$2"); shift 2 ;;
    --records) RECORDS=$(fromCaller "$2"); shift 2 ;;
    --no-build) BUILD=0; shift ;;
    --prune) PRUNE=1; shift ;;
    --) shift; SIM_EXTRA=("$@"); break ;;
    *) echo "paper-tables: unknown option $1 (see the header of $0)" >&2; exit 2 ;;
  esac
done
RECORDS=${RECORDS:-$(dirname "$OUT")/results}
BUILD_DIR=${METROLOC_BUILD_DIR:+$(fromCaller "$METROLOC_BUILD_DIR")}
BUILD_DIR=${BUILD_DIR:-build}
case "$BUILD_DIR" in /*) BIN=$BUILD_DIR/bin ;; *) BIN=$PWD/$BUILD_DIR/bin ;; esac
THREADS=${METROLOC_THREADS:-$(nproc)}
FLAGS=(--quiet --threads "$THREADS")

if [ "$BUILD" = 1 ]; then
  bash scripts/setup.sh
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target metroloc-simulate metroloc-ingest metroloc-odometry \
    metroloc-refine metroloc-evaluate
fi
mkdir -p "$RUNS"
LOG=$RUNS/commands.log  # every command that made a run, over all the calls (a call resumes)
echo "# $(date -u +%FT%TZ) $INVOCATION" >>"$LOG"

# Runs a stage unless its manifest exists; logs the command. Returns the stage's exit code.
stage() {  # stage RUN NAME [args...]
  local run=$1 name=$2; shift 2
  [ -f "$run/$name/manifest.json" ] && return 0
  echo "metroloc-$name --run $run ${FLAGS[*]} $*" >>"$LOG"
  "$BIN/metroloc-$name" --run "$run" "${FLAGS[@]}" "$@" 2>"$run/$name.stderr"
}

for preset in $PRESETS; do
  for seed in $SEEDS; do
    base=$RUNS/$preset-$seed
    if [ -f "$base/pruned" ]; then
      echo "== $preset seed $seed: pruned earlier, its results kept"
      continue
    fi
    # The recording is only needed until it is ingested (a kept ingest is not simulated again).
    if [ ! -f "$base/input/recording.bag" ] && [ ! -f "$base/ingest/manifest.json" ]; then
      echo "metroloc-simulate --scenario $preset --seed $seed --run $base ${FLAGS[*]} ${SIM_EXTRA[*]}" >>"$LOG"
      "$BIN/metroloc-simulate" --scenario "$preset" --seed "$seed" --run "$base" "${FLAGS[@]}" "${SIM_EXTRA[@]}"
    fi
    stage "$base" ingest
    for mode in $MODES; do
      # One run folder per mode, sharing the recording, the truth and the ingest (links).
      run=$base/$mode
      mkdir -p "$run"
      for d in input truth ingest; do [ -e "$run/$d" ] || ln -s "../$d" "$run/$d"; done
      echo "== $preset seed $seed: $mode"
      if ! stage "$run" odometry --set "odometry.mode=$mode"; then
        echo "paper-tables: $preset seed $seed mode $mode: odometry failed: $(tail -1 "$run/odometry.stderr"); skipped"
        continue
      fi
      # A failed refinement is noted; the odometry is still evaluated. VIO alone makes no LiDAR
      # features, which the refinement needs: not refined.
      if [ "$mode" = vio ]; then
        echo "paper-tables: $run: not refined (odometry.mode=vio makes no LiDAR features)"
      else
        stage "$run" refine || echo "paper-tables: $run: refine failed: $(tail -1 "$run/refine.stderr")"
      fi
      stage "$run" evaluate || echo "paper-tables: $run: evaluate failed: $(tail -1 "$run/evaluate.stderr")"
    done
    if [ "$PRUNE" = 1 ]; then
      rm -f "$base/input/recording.bag" "$base/ingest/lidar.bin"
      date -u +%FT%TZ >"$base/pruned"
      echo "== $preset seed $seed: pruned (recording and ingested LiDAR deleted)"
    fi
  done
done

/usr/bin/python3 scripts/paper_tables.py --runs "$RUNS" --seeds "$SEEDS" --presets "$PRESETS" --modes "$MODES" \
  --commands "$LOG" --invocation "$INVOCATION" --out "$OUT" --records "$RECORDS"
echo "paper-tables: wrote $OUT (records in $RECORDS)"
