// The "hokuyo", "legs", "xtion" and "upper_body" objects of GET /status (README "GET /status").

#include "motl/daemon/perception_pipeline.hpp"

#include <nlohmann/json.hpp>

namespace motl::daemon {

namespace {

nlohmann::ordered_json latency(const LatencySummary& l) {
  return {{"count", l.count}, {"p50_ms", l.p50_ms}, {"p99_ms", l.p99_ms}, {"max_ms", l.max_ms}};
}

nlohmann::ordered_json hokuyo_json(const PerceptionSnapshot& s) {
  nlohmann::ordered_json h = {{"enabled", s.hokuyo_enabled}};
  if (!s.hokuyo) return h;
  const hokuyo::ClientStats& c = *s.hokuyo;
  nlohmann::ordered_json disconnects = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < hokuyo::kDisconnectCount; ++i)
    disconnects[hokuyo::to_string(static_cast<hokuyo::Disconnect>(i))] = c.disconnects[i];
  nlohmann::ordered_json parser = nlohmann::ordered_json::object();
  for (std::size_t i = 1; i < scip::kDecodeErrorCount; ++i)
    parser[scip::to_string(static_cast<scip::DecodeError>(i))] = c.stream.parser_errors[i];
  h["state"] = hokuyo::to_string(c.state);
  h["connected"] = c.state == hokuyo::ClientState::kStreaming;
  h["scans"] = c.scans;
  h["scan_rate_hz"] = c.scan_rate_hz;
  h["queue_drops"] = c.queue_drops;
  h["queue_depth"] = s.scan_queue_depth;
  h["queue_capacity"] = s.scan_queue_capacity;
  h["connects"] = c.connects;
  h["reconnects"] = c.reconnects;
  h["disconnects"] = disconnects;
  h["bytes"] = c.bytes;
  h["parser_errors"] = parser;
  h["skipped_lines"] = c.stream.skipped_lines;
  h["scan_errors"] = c.stream.scan_errors;
  h["off_timeline"] = c.stream.off_timeline;
  h["clock_resets"] = c.stream.clock_resets;
  h["truncated_replies"] = c.stream.truncated_replies;
  h["last_error"] = c.last_error;
  if (c.version) {
    h["sensor"] = {{"vendor", c.version->vendor},
                   {"product", c.version->product},
                   {"firmware", c.version->firmware},
                   {"protocol", c.version->protocol},
                   {"serial", c.version->serial}};
  }
  return h;
}

nlohmann::ordered_json xtion_json(const PerceptionSnapshot& s) {
  nlohmann::ordered_json x = {{"enabled", s.xtion_enabled}};
  if (!s.xtion) return x;
  const xtion::ClientStats& c = *s.xtion;
  nlohmann::ordered_json disconnects = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < xtion::kDisconnectCount; ++i)
    disconnects[xtion::to_string(static_cast<xtion::Disconnect>(i))] = c.disconnects[i];
  nlohmann::ordered_json refused = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < xtion::kRefusalCount; ++i)
    refused[xtion::to_string(static_cast<xtion::Refusal>(i))] = c.refused[i];
  x["state"] = xtion::to_string(c.state);
  x["connected"] = c.state == xtion::ClientState::kStreaming;
  x["frames"] = c.frames;
  x["pushed"] = c.pushed;
  x["queue_drops"] = c.dropped_queue_full;
  x["refused"] = refused;
  x["connects"] = c.connects;
  x["reconnects"] = c.reconnects;
  x["disconnects"] = disconnects;
  x["clock_resets"] = c.clock_resets;
  return x;
}

}  // namespace

std::string sensor_status_json(const PerceptionSnapshot& s) {
  nlohmann::ordered_json legs = {{"enabled", s.legs_enabled},
                         {"scans", s.leg_scans},
                         {"detections", s.leg_detections},
                         {"frames_dropped", s.leg_frames_dropped},
                         {"queue_depth", s.leg_frame_queue_depth},
                         {"queue_capacity", s.leg_frame_queue_capacity},
                         {"latency", latency(s.leg_latency)}};
  nlohmann::ordered_json bodies = {{"enabled", s.upper_body_enabled},
                                   {"frames", s.depth_frames},
                                   {"detections", s.upper_body_detections},
                                   {"frames_dropped", s.upper_body_frames_dropped},
                                   {"queue_depth", s.upper_body_queue_depth},
                                   {"queue_capacity", s.upper_body_queue_capacity},
                                   {"latency", latency(s.upper_body_latency)}};
  nlohmann::ordered_json merge = {{"released", s.merge.released}, {"ignored", s.frames_ignored}};
  for (std::size_t d = 0; d < kDetectorCount; ++d) {
    const char* name = to_string(static_cast<DetectorId>(d));
    merge["added"][name] = s.merge.added[d];
    merge["late"][name] = s.merge.late[d];
    merge["overflow"][name] = s.merge.overflow[d];
  }
  nlohmann::ordered_json out = {
      {"hokuyo", hokuyo_json(s)}, {"legs", legs}, {"xtion", xtion_json(s)}, {"upper_body", bodies}, {"merge", merge}};
  // Invalid UTF-8 in a sensor's text (a garbled VV reply) is replaced, never thrown.
  return out.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace motl::daemon
