#!/bin/sh
# Configures, builds (Release, all cores) and runs the whole ctest suite from the source tree;
# then every fuzz target for FUZZ_SECONDS (default 5) under libFuzzer with ASan + UBSan
# (tools/fuzz.sh, its own clang build in build-fuzz); then, when SANITIZE names them, the tests
# again under the sanitizers (asan: ASan + UBSan, tsan: TSan on the threaded tests, all: both;
# tools/sanitize.sh, its builds in build-asan and build-tsan). README "Fuzzing and sanitizers".
# FUZZ_SECONDS=0 leaves the fuzzing out. SANITIZE defaults to all (what CI runs); none leaves the
# sanitizers out.
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure --no-tests=error -j"$(nproc)"
fuzz_seconds="${FUZZ_SECONDS:-5}"
[ "$fuzz_seconds" = 0 ] || tools/fuzz.sh "$fuzz_seconds"
sanitize="${SANITIZE:-all}"
case "$sanitize" in
  none) ;;
  asan | tsan | all) tools/sanitize.sh "$sanitize" ;;
  *) echo "build-and-test: SANITIZE must be none, asan, tsan or all, not '$sanitize'" >&2; exit 2 ;;
esac
