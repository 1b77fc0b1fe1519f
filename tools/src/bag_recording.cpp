#include "bag_recording.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "motl/core/laser_scan_codec.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_wire.hpp"
#include "motl/sim/odometry_csv.hpp"
#include "motl/sim/recording.hpp"

namespace motl::tools {

namespace fs = std::filesystem;

BagImport import_bag(const std::string& bag, const std::string& dir, const BagTopics& topics, bool quiet) {
  rosbag_io::BagReader reader(bag);
  BagImport r;
  // Every topic is checked (present, of its type and md5 sum) before anything is written.
  reader.check_topic(topics.vlp16, rosbag_io::kVelodyneScanType, rosbag_io::kVelodyneScanMd5);
  r.with_odometry = topics.odometry_required || reader.has_topic(topics.odometry);
  if (r.with_odometry) reader.check_topic(topics.odometry, rosbag_io::kOdometryType, rosbag_io::kOdometryMd5);
  r.with_laser_scans = topics.laser_scan_required || reader.has_topic(topics.laser_scan);
  if (r.with_laser_scans) reader.check_topic(topics.laser_scan, rosbag_io::kLaserScanType, rosbag_io::kLaserScanMd5);
  fs::create_directories(dir);
  {
    PcapWriter pcap((fs::path(dir) / "vlp16.pcap").string());
    r.scans = reader.read_vlp16(topics.vlp16, [&](const rosbag_io::Vlp16Packet& p) {
      pcap.write(p.stamp_ns, sim::kSensorIp, vlp16::kDefaultDataPort, sim::kHostIp, vlp16::kDefaultDataPort,
                 p.bytes.data(), p.bytes.size());
      if (++r.packets % 20000 == 0 && !quiet)
        std::fprintf(stderr, "\r%s: %llu VLP-16 packets", bag.c_str(), static_cast<unsigned long long>(r.packets));
    });
    pcap.close();
  }
  const fs::path csv_path = fs::path(dir) / "odom.csv";
  if (r.with_odometry) {
    std::ofstream csv(csv_path, std::ios::binary | std::ios::trunc);
    if (!csv) throw std::runtime_error(csv_path.string() + ": cannot create");
    csv << sim::kOdometryCsvHeader;
    r.odometry = reader.read_odometry(topics.odometry, [&](const Odometry& o) { csv << sim::odometry_csv_line(o); });
    csv.close();
    if (!csv) throw std::runtime_error(csv_path.string() + ": write failed");
  } else {
    std::error_code ec;
    fs::remove(csv_path, ec);  // an earlier import's odometry is not this bag's
  }
  const fs::path scans_path = fs::path(dir) / "laser_scans.bin";
  if (r.with_laser_scans) {
    std::ofstream out(scans_path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(scans_path.string() + ": cannot create");
    std::vector<std::uint8_t> bytes = encode_laser_scan_file_header();
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    r.laser_scans = reader.read_laser_scans(topics.laser_scan, [&](const LaserScan& scan) {
      bytes.clear();
      append_laser_scan_record(scan, bytes);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
    out.close();
    if (!out) throw std::runtime_error(scans_path.string() + ": write failed");
  } else {
    std::error_code ec;
    fs::remove(scans_path, ec);
  }
  if (!quiet && r.packets >= 20000) std::fprintf(stderr, "\n");
  return r;
}

std::string describe(const BagImport& r, const std::string& bag, const BagTopics& topics, const std::string& dir) {
  char line[1024];
  std::snprintf(line, sizeof line,
                "%s: %llu VLP-16 packets in %llu scans from %s, %llu odometry messages from %s, %llu laser scans "
                "from %s -> %s",
                bag.c_str(), static_cast<unsigned long long>(r.packets), static_cast<unsigned long long>(r.scans),
                topics.vlp16.c_str(), static_cast<unsigned long long>(r.odometry),
                r.with_odometry ? topics.odometry.c_str() : "(none)", static_cast<unsigned long long>(r.laser_scans),
                r.with_laser_scans ? topics.laser_scan.c_str() : "(none)", dir.c_str());
  return line;
}

}  // namespace motl::tools
