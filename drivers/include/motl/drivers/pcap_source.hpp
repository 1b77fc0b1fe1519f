#pragma once
// UDP datagrams from a pcap file (libpcap). Link types: Ethernet (with 802.1Q/802.1ad tags) and
// Linux cooked capture v1/v2. IPv4 and UDP header lengths are read from the headers, records
// shorter than their claimed size are refused and counted.

#include <memory>
#include <string>
#include <vector>

#include "motl/drivers/datagram.hpp"

namespace motl {

struct PcapSourceOptions {
  std::string path;
  std::vector<std::uint16_t> ports;  // destination ports to accept; empty accepts every UDP datagram
};

// Owned by one thread. The constructor throws std::runtime_error naming the file when it cannot
// be opened or has an unsupported link type.
class PcapSource final : public DatagramSource {
 public:
  explicit PcapSource(PcapSourceOptions options);
  ~PcapSource() override;
  PcapSource(const PcapSource&) = delete;
  PcapSource& operator=(const PcapSource&) = delete;

  // Never waits: returns kEndOfStream at the end of the file or on a file-level error
  // (then stats().error says why).
  ReadResult read(Datagram& out, std::chrono::milliseconds timeout) override;
  SourceStats stats() const override;
  std::uint64_t records() const;  // pcap records read so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Parses one captured frame of the given DLT into a datagram. Returns false and says why in
// `reason` ("truncated", "malformed" or "filtered"). Exposed for tests and fuzzing.
bool parse_captured_frame(int link_type, const std::uint8_t* frame, std::size_t caplen,
                          std::size_t wire_len, Datagram& out, const char*& reason);

// Writes UDP datagrams into a pcap file (Ethernet link type, microsecond stamps) that tcpdump,
// tshark and MOTL read. Owned by one thread. Throws std::runtime_error on I/O failure.
class PcapWriter {
 public:
  explicit PcapWriter(const std::string& path);
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  void write(TimeNs stamp_ns, std::uint32_t src_ip, std::uint16_t src_port, std::uint32_t dst_ip,
             std::uint16_t dst_port, const std::uint8_t* payload, std::size_t size);
  void close();  // flushes; also done by the destructor

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl
