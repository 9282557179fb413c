#!/usr/bin/env bash
# Installs missing Debian packages, then builds Release and runs the whole test suite. This is
# what CI runs. The same suite under AddressSanitizer + UndefinedBehaviorSanitizer is
# `cmake --workflow --preset ci-sanitize` (build/debug); pass --sanitize to run it here too.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --workflow --preset ci
if [ "${1:-}" = "--sanitize" ]; then
  cmake --workflow --preset ci-sanitize
fi
