#pragma once
// vlp16_hits.bin: what every VLP-16 return of a recording hit, so that any point or cluster can
// be labelled exactly. All fields little-endian (tools/sim/FORMATS.md):
//
//   header, 32 bytes:
//     0  char[8]  magic "MOTLHITS"
//     8  u32      version (1)
//    12  u32      header size in bytes (32)
//    16  u64      data packets
//    24  u64      returns
//   then for every data packet, in the order of vlp16.pcap:
//     u32 packet index (0-based), u16 returns in this packet, u16 reserved (0)
//     returns × { u16 object id, u8 object class (ObjectClass), u8 laser id }
//
// Returns are in packet order: block, then record, only records with a return (in dual mode
// one entry per firing, at the even block, matching the decoder's deduplicated point). This is
// the order in which motl::vlp16::unpack emits points, so the n-th decoded point of a packet is
// the n-th entry; the laser id is there to check the alignment.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "motl/sim/object_class.hpp"
#include "motl/sim/vlp16_renderer.hpp"

namespace motl::sim {

inline constexpr char kHitsMagic[8] = {'M', 'O', 'T', 'L', 'H', 'I', 'T', 'S'};
inline constexpr std::uint32_t kHitsVersion = 1;
inline constexpr std::uint32_t kHitsHeaderBytes = 32;

// Owned by one thread. Throws std::runtime_error on I/O failure.
class HitsWriter {
 public:
  explicit HitsWriter(const std::string& path);
  ~HitsWriter();
  HitsWriter(const HitsWriter&) = delete;
  HitsWriter& operator=(const HitsWriter&) = delete;

  void add(const RenderedPacket& packet);
  void close();  // writes the counts into the header; also done by the destructor
  std::uint64_t returns() const { return returns_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t packets_ = 0;
  std::uint64_t returns_ = 0;
  std::vector<std::uint8_t> buffer_;
};

struct HitRecord {
  std::uint16_t object_id = 0;
  ObjectClass object_class = ObjectClass::kNone;
  std::uint8_t laser = 0;
};

struct HitsPacket {
  std::uint32_t index = 0;
  std::vector<HitRecord> records;
};

// Reads a whole hits file (tests and tools). Throws std::runtime_error on a malformed file.
std::vector<HitsPacket> read_hits_file(const std::string& path);

}  // namespace motl::sim
