#!/usr/bin/env bash
# Runs every libFuzzer target (or those named) for SECONDS each, one process
# each (-jobs would share the 2 cores), from a copy of its seed corpus; prints
# executions, coverage and crashes per target. Needs the fuzz build:
#   CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGINGA_FUZZ=ON -DGINGA_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_all -j1
# Usage: tests/fuzz/run-long.sh [SECONDS=3600] [KIND...]   (exit 1 if any target crashed)
# FUZZ_RUNS=N also stops each target after N executions.
set -uo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-3600}
shift || true
kinds=("$@")
[ ${#kinds[@]} -eq 0 ] && kinds=(bvh position_csv music_to_dance beats model job landmark_map hardware trajectory check_report)
failed=0
for kind in "${kinds[@]}"; do
  bin=build-fuzz/tests/fuzz/fuzz_$kind
  [ -x "$bin" ] || { echo "$kind: $bin not built"; failed=1; continue; }
  work=$(mktemp -d)
  cp tests/fuzz/corpus/"$kind"/* "$work"/
  log=$(mktemp)
  # Crash inputs land in build-fuzz/crashes/<kind>/ for a reproducer: $bin FILE
  mkdir -p build-fuzz/crashes/"$kind"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "$bin" -max_total_time="$seconds" -runs="${FUZZ_RUNS:--1}" -max_len=16384 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix=build-fuzz/crashes/"$kind"/ "$work" >"$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -n 1)
  printf '%-15s exit %d  executions %s  %s  %s  corpus %s files\n' "$kind" "$rc" "${execs:-?}" "${cov:-cov: ?}" "${ft:-ft: ?}" "$(ls "$work" | wc -l)"
  if [ $rc -ne 0 ]; then
    failed=1
    grep -m 5 -E 'ERROR|SUMMARY|terminate|what\(\)' "$log"
  fi
  rm -rf "$work" "$log"
done
exit $failed
