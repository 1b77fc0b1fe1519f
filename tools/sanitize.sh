#!/bin/sh
# The test suite under sanitizers (README "Fuzzing and sanitizers"), with the default compiler:
#   asan: build-asan, AddressSanitizer + UndefinedBehaviorSanitizer (UB is fatal), every ctest
#         test except the `soak` label and package_test (it packs and inspects files, it runs
#         no program of ours);
#   tsan: build-tsan, ThreadSanitizer, the threaded tests (tsan_tests below).
# Both -O1 -g1 (line tables: every report has file and line; at -O2 -g the ASan + UBSan build
# took three times as long: status_server.cpp alone 281 s against 87 s). Reports of every process
# (the tests and the motld/motl they start) are also written to build-*/sanitizer-reports/ and
# listed at the end. Exits 1 when a test fails or any report was written.
# Leaks inside Debian's libraries are suppressed by tools/lsan.supp, TSan's reports inside
# libOpenNI2 by tools/tsan.supp, each with its reason.
# Left out of both, by gtest filter: MultisensorTest.ATenTimesFasterReplayGivesTheRecordedSpeeds,
# which replays at ten times the sensors' rate and needs the throughput of an optimised build
# (it runs in every Release ctest).
# SANITIZE_EXCLUDE=REGEX leaves out the tests it matches (ctest -E).
# MOTL_BUILD_LOCK=FILE runs the configure and build steps under `flock FILE` (shared machines).
# Usage: tools/sanitize.sh [asan|tsan|all]   (default all)
set -eu
cd "$(dirname "$0")/.."
variant="${1:-all}"
case "$variant" in
  asan | tsan | all) ;;
  *) echo "usage: tools/sanitize.sh [asan|tsan|all]" >&2; exit 2 ;;
esac
jobs="$(nproc)"
exclude="${SANITIZE_EXCLUDE:-}"
# The tests whose processes run threads of ours side by side: the queues, the doorbell, the model
# slot, the learner thread, the pipeline, the status server and live view, the sensor clients, and
# every test of motld as a process. The offline tools' tests (rosbag, annotations, output schema,
# determinism, package) are left out: their one other thread is the learner thread, tested here
# alone and inside motld, and under TSan they would cost more than the rest together. So is
# multisensor_test: three sensors at real time are more than a TSan build processes on two cores
# (its counts of fused frames fall short); its threads are those of the motld tests here.
tsan_tests="doorbell_test spsc_queue_test model_slot_test learner_thread_test vlp16_pipeline_test
  status_server_test live_view_test daemon_output_test hokuyo_client_test xtion_client_test
  daemon_replay_test learning_loop_test motld_fault_test motld_stop_test motld_reload_test
  metrics_parse_test motl_replay_test live_view_browser_test"

locked() {
  if [ -n "${MOTL_BUILD_LOCK:-}" ]; then flock "$MOTL_BUILD_LOCK" "$@"; else "$@"; fi
}

# configure BUILD_DIR FLAGS: -O1 -g1 with FLAGS on every compile and link. The queue's and the
# slot's own TSan test targets are off: they cannot be mixed with these flags.
configure() {
  locked cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOTL_SANITIZE_THREAD=OFF \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_C_FLAGS="$2" -DCMAKE_CXX_FLAGS="$2" -DCMAKE_EXE_LINKER_FLAGS="$2" \
    -DCMAKE_SHARED_LINKER_FLAGS="$2" >/dev/null
}

# reports BUILD_DIR: lists the sanitizer reports written there; fails when there is any.
reports() {
  found=$(find "$1/sanitizer-reports" -type f 2>/dev/null | sort)
  if [ -z "$found" ]; then
    echo "sanitize: $1: no sanitizer reports"
    return 0
  fi
  echo "sanitize: $1: sanitizer reports:"
  for f in $found; do
    echo "== $f"
    grep -E "^(WARNING|ERROR|SUMMARY): |runtime error: " "$f" | head -n 5
  done
  return 1
}

failed=0
# gtest cases left out (see above); every other case of their programs runs.
export GTEST_FILTER="-MultisensorTest.ATenTimesFasterReplayGivesTheRecordedSpeeds"

if [ "$variant" != tsan ]; then
  # No vptr check: it probes the object's memory through a pipe, so while a test has exhausted
  # the file descriptors (status_server_test's accept back-off) every virtual call is reported
  # as "invalid vptr". ASan still catches the use-after-free that check would otherwise see.
  configure build-asan "-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  locked cmake --build build-asan -j"$jobs"
  rm -rf build-asan/sanitizer-reports
  mkdir -p build-asan/sanitizer-reports
  # log_path: a report of a motld or motl that a test started is not lost in its stderr.
  # LSAN_OPTIONS: the leaks of Debian's libraries, each named with its reason in tools/lsan.supp.
  ASAN_OPTIONS="detect_leaks=1:log_path=$PWD/build-asan/sanitizer-reports/asan" \
    LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0" \
    UBSAN_OPTIONS="print_stacktrace=1:log_path=$PWD/build-asan/sanitizer-reports/ubsan" \
    ctest --test-dir build-asan --output-on-failure --no-tests=error -j"$jobs" -LE soak \
    -E "^package_test\$${exclude:+|$exclude}" || failed=1
  reports build-asan || failed=1
fi

if [ "$variant" != asan ]; then
  configure build-tsan "-fsanitize=thread -fno-omit-frame-pointer"
  # Only what the selected tests need: the test programs and what they run (a test made with
  # motl_test has its target's name and depends on the motld and motl it starts).
  # shellcheck disable=SC2086
  locked cmake --build build-tsan -j"$jobs" --target $tsan_tests
  rm -rf build-tsan/sanitizer-reports
  mkdir -p build-tsan/sanitizer-reports
  selected=$(echo $tsan_tests | tr ' ' '|')
  # The reports inside Debian's libOpenNI2, each named with its reason in tools/tsan.supp.
  TSAN_OPTIONS="second_deadlock_stack=1:suppressions=$PWD/tools/tsan.supp:log_path=$PWD/build-tsan/sanitizer-reports/tsan" \
    ctest --test-dir build-tsan --output-on-failure --no-tests=error -j"$jobs" -R "^($selected)\$" \
    ${exclude:+-E "$exclude"} || failed=1
  reports build-tsan || failed=1
fi

exit "$failed"
