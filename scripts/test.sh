#!/usr/bin/env bash
# Installs missing Debian packages, then builds and runs the whole test suite twice: Release
# (workflow `ci`, build/release) and then under AddressSanitizer + UndefinedBehaviorSanitizer
# (workflow `ci-sanitize`, build/debug, LeakSanitizer suppressions in tests/lsan.supp). Between
# the two, clang-tidy checks every C++ source changed since tests/clang_tidy_baseline.tsv was
# last written and fails on a warning the baseline does not list. This is what CI runs; it
# stops at the first stage that fails.
set -euo pipefail
cd "$(dirname "$0")/.."
# The former --sanitize flag is accepted and changes nothing: both stages always run.
if [ "$#" -gt 1 ] || { [ "$#" -eq 1 ] && [ "$1" != "--sanitize" ]; }; then
  echo "usage: scripts/test.sh   (no arguments; runs Release, then the sanitizer build)" >&2
  exit 2
fi
scripts/setup.sh
cmake --workflow --preset ci
scripts/clang_tidy.sh --since-baseline
cmake --workflow --preset ci-sanitize
