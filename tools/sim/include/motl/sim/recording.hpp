#pragma once
// A recording directory (FORMATS.md): vlp16.pcap, vlp16_hits.bin, truth.jsonl, odom.csv,
// manifest.yaml and a copy of the scene file; when the scene enables the Hokuyo also
// hokuyo.scip and hokuyo_hits.bin (the writer renders its scans itself, up to each VLP-16
// packet's time); when it enables the Xtion and a depth sink is given, also xtion.oni (through
// the sink) and xtion_frames.csv. Owned by one thread; throws std::runtime_error on I/O failure.

#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/scip_codec.hpp"
#include "motl/drivers/scip_recording.hpp"
#include "motl/sim/hits_file.hpp"
#include "motl/sim/hokuyo_truth.hpp"
#include "motl/sim/odometry_sim.hpp"
#include "motl/sim/truth.hpp"
#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/xtion_renderer.hpp"
#include "motl/sim/xtion_truth.hpp"

namespace motl::sim {

// Addresses of the simulated sensor and host (the VLP-16's factory defaults).
inline constexpr std::uint32_t kSensorIp = 0xC0A801C9;  // 192.168.1.201
inline constexpr std::uint32_t kHostIp = 0xC0A80164;    // 192.168.1.100

struct RecordingInfo {
  std::string scene_path;
  std::string scene_text;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  TimeNs start_utc_ns = 0;
};

// Where a recording's depth frames go (xtion.oni, written with OpenNI's recorder). The program
// that writes recordings provides it: it links OpenNI2, the simulator library does not.
class DepthFrameSink {
 public:
  virtual ~DepthFrameSink() = default;
  virtual void write(const DepthImage& image, std::uint64_t device_timestamp_us) = 0;
  virtual void close() = 0;
};
using DepthSinkFactory = std::function<std::unique_ptr<DepthFrameSink>(const std::string& path, const XtionSpec& spec)>;

class RecordingWriter {
 public:
  // Creates `dir` (and parents) if needed; existing recording files in it are replaced. The
  // Xtion is recorded when the scene enables it and `depth_sink` is given.
  RecordingWriter(const std::string& dir, const World& world, const Vlp16Renderer& renderer,
                  RecordingInfo info, const DepthSinkFactory& depth_sink = {});
  void add(const RenderedPacket& packet);
  // Closes every file and writes manifest.yaml last, so a manifest means a complete recording.
  void finish();

  std::uint64_t data_packets() const { return data_packets_; }
  std::uint64_t position_packets() const { return position_packets_; }
  std::uint64_t odometry_messages() const { return odometry_messages_; }
  std::uint64_t hokuyo_scans() const { return hokuyo_scans_; }
  std::uint64_t xtion_frames() const { return xtion_frames_; }

  // The scan command whose replies hokuyo.scip holds: ME over all 1081 steps, until QT.
  static scip::ScanRequest hokuyo_request();

 private:
  void add_hokuyo_until(TimeNs stamp_ns);
  void add_xtion_until(TimeNs stamp_ns);


  std::string dir_;
  const World& world_;
  const Vlp16Renderer& renderer_;
  RecordingInfo info_;
  PcapWriter pcap_;
  HitsWriter hits_;
  std::ofstream truth_file_;
  TruthWriter truth_;
  OdometrySimulator odometry_;
  std::ofstream odom_file_;
  std::uint64_t odometry_messages_ = 0;
  std::uint64_t data_packets_ = 0;
  std::uint64_t position_packets_ = 0;
  // The Hokuyo, when the scene enables it.
  std::unique_ptr<Utm30lxRenderer> hokuyo_;
  std::unique_ptr<ScipRecordingWriter> scip_;
  std::unique_ptr<HokuyoHitsWriter> hokuyo_hits_;
  std::unique_ptr<HokuyoTruthWriter> hokuyo_truth_;
  RenderedScan scan_;
  std::string reply_;
  std::uint64_t hokuyo_scans_ = 0;
  // The Xtion, when the scene enables it and a sink was given.
  std::unique_ptr<XtionRenderer> xtion_;
  std::unique_ptr<DepthFrameSink> depth_sink_;
  std::unique_ptr<XtionTruthWriter> xtion_truth_;
  std::ofstream xtion_index_;
  RenderedDepthFrame depth_;
  std::uint64_t xtion_frames_ = 0;
};

// Sim time 0 unless `motl sim --start` says otherwise; also what in-memory renders use.
inline constexpr const char* kDefaultStartUtc = "2026-01-01T12:00:00Z";
TimeNs default_start_utc_ns();

// "2026-01-01T12:00:00Z" <-> UTC ns since the epoch. parse returns false on a malformed time.
bool parse_utc(const std::string& text, TimeNs& out);
std::string format_utc(TimeNs utc_ns);
// FNV-1a 64 of the bytes, as "fnv1a64:0123456789abcdef": identifies a scene file's content.
std::string content_hash(const std::string& bytes);

}  // namespace motl::sim
