#!/bin/sh
# Fuzzes every parser with libFuzzer under ASan + UBSan (README "Fuzzing and sanitizers"):
# configures build-fuzz with clang and MOTL_FUZZ=ON, builds the targets, writes the seed corpora
# and runs each target for SECONDS_PER_TARGET (default 10), one after the other. Prints each
# target's executions; exits 1 on any finding (crash, sanitizer report, leak, timeout,
# out-of-memory), whose reproducer is left in build-fuzz/fuzz/artifacts/TARGET/ (run the target
# on that file to replay it). The corpora grow in build-fuzz/fuzz/corpus/ across runs.
# MOTL_BUILD_LOCK=FILE runs the configure and build steps under `flock FILE` (shared machines).
# Usage: tools/fuzz.sh [SECONDS_PER_TARGET]
set -eu
cd "$(dirname "$0")/.."
seconds="${1:-10}"
case "$seconds" in
  '' | *[!0-9]*) echo "usage: tools/fuzz.sh [SECONDS_PER_TARGET]" >&2; exit 2 ;;
esac

locked() {
  if [ -n "${MOTL_BUILD_LOCK:-}" ]; then flock "$MOTL_BUILD_LOCK" "$@"; else "$@"; fi
}

build=build-fuzz
locked cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DMOTL_FUZZ=ON -DMOTL_SANITIZE_THREAD=OFF >/dev/null
locked cmake --build "$build" --target motl_fuzz -j"$(nproc)"

work="$build/fuzz"
rm -rf "$work/seeds" "$work/logs"
mkdir -p "$work/seeds" "$work/logs"
"$build/tests/fuzz/motl_fuzz_seeds" . "$work/seeds" >/dev/null

symbolizer=$(command -v llvm-symbolizer || command -v llvm-symbolizer-14 || true)
[ -z "$symbolizer" ] || export ASAN_SYMBOLIZER_PATH="$symbolizer"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"

failed=""
for target in vlp16_stream pcap_frame pcap_file odometry model sample_store config http_request scip_reply \
  hokuyo_stream leg_model upper_body upper_body_template laser_scans depth_frames \
  revolutions training_request xtion_frame ros_messages; do
  case "$target" in
    vlp16_stream) options="-max_len=16384" ;;          # up to 13 data packets
    pcap_file) options="-max_len=32768" ;;             # a file of ~25 records
    config) options="-dict=$work/seeds/config.dict" ;;
    http_request) options="-dict=tests/fuzz/http.dict -max_len=8192" ;;  # the server reads 8 KiB
    scip_reply | hokuyo_stream) options="-max_len=16384" ;;  # a few scans of 1,081 steps
    xtion_frame) options="-max_len=16384" ;;           # frames of up to 64x64 pixels
    ros_messages) options="-max_len=16384" ;;          # a VelodyneScan of a few packets, small images and clouds
    *) options="" ;;
  esac
  # Seeds: generated into $work/seeds/TARGET (none for some targets) and committed text seeds
  # in tests/fuzz/seeds/TARGET.
  mkdir -p "$work/corpus/$target" "$work/artifacts/$target" "$work/seeds/$target"
  set -- "$work/corpus/$target" "$work/seeds/$target"
  [ ! -d "tests/fuzz/seeds/$target" ] || set -- "$@" "tests/fuzz/seeds/$target"
  log="$work/logs/$target.log"
  status=0
  # shellcheck disable=SC2086
  "$build/tests/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/$target/" $options "$@" >"$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  corpus=$(find "$work/corpus/$target" -type f | wc -l)
  if [ "$status" -eq 0 ]; then
    echo "fuzz_$target: ${execs:-?} executions in ${seconds} s, corpus $corpus, no finding"
  else
    echo "fuzz_$target: ${execs:-?} executions, FINDING (exit $status), log $log:"
    grep -E "ERROR: |runtime error: |SUMMARY: |Test unit written to|==ERROR" "$log" | head -n 20 | sed 's/^/  /'
    failed="$failed $target"
  fi
done

if [ -n "$failed" ]; then
  echo "fuzz: findings in:$failed"
  exit 1
fi
echo "fuzz: no findings"
