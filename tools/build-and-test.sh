#!/bin/sh
# Configures, builds (Release, all cores) and runs the whole ctest suite from the source tree,
# then every fuzz target for FUZZ_SECONDS (default 5) under libFuzzer with ASan + UBSan
# (tools/fuzz.sh, its own clang build in build-fuzz; README "Fuzzing and sanitizers");
# FUZZ_SECONDS=0 leaves the fuzzing out.
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure --no-tests=error -j"$(nproc)"
fuzz_seconds="${FUZZ_SECONDS:-5}"
[ "$fuzz_seconds" = 0 ] || tools/fuzz.sh "$fuzz_seconds"
