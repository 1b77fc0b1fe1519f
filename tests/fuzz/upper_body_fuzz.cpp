// The RGB-D detector on arbitrary depth frames (size, intrinsics, camera pitch, pixels, every
// value including 0 and 65535): UpperBodyDetector::detect must give a frame or
// std::invalid_argument, never a crash, and finite positions. The detector's free-space grid is
// 5 bins a metre here instead of 20 (the same code over a sixteenth of the bins): at 20,
// smoothing the grid took most of each run. (Template files are fuzz_upper_body_template.)

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "motl/core/upper_body_detector.hpp"
#include "motl/core/upper_body_template.hpp"

namespace {

template <typename T>
T take(const std::uint8_t*& data, std::size_t& size) {
  T v{};
  if (size >= sizeof(T)) {
    std::memcpy(&v, data, sizeof(T));
    data += sizeof(T);
    size -= sizeof(T);
  }
  return v;
}

void try_frame(const std::uint8_t* data, std::size_t size) {
  static const auto tmpl =
      std::make_shared<const motl::UpperBodyTemplate>(motl::test_only::analytic_upper_body_template());
  motl::DepthImage image;
  image.width = 8 + take<std::uint8_t>(data, size) % 120;
  image.height = 8 + take<std::uint8_t>(data, size) % 90;
  const double f = 20.0 + take<std::uint8_t>(data, size);
  image.intrinsics = {f, f * (0.5 + take<std::uint8_t>(data, size) / 255.0), image.width / 2.0, image.height / 2.0};
  motl::CameraMount mount{0.2, 0.0, 0.5 + take<std::uint8_t>(data, size) / 100.0, 0.0,
                          (static_cast<int>(take<std::uint8_t>(data, size)) - 128) / 300.0, 0.0};
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  image.depth_mm.resize(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    // Each byte pair a pixel, repeated over the image: runs of people-like depths and holes.
    image.depth_mm[i] = size >= 2 ? static_cast<std::uint16_t>(data[(2 * i) % (size - 1)] * 40 + data[(2 * i + 1) % size] % 40)
                                  : static_cast<std::uint16_t>(1500);
  }
  try {
    motl::UpperBodyDetectorOptions options;
    options.rois.bins_per_m_x = 5.0;
    options.rois.bins_per_m_z = 5.0;
    options.rois.region_size_threshold = 2;
    motl::UpperBodyDetector detector(tmpl, mount, options);
    const motl::DetectionFrame frame = detector.detect(image);
    for (const motl::Detection& d : frame.detections) {
      if (!std::isfinite(d.position_m.x()) || !std::isfinite(d.position_m.y())) std::abort();
      if (!(d.probability >= 0.0 && d.probability <= 1.0)) std::abort();
    }
  } catch (const std::invalid_argument&) {
    // an inconsistent image or mount, refused
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try_frame(data, size);
  return 0;
}
