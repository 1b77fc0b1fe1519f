// UDP datagrams from pcap files. The link, IPv4 and UDP headers are parsed field by field with
// their lengths read from the headers (the ros velodyne reader assumes 42 bytes; see the
// reliability notes): a record is only used when every claimed length fits what was captured.

#include "motl/drivers/pcap_source.hpp"

#include <pcap/pcap.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "byte_io.hpp"

namespace motl {

namespace {

using detail::read_be16;
using detail::read_be32;

constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
constexpr std::uint16_t kEtherTypeVlan = 0x8100;
constexpr std::uint16_t kEtherTypeQinQ = 0x88A8;
constexpr std::size_t kEthernetHeaderBytes = 14;
constexpr std::size_t kVlanTagBytes = 4;
constexpr std::size_t kSllHeaderBytes = 16;   // Linux cooked v1: protocol at 14
constexpr std::size_t kSll2HeaderBytes = 20;  // Linux cooked v2: protocol at 0
constexpr std::size_t kIpv4MinHeaderBytes = 20;
constexpr std::size_t kUdpHeaderBytes = 8;
constexpr std::uint8_t kIpProtocolUdp = 17;

bool supported_link_type(int link_type) {
  return link_type == DLT_EN10MB || link_type == DLT_LINUX_SLL || link_type == DLT_LINUX_SLL2 ||
         link_type == DLT_RAW;
}

}  // namespace

bool parse_captured_frame(int link_type, const std::uint8_t* frame, std::size_t caplen,
                          std::size_t wire_len, Datagram& out, const char*& reason) {
  if (caplen < wire_len) {
    reason = "truncated";
    return false;
  }
  std::size_t offset = 0;
  std::uint16_t ether_type = kEtherTypeIpv4;
  switch (link_type) {
    case DLT_EN10MB:
      if (caplen < kEthernetHeaderBytes) {
        reason = "malformed";
        return false;
      }
      ether_type = read_be16(frame + 12);
      offset = kEthernetHeaderBytes;
      while (ether_type == kEtherTypeVlan || ether_type == kEtherTypeQinQ) {
        if (caplen < offset + kVlanTagBytes) {
          reason = "malformed";
          return false;
        }
        ether_type = read_be16(frame + offset + 2);
        offset += kVlanTagBytes;
      }
      break;
    case DLT_LINUX_SLL:
      if (caplen < kSllHeaderBytes) {
        reason = "malformed";
        return false;
      }
      ether_type = read_be16(frame + 14);
      offset = kSllHeaderBytes;
      break;
    case DLT_LINUX_SLL2:
      if (caplen < kSll2HeaderBytes) {
        reason = "malformed";
        return false;
      }
      ether_type = read_be16(frame);
      offset = kSll2HeaderBytes;
      break;
    case DLT_RAW:
      if (caplen < 1 || (frame[0] >> 4) != 4) {
        reason = "filtered";
        return false;
      }
      break;
    default:
      reason = "malformed";
      return false;
  }
  if (ether_type != kEtherTypeIpv4) {
    reason = "filtered";
    return false;
  }

  const std::uint8_t* ip = frame + offset;
  const std::size_t available = caplen - offset;
  if (available < kIpv4MinHeaderBytes || (ip[0] >> 4) != 4) {
    reason = "malformed";
    return false;
  }
  const std::size_t ip_header_bytes = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  const std::size_t ip_total_bytes = read_be16(ip + 2);
  if (ip_header_bytes < kIpv4MinHeaderBytes || ip_total_bytes < ip_header_bytes || ip_total_bytes > available) {
    reason = "malformed";
    return false;
  }
  if (ip[9] != kIpProtocolUdp) {
    reason = "filtered";
    return false;
  }
  const std::uint16_t fragment = read_be16(ip + 6);
  if ((fragment & 0x3FFF) != 0) {  // more-fragments flag or a fragment offset: not reassembled
    reason = "filtered";
    return false;
  }
  if (ip_total_bytes < ip_header_bytes + kUdpHeaderBytes) {
    reason = "malformed";
    return false;
  }
  const std::uint8_t* udp = ip + ip_header_bytes;
  const std::size_t udp_bytes = read_be16(udp + 4);
  if (udp_bytes < kUdpHeaderBytes || udp_bytes > ip_total_bytes - ip_header_bytes) {
    reason = "malformed";
    return false;
  }
  const std::size_t payload_bytes = udp_bytes - kUdpHeaderBytes;
  if (payload_bytes > Datagram::kCapacity) {
    reason = "oversize";
    return false;
  }
  out.src_ip = read_be32(ip + 12);
  out.src_port = read_be16(udp);
  out.dst_port = read_be16(udp + 2);
  out.size = static_cast<std::uint16_t>(payload_bytes);
  std::memcpy(out.bytes.data(), udp + kUdpHeaderBytes, payload_bytes);
  return true;
}

struct PcapSource::Impl {
  PcapSourceOptions options;
  pcap_t* handle = nullptr;
  int link_type = 0;
  std::uint64_t records = 0;
  SourceStats stats;
  bool ended = false;
};

PcapSource::PcapSource(PcapSourceOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  impl_->handle = pcap_open_offline_with_tstamp_precision(impl_->options.path.c_str(),
                                                          PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (impl_->handle == nullptr) {
    throw std::runtime_error("cannot open pcap file '" + impl_->options.path + "': " + errbuf);
  }
  impl_->link_type = pcap_datalink(impl_->handle);
  if (!supported_link_type(impl_->link_type)) {
    const char* name = pcap_datalink_val_to_name(impl_->link_type);
    const std::string message = "pcap file '" + impl_->options.path + "' has link type " +
                                std::to_string(impl_->link_type) + " (" + (name ? name : "unknown") +
                                "); supported: EN10MB (Ethernet, VLAN tags), LINUX_SLL, LINUX_SLL2, RAW";
    pcap_close(impl_->handle);
    throw std::runtime_error(message);
  }
}

PcapSource::~PcapSource() {
  if (impl_->handle != nullptr) pcap_close(impl_->handle);
}

ReadResult PcapSource::read(Datagram& out, std::chrono::milliseconds /*timeout*/) {
  Impl& s = *impl_;
  while (!s.ended) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(s.handle, &header, &data);
    if (rc == PCAP_ERROR_BREAK) {
      s.ended = true;
      break;
    }
    if (rc < 0) {
      // libpcap reports a record cut short by the end of the file as an error.
      s.stats.error = std::string("record ") + std::to_string(s.records + 1) + ": " + pcap_geterr(s.handle);
      if (s.stats.error.find("truncated") != std::string::npos) ++s.stats.truncated;
      s.ended = true;
      break;
    }
    if (rc == 0) continue;
    ++s.records;
    const char* reason = "";
    if (!parse_captured_frame(s.link_type, data, header->caplen, header->len, out, reason)) {
      if (std::strcmp(reason, "filtered") == 0) {
        ++s.stats.filtered;
      } else if (std::strcmp(reason, "malformed") == 0) {
        ++s.stats.malformed;
      } else {
        ++s.stats.truncated;  // cut short by the snap length, or larger than any sensor sends
      }
      continue;
    }
    const auto& ports = s.options.ports;
    if (!ports.empty() && std::find(ports.begin(), ports.end(), out.dst_port) == ports.end()) {
      ++s.stats.filtered;
      continue;
    }
    // Opened with nanosecond precision, so tv_usec holds nanoseconds.
    out.host_stamp_ns = static_cast<TimeNs>(header->ts.tv_sec) * kNsPerS + static_cast<TimeNs>(header->ts.tv_usec);
    ++s.stats.datagrams;
    return ReadResult::kDatagram;
  }
  return ReadResult::kEndOfStream;
}

SourceStats PcapSource::stats() const { return impl_->stats; }
std::uint64_t PcapSource::records() const { return impl_->records; }

}  // namespace motl
