// `motl bench bag`: reading the VLP-16 from a ROS1 bag against reading the same packets from a
// pcap, both through MOTL's VLP-16 codec to revolutions, on one core, in the same process.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench.hpp"
#include "bench_util.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/ros_bag.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"

namespace motl::tools {
namespace {

namespace fs = std::filesystem;

struct Read {
  double seconds = 0.0;
  std::uint64_t packets = 0, revolutions = 0, points = 0;
};

// The codec and the counts, whatever the packets come from.
struct Decoder {
  vlp16::Stream stream;
  std::vector<Revolution> done;
  Read r;
  void add(const Datagram& d) {
    stream.add(d, done);
    ++r.packets;
    for (const Revolution& rev : done) r.points += rev.points.size();
    r.revolutions += done.size();
    done.clear();
  }
};

Read read_bag(const std::string& path) {
  const auto start = BenchClock::now();
  rosbag_io::BagReader reader(path);
  Decoder decoder;
  Datagram d;
  d.size = static_cast<std::uint16_t>(rosbag_io::kVlp16PacketBytes);
  d.dst_port = vlp16::kDefaultDataPort;
  reader.read_vlp16(rosbag_io::kDefaultVlp16Topic, [&](const rosbag_io::Vlp16Packet& p) {
    std::copy(p.bytes.begin(), p.bytes.end(), d.bytes.begin());
    d.host_stamp_ns = p.stamp_ns;
    decoder.add(d);
  });
  decoder.r.seconds = ms_since(start) / 1e3;
  return decoder.r;
}

Read read_pcap(const std::string& path) {
  const auto start = BenchClock::now();
  PcapSource source(PcapSourceOptions{path, {vlp16::kDefaultDataPort}});
  Decoder decoder;
  Datagram d;
  while (source.read(d, std::chrono::milliseconds(0)) == ReadResult::kDatagram) decoder.add(d);
  decoder.r.seconds = ms_since(start) / 1e3;
  return decoder.r;
}

}  // namespace

int bench_bag(const BenchOptions& options) {
  std::string pattern = (fs::temp_directory_path() / "motl-bench-bag-XXXXXX").string();
  const char* tmp = ::mkdtemp(pattern.data());
  if (tmp == nullptr) {
    std::perror("motl bench bag: mkdtemp");
    return 1;
  }
  const fs::path dir = tmp;
  int status = 0;
  try {
    // The scene's data packets, once into a pcap and once into a bag (a VelodyneScan a revolution).
    const sim::Scene scene = sim::load_scene_file(options.scene);
    const sim::World world(scene, options.seed, options.seconds + 60.0);
    sim::Vlp16Renderer renderer(world, scene.vlp16, sim::default_start_utc_ns(), options.seed);
    const TimeNs end_ns = renderer.start_utc_ns() + static_cast<TimeNs>(options.seconds * 1e9);
    {
      PcapWriter pcap((dir / "vlp16.pcap").string());
      rosbag_io::BagWriter bag((dir / "vlp16.bag").string());
      std::vector<rosbag_io::Vlp16Packet> scan;
      sim::RenderedPacket packet;
      while (renderer.next_stamp_ns() < end_ns) {
        renderer.render(packet);
        pcap.write(packet.send_ns, sim::kSensorIp, vlp16::kDefaultDataPort, sim::kHostIp, vlp16::kDefaultDataPort,
                   packet.bytes.data(), packet.bytes.size());
        rosbag_io::Vlp16Packet p;
        p.stamp_ns = packet.send_ns;
        std::copy(packet.bytes.begin(), packet.bytes.end(), p.bytes.begin());
        scan.push_back(p);
        if (scan.size() == rosbag_io::kPacketsPerScan) {
          bag.write_vlp16_scan(rosbag_io::kDefaultVlp16Topic, scan, "velodyne");
          scan.clear();
        }
      }
      if (!scan.empty()) bag.write_vlp16_scan(rosbag_io::kDefaultVlp16Topic, scan, "velodyne");
    }
    std::vector<double> bag_s, pcap_s;
    Read b, p;
    for (int rep = 0; rep < options.repetitions; ++rep) {
      // Alternated, so that a busy moment of the machine falls on both.
      b = read_bag((dir / "vlp16.bag").string());
      p = read_pcap((dir / "vlp16.pcap").string());
      bag_s.push_back(b.seconds);
      pcap_s.push_back(p.seconds);
    }
    const double bag_median = percentile(bag_s, 0.5), pcap_median = percentile(pcap_s, 0.5);
    const std::uint64_t scans = (b.packets + rosbag_io::kPacketsPerScan - 1) / rosbag_io::kPacketsPerScan;
    std::printf("motl bench bag: %.0f s of %s, %llu packets (%llu VelodyneScans), %llu revolutions (median of %d)\n",
                options.seconds, fs::path(options.scene).stem().c_str(), static_cast<unsigned long long>(b.packets),
                static_cast<unsigned long long>(scans), static_cast<unsigned long long>(b.revolutions),
                options.repetitions);
    std::printf("  bag : %.0f messages/s, %.0f packets/s, %.0f revolutions/s (%.1fx real time)\n",
                static_cast<double>(scans) / bag_median, static_cast<double>(b.packets) / bag_median,
                static_cast<double>(b.revolutions) / bag_median, options.seconds / bag_median);
    std::printf("  pcap: %.0f packets/s, %.0f revolutions/s (%.1fx real time)\n",
                static_cast<double>(p.packets) / pcap_median, static_cast<double>(p.revolutions) / pcap_median,
                options.seconds / pcap_median);
    std::printf("  bag / pcap time: %.2f; the same revolutions and points: %s\n", bag_median / pcap_median,
                b.revolutions == p.revolutions && b.points == p.points ? "yes" : "NO");
    if (b.revolutions != p.revolutions || b.points != p.points) status = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motl bench bag: %s\n", e.what());
    status = 1;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return status;
}

}  // namespace motl::tools
