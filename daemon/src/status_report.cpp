#include "motl/daemon/status_report.hpp"

#include <spdlog/fmt/fmt.h>

#include "motl/drivers/vlp16_packet.hpp"

namespace motl::daemon {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

const char* return_mode_name(std::uint8_t mode) {
  switch (mode) {
    case 0: return "";
    case static_cast<std::uint8_t>(vlp16::ReturnMode::kStrongest): return "strongest";
    case static_cast<std::uint8_t>(vlp16::ReturnMode::kLast): return "last";
    case static_cast<std::uint8_t>(vlp16::ReturnMode::kDual): return "dual";
    default: return "unknown";
  }
}

const char* pps_name(std::uint64_t position_packets, std::uint8_t pps) {
  if (position_packets == 0) return "";
  static const char* const kNames[] = {"none", "synchronizing", "locked", "error"};
  return pps < 4 ? kNames[pps] : "unknown";
}

// "queue_full=0 truncated=0 ..." for the log line, `"queue_full":0,...` for JSON.
template <typename Emit>
void for_each_drop_impl(const Vlp16Snapshot& s, Emit&& emit) {
  emit("queue_full", s.queue_full);
  emit("truncated", s.source.truncated);
  emit("malformed", s.source.malformed);
  emit("filtered", s.source.filtered);
  emit("other_port", s.stream.other_port);
  for (std::size_t i = 1; i < vlp16::kDecodeErrorCount; ++i)
    emit(vlp16::to_string(static_cast<vlp16::DecodeError>(i)), s.stream.errors[i]);
}

double rate(std::uint64_t now, std::uint64_t before, double interval_s) {
  return interval_s > 0.0 && now >= before ? static_cast<double>(now - before) / interval_s : 0.0;
}

}  // namespace

void for_each_vlp16_drop(const Vlp16Snapshot& s, const std::function<void(const char* reason, std::uint64_t n)>& emit) {
  for_each_drop_impl(s, emit);
}

std::uint64_t total_drops(const Vlp16Snapshot& s) {
  std::uint64_t total = 0;
  for_each_drop_impl(s, [&](const char*, std::uint64_t n) { total += n; });
  return total;
}

std::string health_json(const HealthReport& report) {
  std::string problems;
  for (const std::string& p : report.problems) problems += (problems.empty() ? "" : ",") + json_string(p);
  return fmt::format("{{\"state\":{},\"problems\":[{}]}}", json_string(to_string(report.state)), problems);
}

std::string status_server_json(const StatusServerStats& s) {
  return fmt::format("{{\"connections\":{},\"requests\":{},\"refused\":{},\"timed_out\":{},\"accept_errors\":{},"
                     "\"viewers\":{},\"viewers_total\":{},\"viewers_cut\":{},\"view_frames_sent\":{},"
                     "\"view_frames_dropped\":{},\"view_frames_superseded\":{}}}",
                     s.connections, s.requests, s.refused, s.timed_out, s.accept_errors, s.viewers, s.viewers_total,
                     s.viewers_cut, s.frames_sent, s.frames_dropped, s.frames_superseded);
}

std::string status_json(const DaemonInfo& info, double uptime_s, double revolution_rate_hz, const Vlp16Snapshot& s,
                        const std::string& perception_json, const std::string& health, const std::string& server) {
  std::string drops = fmt::format("\"total\":{}", total_drops(s));
  for_each_drop_impl(s, [&](const char* name, std::uint64_t n) { drops += fmt::format(",\"{}\":{}", name, n); });
  const auto& a = s.stream.assembler;
  std::string v;
  v += fmt::format("\"port\":{},\"position_port\":{},", info.vlp16_port, info.vlp16_position_port);
  v += fmt::format("\"datagrams\":{},\"processed\":{},", s.source.datagrams, s.stream.datagrams);
  v += fmt::format("\"data_packets\":{},\"position_packets\":{},", s.stream.data_packets, s.stream.position_packets);
  v += fmt::format("\"revolutions\":{},\"revolution_rate_hz\":{:.3f},\"flushed_revolutions\":{},", a.revolutions,
                   revolution_rate_hz, s.flushed_revolutions);
  v += fmt::format("\"points\":{},\"lost_packets\":{},\"reordered\":{},", s.stream.points, a.lost_packets,
                   a.reordered);
  v += fmt::format("\"clock_resets\":{},\"discarded_revolutions\":{},", s.stream.clock_resets,
                   s.stream.discarded_revolutions);
  v += fmt::format("\"drops\":{{{}}},\"kernel_drops\":{},", drops, s.source.kernel_drops);
  v += fmt::format("\"rcvbuf_requested\":{},\"rcvbuf_effective\":{},", s.source.rcvbuf_requested,
                   s.source.rcvbuf_effective);
  v += fmt::format("\"queue_depth\":{},\"queue_capacity\":{},", s.queue_depth, s.queue_capacity);
  v += fmt::format("\"product\":{},\"product_id\":{},", json_string(s.stream.product_id == 0 ? "" : vlp16::product_name(s.stream.product_id)),
                   s.stream.product_id);
  v += fmt::format("\"return_mode\":{},\"pps_status\":{},", json_string(return_mode_name(s.stream.return_mode)),
                   json_string(pps_name(s.stream.position_packets, s.stream.pps_status)));
  v += fmt::format("\"last_revolution\":{{\"completeness\":{:.4f},\"points\":{},\"end_ns\":{}}},",
                   s.last_completeness, s.last_revolution_points, s.last_revolution_end_ns);
  v += fmt::format("\"last_error\":{},\"source_error\":{}", json_string(s.last_error), json_string(s.source.error));
  return fmt::format("{{\"version\":{},\"status_port\":{},\"uptime_s\":{:.3f}{},\"vlp16\":{{{}}}{}}}\n",
                     json_string(info.version), info.status_port, uptime_s,
                     (health.empty() ? "" : ",\"health\":" + health) + (server.empty() ? "" : ",\"status_server\":" + server), v,
                     perception_json.empty() ? "" : ",\"perception\":" + perception_json);
}

std::string stats_line(const Vlp16Snapshot& c, const Vlp16Snapshot& p, double interval_s) {
  std::string drops;
  for_each_drop_impl(c, [&](const char* name, std::uint64_t n) { drops += fmt::format(" {}={}", name, n); });
  return fmt::format(
      "vlp16: datagrams {} ({:.0f}/s) data {} position {} revolutions {} ({:.2f} Hz) points {} lost {} "
      "reordered {} completeness {:.3f} queue {}/{} drops {} [{} ] kernel_drops {}",
      c.source.datagrams, rate(c.source.datagrams, p.source.datagrams, interval_s), c.stream.data_packets,
      c.stream.position_packets, c.stream.assembler.revolutions,
      rate(c.stream.assembler.revolutions, p.stream.assembler.revolutions, interval_s), c.stream.points,
      c.stream.assembler.lost_packets, c.stream.assembler.reordered, c.last_completeness, c.queue_depth,
      c.queue_capacity, total_drops(c), drops, c.source.kernel_drops);
}

std::string status_text(const Vlp16Snapshot& c, const Vlp16Snapshot& p, double interval_s) {
  const double pps = rate(c.source.datagrams, p.source.datagrams, interval_s);
  if (pps == 0.0) return fmt::format("vlp16: no data (drops {}, kernel {})", total_drops(c), c.source.kernel_drops);
  return fmt::format("vlp16: {:.0f} pps, {:.1f} Hz, drops {}, kernel drops {}", pps,
                     rate(c.stream.assembler.revolutions, p.stream.assembler.revolutions, interval_s),
                     total_drops(c), c.source.kernel_drops);
}

}  // namespace motl::daemon
