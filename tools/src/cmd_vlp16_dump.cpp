// `motl vlp16-dump FILE.pcap`: decoded points as CSV, or a summary of the capture.

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"

namespace motl::tools {

namespace {

constexpr const char* kUsage =
    "usage: motl vlp16-dump FILE.pcap [--summary] [--port N] [--position-port N] [--cut-azimuth DEG]\n"
    "\n"
    "Decodes the VLP-16 packets of a pcap file and prints every point as CSV:\n"
    "  revolution,laser,return,azimuth_deg,distance_m,intensity,x,y,z,stamp_ns\n"
    "return: 0 strongest, 1 last, 2 strongest and last (dual mode, one point for both).\n"
    "x, y, z in metres in the sensor frame (x forward, y left, z up); stamp_ns is host time.\n"
    "\n"
    "  --summary           print packets, revolutions, points, product, return mode and errors instead\n"
    "  --port N            data port (default 2368; 0 = any port, packets told apart by size)\n"
    "  --position-port N   position packet port (default 8308)\n"
    "  --cut-azimuth DEG   azimuth where a revolution ends (default 180, the rear)\n"
    "\n"
    "Exit status: 0 when VLP-16 data was decoded, 1 when none was (for example a capture of a\n"
    "sensor that is not of the VLP-16 family), 2 on bad arguments.\n";

const char* return_mode_name(std::uint8_t mode) {
  switch (mode) {
    case 0x37: return "strongest";
    case 0x38: return "last";
    case 0x39: return "dual";
    default: return "none";
  }
}

void print_revolution(const Revolution& revolution) {
  for (const LidarPoint& p : revolution.points) {
    std::printf("%" PRIu64 ",%u,%u,%.3f,%.3f,%u,%.4f,%.4f,%.4f,%" PRId64 "\n", revolution.index, p.laser,
                static_cast<unsigned>(p.return_kind), p.azimuth_deg, p.distance_m, p.intensity, p.x_m, p.y_m,
                p.z_m, p.stamp_ns);
  }
}

std::uint16_t parse_port(const char* text) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value < 0 || value > 65535) {
    throw std::invalid_argument(std::string("not a port number: '") + text + "'");
  }
  return static_cast<std::uint16_t>(value);
}

}  // namespace

int cmd_vlp16_dump(int argc, char** argv) {
  std::string path;
  bool summary = false;
  vlp16::StreamOptions options;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      const bool has_value = i + 1 < argc;
      if (arg == "--help" || arg == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (arg == "--summary") {
        summary = true;
      } else if (arg == "--port" && has_value) {
        options.data_port = parse_port(argv[++i]);
      } else if (arg == "--position-port" && has_value) {
        options.position_port = parse_port(argv[++i]);
      } else if (arg == "--cut-azimuth" && has_value) {
        options.assembler.cut_azimuth_deg = std::stod(argv[++i]);
      } else if (!arg.empty() && arg[0] != '-' && path.empty()) {
        path = arg;
      } else {
        throw std::invalid_argument("unexpected argument '" + arg + "'");
      }
    }
    if (path.empty()) throw std::invalid_argument("no pcap file given");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl vlp16-dump: %s\n\n%s", e.what(), kUsage);
    return 2;
  }

  PcapSource source({path, {}});
  vlp16::Stream stream(options);
  std::vector<Revolution> revolutions;
  Datagram datagram;
  if (!summary) std::puts("revolution,laser,return,azimuth_deg,distance_m,intensity,x,y,z,stamp_ns");
  std::uint64_t revolution_count = 0;
  auto emit = [&](const Revolution& r) {
    ++revolution_count;
    if (!summary) print_revolution(r);
  };
  while (source.read(datagram, std::chrono::milliseconds(0)) == ReadResult::kDatagram) {
    stream.add(datagram, revolutions);
    for (const Revolution& r : revolutions) emit(r);
    revolutions.clear();
  }
  if (const auto last = stream.finish()) emit(*last);

  const vlp16::StreamCounters& c = stream.counters();
  const SourceStats s = source.stats();
  if (summary) {
    std::printf("records: %" PRIu64 "\n", source.records());
    std::printf("udp datagrams: %" PRIu64 "\n", s.datagrams);
    std::printf("data packets: %" PRIu64 "\n", c.data_packets);
    std::printf("position packets: %" PRIu64 "\n", c.position_packets);
    std::printf("revolutions: %" PRIu64 "\n", revolution_count);
    std::printf("points: %" PRIu64 "\n", c.points);
    std::printf("product: %s (0x%02X)\n", c.data_packets ? vlp16::product_name(c.product_id) : "none",
                c.product_id);
    std::printf("return mode: %s\n", return_mode_name(c.return_mode));
    std::printf("lost packets: %" PRIu64 "\n", c.assembler.lost_packets);
    std::printf("reordered packets: %" PRIu64 "\n", c.assembler.reordered);
    std::printf("errors: %" PRIu64 "\n", c.drops() + s.truncated + s.malformed);
    for (std::size_t e = 1; e < vlp16::kDecodeErrorCount; ++e) {
      if (c.errors[e] != 0) {
        std::printf("  %s: %" PRIu64 "\n", vlp16::to_string(static_cast<vlp16::DecodeError>(e)), c.errors[e]);
      }
    }
    if (s.truncated) std::printf("  truncated records: %" PRIu64 "\n", s.truncated);
    if (s.malformed) std::printf("  malformed records: %" PRIu64 "\n", s.malformed);
    if (s.filtered) std::printf("skipped (not VLP-16 UDP): %" PRIu64 "\n", s.filtered);
  }
  if (!s.error.empty()) std::fprintf(stderr, "motl vlp16-dump: %s: %s\n", path.c_str(), s.error.c_str());
  if (c.data_packets == 0) {
    std::fprintf(stderr, "motl vlp16-dump: %s: no VLP-16 data decoded%s%s\n", path.c_str(),
                 stream.last_error().empty() ? "" : ": ", stream.last_error().c_str());
    return 1;
  }
  if (!stream.last_error().empty()) {
    std::fprintf(stderr, "motl vlp16-dump: %s: some packets refused, last: %s\n", path.c_str(),
                 stream.last_error().c_str());
  }
  return 0;
}

}  // namespace motl::tools
