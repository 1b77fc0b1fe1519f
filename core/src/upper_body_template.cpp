#include "motl/core/upper_body_template.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include "binary_codec.hpp"

namespace motl {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'T', 'L', 'U', 'B', 'T', 'P'};
constexpr int kMaxCropSide = 4096;
constexpr int kMaxProfileRadius = 31;

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("upper-body template: " + what); }

std::size_t cells(int size) { return static_cast<std::size_t>(size) * static_cast<std::size_t>(size); }

// Normalised Gaussian taps 1 + 2·ceil(precision·sigma) long (the reference's getGaussian1D);
// returns the radius. A non-positive sigma gives the identity.
int gaussian_taps(double sigma, double precision, std::array<float, 2 * kMaxProfileRadius + 1>& taps) {
  if (!(sigma > 0.0) || !(precision > 0.0)) {
    taps[0] = 1.0f;
    return 0;
  }
  const int radius = std::min(kMaxProfileRadius, static_cast<int>(std::ceil(precision * sigma)));
  double sum = 0.0;
  for (int k = -radius; k <= radius; ++k) sum += std::exp(-0.5 * k * k / (sigma * sigma));
  for (int k = -radius; k <= radius; ++k) {
    taps[static_cast<std::size_t>(k + radius)] = static_cast<float>(std::exp(-0.5 * k * k / (sigma * sigma)) / sum);
  }
  return radius;
}

}  // namespace

void check_upper_body_template(const UpperBodyTemplate& t) {
  if (t.size < kMinUpperBodyTemplateSize || t.size > kMaxUpperBodyTemplateSize) {
    invalid("size " + std::to_string(t.size) + " outside [" + std::to_string(kMinUpperBodyTemplateSize) + ", " +
            std::to_string(kMaxUpperBodyTemplateSize) + "]");
  }
  if (t.values.size() != cells(t.size)) {
    invalid(std::to_string(t.values.size()) + " values for size " + std::to_string(t.size));
  }
  bool any_on = false;
  for (float v : t.values) {
    if (!std::isfinite(v) || v < 0.0f) invalid("a value is negative or not finite");
    any_on = any_on || v > 0.0f;
  }
  if (!any_on) invalid("no pixel on the silhouette");
}

void check_depth_image(const DepthImage& image) {
  auto fail = [](const std::string& why) { throw std::invalid_argument("depth image: " + why); };
  if (image.width < 0 || image.height < 0) fail("negative size");
  const std::size_t expected = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (image.depth_mm.size() != expected) {
    fail(std::to_string(image.depth_mm.size()) + " values for " + std::to_string(image.width) + "x" +
         std::to_string(image.height));
  }
  const CameraIntrinsics& k = image.intrinsics;
  if (!std::isfinite(k.fx) || !std::isfinite(k.fy) || !(k.fx > 0.0) || !(k.fy > 0.0)) fail("focal length");
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy)) fail("principal point");
}

// Steps 1-4 of the header.
bool crop_upper_body(const DepthImage& image, const UpperBodyRegion& region, int template_size,
                     double magnification, const UpperBodyCropOptions& options, UpperBodyCrop& crop) {
  check_depth_image(image);
  if (template_size < 2) invalid("template size " + std::to_string(template_size));
  crop.width = crop.height = 0;
  crop.depth_m.clear();
  crop.profile.clear();
  crop.heads.clear();
  if (!(region.height_px > 0.0) || !(region.width_px > 0.0) || !(magnification > 0.0) ||
      !std::isfinite(region.left_px) || !std::isfinite(region.top_px) || !std::isfinite(region.height_px) ||
      !std::isfinite(region.width_px)) {
    return false;
  }
  // Step 3: the box's full height becomes 3·template_size crop pixels.
  const double scale = region.height_px / (3.0 * template_size) / magnification;
  // Step 1: the top (1 + inc)/2 of the box, starting inc/2 of it above the box.
  const double raise_px = region.height_px * options.inc_height_ratio / 2.0;
  const double crop_top_px = region.top_px - raise_px;
  const double inner_w = std::floor(region.width_px / scale);
  const double inner_h = std::floor((region.height_px / 2.0 + raise_px) / scale);
  if (!(inner_w >= 1.0) || !(inner_h >= 1.0) || inner_w > kMaxCropSide || inner_h > kMaxCropSide) return false;
  const int iw = static_cast<int>(inner_w);
  const int ih = static_cast<int>(inner_h);
  // Step 4: padding.
  const int pad_left = template_size / 2 - 1;
  crop.width = iw + template_size;
  crop.height = ih + std::max(0, options.inc_cropped_height_px);
  crop.depth_m.assign(static_cast<std::size_t>(crop.width) * static_cast<std::size_t>(crop.height), 0.0f);
  crop.scale_px = scale;
  crop.origin_u_px = region.left_px - pad_left * scale;
  crop.origin_v_px = crop_top_px;

  // Step 2: the depth band; nearest-neighbour sampling at each crop pixel's centre.
  const double half_band = (region.depth_extent_m + options.depth_band_margin_m) / 2.0;
  const float band_lo = static_cast<float>(region.depth_m - half_band);
  const float band_hi = static_cast<float>(region.depth_m + half_band);
  crop.scratch.resize(static_cast<std::size_t>(iw));
  for (int x = 0; x < iw; ++x) {
    const double u = std::floor(region.left_px + (x + 0.5) * scale);
    crop.scratch[static_cast<std::size_t>(x)] = (u >= 0.0 && u < image.width) ? static_cast<int>(u) : -1;
  }
  for (int y = 0; y < ih; ++y) {
    const double v = std::floor(crop_top_px + (y + 0.5) * scale);
    if (v < 0.0 || v >= image.height) continue;
    const std::uint16_t* row = image.depth_mm.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(image.width);
    float* out = crop.depth_m.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(crop.width) + pad_left;
    for (int x = 0; x < iw; ++x) {
      const int u = crop.scratch[static_cast<std::size_t>(x)];
      if (u < 0) continue;
      const float d = 0.001f * static_cast<float>(row[u]);
      if (d > band_lo && d < band_hi) out[x] = d;
    }
  }
  return true;
}

// Step 5: the reference's ExtractSlopsOnBorder + FindLocalMax, on the crop itself (the reference
// first applies a morphological opening, see upper_body_detector.hpp).
void find_head_candidates(UpperBodyCrop& crop, int template_size, const UpperBodyCropOptions& options) {
  crop.heads.clear();
  const int w = crop.width;
  const int h = crop.height;
  crop.profile.assign(static_cast<std::size_t>(std::max(w, 0)), 0.0f);
  if (w < 2 || h < 1) return;
  // Contour height: rows between the first row with data and the bottom (0 for an empty column).
  crop.scratch.resize(static_cast<std::size_t>(w));
  for (int x = 0; x < w; ++x) {
    int y0 = h - 1;
    for (int y = 0; y < h; ++y) {
      if (crop.depth_m[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] > 0.0f) {
        y0 = y;
        break;
      }
    }
    crop.scratch[static_cast<std::size_t>(x)] = h - 1 - y0;
  }
  // Gaussian smoothing, edges replicated.
  std::array<float, 2 * kMaxProfileRadius + 1> taps{};
  const int radius = gaussian_taps(options.profile_sigma_px, options.profile_precision, taps);
  for (int x = 0; x < w; ++x) {
    float s = 0.0f;
    for (int k = -radius; k <= radius; ++k) {
      const int xx = std::clamp(x + k, 0, w - 1);
      s += taps[static_cast<std::size_t>(k + radius)] * static_cast<float>(crop.scratch[static_cast<std::size_t>(xx)]);
    }
    crop.profile[static_cast<std::size_t>(x)] = s;
  }
  // Local maxima of the profile from the signs of its rounded slopes; a plateau gives its middle.
  auto slope = [&](int i) {
    if (i >= w - 1) return 0.0f;
    return std::round(crop.profile[static_cast<std::size_t>(i + 1)] - crop.profile[static_cast<std::size_t>(i)]);
  };
  auto add = [&](int column) {
    HeadCandidate c;
    c.column = column;
    c.profile = crop.profile[static_cast<std::size_t>(column)];
    c.window_x = std::max(column - template_size / 2, 0);
    c.window_y = std::max(h - 1 - static_cast<int>(c.profile) - options.head_margin_px, 0);
    crop.heads.push_back(c);
  };
  int sign = 0;
  int last_x = 0;
  if (slope(0) < 0.0f) {
    add(0);
    sign = -1;
  }
  for (int x = 1; x < w; ++x) {
    const float s = slope(x);
    if (s > 0.0f) {
      last_x = x;
      sign = 1;
    } else if (s < 0.0f) {
      if (sign == 1) add((x + last_x + 1) / 2);  // ceil((x + last_x) / 2)
      last_x = x;
      sign = -1;
    }
  }
}

// Step 6.
float window_median(const UpperBodyCrop& crop, int x, int y, int template_size, int patch_px,
                    std::vector<float>& scratch) {
  const int x_end = std::min(crop.width, x + template_size);
  const int y_end = std::min(crop.height, y + template_size);
  if (x >= x_end || y >= y_end || patch_px < 1) return 0.0f;
  const int cx = (x + x_end) / 2;
  const int cy = (y + y_end) / 2;
  const int x0 = std::max(0, cx - patch_px / 2);
  const int x1 = std::min(crop.width, cx - patch_px / 2 + patch_px);
  const int y0 = std::max(0, cy - patch_px / 2);
  const int y1 = std::min(crop.height, cy - patch_px / 2 + patch_px);
  scratch.clear();
  for (int yy = y0; yy < y1; ++yy) {
    for (int xx = x0; xx < x1; ++xx) scratch.push_back(crop.at(xx, yy));
  }
  if (scratch.size() < 2) return 0.0f;
  const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2);
  std::nth_element(scratch.begin(), mid, scratch.end());
  return *mid;
}

UpperBodyTemplateAccumulator::UpperBodyTemplateAccumulator(int size, UpperBodyCropOptions options)
    : size_(size), options_(options) {
  if (size < kMinUpperBodyTemplateSize || size > kMaxUpperBodyTemplateSize) invalid("size " + std::to_string(size));
  on_.assign(cells(size), 0);
  sum_.assign(cells(size), 0.0);
}

bool UpperBodyTemplateAccumulator::add(const DepthImage& image, const UpperBodyRegion& region) {
  const int size = size_;
  if (!crop_upper_body(image, region, size, 1.0, options_, crop_)) {
    ++skipped_;
    return false;
  }
  find_head_candidates(crop_, size, options_);
  // The highest contour is the head; ties go to the candidate nearest the crop's middle.
  const double middle = crop_.width / 2.0;
  const HeadCandidate* head = nullptr;
  for (const HeadCandidate& c : crop_.heads) {
    if (head == nullptr || c.profile > head->profile ||
        (c.profile == head->profile && std::abs(c.column - middle) < std::abs(head->column - middle))) {
      head = &c;
    }
  }
  const float median = head == nullptr ? 0.0f
                                       : window_median(crop_, head->window_x, head->window_y, size,
                                                       options_.median_patch_px, scratch_);
  if (!(median > 0.0f)) {
    ++skipped_;
    return false;
  }
  ++used_;
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      const float d = crop_.at(head->window_x + i, head->window_y + j);
      if (d <= 0.0f) continue;
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(size) + static_cast<std::size_t>(i);
      ++on_[k];
      sum_[k] += static_cast<double>(d / median);
    }
  }
  return true;
}

UpperBodyTemplate UpperBodyTemplateAccumulator::build() const {
  if (used_ == 0) invalid("no usable example (" + std::to_string(skipped_) + " skipped)");
  UpperBodyTemplate t;
  t.size = size_;
  t.example_count = used_;
  t.values.assign(cells(size_), 0.0f);
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    if (2 * on_[k] > used_) t.values[k] = static_cast<float>(sum_[k] / on_[k]);
  }
  check_upper_body_template(t);
  return t;
}

UpperBodyTemplate build_upper_body_template(const std::vector<TemplateExample>& examples, int size,
                                            const UpperBodyCropOptions& options) {
  UpperBodyTemplateAccumulator accumulator(size, options);
  for (const TemplateExample& example : examples) accumulator.add(example.image, example.region);
  return accumulator.build();
}

std::vector<std::uint8_t> encode_upper_body_template(const UpperBodyTemplate& t) {
  check_upper_body_template(t);
  detail::ByteWriter payload;
  for (float v : t.values) payload.f32(v);
  const std::vector<std::uint8_t>& body = payload.bytes();
  detail::ByteWriter out;
  out.raw(kMagic, sizeof kMagic);
  out.u32(kUpperBodyTemplateFormatVersion);
  out.u32(static_cast<std::uint32_t>(t.size));
  out.u32(t.example_count);
  out.u64(body.size());
  out.u32(detail::crc32(body.data(), body.size()));
  out.u32(detail::crc32(out.bytes().data(), out.bytes().size()));
  out.raw(body.data(), body.size());
  return std::move(out.bytes());
}

UpperBodyTemplate decode_upper_body_template(const std::vector<std::uint8_t>& bytes) {
  auto fail = [](const std::string& why) {
    throw UpperBodyTemplateFormatError("upper-body template file refused: " + why);
  };
  if (bytes.size() < kUpperBodyTemplateHeaderBytes) {
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, the header alone is " +
         std::to_string(kUpperBodyTemplateHeaderBytes));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) fail("wrong magic (not a MOTL upper-body template)");
  try {
    detail::ByteReader h(bytes.data() + sizeof kMagic, kUpperBodyTemplateHeaderBytes - sizeof kMagic);
    const std::uint32_t version = h.u32();
    const std::uint32_t size = h.u32();
    UpperBodyTemplate t;
    t.example_count = h.u32();
    const std::uint64_t length = h.u64();
    const std::uint32_t payload_crc = h.u32();
    const std::uint32_t header_crc = h.u32();
    if (detail::crc32(bytes.data(), kUpperBodyTemplateHeaderBytes - 4) != header_crc) {
      fail("header checksum mismatch (corrupted)");
    }
    if (version != kUpperBodyTemplateFormatVersion) {
      fail("format version " + std::to_string(version) + ", this build reads " +
           std::to_string(kUpperBodyTemplateFormatVersion));
    }
    if (size < static_cast<std::uint32_t>(kMinUpperBodyTemplateSize) ||
        size > static_cast<std::uint32_t>(kMaxUpperBodyTemplateSize)) {
      fail("template size " + std::to_string(size));
    }
    t.size = static_cast<int>(size);
    const std::size_t body_size = bytes.size() - kUpperBodyTemplateHeaderBytes;
    if (length != body_size || body_size != 4 * cells(t.size)) {
      fail("payload length " + std::to_string(length) + ", the file holds " + std::to_string(body_size) +
           " bytes after the header and a size " + std::to_string(size) + " template needs " +
           std::to_string(4 * cells(t.size)) + " (truncated or padded)");
    }
    const std::uint8_t* body = bytes.data() + kUpperBodyTemplateHeaderBytes;
    if (detail::crc32(body, body_size) != payload_crc) fail("payload checksum mismatch (corrupted)");
    detail::ByteReader r(body, body_size);
    t.values.resize(cells(t.size));
    for (float& v : t.values) v = r.f32();
    check_upper_body_template(t);
    return t;
  } catch (const detail::FormatError& e) {
    fail(e.what());
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  throw UpperBodyTemplateFormatError("upper-body template file refused");  // not reached
}

namespace test_only {

UpperBodyTemplate analytic_upper_body_template(int size) {
  if (size < kMinUpperBodyTemplateSize || size > kMaxUpperBodyTemplateSize) invalid("size " + std::to_string(size));
  UpperBodyTemplate t;
  t.size = size;
  t.values.assign(cells(size), 0.0f);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      // Pixel centre in window units, x from the middle.
      const double x = std::abs((i + 0.5) / size - 0.5);
      const double y = (j + 0.5) / size;
      const double hx = x / 0.15;
      const double hy = (y - 0.3) / 0.2;
      const bool head = hx * hx + hy * hy <= 1.0;
      const bool neck = x <= 0.1 && y >= 0.45 && y <= 0.62;
      const double sx = x / 0.43;
      const bool shoulders = x <= 0.43 && y >= 0.56 + 0.12 * sx * sx;
      if (head || neck || shoulders) t.values[static_cast<std::size_t>(j * size + i)] = 1.0f;
    }
  }
  return t;
}

}  // namespace test_only
}  // namespace motl
