#include "motl/drivers/hokuyo_stream.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "motl/drivers/scip_encoder.hpp"

namespace motl::hokuyo {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kMmPerM = 1000.0;
constexpr TimeNs kNsPerMinute = 60 * kNsPerS;

bool is_scan_command(std::string_view command) {
  return command == "MD" || command == "MS" || command == "ME";
}

// PP values a scan can be placed with: a positive resolution and speed, the front inside the
// step range, DMIN below DMAX.
bool consistent(const scip::SensorParameters& p) {
  return p.steps_per_turn > 0 && p.scan_rpm > 0 && p.first_step <= p.front_step && p.front_step <= p.last_step &&
         p.min_distance_mm < p.max_distance_mm;
}

}  // namespace

std::uint64_t StreamCounters::parser_drops() const {
  return std::accumulate(parser_errors.begin(), parser_errors.end(), std::uint64_t{0});
}

Stream::Stream(StreamOptions options)
    : options_(options), offset_(options.clock_window_ns), geometry_(scip::utm30lx::parameters()) {}

const StreamCounters& Stream::counters() const {
  const scip::ParserCounters& p = parser_.counters();
  counters_.bytes = p.bytes;
  counters_.skipped_lines = p.skipped_lines;
  counters_.parser_errors = p.errors;
  return counters_;
}

void Stream::add(std::string_view bytes, TimeNs host_ns, std::vector<LaserScan>& scans,
                 std::vector<scip::Reply>* replies) {
  while (!bytes.empty()) {
    const std::string_view chunk = bytes;
    const bool complete = parser_.parse(bytes, reply_);
    if (parser_.counters().drops() != parser_errors_seen_) {
      parser_errors_seen_ = parser_.counters().drops();
      last_error_ = std::string("SCIP reply refused: ") + scip::to_string(parser_.last_error());
    }
    if (!complete) {
      // All of `chunk` went into a reply still incomplete (line ends alone start nothing).
      if (chunk.find_first_not_of("\r\n") != std::string_view::npos) partial_reply_ = true;
      break;
    }
    partial_reply_ = false;
    on_reply(reply_, host_ns, scans, replies);
  }
}

void Stream::reset_connection() {
  if (partial_reply_) ++counters_.truncated_replies;
  partial_reply_ = false;
  parser_.reset();
}

void Stream::on_reply(const scip::Reply& reply, TimeNs host_ns, std::vector<LaserScan>& scans,
                      std::vector<scip::Reply>* replies) {
  if (reply.kind != scip::ReplyKind::kScan) {
    ++counters_.other_replies;
    if (reply.kind == scip::ReplyKind::kParameters) {
      if (consistent(reply.parameters)) {
        parameters_ = reply.parameters;
        geometry_ = reply.parameters;
      } else {
        ++counters_.bad_parameters;
        last_error_ = "PP reply with inconsistent parameters ignored";
      }
    }
    if (is_scan_command(reply.command()) && reply.status != "00") {
      // A scan command refused, or a scan replaced by a status (laser malfunction, ...).
      ++counters_.scan_errors;
      last_error_ = std::string(reply.command()) + " status " + reply.status + ": " +
                    scip::describe_status(reply.command(), reply.status);
    }
    if (replies != nullptr) replies->push_back(reply);
    return;
  }
  TimeNs sensor_ns = 0;
  if (!place_on_timeline(reply.timestamp_ms, host_ns, sensor_ns)) {
    ++counters_.off_timeline;
    return;
  }
  // The offset is learnt from the time the last value was measured (see the header).
  const double end_step = static_cast<double>(reply.scan.request.end_step);
  const TimeNs offset_ns = offset_.update(sensor_ns + step_time_ns(end_step), host_ns);
  scans.emplace_back();
  to_laser_scan(reply.scan, sensor_ns + offset_ns, scans.back());
  ++sequence_;
  ++counters_.scans;
}

TimeNs Stream::step_time_ns(double step) const {
  const double period_ns = static_cast<double>(kNsPerMinute) / geometry_.scan_rpm;
  const double turns = (step - geometry_.front_step) / geometry_.steps_per_turn + 0.5;  // from the rear
  return static_cast<TimeNs>(std::llround(turns * period_ns));
}

void Stream::to_laser_scan(const scip::ScanData& data, TimeNs stamp_ns, LaserScan& out) const {
  const std::size_t cluster = std::max<std::size_t>(1, data.request.cluster_count);
  const double first_step = data.request.start_step + (static_cast<double>(cluster) - 1.0) / 2.0;
  const double period_ns = static_cast<double>(kNsPerMinute) / geometry_.scan_rpm;
  const double step_rad = kTwoPi / geometry_.steps_per_turn;

  out.first_step_ns = stamp_ns + step_time_ns(first_step);
  out.step_period_ns =
      static_cast<TimeNs>(std::llround(period_ns * static_cast<double>(cluster) / geometry_.steps_per_turn));
  out.first_angle_rad = (first_step - geometry_.front_step) * step_rad;
  out.angle_increment_rad = step_rad * static_cast<double>(cluster);
  out.min_range_m = static_cast<float>(geometry_.min_distance_mm / kMmPerM);
  out.max_range_m = static_cast<float>(geometry_.max_distance_mm / kMmPerM);
  out.sequence = sequence_;

  const std::size_t n = data.distance_mm.size();
  out.range_m.resize(n);
  out.error_code.clear();
  bool any_error = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t d = data.distance_mm[i];
    if (d < geometry_.min_distance_mm || d > geometry_.max_distance_mm) {
      // An error code of the sensor (no echo, too near, ...), not a range; or a value beyond
      // DMAX, which no sensor sends (corrupt data or parameters): no measurement either.
      if (!any_error) out.error_code.assign(n, 0);
      any_error = true;
      out.error_code[i] = d < geometry_.min_distance_mm ? static_cast<std::uint16_t>(d) : kBeyondMaxRangeCode;
      out.range_m[i] = std::numeric_limits<float>::quiet_NaN();
    } else {
      out.range_m[i] = static_cast<float>(d / kMmPerM);
    }
  }
  out.intensity.assign(data.intensity.begin(), data.intensity.end());
}

bool Stream::place_on_timeline(std::uint32_t counter_ms, TimeNs host_ns, TimeNs& sensor_ns) {
  // Unwrapped on a copy: a scan off the timeline must not move the unwrapper.
  scip::TimestampUnwrapper trial = unwrapper_;
  const TimeNs trial_ns = trial.unwrap_ms(counter_ms) * kNsPerMs;
  if (last_sensor_ns_) {
    const TimeNs predicted_ns = *last_sensor_ns_ + (host_ns - last_host_ns_);
    const bool stepped_back = trial_ns < *last_sensor_ns_ - options_.clock_step_tolerance_ns;
    const bool stepped_forward = trial_ns > predicted_ns + options_.clock_step_tolerance_ns;
    if (stepped_back || stepped_forward) {
      const TimeNs offset_ns = host_ns - trial_ns;
      if (candidate_offset_ns_ && std::abs(offset_ns - *candidate_offset_ns_) <= options_.clock_step_tolerance_ns) {
        ++candidate_scans_;
      } else {
        candidate_offset_ns_ = offset_ns;
        candidate_scans_ = 1;
      }
      if (candidate_scans_ < options_.clock_reset_scans) return false;
      const TimeNs deviation_ns = stepped_back ? trial_ns - *last_sensor_ns_ : trial_ns - predicted_ns;
      char text[192];
      std::snprintf(text, sizeof text,
                    "sensor clock stepped %s by %.3f s (sensor reboot or a recording restarted): time mapping "
                    "restarted",
                    stepped_back ? "back" : "forward", static_cast<double>(std::abs(deviation_ns)) / 1e9);
      last_error_ = text;
      ++counters_.clock_resets;
      reset_timeline();
      trial = unwrapper_;
      sensor_ns = trial.unwrap_ms(counter_ms) * kNsPerMs;
    } else {
      candidate_offset_ns_.reset();
      candidate_scans_ = 0;
      sensor_ns = trial_ns;
    }
  } else {
    sensor_ns = trial_ns;
  }
  unwrapper_ = trial;
  if (!last_sensor_ns_ || sensor_ns > *last_sensor_ns_) {
    last_sensor_ns_ = sensor_ns;
    last_host_ns_ = host_ns;
  }
  return true;
}

void Stream::reset_timeline() {
  unwrapper_.reset();
  offset_.reset();
  last_sensor_ns_.reset();
  candidate_offset_ns_.reset();
  candidate_scans_ = 0;
}

}  // namespace motl::hokuyo
