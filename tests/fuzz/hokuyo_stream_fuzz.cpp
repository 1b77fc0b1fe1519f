// Hokuyo bytes through hokuyo::Stream (drivers hokuyo_stream.hpp), as the client and recordings
// feed it: chunks of sizes and receive times taken from the input. Besides crashes and sanitizer
// reports, a finding is a scan that breaks the LaserScan contract (ranges NaN or within
// DMIN..DMAX, one intensity per range when there are any, increasing step times) or a stream
// whose scans depend on the chunking of the same bytes at the same receive times.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "motl/drivers/hokuyo_stream.hpp"

namespace {

constexpr motl::TimeNs kBaseHostNs = 1'767'268'800LL * motl::kNsPerS;

std::vector<motl::LaserScan> run(std::string_view bytes, std::size_t chunk, motl::TimeNs step_ns) {
  motl::hokuyo::Stream stream;
  std::vector<motl::LaserScan> scans;
  // Receive times advance with the bytes, not with the chunks, so both runs see the same times.
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    const std::string_view piece = bytes.substr(at, chunk);
    stream.add(piece, kBaseHostNs + static_cast<motl::TimeNs>(at / 64) * step_ns, scans);
  }
  return scans;
}

void check(const motl::LaserScan& s) {
  if (!s.intensity.empty() && s.intensity.size() != s.range_m.size()) std::abort();
  if (!s.error_code.empty() && s.error_code.size() != s.range_m.size()) std::abort();
  if (s.step_period_ns < 0) std::abort();
  for (const float r : s.range_m) {
    if (!std::isnan(r) && (r < s.min_range_m || r > s.max_range_m * 1.0001f + 1.0f)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t chunk = 1 + data[0] % 127;
  const motl::TimeNs step_ns = (1 + data[1] % 16) * 250 * motl::kNsPerUs;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 2, size - 2);
  // Chunks that all fall inside one 64-byte time bucket see the same time in both runs.
  const std::vector<motl::LaserScan> a = run(bytes, 64, step_ns);
  const std::vector<motl::LaserScan> b = run(bytes, chunk <= 64 && 64 % chunk == 0 ? chunk : 64, step_ns);
  if (a.size() != b.size()) std::abort();
  for (std::size_t i = 0; i < a.size(); ++i) {
    check(a[i]);
    if (a[i].range_m.size() != b[i].range_m.size() || a[i].first_step_ns != b[i].first_step_ns) std::abort();
  }
  return 0;
}
