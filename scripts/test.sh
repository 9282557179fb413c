#!/usr/bin/env bash
# Installs missing Debian packages, then builds and runs the whole test suite twice: Release,
# and Debug with AddressSanitizer + UndefinedBehaviorSanitizer. This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --workflow --preset ci
cmake --workflow --preset ci-sanitize
