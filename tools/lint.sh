#!/usr/bin/env bash
# Lint (CI runs it from .ci/run): clang-format (.clang-format: Google-based,
# 120 columns) and clang-tidy (.clang-tidy) on the C++ sources.
#
#   tools/lint.sh [--changed REV] [--build DIR] [--jobs N] [--format-only]
#
# clang-format: every tracked .cc/.h file must be formatted
# (`clang-format --dry-run -Werror`; fix with `clang-format -i FILE`).
# clang-tidy: the .cc files of tga/ retarget/ sim/ tools/ (all of them, or
# with --changed REV those changed since REV, and those whose header
# changed), N at a time (default 2), with DIR/compile_commands.json
# (default build/; configure first: cmake -S . -B build).
# Exit 0: clean; 1: findings (listed); 2: usage or a missing tool.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build changed="" jobs=2 tidy_too=1
while [ $# -gt 0 ]; do
  case "$1" in
    --changed) changed="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --format-only) tidy_too=0; shift ;;
    *) echo "usage: tools/lint.sh [--changed REV] [--build DIR] [--jobs N] [--format-only]" >&2; exit 2 ;;
  esac
done
for tool in clang-format clang-tidy; do
  command -v "$tool" >/dev/null || { echo "lint: $tool not found (tools/install-deps.sh installs it)" >&2; exit 2; }
done
[ $tidy_too = 0 ] || [ -f "$build/compile_commands.json" ] || { echo "lint: no $build/compile_commands.json (cmake -S . -B $build)" >&2; exit 2; }
status=0
start=$(date +%s)

mapfile -t sources < <(git ls-files '*.cc' '*.h')
if ! clang-format --dry-run -Werror "${sources[@]}"; then
  echo "lint: clang-format: the files above are not formatted (clang-format -i FILE)"; status=1
fi
echo "lint: clang-format: ${#sources[@]} files checked ($(( $(date +%s) - start )) s)"

[ $tidy_too = 1 ] || exit $status
if [ -n "$changed" ]; then
  # .cc files changed since REV, and the .cc of a changed header.
  mapfile -t tidy < <(git diff --name-only --diff-filter=d "$changed" -- 'tga/*' 'retarget/*' 'sim/*' 'tools/*' |
                      sed -n 's/\.h$/.cc/; /\.cc$/p' | sort -u | while read -r f; do [ -f "$f" ] && echo "$f"; done)
else
  mapfile -t tidy < <(git ls-files 'tga/*.cc' 'retarget/*.cc' 'sim/*.cc' 'tools/*.cc')
fi
tidy_start=$(date +%s)
if [ ${#tidy[@]} -gt 0 ]; then
  log=$(mktemp)
  if ! printf '%s\n' "${tidy[@]}" | xargs -P "$jobs" -n 1 clang-tidy -p "$build" --quiet >"$log" 2>&1; then
    grep -E 'warning:|error:' "$log" | sort -u
    echo "lint: clang-tidy: findings above"; status=1
  fi
  rm -f "$log"
fi
echo "lint: clang-tidy: ${#tidy[@]} files${changed:+ changed since $changed} ($(( $(date +%s) - tidy_start )) s on $jobs jobs)"
exit $status
