#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) on the project's C++ sources and fails on any warning
# that tests/clang_tidy_baseline.tsv does not already list.
#   scripts/clang_tidy.sh                 files changed since main's merge base (or HEAD~1 on main)
#   scripts/clang_tidy.sh --last-commit   files the last commit changed (a merge: all it brought)
#   scripts/clang_tidy.sh --since-baseline  files changed since the commit that last wrote the
#                                         baseline (what CI runs: scripts/test.sh)
#   scripts/clang_tidy.sh --all           every .cpp under framework/ methods/ scenes/ tests/
#   scripts/clang_tidy.sh FILE...         the named files
# Options (before the files):
#   --write-baseline  record the warnings of the checked files as accepted (replaces their
#                     entries in the baseline; with --all, the whole baseline)
#   --strict          fail on every warning, accepted or not
# The baseline counts distinct warnings per (file, check) — line numbers move with every edit,
# counts do not — so a change may move or remove accepted warnings but not add one. A header's
# warnings are found through the .cpp files that include it. Uses
# build/release/compile_commands.json (configure with `cmake --preset release` first;
# CLANG_TIDY_BUILD=DIR picks another build directory). Exit code 1 on a new warning, 2 on misuse.
set -euo pipefail
cd "$(dirname "$0")/.."
db=${CLANG_TIDY_BUILD:-build/release}
baseline=tests/clang_tidy_baseline.tsv
mode=changed
write=0
strict=0
files=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --all) mode=all; shift ;;
    --last-commit) mode=last; shift ;;
    --since-baseline) mode=since; shift ;;
    --write-baseline) write=1; shift ;;
    --strict) strict=1; shift ;;
    -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "clang_tidy: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) mode=files; files+=("$1"); shift ;;
  esac
done
if [ ! -f "$db/compile_commands.json" ]; then
  echo "clang_tidy: $db/compile_commands.json missing; run: cmake --preset release" >&2
  exit 2
fi
if ! command -v clang-tidy >/dev/null 2>&1; then
  echo "clang_tidy: clang-tidy not found (Debian package clang-tidy; scripts/setup.sh installs it)" >&2
  exit 2
fi
sources=('framework/*.cpp' 'methods/*.cpp' 'scenes/*.cpp' 'tests/*.cpp')
case "$mode" in
  all) mapfile -t files < <(git ls-files "${sources[@]}") ;;
  last)
    if git rev-parse -q --verify HEAD~1 >/dev/null; then
      mapfile -t files < <(git diff --name-only --diff-filter=AMR HEAD~1 HEAD -- "${sources[@]}")
    else
      mapfile -t files < <(git ls-files "${sources[@]}")
    fi ;;
  since)
    base=$(git log -1 --format=%H -- "$baseline" 2>/dev/null || true)
    if [ -z "$base" ]; then
      mapfile -t files < <(git ls-files "${sources[@]}")
    else
      mapfile -t files < <(git diff --name-only --diff-filter=AMR "$base" HEAD -- "${sources[@]}")
    fi ;;
  changed)
    base=$(git merge-base HEAD main 2>/dev/null || true)
    if [ -z "$base" ] || [ "$base" = "$(git rev-parse HEAD)" ]; then base=HEAD~1; fi
    mapfile -t files < <(git diff --name-only --diff-filter=AMR "$base" -- "${sources[@]}") ;;
esac
# Only files the build knows (generated and fuzz-only sources are not in the database).
checked=()
for f in "${files[@]}"; do
  if grep -q "\"file\": \".*/$f\"" "$db/compile_commands.json"; then checked+=("$f"); fi
done
if [ ${#checked[@]} -eq 0 ]; then
  echo "clang_tidy: no C++ sources to check"
  exit 0
fi
echo "clang_tidy: checking ${#checked[@]} file(s) with $(nproc) jobs"
start=$(date +%s)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# One output file per source; clang-tidy's exit status is ignored (the warnings decide).
printf '%s\n' "${checked[@]}" |
  xargs -P "$(nproc)" -I{} sh -c \
    'clang-tidy -p "$1" --quiet --extra-arg=-Wno-unknown-warning-option "$2" \
       > "$3/$(echo "$2" | tr / _).log" 2>/dev/null || true' sh "$db" {} "$out"
root=$(pwd)
# Distinct warnings: "file<TAB>line<TAB>col<TAB>check<TAB>message", file relative to the root.
cat "$out"/*.log | sed -n 's/^\(\/[^:]*\):\([0-9]*\):\([0-9]*\): \(warning\|error\): \(.*\) \[\([a-z0-9.,-]*\)\]$/\1\t\2\t\3\t\6\t\5/p' |
  sed "s|^$root/||; s/\t\([a-z0-9.-]*\),-warnings-as-errors\t/\t\1\t/" | sort -u > "$out/found.tsv"
# Per (file, check) counts of what was found.
cut -f1,4 "$out/found.tsv" | sort | uniq -c | awk '{print $2 "\t" $3 "\t" $1}' > "$out/counts.tsv"
touch "$baseline"
status=0
if [ $write -eq 1 ]; then
  # Keep the entries of files not checked now (whose warnings were not looked at), replace the
  # rest. A header is replaced when any checked file reported on it.
  printf '%s\n' "${checked[@]}" > "$out/checked.txt"
  cut -f1 "$out/counts.tsv" | sort -u >> "$out/checked.txt"
  if [ "$mode" = all ]; then : > "$out/kept.tsv"; else
    grep -v '^#' "$baseline" | awk -F'\t' -v list="$out/checked.txt" \
      'FILENAME == list {seen[$1]=1; next} !($1 in seen)' "$out/checked.txt" - > "$out/kept.tsv" || true
  fi
  { echo "# clang-tidy warnings accepted for now: file, check, distinct count (scripts/clang_tidy.sh)"
    sort "$out/kept.tsv" "$out/counts.tsv"; } > "$baseline"
  echo "clang_tidy: baseline written: $(grep -vc '^#' "$baseline") (file, check) entries," \
       "$(grep -v '^#' "$baseline" | awk -F'\t' '{s+=$3} END {print s+0}') warnings"
else
  # New: a (file, check) count above the baseline's (or any, with --strict).
  awk -F'\t' -v strict=$strict -v base="$baseline" 'FILENAME == base { if ($0 !~ /^#/) allowed[$1 "\t" $2] = $3; next }
       { key = $1 "\t" $2; if (strict || $3 > allowed[key] + 0)
           print key "\t" $3 "\t" (allowed[key] + 0) }' "$baseline" "$out/counts.tsv" > "$out/new.tsv"
  if [ -s "$out/new.tsv" ]; then
    status=1
    echo "clang_tidy: new warnings (file, check, found, accepted):"
    cat "$out/new.tsv"
    awk -F'\t' 'NR==FNR {bad[$1 "\t" $2]=1; next} ($1 "\t" $4) in bad {print $1 ":" $2 ":" $3 ": " $5 " [" $4 "]"}' \
      "$out/new.tsv" "$out/found.tsv"
  fi
fi
total=$(wc -l < "$out/found.tsv")
echo "clang_tidy: ${#checked[@]} file(s) in $(( $(date +%s) - start )) s; ${total} distinct warning(s);" \
     "$([ $status -eq 0 ] && echo 'none new' || echo 'NEW ones above')"
exit $status
