// Decode + assembly throughput of the VLP-16 path on one core.
//
//   vlp16_bench                       synthetic 600 RPM stream (every record returns)
//   MOTL_BENCH_PCAP=rec/vlp16.pcap vlp16_bench   a recording, e.g. from `motl sim`
//
// Reports revolutions/s and packets/s for vlp16::Stream (codec, clock, unpacking, assembly).

#include <benchmark/benchmark.h>

#include <cstdlib>

#include "../unit/vlp16_synth.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"

namespace {

using namespace motl;

std::vector<Datagram> synthetic_packets(int count) {
  test::SynthSensor sensor;
  std::vector<Datagram> out;
  out.reserve(count);
  for (int i = 0; i < count; ++i) {
    sensor.distance = static_cast<std::uint16_t>(1000 + (i * 37) % 3000);
    out.push_back(sensor.next_datagram(1'767'268'800LL * kNsPerS + i * 1'327'104LL));
  }
  return out;
}

std::vector<Datagram> recorded_packets(const char* path) {
  PcapSource source({path, {vlp16::kDefaultDataPort}});
  std::vector<Datagram> out;
  Datagram d;
  while (source.read(d, {}) == ReadResult::kDatagram) out.push_back(d);
  return out;
}

void run(benchmark::State& state, const std::vector<Datagram>& packets) {
  std::uint64_t revolutions = 0, points = 0;
  std::vector<Revolution> completed;
  for (auto _ : state) {
    vlp16::Stream stream;
    for (const Datagram& d : packets) {
      stream.add(d, completed);
      revolutions += completed.size();
      for (const Revolution& r : completed) points += r.points.size();
      completed.clear();
    }
    benchmark::DoNotOptimize(points);
  }
  state.counters["revolutions_per_s"] = benchmark::Counter(static_cast<double>(revolutions), benchmark::Counter::kIsRate);
  state.counters["packets_per_s"] =
      benchmark::Counter(static_cast<double>(packets.size() * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}

void BM_DecodeAndAssembleSynthetic(benchmark::State& state) {
  static const std::vector<Datagram> packets = synthetic_packets(754 * 10);
  run(state, packets);
}
BENCHMARK(BM_DecodeAndAssembleSynthetic)->Unit(benchmark::kMillisecond);

void BM_DecodeAndAssembleRecording(benchmark::State& state) {
  const char* path = std::getenv("MOTL_BENCH_PCAP");
  if (path == nullptr) {
    state.SkipWithError("set MOTL_BENCH_PCAP to a VLP-16 pcap to run this benchmark");
    return;
  }
  static const std::vector<Datagram> packets = recorded_packets(path);
  run(state, packets);
}
BENCHMARK(BM_DecodeAndAssembleRecording)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
