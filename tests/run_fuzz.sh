#!/usr/bin/env bash
# Usage: run_fuzz.sh FUZZ_SOURCE_DIR BUILD_DIR SECONDS TARGET [PREBUILT_FUZZER]
# Builds the libFuzzer target TARGET of the stand-alone clang project in FUZZ_SOURCE_DIR (unless
# a prebuilt fuzzer is given), then fuzzes it for SECONDS from the seeds in
# FUZZ_SOURCE_DIR/corpus (copied, so new units never land in the source tree).
# Exit 77 (ctest: skipped) when clang or the libFuzzer runtime is unavailable.
set -euo pipefail
src=$1 build=$2 seconds=$3 target=$4 fuzzer=${5:-}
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
  fuzzer=$build/$target
fi
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
cp "$src"/corpus/* "$corpus"/
# A finding exits 1: libFuzzer's own default, 77, is what ctest reads as "skipped".
"$fuzzer" -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=2048 -print_final_stats=1 \
  -error_exitcode=1 -timeout_exitcode=1 "$corpus"
