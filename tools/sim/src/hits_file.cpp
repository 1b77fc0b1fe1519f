#include "motl/sim/hits_file.hpp"

#include <cstring>
#include <stdexcept>

namespace motl::sim {
namespace {

void put16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::vector<std::uint8_t> header(std::uint64_t packets, std::uint64_t returns) {
  std::vector<std::uint8_t> b(kHitsMagic, kHitsMagic + 8);
  put32(b, kHitsVersion);
  put32(b, kHitsHeaderBytes);
  put64(b, packets);
  put64(b, returns);
  return b;
}

}  // namespace

HitsWriter::HitsWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create hits file");
  const auto h = header(0, 0);
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) {
    throw std::runtime_error(path + ": write failed");
  }
}

HitsWriter::~HitsWriter() {
  try {
    close();
  } catch (...) {  // destructors do not throw; close() explicitly to see errors
  }
}

void HitsWriter::add(const RenderedPacket& packet) {
  buffer_.clear();
  put32(buffer_, static_cast<std::uint32_t>(packet.index));
  put16(buffer_, static_cast<std::uint16_t>(packet.points.size()));
  put16(buffer_, 0);
  for (const EmittedPoint& p : packet.points) {
    put16(buffer_, static_cast<std::uint16_t>(p.object_id));
    buffer_.push_back(static_cast<std::uint8_t>(p.object_class));
    buffer_.push_back(p.laser);
  }
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw std::runtime_error(path_ + ": write failed");
  }
  ++packets_;
  returns_ += packet.points.size();
}

void HitsWriter::close() {
  if (file_ == nullptr) return;
  const auto h = header(packets_, returns_);
  const bool ok = std::fseek(file_, 0, SEEK_SET) == 0 &&
                  std::fwrite(h.data(), 1, h.size(), file_) == h.size();
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw std::runtime_error(path_ + ": write failed");
}

std::vector<HitsPacket> read_hits_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(path + ": cannot open");
  std::vector<std::uint8_t> data;
  std::uint8_t chunk[65536];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) data.insert(data.end(), chunk, chunk + n);
  std::fclose(f);
  if (data.size() < kHitsHeaderBytes || std::memcmp(data.data(), kHitsMagic, 8) != 0 ||
      get(data.data() + 8, 4) != kHitsVersion) {
    throw std::runtime_error(path + ": not a version 1 hits file");
  }
  const std::uint64_t packets = get(data.data() + 16, 8);
  std::size_t at = get(data.data() + 12, 4);
  std::vector<HitsPacket> out;
  for (std::uint64_t i = 0; i < packets; ++i) {
    if (at + 8 > data.size()) throw std::runtime_error(path + ": truncated");
    HitsPacket p;
    p.index = static_cast<std::uint32_t>(get(data.data() + at, 4));
    const std::size_t count = get(data.data() + at + 4, 2);
    at += 8;
    if (at + 4 * count > data.size()) throw std::runtime_error(path + ": truncated");
    for (std::size_t k = 0; k < count; ++k, at += 4) {
      p.records.push_back({static_cast<std::uint16_t>(get(data.data() + at, 2)),
                           static_cast<ObjectClass>(data[at + 2]), data[at + 3]});
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace motl::sim
