#!/usr/bin/env bash
# Installs every Debian bookworm package metroloc needs to build, test and run.
# Idempotent: when everything is present it prints nothing and exits 0.
# Usage: scripts/setup.sh [--check]   (--check: list what is missing, install nothing)
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git make libssl-dev
  # estimation and geometry
  libeigen3-dev libceres-dev libsuitesparse-dev libtbb-dev
  # point clouds, images, volumes, compression, geodesy
  libpcl-dev libopencv-dev libopenvdb-dev libdraco-dev libgeographiclib-dev
  # ray casting for the simulator (LiDAR returns, camera images)
  libembree-dev
  # plumbing
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  # ROS1 bags without ROS
  librosbag-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # scripts: schema validation, plots
  python3 python3-jsonschema python3-yaml python3-numpy python3-matplotlib
  # the report: the map's projected CRS and the trajectories' ENU frames (PROJ), and the page
  # opened in a headless browser by its test
  python3-pyproj chromium
  # tests: the independent reference for trajectory metrics (rotation angles as evo computes them)
  python3-scipy
  # export tests: independent readers of the map (vdb_print, CartConvert, gdalsrsinfo); the npm
  # readers (copc, draco3d) come from tests/export/js/package-lock.json below
  libopenvdb-tools geographiclib-tools gdal-bin
  # scripts/nightly.sh and its test: a single-node Slurm cluster on 127.0.0.1 (tests/scripts/test_nightly.py)
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${1:-}" = "--check" ]; then
  js="$(cd "$(dirname "$0")/.." && pwd)/tests/export/js/node_modules"
  { [ -d "$js/copc" ] && [ -d "$js/draco3d" ]; } || missing+=("npm:copc,draco3d(tests/export/js)")
  [ ${#missing[@]} -eq 0 ] && exit 0
  printf 'missing: %s\n' "${missing[*]}"; exit 1
fi
install_npm_readers() {
  # The export tests' JavaScript readers, pinned by tests/export/js/package-lock.json, installed
  # beside it (node_modules/ is not committed). Node and npm: Debian's nodejs/npm if none is there.
  local dir; dir="$(cd "$(dirname "$0")/.." && pwd)/tests/export/js"
  [ -d "$dir/node_modules/copc" ] && [ -d "$dir/node_modules/draco3d" ] && return 0
  if ! command -v npm >/dev/null; then
    $SUDO apt-get "${APT[@]}" install -y -qq --no-install-recommends nodejs npm >>/tmp/metroloc-setup.log 2>&1
  fi
  echo "setup: npm ci in tests/export/js"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >>/tmp/metroloc-setup.log 2>&1) || {
    echo "setup: npm ci failed; last lines of /tmp/metroloc-setup.log:" >&2; tail -20 /tmp/metroloc-setup.log >&2; exit 1; }
}
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
APT=(-o DPkg::Lock::Timeout=600 -o Acquire::Retries=3)
if [ ${#missing[@]} -eq 0 ]; then install_npm_readers; exit 0; fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get "${APT[@]}" update -qq
$SUDO apt-get "${APT[@]}" install -y -qq --no-install-recommends "${missing[@]}" >/tmp/metroloc-setup.log 2>&1 || {
  echo "setup: apt-get install failed; last lines of /tmp/metroloc-setup.log:" >&2
  tail -20 /tmp/metroloc-setup.log >&2; exit 1; }
install_npm_readers
echo "setup: done"
