#!/usr/bin/env bash
# Installs the Debian 12 packages survey needs to build, test and run.
# Only missing packages are installed; running it again is a no-op.
# Usage: tools/install_deps.sh   (as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libopencv-dev libopencv-contrib-dev
  libgdal-dev gdal-bin python3-gdal python3-matplotlib
  libgeographiclib-dev
  libsqlite3-dev sqlite3
  libeigen3-dev
  libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  parallel
  clang-format
  clang libclang-rt-14-dev  # tools/fuzz.sh: clang with libFuzzer and the sanitizer runtimes
  slurmctld slurmd slurm-client munge  # tests/slurm: the README's Slurm recipe on a local node
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install_deps: done"
