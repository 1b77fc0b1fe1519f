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

}  // namespace motl::sim
