#include "motl/drivers/vlp16_wire.hpp"

namespace motl::vlp16 {

const char* product_name(std::uint8_t product_id) {
  switch (product_id) {
    case kProductHdl32e: return "HDL-32E";
    case kProductVlp16: return "VLP-16";
    case kProductPuckHiRes: return "Puck Hi-Res";
    case kProductVlp32c: return "VLP-32C";
    case kProductVelarray: return "Velarray";
    case kProductVls128: return "VLS-128";
    default: return "unknown";
  }
}

}  // namespace motl::vlp16
