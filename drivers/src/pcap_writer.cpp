// Writes UDP datagrams as Ethernet/IPv4/UDP frames into a classic microsecond pcap file.

#include <pcap/pcap.h>

#include <array>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "byte_io.hpp"
#include "motl/drivers/pcap_source.hpp"

namespace motl {

namespace {

constexpr std::size_t kFrameHeaderBytes = 14 + 20 + 8;
constexpr int kSnapLength = 65535;

std::uint16_t ipv4_checksum(const std::uint8_t* header, std::size_t bytes) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < bytes; i += 2) sum += detail::read_be16(header + i);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFF);
}

}  // namespace

struct PcapWriter::Impl {
  std::string path;
  pcap_t* dead = nullptr;
  pcap_dumper_t* dumper = nullptr;
  std::vector<std::uint8_t> frame;
  std::uint16_t ip_id = 0;
};

PcapWriter::PcapWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->dead = pcap_open_dead(DLT_EN10MB, kSnapLength);
  if (impl_->dead == nullptr) throw std::runtime_error("pcap_open_dead failed");
  impl_->dumper = pcap_dump_open(impl_->dead, path.c_str());
  if (impl_->dumper == nullptr) {
    const std::string message = "cannot create pcap file '" + path + "': " + pcap_geterr(impl_->dead);
    pcap_close(impl_->dead);
    throw std::runtime_error(message);
  }
}

PcapWriter::~PcapWriter() {
  try {
    close();
  } catch (...) {
    // The destructor cannot report; callers who care call close() themselves.
  }
}

void PcapWriter::write(TimeNs stamp_ns, std::uint32_t src_ip, std::uint16_t src_port, std::uint32_t dst_ip,
                       std::uint16_t dst_port, const std::uint8_t* payload, std::size_t size) {
  using detail::write_be16;
  using detail::write_be32;
  if (impl_->dumper == nullptr) throw std::runtime_error("pcap file '" + impl_->path + "' is closed");
  if (size > 65507) throw std::invalid_argument("UDP payload too large for one datagram");
  std::vector<std::uint8_t>& f = impl_->frame;
  f.assign(kFrameHeaderBytes + size, 0);
  // Ethernet: locally administered MACs derived from the IPv4 addresses, type IPv4.
  const std::array<std::uint8_t, 2> mac_prefix = {0x02, 0x00};
  std::copy(mac_prefix.begin(), mac_prefix.end(), f.begin());
  write_be32(f.data() + 2, dst_ip);
  std::copy(mac_prefix.begin(), mac_prefix.end(), f.begin() + 6);
  write_be32(f.data() + 8, src_ip);
  write_be16(f.data() + 12, 0x0800);
  std::uint8_t* ip = f.data() + 14;
  ip[0] = 0x45;  // IPv4, 20-byte header
  write_be16(ip + 2, static_cast<std::uint16_t>(20 + 8 + size));
  write_be16(ip + 4, impl_->ip_id++);
  write_be16(ip + 6, 0x4000);  // don't fragment
  ip[8] = 64;
  ip[9] = 17;
  write_be32(ip + 12, src_ip);
  write_be32(ip + 16, dst_ip);
  write_be16(ip + 10, ipv4_checksum(ip, 20));
  std::uint8_t* udp = ip + 20;
  write_be16(udp, src_port);
  write_be16(udp + 2, dst_port);
  write_be16(udp + 4, static_cast<std::uint16_t>(8 + size));  // checksum 0: not computed
  std::copy(payload, payload + size, udp + 8);

  pcap_pkthdr header{};
  header.ts.tv_sec = static_cast<time_t>(stamp_ns / kNsPerS);
  header.ts.tv_usec = static_cast<suseconds_t>((stamp_ns % kNsPerS) / kNsPerUs);
  header.caplen = static_cast<bpf_u_int32>(f.size());
  header.len = header.caplen;
  pcap_dump(reinterpret_cast<u_char*>(impl_->dumper), &header, f.data());
}

void PcapWriter::close() {
  if (impl_->dumper == nullptr) return;
  const bool failed = pcap_dump_flush(impl_->dumper) != 0 || std::ferror(pcap_dump_file(impl_->dumper)) != 0;
  pcap_dump_close(impl_->dumper);
  pcap_close(impl_->dead);
  impl_->dumper = nullptr;
  impl_->dead = nullptr;
  if (failed) throw std::runtime_error("writing pcap file '" + impl_->path + "' failed");
}

}  // namespace motl
