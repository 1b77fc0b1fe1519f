// Writes the seed corpora of the fuzz targets, one folder per target, from what the repository
// holds: the real captures in tests/data (split into single datagrams and records for the packet
// targets, whole and cut down for the pcap file target, in every supported link type),
// config/motld.yaml and the default configuration, and small valid model files and sample
// stores trained here. Text seeds (config snippets, HTTP requests) are committed in
// tests/fuzz/seeds/ instead. tools/fuzz.sh runs it before fuzzing.
//
// Usage: motl_fuzz_seeds SOURCE_DIR OUT_DIR   (writes OUT_DIR/<target>/ and OUT_DIR/config.dict)

#include <pcap/pcap.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "learning_test_data.hpp"  // tests/unit: the toy training sets of the classifier tests
#include "motl/core/learner_state_codec.hpp"
#include "motl/core/leg_classifier.hpp"
#include "motl/core/depth_frame_codec.hpp"
#include "motl/core/laser_scan_codec.hpp"
#include "motl/core/revolution_codec.hpp"
#include "motl/core/upper_body_template.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/core/training_request_codec.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/daemon/config.hpp"
#include "motl/drivers/odometry_codec.hpp"
#include "motl/drivers/pcap_source.hpp"
#include "motl/drivers/scip_encoder.hpp"
#include "motl/drivers/vlp16_packet.hpp"
#include "vlp16_stream_input.hpp"

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

namespace {

struct Record {
  std::uint32_t ts_sec = 0;
  std::uint32_t ts_usec = 0;
  std::uint32_t wire_len = 0;
  Bytes frame;
};

struct Capture {
  int link_type = 0;
  std::vector<Record> records;
};

// Every record libpcap can read (a truncated last record ends the list).
Capture read_capture(const fs::path& path) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* handle = pcap_open_offline(path.c_str(), errbuf);
  if (handle == nullptr) throw std::runtime_error("cannot open " + path.string() + ": " + errbuf);
  Capture capture;
  capture.link_type = pcap_datalink(handle);
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(handle, &header, &data) == 1) {
    Record r;
    r.ts_sec = static_cast<std::uint32_t>(header->ts.tv_sec);
    r.ts_usec = static_cast<std::uint32_t>(header->ts.tv_usec);
    r.wire_len = header->len;
    r.frame.assign(data, data + header->caplen);
    capture.records.push_back(std::move(r));
  }
  pcap_close(handle);
  return capture;
}

Bytes read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void write_text(const fs::path& path, const std::string& text) { write_file(path, Bytes(text.begin(), text.end())); }

std::uint32_t read_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
void put_le16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put_le32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_be16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}

// ---- link types: an untagged Ethernet/IPv4 frame rewritten for each one PcapSource reads ----

constexpr std::size_t kEthernetBytes = 14;

struct Link {
  const char* name;
  std::uint32_t linktype;    // LINKTYPE_ value in a pcap file header
  std::uint8_t selector;     // pcap_frame_fuzz.cpp's first byte
};
constexpr Link kLinks[] = {
    {"en10mb", 1, 0}, {"vlan", 1, 0}, {"qinq", 1, 0}, {"sll", 113, 1}, {"sll2", 276, 2}, {"raw", 101, 3},
};

Bytes relink(const Bytes& ethernet, const Link& link) {
  if (ethernet.size() < kEthernetBytes) return ethernet;
  const Bytes ip(ethernet.begin() + kEthernetBytes, ethernet.end());
  const std::string name = link.name;
  Bytes out;
  if (name == "en10mb") return ethernet;
  if (name == "vlan" || name == "qinq") {
    out.assign(ethernet.begin(), ethernet.begin() + 12);
    if (name == "qinq") out.insert(out.end(), {0x88, 0xA8, 0x00, 0x02});
    out.insert(out.end(), {0x81, 0x00, 0x00, 0x01});
    out.insert(out.end(), ethernet.begin() + 12, ethernet.end());
    return out;
  }
  if (name == "sll") {  // packet type, ARPHRD_ETHER, address length, address[8], protocol
    put_be16(out, 0);
    put_be16(out, 1);
    put_be16(out, 6);
    out.insert(out.end(), ethernet.begin() + 6, ethernet.begin() + 12);
    out.insert(out.end(), {0, 0});
    put_be16(out, 0x0800);
  } else if (name == "sll2") {  // protocol, reserved, interface index, ARPHRD_ETHER, type, length, address[8]
    put_be16(out, 0x0800);
    put_be16(out, 0);
    out.insert(out.end(), {0, 0, 0, 1});
    put_be16(out, 1);
    out.push_back(0);
    out.push_back(6);
    out.insert(out.end(), ethernet.begin() + 6, ethernet.begin() + 12);
    out.insert(out.end(), {0, 0});
  }
  out.insert(out.end(), ip.begin(), ip.end());
  return out;
}

// A pcap file of `records` (microsecond magic, or nanosecond with `nano`).
Bytes pcap_file(std::uint32_t linktype, const std::vector<Record>& records, const Link* relink_to, bool nano) {
  Bytes b;
  put_le32(b, nano ? 0xA1B23C4Du : 0xA1B2C3D4u);
  put_le16(b, 2);
  put_le16(b, 4);
  put_le32(b, 0);
  put_le32(b, 0);
  put_le32(b, 65535);
  put_le32(b, linktype);
  for (const Record& r : records) {
    const Bytes frame = relink_to ? relink(r.frame, *relink_to) : r.frame;
    const auto extra = static_cast<std::uint32_t>(r.wire_len - std::min<std::size_t>(r.wire_len, r.frame.size()));
    put_le32(b, r.ts_sec);
    put_le32(b, nano ? r.ts_usec * 1000u : r.ts_usec);
    put_le32(b, static_cast<std::uint32_t>(frame.size()));
    put_le32(b, static_cast<std::uint32_t>(frame.size()) + extra);
    b.insert(b.end(), frame.begin(), frame.end());
  }
  return b;
}

// The UDP payload and destination port of an Ethernet/IPv4 frame, read tolerantly (the HDL-32E
// capture's position packets have a wrong IPv4 total length, which PcapSource refuses).
bool udp_payload(const Bytes& f, Bytes& payload, std::uint16_t& dst_port) {
  if (f.size() < kEthernetBytes + 20 + 8 || f[12] != 0x08 || f[13] != 0x00) return false;
  const std::size_t ihl = static_cast<std::size_t>(f[kEthernetBytes] & 0x0F) * 4;
  const std::size_t udp = kEthernetBytes + ihl;
  if (ihl < 20 || f[kEthernetBytes + 9] != 17 || f.size() < udp + 8) return false;
  dst_port = static_cast<std::uint16_t>(f[udp + 2] << 8 | f[udp + 3]);
  payload.assign(f.begin() + static_cast<std::ptrdiff_t>(udp + 8), f.end());
  return true;
}

std::uint32_t sensor_us(const Bytes& payload) {
  if (payload.size() == motl::vlp16::kDataPacketBytes) return read_le32(payload.data() + motl::vlp16::kTimestampOffset);
  if (payload.size() == motl::vlp16::kPositionPacketBytes) {
    return read_le32(payload.data() + motl::vlp16::kPositionTimestampOffset);
  }
  return 0;
}

std::uint8_t port_selector(std::uint16_t port) {
  if (port == motl::vlp16::kDefaultDataPort) return motl::fuzz::kDataPortSelector;
  if (port == motl::vlp16::kDefaultPositionPort) return motl::fuzz::kPositionPortSelector;
  return static_cast<std::uint8_t>(port);
}

// A stream input of datagrams; host time starts at the first one's sensor time within the hour
// (the base is on an hour boundary) and steps as recorded.
Bytes stream_input(const std::vector<const Record*>& records) {
  Bytes input;
  bool first = true;
  std::uint64_t last_us = 0;
  for (const Record* r : records) {
    Bytes payload;
    std::uint16_t port = 0;
    if (!udp_payload(r->frame, payload, port)) continue;
    const std::uint64_t now_us = std::uint64_t{r->ts_sec} * 1'000'000u + r->ts_usec;
    if (first) input = motl::fuzz::stream_prefix(sensor_us(payload));
    const std::uint64_t step = first || now_us < last_us ? 0 : std::min<std::uint64_t>(now_us - last_us, 65535);
    motl::fuzz::append_record(input, port_selector(port), static_cast<std::uint16_t>(step), payload.data(),
                              payload.size());
    first = false;
    last_us = now_us;
  }
  return input;
}

Bytes single_datagram(std::uint8_t selector, const Bytes& payload) {
  Bytes input = motl::fuzz::stream_prefix(sensor_us(payload));
  motl::fuzz::append_record(input, selector, 0, payload.data(), payload.size());
  return input;
}

std::string numbered(const std::string& stem, std::size_t i) {
  char text[16];
  std::snprintf(text, sizeof text, "_%03zu", i);
  return stem + text;
}

// ---- the targets ----

void packet_seeds(const fs::path& data, const fs::path& out) {
  const fs::path stream = out / "vlp16_stream", frames = out / "pcap_frame", files = out / "pcap_file";
  const Capture vlp16 = read_capture(data / "vlp16_real_84packets.pcap");
  const Capture hdl = read_capture(data / "hdl32e_real_100packets.pcap");

  // Stream: every datagram of both captures alone, then runs of 8 consecutive VLP-16 packets
  // (one of them crosses the revolution cut at 180 degrees).
  for (const auto* capture : {&vlp16, &hdl}) {
    const std::string stem = capture == &vlp16 ? "vlp16" : "hdl32e";
    for (std::size_t i = 0; i < capture->records.size(); ++i) {
      write_file(stream / numbered(stem, i), stream_input({&capture->records[i]}));
    }
  }
  for (std::size_t i = 0; i + 8 <= vlp16.records.size(); i += 4) {
    std::vector<const Record*> run;
    for (std::size_t j = i; j < i + 8; ++j) run.push_back(&vlp16.records[j]);
    write_file(stream / numbered("vlp16_run", i), stream_input(run));
  }
  // Position packets (neither capture has a valid one): locked with a $GPRMC, and empty.
  motl::vlp16::PositionPacket position;
  position.timestamp_us = 1'234'567'890;
  position.pps_status = 2;
  position.nmea = motl::vlp16::make_gprmc(motl::fuzz::kBaseHostNs + 1'234'567'890'000, 53.2307, -0.5406);
  Bytes payload(motl::vlp16::kPositionPacketBytes);
  motl::vlp16::encode_position_packet(position, payload.data());
  write_file(stream / "position_gprmc", single_datagram(motl::fuzz::kPositionPortSelector, payload));
  position.pps_status = 0;
  position.nmea.clear();
  motl::vlp16::encode_position_packet(position, payload.data());
  write_file(stream / "position_empty", single_datagram(motl::fuzz::kPositionPortSelector, payload));
  // The hostile payloads of tests/data/malformed.
  for (const auto& entry : fs::directory_iterator(data / "malformed")) {
    if (entry.path().extension() != ".bin") continue;
    const bool is_position = entry.path().filename().string().rfind("position_", 0) == 0;
    write_file(stream / ("malformed_" + entry.path().stem().string()),
               single_datagram(is_position ? motl::fuzz::kPositionPortSelector : motl::fuzz::kDataPortSelector,
                               read_file(entry.path())));
  }

  // Frames: the first records of each capture in every link type, each HDL-32E position record
  // (malformed IPv4 length), and a record cut by the snap length.
  for (const auto* capture : {&vlp16, &hdl}) {
    const std::string stem = capture == &vlp16 ? "vlp16" : "hdl32e";
    for (std::size_t i = 0; i < 2 && i < capture->records.size(); ++i) {
      for (const Link& link : kLinks) {
        Bytes seed = {link.selector, 0};
        const Bytes frame = relink(capture->records[i].frame, link);
        seed.insert(seed.end(), frame.begin(), frame.end());
        write_file(frames / (numbered(stem, i) + "_" + link.name), seed);
      }
    }
  }
  std::size_t positions = 0;
  for (const Record& r : hdl.records) {
    Bytes p;
    std::uint16_t port = 0;
    if (udp_payload(r.frame, p, port) && port == motl::vlp16::kDefaultPositionPort && positions++ < 2) {
      Bytes seed = {0, 0};
      seed.insert(seed.end(), r.frame.begin(), r.frame.end());
      write_file(frames / numbered("hdl32e_position", positions), seed);
    }
  }
  {
    Bytes seed = {0, 100};
    seed.insert(seed.end(), vlp16.records[0].frame.begin(), vlp16.records[0].frame.begin() + 200);
    write_file(frames / "vlp16_snaplen_cut", seed);
  }

  // Files: both captures whole, cut to their first records in every link type (microsecond and
  // nanosecond stamps), and the hostile pcaps of tests/data/malformed.
  fs::copy_file(data / "vlp16_real_84packets.pcap", files / "vlp16_real_84packets.pcap",
                fs::copy_options::overwrite_existing);
  fs::copy_file(data / "hdl32e_real_100packets.pcap", files / "hdl32e_real_100packets.pcap",
                fs::copy_options::overwrite_existing);
  const std::vector<Record> head(vlp16.records.begin(), vlp16.records.begin() + 3);
  for (const Link& link : kLinks) {
    write_file(files / (std::string("vlp16_head_") + link.name + ".pcap"), pcap_file(link.linktype, head, &link, false));
  }
  write_file(files / "vlp16_head_nano.pcap", pcap_file(1, head, nullptr, true));
  std::vector<Record> mixed(hdl.records.begin(), hdl.records.begin() + 2);
  for (const Record& r : hdl.records) {
    Bytes p;
    std::uint16_t port = 0;
    if (udp_payload(r.frame, p, port) && port == motl::vlp16::kDefaultPositionPort) {
      mixed.push_back(r);
      break;
    }
  }
  write_file(files / "hdl32e_head.pcap", pcap_file(1, mixed, nullptr, false));
  for (const auto& entry : fs::directory_iterator(data / "malformed")) {
    if (entry.path().extension() == ".pcap") {
      fs::copy_file(entry.path(), files / ("malformed_" + entry.path().filename().string()),
                    fs::copy_options::overwrite_existing);
    }
  }
}

void odometry_seeds(const fs::path& out) {
  motl::Odometry o;
  o.stamp_ns = motl::fuzz::kBaseHostNs + 12'345'678;
  o.x_m = 1.25;
  o.y_m = -3.5;
  o.yaw_rad = 0.7;
  const auto plain = motl::odometry::encode(o, 1);
  write_file(out / "pose", Bytes(plain.begin(), plain.end()));
  o.has_velocity = true;
  o.forward_mps = 0.8;
  o.left_mps = -0.05;
  o.yaw_rate_radps = 0.3;
  const auto moving = motl::odometry::encode(o, 4'294'967'295u);
  write_file(out / "pose_velocity", Bytes(moving.begin(), moving.end()));
}

void codec_seeds(const fs::path& out) {
  // Models: the classifier tests' toy sets, a small one and one with few support vectors.
  const motl::Model small = motl::train_svm(motl::test::toy_samples(40, 21), motl::SvmOptions{}, 3);
  write_file(out / "model" / "toy40.bin", motl::serialize(small));
  const motl::Model tiny = motl::train_svm(motl::test::toy_samples(8, 7), motl::SvmOptions{}, 1);
  write_file(out / "model" / "toy8.bin", motl::serialize(tiny));

  // Sample stores: an empty one and one two iterations in.
  motl::LearnerState empty;
  write_file(out / "sample_store" / "empty.bin", motl::serialize_learner_state(empty));
  motl::LearnerState state;
  state.iteration = 2;
  state.positives_seen = 10;
  state.negatives_seen = 12;
  state.batch_positives = 1;
  state.batch_negatives = 2;
  state.rng_state = 42;
  for (const motl::Sample& s : motl::test::toy_samples(8, 3)) {
    (s.label > 0 ? state.positives : state.negatives).push_back(s);
  }
  state.validation = motl::test::toy_samples(2, 4);
  state.stability = {0.12, 0.25};
  write_file(out / "sample_store" / "two_iterations.bin", motl::serialize_learner_state(state));

  // Training requests: a small one with the defaults, one with grid search and other options.
  write_file(out / "training_request" / "toy8.bin",
             motl::serialize_training_request(motl::test::toy_samples(8, 5), motl::SvmOptions{}, 1));
  motl::SvmOptions grid;
  grid.c = 2.0;
  grid.gamma = 0.5;
  grid.shrinking = true;
  grid.random_seed = 9;
  grid.grid.enabled = true;
  grid.grid.folds = 3;
  write_file(out / "training_request" / "grid3.bin",
             motl::serialize_training_request(motl::test::toy_samples(3, 6), grid, 7));
}

// Hokuyo streams: the handshake replies and ME and MD scans as a UTM-30LX sends them (the
// committed text seeds of scip_reply are reused too); leg models: two small trained forests.
void hokuyo_seeds(const fs::path& out) {
  namespace scip = motl::scip;
  std::string stream;
  scip::append_version_reply("VV", scip::utm30lx::version_info(), stream);
  scip::append_parameters_reply("PP", scip::utm30lx::parameters(), stream);
  std::vector<std::uint32_t> distances(1081), intensities(1081);
  for (std::size_t i = 0; i < distances.size(); ++i) {
    distances[i] = i % 97 == 0 ? 1 : static_cast<std::uint32_t>(800 + (i * 37) % 5000);
    intensities[i] = static_cast<std::uint32_t>(1000 + i);
  }
  scip::ScanRequest me;
  me.type = scip::ScanType::kMe;
  for (std::uint32_t k = 0; k < 3; ++k) scip::append_scan_reply(me, "", 1000 + 25 * k, distances, intensities, stream);
  write_text(out / "hokuyo_stream" / "handshake_me3", std::string("\x05\x04") + stream);
  std::string md;
  scip::ScanRequest mdr;
  mdr.start_step = 100;
  mdr.end_step = 300;
  mdr.cluster_count = 2;
  const std::vector<std::uint32_t> few(distances.begin(), distances.begin() + 101);
  scip::append_scan_reply(mdr, "", 16777200, few, {}, md);
  scip::append_scan_reply(mdr, "", 10, few, {}, md);  // the counter wrapped
  write_text(out / "hokuyo_stream" / "md_wrap", std::string("\x20\x01") + md);

  std::vector<motl::LegFeatureVector> x;
  std::vector<std::uint8_t> leg;
  for (int i = 0; i < 200; ++i) {
    motl::LegFeatureVector f{};
    for (std::size_t j = 0; j < f.size(); ++j) f[j] = static_cast<float>((i * 31 + static_cast<int>(j) * 7) % 100) / 50.0f;
    x.push_back(f);
    leg.push_back(static_cast<std::uint8_t>(f[4] < 0.6f));
  }
  motl::LegForestOptions options;
  options.tree_count = 3;
  options.max_depth = 3;
  const auto small = motl::serialize(motl::train_leg_forest(x, leg, options));
  write_file(out / "leg_model" / "three_trees.bin", Bytes(small.begin(), small.end()));
  options.tree_count = 1;
  options.max_depth = 1;
  const auto stump = motl::serialize(motl::train_leg_forest(x, leg, options));
  write_file(out / "leg_model" / "stump.bin", Bytes(stump.begin(), stump.end()));
}

// The upper-body targets: the drawn template's file (so mutations start from a valid one) and
// depth-frame-shaped inputs (sizes, focal length, mount bytes, then pixel pairs).
void upper_body_seeds(const fs::path& out) {
  const auto t = motl::encode_upper_body_template(motl::test_only::analytic_upper_body_template());
  write_file(out / "upper_body_template" / "drawn_template.bin", Bytes(t.begin(), t.end()));
  Bytes frame = {80, 60, 60, 128, 100, 128};
  for (int i = 0; i < 400; ++i) frame.push_back(static_cast<std::uint8_t>(i % 7 == 0 ? 0 : 50 + (i % 13)));
  write_file(out / "upper_body" / "frame.bin", frame);
}

// OpenNI2 frames for fuzz_xtion_frame (its input layout): an 8x6 depth frame without and with
// stride padding, and a 320x240 one cut short.
void xtion_frame_seeds(const fs::path& out) {
  auto frame = [](std::uint8_t mode, int width, int height, int stride, std::size_t data_bytes) {
    Bytes b = {mode, static_cast<std::uint8_t>(width - 1), static_cast<std::uint8_t>(height - 1)};
    for (const int v : {100, width, height, stride}) put_le32(b, static_cast<std::uint32_t>(v));
    for (std::size_t i = 0; i < data_bytes; ++i) b.push_back(static_cast<std::uint8_t>(i * 37 % 251));
    return b;
  };
  write_file(out / "xtion_frame" / "dense.bin", frame(2, 8, 6, 16, 16 * 6));
  write_file(out / "xtion_frame" / "padded.bin", frame(2, 8, 6, 20, 20 * 6));
  write_file(out / "xtion_frame" / "short_qvga.bin", frame(1, 320, 240, 640, 600));
}

// Serialized ROS messages for fuzz_ros_messages (first byte: the message type, as the target
// reads it): a VelodyneScan of one packet, a LaserScan, a CameraInfo, a 4x3 depth image in 16UC1
// and in 32FC1, a PointCloud2 with x, y, z, intensity, ring and time, and a TFMessage.
void ros_message_seeds(const fs::path& out) {
  auto f32 = [](Bytes& b, float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    put_le32(b, bits);
  };
  auto f64 = [](Bytes& b, double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    put_le32(b, static_cast<std::uint32_t>(bits));
    put_le32(b, static_cast<std::uint32_t>(bits >> 32));
  };
  auto str = [](Bytes& b, const std::string& s) {
    put_le32(b, static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  };
  auto header = [&](std::uint8_t type, const std::string& frame) {
    Bytes b = {type};
    put_le32(b, 7);           // seq
    put_le32(b, 1700000000);  // stamp.sec
    put_le32(b, 250000000);   // stamp.nsec
    str(b, frame);
    return b;
  };
  const fs::path dir = out / "ros_messages";
  Bytes scan = header(0, "velodyne");
  put_le32(scan, 1);
  put_le32(scan, 1700000000);
  put_le32(scan, 200000000);
  for (std::size_t i = 0; i < 1206; ++i) scan.push_back(static_cast<std::uint8_t>(i % 256));
  write_file(dir / "velodyne_scan.bin", scan);

  Bytes laser = header(1, "laser");
  for (const float v : {-2.35f, 2.35f, 0.00436f, 0.0000174f, 0.025f, 0.023f, 30.0f}) f32(laser, v);
  put_le32(laser, 5);
  for (const float v : {1.0f, 0.0f, 2.5f, 31.0f, 4.0f}) f32(laser, v);
  put_le32(laser, 5);
  for (const float v : {100.0f, 0.0f, 250.0f, 10.0f, 80.0f}) f32(laser, v);
  write_file(dir / "laser_scan.bin", laser);

  auto info = [&](std::uint32_t width, std::uint32_t height) {
    Bytes b = header(2, "camera_depth_optical_frame");
    put_le32(b, height);
    put_le32(b, width);
    str(b, "plumb_bob");
    put_le32(b, 5);
    for (int i = 0; i < 5; ++i) f64(b, 0.0);
    for (const double v : {570.3, 0.0, 319.5, 0.0, 570.3, 239.5, 0.0, 0.0, 1.0}) f64(b, v);
    for (int i = 0; i < 9 + 12; ++i) f64(b, i % 4 == 0 ? 1.0 : 0.0);
    for (int i = 0; i < 6; ++i) put_le32(b, 0);  // binning, roi
    b.push_back(0);
    return b;
  };
  write_file(dir / "camera_info.bin", info(640, 480));

  for (const bool metres : {false, true}) {
    Bytes b = header(3, "camera_depth_optical_frame");
    put_le32(b, 3);
    put_le32(b, 4);
    str(b, metres ? "32FC1" : "16UC1");
    b.push_back(0);
    const std::uint32_t step = metres ? 16 : 8;
    put_le32(b, step);
    put_le32(b, step * 3);
    for (int i = 0; i < 12; ++i) {
      if (metres) {
        f32(b, i == 5 ? std::nanf("") : 0.5f + 0.25f * static_cast<float>(i));
      } else {
        put_le16(b, static_cast<std::uint16_t>(i == 5 ? 0 : 800 + 100 * i));
      }
    }
    write_file(dir / (metres ? "depth_32fc1.bin" : "depth_16uc1.bin"), b);
  }

  Bytes cloud = header(4, "velodyne");
  put_le32(cloud, 1);  // height
  put_le32(cloud, 3);  // width
  put_le32(cloud, 6);  // fields
  struct Field {
    const char* name;
    std::uint32_t offset;
    std::uint8_t datatype;
  };
  for (const Field& f : {Field{"x", 0, 7}, Field{"y", 4, 7}, Field{"z", 8, 7}, Field{"intensity", 12, 7},
                         Field{"ring", 16, 4}, Field{"time", 18, 7}}) {
    str(cloud, f.name);
    put_le32(cloud, f.offset);
    cloud.push_back(f.datatype);
    put_le32(cloud, 1);
  }
  cloud.push_back(0);       // is_bigendian
  put_le32(cloud, 22);      // point_step
  put_le32(cloud, 66);      // row_step
  put_le32(cloud, 66);      // data
  for (int i = 0; i < 3; ++i) {
    for (const float v : {3.0f + static_cast<float>(i), 1.0f - static_cast<float>(i), 0.2f, 40.0f}) f32(cloud, v);
    put_le16(cloud, static_cast<std::uint16_t>(7 + i));
    f32(cloud, 0.001f * static_cast<float>(i));
  }
  cloud.push_back(1);  // is_dense
  write_file(dir / "point_cloud.bin", cloud);

  Bytes tf = {5};
  put_le32(tf, 1);
  put_le32(tf, 3);
  put_le32(tf, 1700000000);
  put_le32(tf, 0);
  str(tf, "base_link");
  str(tf, "velodyne");
  for (const double v : {0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0}) f64(tf, v);
  write_file(dir / "transforms.bin", tf);

  write_file(dir / "frame_id.bin", header(6, "odom"));
}

// The laser-scan records: a UTM-30LX-like sweep with NaNs and intensities, and one without.
void laser_scan_seeds(const fs::path& out) {
  motl::LaserScan s;
  s.first_step_ns = 1'700'000'000'000'000'000LL;
  s.step_period_ns = 17'361;
  s.first_angle_rad = -2.356;
  s.angle_increment_rad = 0.0043633;
  s.min_range_m = 0.023f;
  s.max_range_m = 30.0f;
  for (int i = 0; i < 64; ++i) {
    s.range_m.push_back(i % 9 == 0 ? std::nanf("") : 0.5f + 0.1f * static_cast<float>(i));
    s.intensity.push_back(static_cast<float>(i));
  }
  for (const bool intensities : {true, false}) {
    if (!intensities) s.intensity.clear();
    std::vector<std::uint8_t> record;
    motl::append_laser_scan_record(s, record);
    write_file(out / "laser_scans" / (intensities ? "with_intensity.bin" : "ranges_only.bin"),
               Bytes(record.begin() + 4, record.end() - 4));
  }
}

// The depth-frame records: a small frame with a blob, holes and a long run, and one without holes.
void depth_frame_seeds(const fs::path& out) {
  motl::DepthImage f;
  f.stamp_ns = 1'700'000'000'000'000'000LL;
  f.width = 40;
  f.height = 30;
  f.intrinsics = motl::CameraIntrinsics{35.6, 35.6, 19.5, 14.5};
  f.depth_mm.assign(1200, 0);
  for (int v = 5; v < 20; ++v)
    for (int u = 10; u < 18; ++u) f.depth_mm[static_cast<std::size_t>(v * 40 + u)] = static_cast<std::uint16_t>(1500 + u * v);
  for (const bool holes : {true, false}) {
    if (!holes) std::fill(f.depth_mm.begin(), f.depth_mm.end(), std::uint16_t{2000});
    std::vector<std::uint8_t> record;
    motl::append_depth_frame_record(f, record);
    write_file(out / "depth_frames" / (holes ? "with_holes.bin" : "dense.bin"), Bytes(record.begin() + 4, record.end() - 4));
  }
}

// The revolution records: a few points of every ring, one of them a last return.
void revolution_seeds(const fs::path& out) {
  motl::Revolution r;
  r.start_ns = 1'700'000'000'000'000'000LL;
  r.end_ns = r.start_ns + 99'000'000;
  r.completeness = 1.0;
  for (int i = 0; i < 16; ++i) {
    motl::LidarPoint p;
    p.x_m = 1.0f + static_cast<float>(i);
    p.y_m = -0.5f * static_cast<float>(i);
    p.z_m = 0.1f * static_cast<float>(i) - 0.8f;
    p.ring = static_cast<std::uint8_t>(i);
    p.intensity = static_cast<std::uint8_t>(i * 15);
    p.return_kind = i == 3 ? motl::ReturnKind::kLast : motl::ReturnKind::kStrongest;
    p.stamp_ns = r.start_ns + i * 6'000'000LL;
    r.points.push_back(p);
  }
  std::vector<std::uint8_t> record;
  motl::append_revolution_record(r, record);
  write_file(out / "revolutions" / "rings.bin", Bytes(record.begin() + 4, record.end() - 4));
}

void config_seeds(const fs::path& source, const fs::path& out) {
  const fs::path dir = out / "config";
  fs::copy_file(source / "config" / "motld.yaml", dir / "motld.yaml", fs::copy_options::overwrite_existing);
  // Every key with its default (what --print-config prints), and the same as overrides.
  const std::string defaults = motl::daemon::to_yaml(motl::daemon::parse_config("", "defaults"));
  write_text(dir / "print_config.yaml", defaults);
  std::string overrides = std::string("log:\n  level: debug\n") + '\0' + "vlp16.port=2368" + '\0' +
                          "vlp16.sender=" + '\0' + "learner.svm_gamma=0.5";
  write_text(dir / "overrides", overrides);

  // The dictionary: every key path component, and the enumerated values.
  std::set<std::string> words;
  for (const std::string& key : motl::daemon::config_keys()) {
    std::stringstream parts(key);
    std::string part;
    while (std::getline(parts, part, '.')) words.insert(part);
    words.insert(key + "=");
  }
  for (const char* w : {"true", "false", "ukf", "ekf", "optimal", "greedy", "polar", "cartesian", "3d-only",
                        "3d+2d", "3d+rgbd", "all", "trace", "debug", "info", "warn", "error", "critical", "off",
                        "0.0.0.0", "127.0.0.1", "::1", "239.255.0.1", "\"\"", ": ", "\n  ", "- ", "{", "}", "[",
                        "]", "&a ", "*a", "!!str ", "~", "null", ".inf", ".nan", "1e308", "-1", "65535",
                        "4294967296", "9223372036854775808"}) {
    words.insert(w);
  }
  std::ofstream dict(out / "config.dict", std::ios::trunc);
  for (const std::string& w : words) {
    dict << '"';
    for (const char c : w) {
      if (c == '"' || c == '\\') {
        dict << '\\' << c;
      } else if (c == '\n') {
        dict << "\\x0A";
      } else {
        dict << c;
      }
    }
    dict << "\"\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: motl_fuzz_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  try {
    const fs::path source = argv[1], out = argv[2];
    for (const char* target : {"vlp16_stream", "pcap_frame", "pcap_file", "odometry", "model", "sample_store",
                               "config", "http_request", "hokuyo_stream", "leg_model", "upper_body",
                               "upper_body_template", "laser_scans", "depth_frames", "revolutions",
                               "training_request", "xtion_frame", "ros_messages"}) {
      fs::create_directories(out / target);
    }
    packet_seeds(source / "tests" / "data", out);
    odometry_seeds(out / "odometry");
    codec_seeds(out);
    hokuyo_seeds(out);
    upper_body_seeds(out);
    xtion_frame_seeds(out);
    ros_message_seeds(out);
    laser_scan_seeds(out);
    depth_frame_seeds(out);
    revolution_seeds(out);
    config_seeds(source, out);
    for (const auto& entry : fs::directory_iterator(out)) {
      if (entry.is_directory()) {
        const auto n = std::distance(fs::directory_iterator(entry.path()), fs::directory_iterator());
        std::cout << "seeds " << entry.path().filename().string() << ": " << n << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "motl_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
