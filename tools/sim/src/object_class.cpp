#include "motl/sim/object_class.hpp"

namespace motl::sim {

const char* to_string(ObjectClass c) {
  switch (c) {
    case ObjectClass::kNone: return "none";
    case ObjectClass::kFloor: return "floor";
    case ObjectClass::kWall: return "wall";
    case ObjectClass::kPillar: return "pillar";
    case ObjectClass::kFurniture: return "furniture";
    case ObjectClass::kClutter: return "clutter";
    case ObjectClass::kPerson: return "person";
    case ObjectClass::kTrolley: return "trolley";
    case ObjectClass::kCleaningMachine: return "cleaning_machine";
    case ObjectClass::kCeiling: return "ceiling";
  }
  return "unknown";
}

const char* to_string(Part p) {
  switch (p) {
    case Part::kNone: return "none";
    case Part::kTorso: return "torso";
    case Part::kHead: return "head";
    case Part::kLeftThigh: return "left_thigh";
    case Part::kLeftShin: return "left_shin";
    case Part::kRightThigh: return "right_thigh";
    case Part::kRightShin: return "right_shin";
    case Part::kLeftArm: return "left_arm";
    case Part::kRightArm: return "right_arm";
    case Part::kWheel: return "wheel";
    case Part::kFurnitureLeg: return "furniture_leg";
  }
  return "unknown";
}

Side leg_side(Part p) {
  switch (p) {
    case Part::kLeftThigh:
    case Part::kLeftShin:
      return Side::kLeft;
    case Part::kRightThigh:
    case Part::kRightShin:
      return Side::kRight;
    default:
      return Side::kNone;
  }
}

}  // namespace motl::sim
