// `motl vlp16-dump FILE.pcap`: decoded points as CSV, or a summary of the capture.

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_exit.hpp"
#include "commands.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"

namespace motl::tools {

namespace {

constexpr const char* kDescription =
    "Decodes the VLP-16 packets of a pcap file and prints every point as CSV:\n"
    "  revolution,laser,return,azimuth_deg,distance_m,intensity,x,y,z,stamp_ns\n"
    "return: 0 strongest, 1 last, 2 strongest and last (dual mode, one point for both).\n"
    "x, y, z in metres in the sensor frame (x forward, y left, z up); stamp_ns is host time.";
constexpr const char* kFooter =
    "Exit status: 0 when VLP-16 data was decoded, 1 when none was (for example a capture of a\n"
    "sensor that is not of the VLP-16 family, or a file that cannot be read), 2 on bad arguments.";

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

}  // namespace

int cmd_vlp16_dump(int argc, char** argv) {
  std::string path;
  bool summary = false;
  vlp16::StreamOptions options;
  CLI::App app(kDescription, "motl vlp16-dump");
  app.footer(kFooter);
  app.add_option("file", path, "the pcap file (FILE.pcap)")->required();
  app.add_flag("--summary", summary,
               "print packets, revolutions, points, product, return mode and errors instead");
  app.add_option("--port", options.data_port, "data port (default 2368; 0 = any port, packets told apart by size)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--position-port", options.position_port, "position packet port (default 8308)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--cut-azimuth", options.assembler.cut_azimuth_deg,
                 "azimuth where a revolution ends, degrees (default 180, the rear)")
      ->check(CLI::Range(0.0, 360.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_exit(app, e);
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
