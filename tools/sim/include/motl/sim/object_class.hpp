#pragma once
// What a simulated ray hit. The numeric values are part of the recording formats
// (vlp16_hits.bin, truth.jsonl; see tools/sim/FORMATS.md): append, never renumber.

#include <cstdint>

namespace motl::sim {

enum class ObjectClass : std::uint8_t {
  kNone = 0,             // no return, or static clutter of unknown kind
  kFloor = 1,
  kWall = 2,
  kPillar = 3,
  kFurniture = 4,        // benches, chairs, tables, boxes
  kClutter = 5,          // bins, plants
  kPerson = 6,
  kTrolley = 7,
  kCleaningMachine = 8,
  kCeiling = 9,
};

const char* to_string(ObjectClass c);

// Object id 0 means "nothing"; the floor is always 1 and the ceiling 2 (when the scene has one).
inline constexpr std::uint32_t kNoObject = 0;
inline constexpr std::uint32_t kFloorId = 1;
inline constexpr std::uint32_t kCeilingId = 2;

}  // namespace motl::sim
