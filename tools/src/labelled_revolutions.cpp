#include "labelled_revolutions.hpp"

#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <stdexcept>

#include "motl/core/revolution_codec.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/vlp16_stream.hpp"
#include "motl/sim/hits_file.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"
#include "record_file.hpp"

namespace motl::tools {

namespace {

struct Hit {
  std::uint32_t object_id;
  sim::ObjectClass object_class;
  std::uint8_t laser;
};

// Feeds packets and their hits through one vlp16::Stream and pairs each completed revolution's
// points with the hits in the same global order.
class Pairer {
 public:
  explicit Pairer(bool labelled = true) : labelled_(labelled) {}

  // Returns the number of revolutions appended to `out`.
  void add(const Datagram& datagram, std::vector<Hit>&& hits, std::deque<LabelledRevolution>& out) {
    const std::uint64_t reordered = stream_.counters().assembler.reordered;
    if (stream_.add(datagram, completed_) != vlp16::DecodeError::kNone ||
        stream_.counters().assembler.reordered != reordered) {
      return;  // the packet's points were not used, neither are its hits
    }
    pending_.insert(pending_.end(), hits.begin(), hits.end());
    for (Revolution& r : completed_) {
      if (!labelled_) {
        LabelledRevolution l;
        l.revolution = std::move(r);
        out.push_back(std::move(l));
        continue;
      }
      if (r.points.size() > pending_.size()) throw std::runtime_error("hits file has fewer returns than the pcap");
      LabelledRevolution l;
      l.object_id.reserve(r.points.size());
      l.object_class.reserve(r.points.size());
      for (const LidarPoint& p : r.points) {
        const Hit& h = pending_.front();
        if (h.laser != p.laser) throw std::runtime_error("hits file and pcap disagree (laser ids differ)");
        l.object_id.push_back(h.object_id);
        l.object_class.push_back(h.object_class);
        pending_.pop_front();
      }
      l.revolution = std::move(r);
      out.push_back(std::move(l));
    }
    completed_.clear();
  }

 private:
  vlp16::Stream stream_;
  std::vector<Revolution> completed_;
  std::deque<Hit> pending_;
  bool labelled_;
};

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

class RecordingSource final : public LabelledRevolutionSource {
 public:
  RecordingSource(const std::string& dir, bool require_hits)
      : hits_path_(dir + "/vlp16_hits.bin"), pcap_(PcapSourceOptions{dir + "/vlp16.pcap", {vlp16::kDefaultDataPort}}) {
    hits_ = std::fopen(hits_path_.c_str(), "rb");
    if (hits_ == nullptr && !require_hits && errno == ENOENT) {
      pairer_ = Pairer(false);  // a real capture: no truth
      return;
    }
    if (hits_ == nullptr) throw std::runtime_error("cannot open " + hits_path_ + ": " + std::strerror(errno));
    std::uint8_t header[sim::kHitsHeaderBytes];
    if (std::fread(header, 1, sizeof header, hits_) != sizeof header || std::memcmp(header, sim::kHitsMagic, 8) != 0 ||
        read_u32(header + 8) != sim::kHitsVersion) {
      std::fclose(hits_);
      throw std::runtime_error(hits_path_ + ": not a version-1 hits file");
    }
  }
  ~RecordingSource() override {
    if (hits_ != nullptr) std::fclose(hits_);
  }

  bool next(LabelledRevolution& out) override {
    while (ready_.empty()) {
      Datagram d;
      if (pcap_.read(d, {}) != ReadResult::kDatagram) {
        if (!pcap_.stats().error.empty()) throw std::runtime_error(pcap_.stats().error);
        return false;
      }
      pairer_.add(d, hits_ != nullptr ? read_packet_hits() : std::vector<Hit>{}, ready_);
    }
    out = std::move(ready_.front());
    ready_.pop_front();
    return true;
  }

 private:
  std::vector<Hit> read_packet_hits() {
    std::uint8_t head[8];
    if (std::fread(head, 1, sizeof head, hits_) != sizeof head) throw std::runtime_error(hits_path_ + ": ends early");
    const std::size_t count = static_cast<std::size_t>(head[4] | (head[5] << 8));
    buffer_.resize(count * 4);
    if (std::fread(buffer_.data(), 1, buffer_.size(), hits_) != buffer_.size()) {
      throw std::runtime_error(hits_path_ + ": ends early");
    }
    std::vector<Hit> hits(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t* r = buffer_.data() + 4 * i;
      hits[i] = {static_cast<std::uint32_t>(r[0] | (r[1] << 8)), static_cast<sim::ObjectClass>(r[2]), r[3]};
    }
    return hits;
  }

  std::string hits_path_;
  PcapSource pcap_;
  std::FILE* hits_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  Pairer pairer_;
  std::deque<LabelledRevolution> ready_;
};

class RenderedSource final : public LabelledRevolutionSource {
 public:
  RenderedSource(const std::string& scene_path, std::uint64_t seed, double seconds)
      : scene_(sim::load_scene_file(scene_path)),
        world_(scene_, seed, seconds + 60.0),
        renderer_(world_, scene_.vlp16, sim::default_start_utc_ns(), seed),
        end_ns_(renderer_.start_utc_ns() + static_cast<TimeNs>(seconds * 1e9)) {}

  bool next(LabelledRevolution& out) override {
    while (ready_.empty()) {
      if (renderer_.next_stamp_ns() >= end_ns_) return false;
      renderer_.render(packet_);
      Datagram d;
      std::memcpy(d.bytes.data(), packet_.bytes.data(), packet_.bytes.size());
      d.size = static_cast<std::uint16_t>(packet_.bytes.size());
      d.dst_port = vlp16::kDefaultDataPort;
      d.host_stamp_ns = packet_.send_ns;
      std::vector<Hit> hits;
      hits.reserve(packet_.points.size());
      for (const sim::EmittedPoint& p : packet_.points) hits.push_back({p.object_id, p.object_class, p.laser});
      pairer_.add(d, std::move(hits), ready_);
    }
    out = std::move(ready_.front());
    ready_.pop_front();
    return true;
  }

 private:
  sim::Scene scene_;
  sim::World world_;
  sim::Vlp16Renderer renderer_;
  TimeNs end_ns_;
  sim::RenderedPacket packet_;
  Pairer pairer_;
  std::deque<LabelledRevolution> ready_;
};

}  // namespace

// DIR/revolutions.bin: revolutions imported from a bag's PointCloud2 (no packets, no truth).
class PointsFileSource final : public LabelledRevolutionSource {
 public:
  explicit PointsFileSource(const std::string& path)
      : file_(path, kMaxRevolutionRecordBytes, check_revolution_file_header, revolution_record_crc) {}
  bool next(LabelledRevolution& out) override {
    if (!file_.next(record_)) return false;
    out.object_id.clear();
    out.object_class.clear();
    try {
      out.revolution = decode_revolution(record_.data(), record_.size());
    } catch (const RevolutionFormatError& e) {
      file_.fail(e.what());
    }
    return true;
  }

 private:
  RecordFileReader file_;
  std::vector<std::uint8_t> record_;
};

std::unique_ptr<LabelledRevolutionSource> open_recording(const std::string& dir, bool require_hits) {
  const std::filesystem::path points = std::filesystem::path(dir) / "revolutions.bin";
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::path(dir) / "vlp16.pcap", ec) && std::filesystem::exists(points, ec)) {
    if (require_hits) throw std::runtime_error(dir + ": revolutions.bin (points from a bag) has no ground truth");
    return std::make_unique<PointsFileSource>(points.string());
  }
  return std::make_unique<RecordingSource>(dir, require_hits);
}

std::unique_ptr<LabelledRevolutionSource> render_scene(const std::string& scene_path, std::uint64_t seed,
                                                       double seconds) {
  return std::make_unique<RenderedSource>(scene_path, seed, seconds);
}

std::string default_scene_path(const std::string& name) {
  namespace fs = std::filesystem;
  for (const char* dir : {MOTL_SCENES_DIR, MOTL_INSTALLED_SCENES_DIR}) {
    const fs::path p = fs::path(dir) / (name + ".yaml");
    if (fs::exists(p)) return p.string();
  }
  return (fs::path(MOTL_SCENES_DIR) / (name + ".yaml")).string();
}

}  // namespace motl::tools
