#!/usr/bin/env bash
# Instructions per pose for each row of bench_solver_count (the same data set and options as
# bench_solver's rows), from valgrind --tool=callgrind: deterministic, so one run is enough and
# machines can be compared. Usage: bench/solver/instructions.sh [BUILD_DIR] [ROW...]
set -euo pipefail
build=${1:-build}
shift || true
tool=$build/bench/solver/bench_solver_count
rows=("$@")
[ ${#rows[@]} -eq 0 ] && mapfile -t rows < <("$tool" list)
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for row in "${rows[@]}"; do
  valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*count*' "$tool" "$row" >/dev/null 2>&1
  total=$(callgrind_annotate "$out" | awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1 }')
  printf '%-36s %8.0f instructions/pose\n' "$row" "$(echo "$total / 4096" | bc -l)"
done
