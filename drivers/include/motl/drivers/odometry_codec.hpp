#pragma once
// The odometry datagram a robot base sends to motld (README "Odometry input"), and its pure
// codec. No sockets, no clocks, no allocation.
//
// One UDP datagram = one message of exactly kOdometryDatagramBytes, little-endian:
//
//   offset size type  field
//        0    4 char  magic "MODO"
//        4    1 u8    version (1)
//        5    1 u8    flags: bit 0 = the velocity fields are valid; other bits 0
//        6    2 u16   reserved, 0
//        8    4 u32   sequence number (wraps; lets the receiver count losses)
//       12    4 u32   reserved, 0
//       16    8 i64   stamp_ns: time of the pose, ns since the Unix epoch, on the clock the
//                     LiDAR's host time is on (same machine, or NTP/PTP-synchronised)
//       24    8 f64   x_m    } robot base pose in the odometry frame
//       32    8 f64   y_m    }  (REP-105 odom: fixed to the world, drifting)
//       40    8 f64   yaw_rad}
//       48    4 f32   forward_mps      } robot-frame velocities (if flags bit 0)
//       52    4 f32   left_mps         }
//       56    4 f32   yaw_rate_radps   }
//       60    4 u32   reserved, 0
//
// Python: struct.pack('<4sBBHIIqdddfffI', b'MODO', 1, flags, 0, seq, 0, stamp_ns, x, y, yaw,
//                     v, v_left, yaw_rate, 0)

#include <array>
#include <cstddef>
#include <cstdint>

#include "motl/core/odometry.hpp"

namespace motl::odometry {

inline constexpr std::size_t kDatagramBytes = 64;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::uint8_t kFlagVelocity = 0x01;
inline constexpr std::uint16_t kDefaultPort = 2370;

enum class DecodeError : std::uint8_t {
  kNone = 0,
  kWrongSize,    // not exactly kDatagramBytes
  kBadMagic,
  kBadVersion,
  kBadFlags,     // unknown flag bits
  kBadReserved,  // a reserved field is not 0
  kBadStamp,     // stamp_ns <= 0
  kNonFinite,    // a NaN or infinite pose (or velocity, when flagged)
};
inline constexpr std::size_t kDecodeErrorCount = 8;
const char* to_string(DecodeError error);

struct Datagram {
  Odometry odometry;
  std::uint32_t sequence = 0;
};

std::array<std::uint8_t, kDatagramBytes> encode(const Odometry& odometry, std::uint32_t sequence);
// On any error `out` is left unchanged.
DecodeError decode(const std::uint8_t* bytes, std::size_t size, Datagram& out);

}  // namespace motl::odometry
