#!/usr/bin/env bash
# Usage: run_fuzz.sh FUZZ_SOURCE_DIR BUILD_DIR SECONDS [PREBUILT_FUZZER]
# Builds the parser fuzzer with clang if no prebuilt one is given, then fuzzes for SECONDS.
# Exit 77 (ctest: skipped) when clang or libFuzzer is unavailable.
set -euo pipefail
src=$1 build=$2 seconds=$3 fuzzer=${4:-}
if [ -z "$fuzzer" ]; then
  clangxx=$(command -v clang++ || true)
  if [ -z "$clangxx" ]; then echo "clang++ not found: fuzz run skipped"; exit 77; fi
  if ! cmake -S "$src" -B "$build" -DCMAKE_CXX_COMPILER="$clangxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$build.log" 2>&1 \
     || ! cmake --build "$build" -j1 >>"$build.log" 2>&1; then
    if grep -qi "fuzzer" "$build.log" && ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-*.a >/dev/null 2>&1; then
      echo "libFuzzer runtime not installed: fuzz run skipped"; exit 77
    fi
    cat "$build.log"; exit 1
  fi
  fuzzer=$build/ik6r-fuzz-packet-parser
fi
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
# Seeds: a few valid frames (ping status, stuffed status, sync write) so the fuzzer starts deep.
printf '\xff\xff\xfd\x00\x01\x07\x00\x55\x00\x08\xd2\x00\x65\xa9' >"$corpus/ping_status"
printf '\xff\xff\xfd\x00\x01\x09\x00\x55\x00\xff\xff\xfd\xfd\xff\xda\x9e' >"$corpus/stuffed_status"
printf '\xff\xff\xfd\x00\xfe\x13\x00\x83\x32\x02\x01\x00\x01\x01\x02\x01\x03\x01\x04\x01\x05\x01\x06\x01\x29\x40' >"$corpus/sync_write"
"$fuzzer" -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=1024 -print_final_stats=1 "$corpus"
