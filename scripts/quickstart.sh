#!/usr/bin/env bash
# Installs missing Debian packages, builds Release, and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --workflow --preset release
build/release/bench run experiments/walker.toml "$@"
