// The simulated UTM-30LX's SCIP 2.0 state machine (Hokuyo C-42-03320B, command descriptions).
// Reply bytes come from motl::scip's encoder only.

#include "motl/sim/scip_server.hpp"

#include <algorithm>

#include "motl/drivers/scip_encoder.hpp"

namespace motl::sim {

namespace {

namespace utm = scip::utm30lx;

constexpr std::size_t kMaxCommandBytes = 128;  // longer command lines are cut (and answered 0E)
constexpr std::uint32_t kMaxShortDistanceMm = (1u << 12) - 1;  // MS: 2 characters
constexpr std::uint32_t kMaxValue = (1u << 18) - 1;            // MD/ME: 3 characters
constexpr char kGarbleByte = 0x01;                             // noise: a control character

// Decimal field of `size` digits at `at`; -1 if it is missing or not digits.
int field(std::string_view text, std::size_t at, std::size_t size) {
  if (text.size() < at + size) return -1;
  int value = 0;
  for (std::size_t i = at; i < at + size; ++i) {
    if (text[i] < '0' || text[i] > '9') return -1;
    value = value * 10 + (text[i] - '0');
  }
  return value;
}

std::optional<scip::ScanType> scan_type(char c) {
  switch (c) {
    case 'D': return scip::ScanType::kMd;
    case 'S': return scip::ScanType::kMs;
    case 'E': return scip::ScanType::kMe;
    default: return std::nullopt;
  }
}

// Step range and cluster count of MD/GD ("ssssbbbbcc" after the 2-letter name): nullopt and the
// status of the first bad field (spec: MD/GD statuses 01–05), or the request.
std::optional<scip::ScanRequest> parse_range(std::string_view body, std::string_view& status) {
  const int start = field(body, 2, 4);
  const int end = field(body, 6, 4);
  const int cluster = field(body, 10, 2);
  status = start < 0 ? "01" : end < 0 ? "02" : cluster < 0 ? "03" : "";
  if (!status.empty()) return std::nullopt;
  if (end > static_cast<int>(utm::kLastStep) || start > static_cast<int>(utm::kLastStep)) {
    status = "04";
    return std::nullopt;
  }
  if (end < start) {
    status = "05";
    return std::nullopt;
  }
  scip::ScanRequest r;
  r.start_step = static_cast<std::uint16_t>(start);
  r.end_step = static_cast<std::uint16_t>(end);
  r.cluster_count = static_cast<std::uint8_t>(cluster);
  return r;
}

}  // namespace

void SyntheticScanSource::next_scan(SourceScan& out) {
  constexpr std::size_t kSteps = utm::kLastStep - utm::kFirstStep + 1;
  out.timestamp_ms = stamp_ms_;
  out.distance_mm.resize(kSteps);
  out.intensity.resize(kSteps);
  for (std::size_t s = 0; s < kSteps; ++s) {
    std::uint32_t d = base_mm_ + static_cast<std::uint32_t>(10 * ((s + sweeps_) % 100));
    if (s % 97 == 5) d = 0;   // no echo
    if (s % 89 == 3) d = 22;  // an error code just below DMIN
    out.distance_mm[s] = d;
    out.intensity[s] = static_cast<std::uint32_t>(1000 + s);
  }
  stamp_ms_ += static_cast<std::uint32_t>(utm::kScanPeriodNs / kNsPerMs);
  ++sweeps_;
}

ScipResponder::ScipResponder(ScanSource& source, ScipFaults faults) : source_(source), faults_(faults) {}

void ScipResponder::set_malfunction(bool on) {
  malfunction_ = on;
  if (on) laser_on_ = false;
}

bool ScipResponder::take_disconnect() {
  const bool pending = disconnect_pending_;
  disconnect_pending_ = false;
  return pending;
}

void ScipResponder::receive(std::string_view bytes, TimeNs now_ns, std::string& out) {
  reply_scratch_.clear();
  for (const char c : bytes) {
    if (c == '\n' && after_cr_) {  // the LF of a CR LF
      after_cr_ = false;
      continue;
    }
    after_cr_ = c == '\r';
    if (c == '\r' || c == '\n') {
      on_command(line_, now_ns, reply_scratch_);
      line_.clear();
    } else if (line_.size() < kMaxCommandBytes) {
      line_.push_back(c);
    }
  }
  emit(reply_scratch_, now_ns, out);
}

void ScipResponder::reply_status(std::string_view echo, std::string_view status, std::string& out) {
  if (status != scip::kStatusOk) ++counters_.error_replies;
  scip::append_status_reply(echo, status, out);
}

void ScipResponder::on_command(std::string_view line, TimeNs now_ns, std::string& out) {
  if (line.empty()) return;  // a stray line end
  ++counters_.commands;
  const std::string_view body = line.substr(0, line.find(';'));
  const std::string_view name = body.substr(0, 2);
  if (time_adjust_ && name != "TM") return reply_status(line, scip::kStatusUndefined, out);

  if (body == "QT") {
    scan_.reset();
    single_.reset();
    laser_on_ = false;
    reply_status(line, scip::kStatusOk, out);
  } else if (body == "SCIP2.0") {
    reply_status(line, scip::kStatusUndefined, out);  // already SCIP 2.0: the command is not defined
  } else if (body == "VV") {
    scip::append_version_reply(line, utm::version_info(), out);
  } else if (body == "PP") {
    scip::append_parameters_reply(line, utm::parameters(), out);
  } else if (body == "II") {
    scip::append_state_reply(line, utm::state(laser_on_, time_now_ms(now_ns), malfunction_), out);
  } else if (body == "BM") {
    if (malfunction_) return reply_status(line, scip::kStatusLaserMalfunction, out);
    if (laser_on_) return reply_status(line, scip::kStatusLaserAlreadyOn, out);
    laser_on_ = true;
    reply_status(line, scip::kStatusOk, out);
  } else if (body == "RS") {
    scan_.reset();
    single_.reset();
    laser_on_ = false;
    restart_clock();
    reply_status(line, scip::kStatusOk, out);
  } else if (name == "TM") {
    on_time_command(line, now_ns, out);
  } else if (name.size() == 2 && name[0] == 'M' && scan_type(name[1])) {
    on_scan_command(line, out);
  } else if (name.size() == 2 && name[0] == 'G' && scan_type(name[1])) {
    on_single_scan_command(line, out);
  } else {
    reply_status(line, scip::kStatusUndefined, out);
  }
}

void ScipResponder::on_time_command(std::string_view line, TimeNs now_ns, std::string& out) {
  const std::string_view body = line.substr(0, line.find(';'));
  const char code = body.size() == 3 ? body[2] : '?';
  if (code == '0') {
    if (time_adjust_) return reply_status(line, "02", out);
    time_adjust_ = true;
    reply_status(line, scip::kStatusOk, out);
  } else if (code == '1') {
    if (!time_adjust_) return reply_status(line, "04", out);
    scip::append_time_reply(line, time_now_ms(now_ns), out);
  } else if (code == '2') {
    if (!time_adjust_) return reply_status(line, "03", out);
    time_adjust_ = false;
    reply_status(line, scip::kStatusOk, out);
  } else {
    reply_status(line, "01", out);
  }
}

void ScipResponder::on_scan_command(std::string_view line, std::string& out) {
  const std::string_view body = line.substr(0, line.find(';'));
  std::string_view status;
  std::optional<scip::ScanRequest> request = parse_range(body, status);
  const int interval = field(body, 12, 1);
  const int count = field(body, 13, 2);
  if (request && interval < 0) status = "06";
  if (request && interval >= 0 && (count < 0 || body.size() != scip::kScanEchoChars)) status = "07";
  if (!status.empty()) return reply_status(line, status, out);
  if (malfunction_) {
    scan_.reset();
    return reply_status(line, scip::kStatusHardwareTrouble, out);
  }
  request->type = *scan_type(body[1]);
  request->scan_interval = static_cast<std::uint8_t>(interval);
  request->scan_count = static_cast<std::uint8_t>(count);
  ActiveScan scan;
  scan.request = *request;
  scan.infinite = count == 0;
  const std::size_t semicolon = line.find(';');
  if (semicolon != std::string_view::npos) scan.tag.assign(line.substr(semicolon + 1));
  scan.skipped = static_cast<std::uint32_t>(interval);  // the first sweep after the command is sent
  scan_ = std::move(scan);
  laser_on_ = true;  // MD/MS/ME switch the laser on themselves
  reply_status(line, scip::kStatusOk, out);
}

void ScipResponder::on_single_scan_command(std::string_view line, std::string& out) {
  const std::string_view body = line.substr(0, line.find(';'));
  std::string_view status;
  std::optional<scip::ScanRequest> request = parse_range(body, status);
  if (request && body.size() != scip::kScanEchoChars - 3) status = "03";
  if (!status.empty()) return reply_status(line, status, out);
  if (!laser_on_) return reply_status(line, scip::kStatusLaserOff, out);
  request->type = *scan_type(body[1]);
  single_ = SingleScan{std::string(line), request->type, *request};
}

void ScipResponder::sweep(TimeNs now_ns, std::string& out) {
  source_.next_scan(last_);
  if (restart_clock_) {
    stamp_base_ms_ = last_.timestamp_ms;
    restart_clock_ = false;
  }
  have_sweep_ = true;
  last_sweep_ns_ = now_ns;
  ++counters_.sweeps;
  reply_scratch_.clear();

  if (single_) {
    values(single_->request, distance_scratch_, intensity_scratch_);
    scip::append_single_scan_reply(single_->echo, single_->type, wire_stamp_ms(), distance_scratch_,
                                   intensity_scratch_, reply_scratch_);
    single_.reset();
  }
  if (scan_ && ++scan_->skipped > scan_->request.scan_interval) {
    scan_->skipped = 0;
    if (faults_.malfunction_after_scans != 0 && !malfunction_fired_ &&
        counters_.scans_sent >= faults_.malfunction_after_scans) {
      malfunction_fired_ = true;
      set_malfunction(true);
    }
    scip::ScanRequest echo = scan_->request;
    if (!scan_->infinite) echo.scan_count = static_cast<std::uint8_t>(scan_->request.scan_count - 1);
    if (malfunction_) {
      // The laser failed while scanning: the scan's echo with a hardware-trouble status, then
      // silence (scanning stops, the laser is off).
      std::string line = scip::scan_command(echo).value_or("MD0000108001000\n");
      line.pop_back();
      if (!scan_->tag.empty()) line += ";" + scan_->tag;
      reply_status(line, scip::kStatusHardwareTrouble, reply_scratch_);
      scan_.reset();
    } else {
      const std::size_t start = reply_scratch_.size();
      values(echo, distance_scratch_, intensity_scratch_);
      scip::append_scan_reply(echo, scan_->tag, wire_stamp_ms(), distance_scratch_, intensity_scratch_,
                              reply_scratch_);
      ++counters_.scans_sent;
      std::string scan_bytes = reply_scratch_.substr(start);
      reply_scratch_.resize(start);
      apply_faults(scan_bytes);
      if (now_ns < stall_until_ns_) ++counters_.scans_stalled;
      reply_scratch_ += scan_bytes;
      if (!scan_->infinite && --scan_->request.scan_count == 0) scan_.reset();
    }
  }
  emit(reply_scratch_, now_ns, out);
  // Faults that follow the scan just sent.
  if (faults_.stall_after_scans != 0 && !stall_fired_ && counters_.scans_sent >= faults_.stall_after_scans) {
    stall_fired_ = true;
    stall_until_ns_ = now_ns + faults_.stall_ns;
  }
  if (faults_.disconnect_after_scans != 0 && !disconnect_fired_ &&
      counters_.scans_sent >= faults_.disconnect_after_scans) {
    disconnect_fired_ = true;
    disconnect_pending_ = true;
  }
}

void ScipResponder::apply_faults(std::string& reply) {
  const std::uint64_t n = counters_.scans_sent;
  // Data start after the echo, status and timestamp lines.
  std::size_t data = 0;
  for (int line = 0; line < 3 && data != std::string::npos; ++line) {
    data = reply.find('\n', data);
    if (data != std::string::npos) ++data;
  }
  if (data == std::string::npos || data >= reply.size()) return;
  const std::size_t data_end = reply.find('\n', data);
  if (data_end == std::string::npos || data_end < data + 2) return;
  if (faults_.garble_every_scans != 0 && n % faults_.garble_every_scans == 0) {
    reply[data + (data_end - data) / 2] = kGarbleByte;
    ++counters_.scans_garbled;
  }
  if (faults_.bad_sum_every_scans != 0 && n % faults_.bad_sum_every_scans == 0) {
    char& sum = reply[data_end - 1];
    sum = static_cast<char>(scip::kCharFirst + ((sum - scip::kCharFirst + 1) & 0x3F));
    ++counters_.scans_bad_sum;
  }
}

void ScipResponder::emit(std::string& reply, TimeNs now_ns, std::string& out) {
  if (now_ns < stall_until_ns_) return;  // stalled: the sensor sends nothing
  counters_.bytes_sent += reply.size();
  out += reply;
}

void ScipResponder::values(const scip::ScanRequest& request, std::vector<std::uint32_t>& distance_mm,
                           std::vector<std::uint32_t>& intensity) const {
  const std::size_t n = scip::expected_values(request);
  const std::size_t cluster = std::max<std::size_t>(1, request.cluster_count);
  const std::uint32_t max_mm = request.type == scip::ScanType::kMs ? kMaxShortDistanceMm : kMaxValue;
  distance_mm.assign(n, 0);
  intensity.assign(request.type == scip::ScanType::kMe ? n : 0, 0);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t first = request.start_step + j * cluster;
    const std::size_t last = std::min<std::size_t>(request.end_step, first + cluster - 1);
    std::optional<std::size_t> best;  // the nearest range of the group, else its smallest code
    for (std::size_t s = first; s <= last; ++s) {
      const std::size_t i = s - utm::kFirstStep;
      const std::uint32_t d = i < last_.distance_mm.size() ? last_.distance_mm[i] : 0;
      if (!best) {
        best = s;
        continue;
      }
      const std::size_t b = *best - utm::kFirstStep;
      const std::uint32_t bd = b < last_.distance_mm.size() ? last_.distance_mm[b] : 0;
      const bool range = utm::is_range(d);
      const bool best_range = utm::is_range(bd);
      if ((range && (!best_range || d < bd)) || (!range && !best_range && d < bd)) best = s;
    }
    const std::size_t b = *best - utm::kFirstStep;
    const std::uint32_t d = b < last_.distance_mm.size() ? last_.distance_mm[b] : 0;
    distance_mm[j] = std::min(d, max_mm);
    if (!intensity.empty() && b < last_.intensity.size()) intensity[j] = std::min(last_.intensity[b], kMaxValue);
  }
}

std::uint32_t ScipResponder::wire_stamp_ms() const {
  return static_cast<std::uint32_t>((last_.timestamp_ms - stamp_base_ms_) & (scip::kTimestampModulusMs - 1));
}

std::uint32_t ScipResponder::time_now_ms(TimeNs now_ns) const {
  if (!have_sweep_) return 0;
  const TimeNs since_ms = std::max<TimeNs>(0, now_ns - last_sweep_ns_) / kNsPerMs;
  return static_cast<std::uint32_t>((wire_stamp_ms() + since_ms) & (scip::kTimestampModulusMs - 1));
}

}  // namespace motl::sim
