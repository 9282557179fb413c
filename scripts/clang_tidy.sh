#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) on the project's C++ sources.
#   scripts/clang_tidy.sh                 files changed since main's merge base (or HEAD~1 on main)
#   scripts/clang_tidy.sh --all           every .cpp under framework/ methods/ scenes/ tests/
#   scripts/clang_tidy.sh FILE...         the named files
# Uses build/release/compile_commands.json (configure with `cmake --preset release` first;
# CLANG_TIDY_BUILD=DIR picks another build directory).
# Exit code 1 when any check fires; 0 when clean or nothing to check.
set -euo pipefail
cd "$(dirname "$0")/.."
db=${CLANG_TIDY_BUILD:-build/release}
if [ ! -f "$db/compile_commands.json" ]; then
  echo "clang_tidy: $db/compile_commands.json missing; run: cmake --preset release" >&2
  exit 2
fi
if ! command -v clang-tidy >/dev/null 2>&1; then
  echo "clang_tidy: clang-tidy not found (Debian package clang-tidy; scripts/setup.sh installs it)" >&2
  exit 2
fi
files=()
if [ "$#" -eq 1 ] && [ "$1" = "--all" ]; then
  mapfile -t files < <(git ls-files 'framework/*.cpp' 'methods/*.cpp' 'scenes/*.cpp' 'tests/*.cpp')
elif [ "$#" -gt 0 ]; then
  files=("$@")
else
  base=$(git merge-base HEAD main 2>/dev/null || true)
  if [ -z "$base" ] || [ "$base" = "$(git rev-parse HEAD)" ]; then base=HEAD~1; fi
  mapfile -t files < <(git diff --name-only --diff-filter=AMR "$base" -- \
                         'framework/*.cpp' 'methods/*.cpp' 'scenes/*.cpp' 'tests/*.cpp')
fi
# Only files the build knows (generated and fuzz-only sources are not in the database).
checked=()
for f in "${files[@]}"; do
  if grep -q "\"file\": \".*/$f\"" "$db/compile_commands.json"; then checked+=("$f"); fi
done
if [ ${#checked[@]} -eq 0 ]; then
  echo "clang_tidy: no C++ sources to check"
  exit 0
fi
echo "clang_tidy: checking ${#checked[@]} file(s)"
start=$(date +%s)
status=0
printf '%s\n' "${checked[@]}" |
  xargs -P "$(nproc)" -n 1 clang-tidy -p "$db" --quiet \
    --extra-arg=-Wno-unknown-warning-option 2>/dev/null || status=1
echo "clang_tidy: ${#checked[@]} file(s) in $(( $(date +%s) - start )) s: $([ $status -eq 0 ] && echo clean || echo 'warnings above')"
exit $status
