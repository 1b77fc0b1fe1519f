#pragma once
// What a simulated ray hit. The numeric values are part of the recording formats
// (vlp16_hits.bin, hokuyo_hits.bin, truth.jsonl; see tools/sim/FORMATS.md): append, never
// renumber.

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

// Which part of an object a ray hit: a person's legs (the 2D leg detector's ground truth) and
// other body parts, and the leg-like parts of clutter (its hard negatives). Set per primitive by
// the body and world builders; untagged geometry is kNone.
enum class Part : std::uint8_t {
  kNone = 0,          // not a tagged part: walls, boxes, seats, a trolley's cage, ...
  kTorso = 1,
  kHead = 2,
  kLeftThigh = 3,     // left and right as the person sees them (body frame +y is left)
  kLeftShin = 4,      // shank down to the floor (the body model has no separate foot)
  kRightThigh = 5,
  kRightShin = 6,
  kLeftArm = 7,       // upper arm and forearm
  kRightArm = 8,
  kWheel = 9,         // trolley castors
  kFurnitureLeg = 10, // table and chair legs, bench supports
};

const char* to_string(Part p);

enum class Side : std::uint8_t { kNone = 0, kLeft = 1, kRight = 2 };
// The leg a part belongs to: kLeft for the left thigh and shin, kRight for the right ones.
Side leg_side(Part p);

// Object id 0 means "nothing"; the floor is always 1 and the ceiling 2 (when the scene has one).
inline constexpr std::uint32_t kNoObject = 0;
inline constexpr std::uint32_t kFloorId = 1;
inline constexpr std::uint32_t kCeilingId = 2;

}  // namespace motl::sim
