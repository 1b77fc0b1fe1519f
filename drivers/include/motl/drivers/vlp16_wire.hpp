#pragma once
// VLP-16 wire format as named constants (VLP-16 User Manual 63-9243 Rev D §8–§9).
// Every multi-byte field is little-endian and is read with memcpy, never by casting a struct.

#include <cstddef>
#include <cstdint>

namespace motl::vlp16 {

// Data packet (UDP payload, default port 2368), manual §9.3.2.
inline constexpr std::size_t kDataPacketBytes = 1206;
inline constexpr std::size_t kBlocksPerPacket = 12;
inline constexpr std::size_t kBlockBytes = 100;
inline constexpr std::size_t kBlockFlagOffset = 0;     // within a block
inline constexpr std::size_t kBlockAzimuthOffset = 2;  // within a block
inline constexpr std::size_t kBlockRecordsOffset = 4;  // within a block
inline constexpr std::size_t kRecordsPerBlock = 32;    // two firing sequences of 16 lasers
inline constexpr std::size_t kRecordBytes = 3;         // distance uint16 + reflectivity uint8
inline constexpr std::size_t kLasers = 16;
inline constexpr std::size_t kTimestampOffset = 1200;   // uint32, µs past the hour
inline constexpr std::size_t kReturnModeOffset = 1204;  // factory byte 1
inline constexpr std::size_t kProductIdOffset = 1205;   // factory byte 2
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;     // bytes FF EE read as LE uint16

inline constexpr double kDistanceUnitM = 0.002;         // 2 mm per count, 0 = no return
inline constexpr std::uint16_t kAzimuthUnitsPerTurn = 36000;  // hundredths of a degree
inline constexpr std::uint32_t kMicrosPerHour = 3'600'000'000u;

// Timing (manual §8.1, §9.4): 16 firings 2.304 µs apart, one sequence every 55.296 µs.
inline constexpr double kFiringIntervalUs = 2.304;
inline constexpr double kSequenceUs = 55.296;
inline constexpr std::size_t kSequencesPerPacketSingle = 24;
inline constexpr std::size_t kSequencesPerPacketDual = 12;

// Position packet (UDP payload, default port 8308), manual §9.3.3.
inline constexpr std::size_t kPositionPacketBytes = 512;
inline constexpr std::size_t kPositionTimestampOffset = 198;  // uint32, µs past the hour
inline constexpr std::size_t kPpsStatusOffset = 202;
inline constexpr std::size_t kNmeaOffset = 206;

inline constexpr std::uint16_t kDefaultDataPort = 2368;
inline constexpr std::uint16_t kDefaultPositionPort = 8308;

// Factory byte 1 (manual table 9-1).
enum class ReturnMode : std::uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };

// Factory byte 2 (manual table 9-2).
inline constexpr std::uint8_t kProductHdl32e = 0x21;
inline constexpr std::uint8_t kProductVlp16 = 0x22;  // also Puck LITE
inline constexpr std::uint8_t kProductPuckHiRes = 0x24;
inline constexpr std::uint8_t kProductVlp32c = 0x28;
inline constexpr std::uint8_t kProductVelarray = 0x31;
inline constexpr std::uint8_t kProductVls128 = 0x63;

// "VLP-16", "HDL-32E", ... or "unknown" for ids not in table 9-2.
const char* product_name(std::uint8_t product_id);

}  // namespace motl::vlp16
