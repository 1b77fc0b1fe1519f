#include "motl/core/detection.hpp"

namespace motl {

const char* to_string(DetectorId detector) {
  switch (detector) {
    case DetectorId::kLidar3d: return "lidar3d";
    case DetectorId::kLegs2d: return "legs2d";
    case DetectorId::kUpperBodyRgbd: return "upper_body_rgbd";
  }
  return "unknown";
}

}  // namespace motl
