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
  # tests: the independent reference for trajectory metrics (rotation angles as evo computes them)
  python3-scipy
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${1:-}" = "--check" ]; then
  [ ${#missing[@]} -eq 0 ] && exit 0
  printf 'missing: %s\n' "${missing[*]}"; exit 1
fi
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
APT=(-o DPkg::Lock::Timeout=600 -o Acquire::Retries=3)
$SUDO apt-get "${APT[@]}" update -qq
$SUDO apt-get "${APT[@]}" install -y -qq --no-install-recommends "${missing[@]}" >/tmp/metroloc-setup.log 2>&1 || {
  echo "setup: apt-get install failed; last lines of /tmp/metroloc-setup.log:" >&2
  tail -20 /tmp/metroloc-setup.log >&2; exit 1; }
echo "setup: done"
