#include "motl/sim/recording.hpp"

#include "motl/sim/odometry_csv.hpp"

#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "motl/drivers/scip_encoder.hpp"

#ifndef MOTL_VERSION
#define MOTL_VERSION "unknown"
#endif

namespace motl::sim {
namespace {

std::string make_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  return dir;
}

std::string join(const std::string& dir, const char* name) { return dir + "/" + name; }

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

TimeNs default_start_utc_ns() {
  TimeNs t = 0;
  parse_utc(kDefaultStartUtc, t);
  return t;
}

bool parse_utc(const std::string& text, TimeNs& out) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char z = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &y, &mo, &d, &h, &mi, &s, &z) != 7 ||
      z != 'Z' || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || s > 60 || y < 1970) {
    return false;
  }
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = s;
  out = static_cast<TimeNs>(timegm(&tm)) * kNsPerS;
  return true;
}

std::string format_utc(TimeNs utc_ns) {
  const std::time_t secs = static_cast<std::time_t>(utc_ns / kNsPerS);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string content_hash(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 0x100000001b3ull;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016" PRIx64, h);
  return buf;
}

RecordingWriter::RecordingWriter(const std::string& dir, const World& world,
                                 const Vlp16Renderer& renderer, RecordingInfo info,
                                 const DepthSinkFactory& depth_sink)
    : dir_(make_dir(dir)),
      world_(world),
      renderer_(renderer),
      info_(std::move(info)),
      pcap_(join(dir_, "vlp16.pcap")),
      hits_(join(dir_, "vlp16_hits.bin")),
      truth_file_(join(dir_, "truth.jsonl"), std::ios::binary | std::ios::trunc),
      truth_(world, renderer, truth_file_),
      odometry_(world, renderer.start_utc_ns(), info_.seed),
      odom_file_(join(dir_, "odom.csv"), std::ios::binary | std::ios::trunc) {
  if (!truth_file_) throw std::runtime_error(join(dir_, "truth.jsonl") + ": cannot create");
  if (!odom_file_) throw std::runtime_error(join(dir_, "odom.csv") + ": cannot create");
  odom_file_ << kOdometryCsvHeader;
  std::filesystem::remove(join(dir_, "manifest.yaml"));
  std::ofstream scene(join(dir_, "scene.yaml"), std::ios::binary | std::ios::trunc);
  scene << info_.scene_text;
  if (!scene) throw std::runtime_error(join(dir_, "scene.yaml") + ": write failed");

  if (world_.scene().xtion.enabled && depth_sink) {
    xtion_ = std::make_unique<XtionRenderer>(world_, world_.scene().xtion, renderer.start_utc_ns(), info_.seed);
    depth_sink_ = depth_sink(join(dir_, "xtion.oni"), world_.scene().xtion);
    xtion_truth_ = std::make_unique<XtionTruthWriter>(world_, *xtion_, truth_file_);
    xtion_index_.open(join(dir_, "xtion_frames.csv"), std::ios::binary | std::ios::trunc);
    if (!xtion_index_) throw std::runtime_error(join(dir_, "xtion_frames.csv") + ": cannot create");
    xtion_index_ << "frame,stamp_ns,device_timestamp_us,receive_ns\n";
  } else {
    std::filesystem::remove(join(dir_, "xtion.oni"));
    std::filesystem::remove(join(dir_, "xtion_frames.csv"));
  }
  if (!world_.scene().hokuyo.enabled) {
    std::filesystem::remove(join(dir_, "hokuyo.scip"));
    std::filesystem::remove(join(dir_, "hokuyo_hits.bin"));
    return;
  }
  hokuyo_ = std::make_unique<Utm30lxRenderer>(world_, world_.scene().hokuyo, renderer.start_utc_ns(), info_.seed);
  scip_ = std::make_unique<ScipRecordingWriter>(join(dir_, "hokuyo.scip"));
  hokuyo_hits_ = std::make_unique<HokuyoHitsWriter>(join(dir_, "hokuyo_hits.bin"));
  hokuyo_truth_ = std::make_unique<HokuyoTruthWriter>(world_, *hokuyo_, truth_file_);
  // What the sensor answered to the client's handshake before the scans (FORMATS.md): VV, PP
  // (a reader takes the geometry from it, as from a live sensor) and the ME acknowledgement.
  const TimeNs t0 = renderer.start_utc_ns();
  reply_.clear();
  scip::append_version_reply("VV", scip::utm30lx::version_info(), reply_);
  scip_->write(t0, reply_);
  reply_.clear();
  scip::append_parameters_reply("PP", scip::utm30lx::parameters(), reply_);
  scip_->write(t0 + kNsPerMs, reply_);
  reply_.clear();
  std::string echo = scip::scan_command(hokuyo_request()).value();
  echo.pop_back();  // the line end
  scip::append_status_reply(echo, scip::kStatusOk, reply_);
  scip_->write(t0 + 2 * kNsPerMs, reply_);
}

scip::ScanRequest RecordingWriter::hokuyo_request() {
  scip::ScanRequest r;
  r.type = scip::ScanType::kMe;
  r.start_step = scip::utm30lx::kFirstStep;
  r.end_step = scip::utm30lx::kLastStep;
  r.cluster_count = 1;
  r.scan_interval = 0;
  r.scan_count = 0;  // until QT
  return r;
}

void RecordingWriter::add_hokuyo_until(TimeNs stamp_ns) {
  if (!hokuyo_) return;
  while (hokuyo_->next_stamp_ns() <= stamp_ns) {
    hokuyo_->render(scan_);
    reply_.clear();
    if (!scip::append_scan_reply(hokuyo_request(), "", scan_.timestamp_ms, scan_.distance_mm, scan_.intensity,
                                 reply_)) {
      throw std::logic_error("Hokuyo scan " + std::to_string(scan_.index) + " does not encode as ME");
    }
    scip_->write(scan_.receive_ns, reply_);
    hokuyo_hits_->add(scan_);
    hokuyo_truth_->add(scan_);
    ++hokuyo_scans_;
  }
}

void RecordingWriter::add_xtion_until(TimeNs stamp_ns) {
  if (!xtion_) return;
  while (xtion_->next_stamp_ns() <= stamp_ns) {
    xtion_->render(depth_);
    depth_sink_->write(depth_.image, depth_.device_timestamp_us);
    xtion_truth_->add(depth_);
    char line[96];
    std::snprintf(line, sizeof line, "%" PRIu64 ",%" PRId64 ",%" PRIu64 ",%" PRId64 "\n", depth_.index,
                  depth_.stamp_ns, depth_.device_timestamp_us, depth_.receive_ns);
    xtion_index_ << line;
    ++xtion_frames_;
  }
}

void RecordingWriter::add(const RenderedPacket& p) {
  pcap_.write(p.send_ns, kSensorIp, vlp16::kDefaultDataPort, kHostIp, vlp16::kDefaultDataPort,
              p.bytes.data(), p.bytes.size());
  ++data_packets_;
  if (p.has_position) {
    pcap_.write(p.position_send_ns, kSensorIp, vlp16::kDefaultPositionPort, kHostIp,
                vlp16::kDefaultPositionPort, p.position_bytes.data(), p.position_bytes.size());
    ++position_packets_;
  }
  hits_.add(p);
  truth_.add(p);
  add_hokuyo_until(p.stamp_ns);
  add_xtion_until(p.stamp_ns);
  // Odometry up to this packet's time, so the file covers the recording at 50 Hz.
  while (odometry_.next_stamp_ns() <= p.stamp_ns) {
    const Odometry o = odometry_.next();
    odom_file_ << odometry_csv_line(o);
    ++odometry_messages_;
  }
}

void RecordingWriter::finish() {
  truth_.finish();
  truth_file_.close();
  if (!truth_file_) throw std::runtime_error(join(dir_, "truth.jsonl") + ": write failed");
  pcap_.close();
  hits_.close();
  odom_file_.close();
  if (!odom_file_) throw std::runtime_error(join(dir_, "odom.csv") + ": write failed");
  if (scip_) scip_->close();
  if (hokuyo_hits_) hokuyo_hits_->close();
  if (depth_sink_) depth_sink_->close();
  if (xtion_index_.is_open()) {
    xtion_index_.close();
    if (!xtion_index_) throw std::runtime_error(join(dir_, "xtion_frames.csv") + ": write failed");
  }

  std::size_t people = 0;
  for (const ObjectInfo& o : world_.objects()) people += o.object_class == ObjectClass::kPerson ? 1 : 0;
  const Vlp16Spec& v = renderer_.spec();
  std::ostringstream m;
  m.setf(std::ios::fixed);
  m.precision(4);
  m << "# MOTL simulator recording (tools/sim/FORMATS.md)\n"
    << "format: motl-recording/1\n"
    << "motl_version: " << MOTL_VERSION << "\n"
    << "scene:\n"
    << "  file: " << base_name(info_.scene_path) << "\n"
    << "  name: " << world_.scene().name << "\n"
    << "  hash: " << content_hash(info_.scene_text) << "\n"
    << "  copy: scene.yaml\n"
    << "seed: " << info_.seed << "\n"
    << "duration_s: " << info_.duration_s << "\n"
    << "start_utc: " << format_utc(info_.start_utc_ns) << "\n"
    << "start_utc_ns: " << info_.start_utc_ns << "\n"
    << "vlp16:\n"
    << "  product_id: 0x22\n"
    << "  return_mode: " << (v.dual_return ? "dual" : "strongest") << "\n"
    << "  rpm: " << v.rpm << "\n"
    << "  start_azimuth_deg: " << v.start_azimuth_deg << "\n"
    << "  mount: {x_m: " << v.mount.x_m << ", y_m: " << v.mount.y_m << ", z_m: " << v.mount.z_m
    << ", roll_deg: " << v.mount.roll_rad / kDegToRad << ", pitch_deg: " << v.mount.pitch_rad / kDegToRad
    << ", yaw_deg: " << v.mount.yaw_rad / kDegToRad << "}\n"
    << "  range_noise_m: " << v.range_noise_m << "\n"
    << "  dropout_probability: " << v.dropout_probability << "\n"
    << "  max_range_m: " << v.max_range_m << "\n"
    << "  source: 192.168.1.201\n"
    << "  destination: 192.168.1.100\n"
    << "  data_port: " << vlp16::kDefaultDataPort << "\n"
    << "  position_port: " << vlp16::kDefaultPositionPort << "\n"
    << "  send_latency_us: " << Vlp16Renderer::kSendLatencyNs / kNsPerUs << "\n"
    << "  cut_azimuth_deg: " << Vlp16Renderer::kCutAzimuthDeg << "\n";
  if (hokuyo_) {
    const HokuyoSpec& h = hokuyo_->spec();
    std::string command = scip::scan_command(hokuyo_request()).value();
    command.pop_back();
    m << "hokuyo:\n"
      << "  model: UTM-30LX\n"
      << "  scan_command: " << command << "\n"
      << "  steps: " << Utm30lxRenderer::kSteps << "\n"
      << "  scan_period_us: " << Utm30lxRenderer::kScanPeriodNs / kNsPerUs << "\n"
      << "  first_step_delay_us: " << Utm30lxRenderer::kFirstStepDelayNs / kNsPerUs << "\n"
      << "  mount: {x_m: " << h.mount.x_m << ", y_m: " << h.mount.y_m << ", z_m: " << h.mount.z_m
      << ", roll_deg: " << h.mount.roll_rad / kDegToRad << ", pitch_deg: " << h.mount.pitch_rad / kDegToRad
      << ", yaw_deg: " << h.mount.yaw_rad / kDegToRad << "}\n"
      << "  range_noise_m: " << h.range_noise_m << "\n"
      << "  dropout_probability: " << h.dropout_probability << "\n"
      << "  intensity_noise: " << h.intensity_noise << "\n"
      << "  max_range_m: " << h.max_range_m << "\n"
      << "  clock_drift_ppm: " << h.clock_drift_ppm << "\n"
      << "  transport_delay_ms: " << h.transport_delay_ms << "\n"
      << "  transport_jitter_ms: " << h.transport_jitter_ms << "\n";
  }
  if (xtion_) {
    const XtionSpec& x = xtion_->spec();
    m << "xtion:\n"
      << "  model: Xtion PRO LIVE\n"
      << "  depth_mode: " << x.width << "x" << x.height << "@" << x.fps << "\n"
      << "  hfov_rad: " << x.hfov_rad << "\n"
      << "  vfov_rad: " << x.vfov_rad << "\n"
      << "  mount: {x_m: " << x.mount.x_m << ", y_m: " << x.mount.y_m << ", z_m: " << x.mount.z_m
      << ", roll_deg: " << x.mount.roll_rad / kDegToRad << ", pitch_deg: " << x.mount.pitch_rad / kDegToRad
      << ", yaw_deg: " << x.mount.yaw_rad / kDegToRad << "}\n"
      << "  range_m: [" << x.min_range_m << ", " << x.max_range_m << "]\n"
      << "  ray_step: " << x.ray_step << "\n"
      << "  transport_delay_ms: " << x.transport_delay_ms << "\n";
  }
  m << "files:\n"
    << "  pcap: vlp16.pcap\n"
    << "  hits: vlp16_hits.bin\n"
    << "  truth: truth.jsonl\n"
    << "  odometry: odom.csv\n";
  if (hokuyo_) m << "  hokuyo: hokuyo.scip\n" << "  hokuyo_hits: hokuyo_hits.bin\n";
  if (xtion_) m << "  xtion: xtion.oni\n" << "  xtion_frames: xtion_frames.csv\n";
  m << "counts:\n"
    << "  data_packets: " << data_packets_ << "\n"
    << "  position_packets: " << position_packets_ << "\n"
    << "  odometry: " << odometry_messages_ << "\n"
    << "  returns: " << hits_.returns() << "\n"
    << "  revolutions: " << truth_.revolutions() << "\n"
    << "  people: " << people << "\n"
    << "  objects: " << world_.objects().size() - 1 << "\n";
  if (hokuyo_) m << "  hokuyo_scans: " << hokuyo_scans_ << "\n";
  if (xtion_) m << "  xtion_frames: " << xtion_frames_ << "\n";
  std::ofstream out(join(dir_, "manifest.yaml"), std::ios::binary | std::ios::trunc);
  out << m.str();
  out.close();
  if (!out) throw std::runtime_error(join(dir_, "manifest.yaml") + ": write failed");
}

}  // namespace motl::sim
