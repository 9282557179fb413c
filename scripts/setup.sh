#!/usr/bin/env bash
# Installs the Debian 12 packages WrenchBench builds and runs with, if any are missing.
# Idempotent and fast when nothing is missing; needs root (or sudo) only to install.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libbullet-dev coinor-libipopt-dev
  libbenchmark-dev libgtest-dev libcli11-dev libsqlite3-dev libtomlplusplus-dev
  nlohmann-json3-dev gnuplot-nox sqlite3
  python3-dev pybind11-dev python3-numpy python3-pandas python3-pytest  # the Python module, the external-method example and their tests
  liborocos-kdl-dev  # the ur5_plate scene's arm model (kinematics and dynamics)
  chromium  # html_report_test opens the HTML report in headless Chromium
  slurmctld slurmd slurm-client munge  # slurm_array_test runs scripts/slurm on a private cluster
  nettle-dev  # SHA-256 of the files an external method's command names (its cell key)
  clang-tidy  # scripts/clang_tidy.sh: the static checks of .clang-tidy, run by scripts/test.sh
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} Debian packages present"
  exit 0
fi

echo "setup: installing missing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "setup: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; then
  echo "setup: apt-get could not install: ${missing[*]} (is this Debian 12 with its archive reachable?)" >&2
  exit 1
fi
echo "setup: done"
