// SCIP 2.0 replies as a sensor sends them (Hokuyo C-42-03320B, communication format; VV, PP and
// II replies; MD/MS/ME and GD/GS data). The decoder of the same format is scip_codec.cpp and
// scip_reply_parser.cpp.

#include "motl/drivers/scip_encoder.hpp"

#include <cstdio>

namespace motl::scip {

namespace {

constexpr std::uint32_t kTimestampMask = static_cast<std::uint32_t>(kTimestampModulusMs - 1);

void append_echo(std::string_view echo, std::string& out) {
  out.append(echo);
  out.push_back('\n');
}

void append_timestamp(std::uint32_t timestamp_ms, std::string& out) {
  char chars[kTimestampChars];
  std::uint32_t value = timestamp_ms & kTimestampMask;
  for (std::size_t i = kTimestampChars; i-- > 0;) {
    chars[i] = static_cast<char>(kCharFirst + (value & 0x3F));
    value >>= kBitsPerChar;
  }
  append_line(std::string_view(chars, kTimestampChars), out);
}

void append_number_line(std::string_view key, std::uint32_t value, std::string& out) {
  char text[16];
  const int n = std::snprintf(text, sizeof text, "%u", static_cast<unsigned>(value));
  append_info_line(key, std::string_view(text, static_cast<std::size_t>(n)), out);
}

std::size_t distance_chars(ScanType type) { return type == ScanType::kMs ? kShortDistanceChars : kDistanceChars; }

bool fits(std::uint32_t value, std::size_t chars) { return (value >> (kBitsPerChar * chars)) == 0; }

}  // namespace

void append_line(std::string_view payload, std::string& out) {
  out.append(payload);
  out.push_back(sum_char(payload));
  out.push_back('\n');
}

void append_info_line(std::string_view key, std::string_view value, std::string& out) {
  const std::size_t start = out.size();
  out.append(key);
  out.push_back(':');
  out.append(value);
  const char sum = sum_char(std::string_view(out).substr(start));  // over "KEY:value"
  out.push_back(';');
  out.push_back(sum);
  out.push_back('\n');
}

void append_status_reply(std::string_view echo, std::string_view status, std::string& out) {
  append_echo(echo, out);
  append_line(status, out);
  out.push_back('\n');
}

void append_time_reply(std::string_view echo, std::uint32_t timestamp_ms, std::string& out) {
  append_echo(echo, out);
  append_line(kStatusOk, out);
  append_timestamp(timestamp_ms, out);
  out.push_back('\n');
}

void append_version_reply(std::string_view echo, const VersionInfo& v, std::string& out) {
  append_echo(echo, out);
  append_line(kStatusOk, out);
  append_info_line("VEND", v.vendor, out);
  append_info_line("PROD", v.product, out);
  append_info_line("FIRM", v.firmware, out);
  append_info_line("PROT", v.protocol, out);
  append_info_line("SERI", v.serial, out);
  out.push_back('\n');
}

void append_parameters_reply(std::string_view echo, const SensorParameters& p, std::string& out) {
  append_echo(echo, out);
  append_line(kStatusOk, out);
  append_info_line("MODL", p.model, out);
  append_number_line("DMIN", p.min_distance_mm, out);
  append_number_line("DMAX", p.max_distance_mm, out);
  append_number_line("ARES", p.steps_per_turn, out);
  append_number_line("AMIN", p.first_step, out);
  append_number_line("AMAX", p.last_step, out);
  append_number_line("AFRT", p.front_step, out);
  append_number_line("SCAN", p.scan_rpm, out);
  out.push_back('\n');
}

void append_state_reply(std::string_view echo, const SensorState& s, std::string& out) {
  append_echo(echo, out);
  append_line(kStatusOk, out);
  append_info_line("MODL", s.model, out);
  append_info_line("LASR", s.laser, out);
  append_info_line("SCSP", s.scan_speed, out);
  append_info_line("MESM", s.measurement_mode, out);
  append_info_line("SBPS", s.bit_rate, out);
  append_info_line("TIME", s.time, out);
  append_info_line("STAT", s.state, out);
  out.push_back('\n');
}

bool append_scan_body(ScanType type, std::uint32_t timestamp_ms, const std::vector<std::uint32_t>& distance_mm,
                      const std::vector<std::uint32_t>& intensity, std::string& out) {
  const bool with_intensity = type == ScanType::kMe;
  const std::size_t d_chars = distance_chars(type);
  if (with_intensity && intensity.size() != distance_mm.size()) return false;
  for (std::size_t i = 0; i < distance_mm.size(); ++i) {
    if (!fits(distance_mm[i], d_chars)) return false;
    if (with_intensity && !fits(intensity[i], kIntensityChars)) return false;
  }
  append_timestamp(timestamp_ms, out);
  // The values as one character string, then cut into 64-character blocks: a value may be
  // split between two lines (the decoder carries the remainder over).
  char block[kDataBlockChars];
  std::size_t used = 0;
  const auto put = [&](std::uint32_t value, std::size_t chars) {
    for (std::size_t i = chars; i-- > 0;) {
      block[used++] = static_cast<char>(kCharFirst + ((value >> (kBitsPerChar * i)) & 0x3F));
      if (used == kDataBlockChars) {
        append_line(std::string_view(block, used), out);
        used = 0;
      }
    }
  };
  for (std::size_t i = 0; i < distance_mm.size(); ++i) {
    put(distance_mm[i], d_chars);
    if (with_intensity) put(intensity[i], kIntensityChars);
  }
  if (used > 0) append_line(std::string_view(block, used), out);
  out.push_back('\n');
  return true;
}

bool append_scan_reply(const ScanRequest& request, std::string_view tag, std::uint32_t timestamp_ms,
                       const std::vector<std::uint32_t>& distance_mm, const std::vector<std::uint32_t>& intensity,
                       std::string& out) {
  const std::optional<std::string> command = scan_command(request);
  if (!command || distance_mm.size() != expected_values(request)) return false;
  const std::size_t start = out.size();
  out.append(*command, 0, kScanEchoChars);
  if (!tag.empty()) {
    out.push_back(';');
    out.append(tag);
  }
  out.push_back('\n');
  append_line(kStatusScanData, out);
  if (!append_scan_body(request.type, timestamp_ms, distance_mm, intensity, out)) {
    out.resize(start);
    return false;
  }
  return true;
}

bool append_single_scan_reply(std::string_view echo, ScanType type, std::uint32_t timestamp_ms,
                              const std::vector<std::uint32_t>& distance_mm,
                              const std::vector<std::uint32_t>& intensity, std::string& out) {
  const std::size_t start = out.size();
  append_echo(echo, out);
  append_line(kStatusOk, out);
  if (!append_scan_body(type, timestamp_ms, distance_mm, intensity, out)) {
    out.resize(start);
    return false;
  }
  return true;
}

namespace utm30lx {

VersionInfo version_info() {
  VersionInfo v;
  v.vendor = "Hokuyo Automatic Co.,Ltd.";
  v.product = "SOKUIKI Sensor TOP-URG UTM-30LX";
  v.firmware = "1.16.01(16/Nov./2009)";
  v.protocol = "SCIP 2.0";
  v.serial = "H0902680";
  return v;
}

SensorParameters parameters() {
  SensorParameters p;
  p.model = "UTM-30LX";
  p.min_distance_mm = kMinDistanceMm;
  p.max_distance_mm = kMaxDistanceMm;
  p.steps_per_turn = kStepsPerTurn;
  p.first_step = kFirstStep;
  p.last_step = kLastStep;
  p.front_step = kFrontStep;
  p.scan_rpm = kScanRpm;
  return p;
}

SensorState state(bool laser_on, std::uint32_t timestamp_ms, bool malfunction) {
  SensorState s;
  s.model = "UTM-30LX";
  s.laser = laser_on ? "ON" : "OFF";
  s.scan_speed = "2400[rpm]";
  s.measurement_mode = laser_on ? "Measuring by Normal Mode" : "Idling";
  s.bit_rate = "USB only";
  char time[8];
  std::snprintf(time, sizeof time, "%06X", static_cast<unsigned>(timestamp_ms & kTimestampMask));
  s.time = time;
  s.state = malfunction ? "Error 050 laser malfunction" : "Stable 000 no error.";
  return s;
}

}  // namespace utm30lx

}  // namespace motl::scip
