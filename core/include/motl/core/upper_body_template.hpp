#pragma once
// The head-and-shoulders depth template of the RGB-D upper-body detector (Jafari et al. ICRA
// 2014; the STRANDS upper_body_detector), the crop step that turns one region of interest into
// the template's scale, and the template file.
//
// The crop step (step 3 of upper_body_detector.hpp) is here, not in
// the detector, because the template builder must see exactly what the detector sees: both call
// crop_upper_body(), find_head_candidates() and window_median(), and nothing else.
//
//   1. crop the upper part of the ROI's image box: from inc_height_ratio/2 of the box height
//      above its top down to half the box height (the reference's evaluation_inc_height_ratio);
//   2. keep the pixels whose depth is inside the ROI's depth band,
//      depth ± (depth extent + depth_band_margin_m)/2, all others 0;
//   3. resample (nearest neighbour: depth is never blended with "no data") so that the box's
//      full height maps to 3·template_size pixels: the template is the top third of the body;
//   4. pad: template_size/2 − 1 columns on the left, template_size/2 + 1 on the right,
//      inc_cropped_height_px rows below, so a template window can slide past the crop's edges;
//   5. head candidates: the local maxima of the smoothed top contour (the first row with data,
//      per column); the window of a candidate is centred on its column and starts head_margin_px
//      rows above the contour there;
//   6. a window is normalised by the median of the median_patch_px square at its centre (zeros
//      included, as the reference does; a median of 0 rejects the window).
//
// Template values are normalised depth: ≈1 on the silhouette (depth / median depth), 0 outside.
//
// Template file (little-endian; CRC-32 as zlib's crc32):
//    0  char[8] magic "MOTLUBTP"
//    8  u32 format version (kUpperBodyTemplateFormatVersion)
//   12  u32 template size (kMinUpperBodyTemplateSize..kMaxUpperBodyTemplateSize)
//   16  u32 examples the template was built from (0: drawn)
//   20  u64 payload length in bytes (4·size²)
//   28  u32 CRC-32 of the payload
//   32  u32 CRC-32 of bytes 0..31 (the header)
//   36  payload: f32 values[size·size], row-major, row 0 at the top
//
// Pure functions, thread-safe. An UpperBodyTemplate is a plain value; share it immutable.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "motl/core/depth_image.hpp"

namespace motl {

inline constexpr int kDefaultUpperBodyTemplateSize = 30;  // the reference's template_size
inline constexpr int kMinUpperBodyTemplateSize = 4;
inline constexpr int kMaxUpperBodyTemplateSize = 512;
inline constexpr std::uint32_t kUpperBodyTemplateFormatVersion = 1;
inline constexpr std::size_t kUpperBodyTemplateHeaderBytes = 36;

struct UpperBodyTemplate {
  int size = 0;                    // the window is size × size crop pixels
  std::vector<float> values;       // size·size, row-major, row 0 at the top; 0 = off the silhouette
  std::uint32_t example_count = 0;  // labelled crops it was averaged from (0: drawn), for audits

  float at(int col, int row) const {
    return values[static_cast<std::size_t>(row) * static_cast<std::size_t>(size) + static_cast<std::size_t>(col)];
  }
};

// Throws std::invalid_argument unless size is within [kMin.., kMax..UpperBodyTemplateSize],
// values holds size² finite, non-negative numbers and at least one is on the silhouette (> 0).
void check_upper_body_template(const UpperBodyTemplate& t);

// Throws std::invalid_argument unless the image is consistent: width, height >= 0, depth_mm holds
// width·height values, fx and fy finite and positive, cx and cy finite.
void check_depth_image(const DepthImage& image);

// One region of interest as the crop step needs it: the ROI's image box (pixels; from the top of
// the head to the feet on the floor, already widened) and the depth band of its points (metres
// along the optical axis).
struct UpperBodyRegion {
  double left_px = 0.0;
  double top_px = 0.0;
  double width_px = 0.0;
  double height_px = 0.0;
  double depth_m = 0.0;         // band centre
  double depth_extent_m = 0.0;  // extent of the ROI's points along the optical axis
};

struct UpperBodyCropOptions {
  double inc_height_ratio = 0.2;     // evaluation_inc_height_ratio
  double depth_band_margin_m = 0.2;  // the 0.2 of the reference's band (H + 0.2)/2
  int inc_cropped_height_px = 20;    // evaluation_inc_cropped_height
  // The reference smooths the top contour with getGaussian1D(3, 1): sigma 3, 7 taps.
  double profile_sigma_px = 3.0;
  double profile_precision = 1.0;
  // The reference starts the window at the contour minus 4, its contour being one row below the
  // first row with data: 3 rows above the head's top.
  int head_margin_px = 3;
  int median_patch_px = 10;  // MedianOfMatrixRejectZero over the window's centre ±5
};

// A head candidate: the contour column and the template window placed on it (crop pixels).
struct HeadCandidate {
  int column = 0;
  int window_x = 0;
  int window_y = 0;
  float profile = 0.0f;  // smoothed contour height at the column (rows above the bottom)
};

// One ROI at template scale. Reused between calls (its vectors keep their capacity).
struct UpperBodyCrop {
  int width = 0;   // padded
  int height = 0;  // padded
  std::vector<float> depth_m;  // row-major; 0 = no data, outside the band, or padding
  double scale_px = 0.0;       // image pixels per crop pixel
  double origin_u_px = 0.0;    // image position of the top-left corner of crop pixel (0, 0)
  double origin_v_px = 0.0;
  std::vector<float> profile;         // smoothed top contour per column (step 5)
  std::vector<HeadCandidate> heads;   // step 5, left to right
  std::vector<int> scratch;           // image columns, then contour heights (reused)

  // 0 outside the crop.
  float at(int x, int y) const {
    if (x < 0 || y < 0 || x >= width || y >= height) return 0.0f;
    return depth_m[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
  }
  // Image coordinates of a crop position (crop pixel x spans [x, x + 1)).
  double u_px(double x) const { return origin_u_px + x * scale_px; }
  double v_px(double y) const { return origin_v_px + y * scale_px; }
};

// Steps 1-4. `magnification` >= 1 enlarges the crop (the reference's multi-scale search,
// evaluation_scale_stride^k); 1 is the nominal scale. Returns false, with an empty crop, when the
// region has no extent at this scale (or would exceed 4096 crop pixels a side). Throws
// std::invalid_argument for an inconsistent image (check_depth_image) or template_size < 2.
bool crop_upper_body(const DepthImage& image, const UpperBodyRegion& region, int template_size,
                     double magnification, const UpperBodyCropOptions& options, UpperBodyCrop& crop);

// Step 5: fills crop.profile and crop.heads.
void find_head_candidates(UpperBodyCrop& crop, int template_size, const UpperBodyCropOptions& options);

// Step 6: the normaliser of the template_size window whose top-left corner is at (x, y); 0 when
// the patch is empty or its median is 0. `scratch` is reused.
float window_median(const UpperBodyCrop& crop, int x, int y, int template_size, int patch_px,
                    std::vector<float>& scratch);

// A labelled upper body: the depth image and the region the detector's ROI step gives for it
// (UpperBodyRoiFinder::find() or UpperBodyDetector::rois() on the labelled frame).
struct TemplateExample {
  DepthImage image;
  UpperBodyRegion region;
};

// The template averaged from labelled examples, each cropped at the nominal scale by the steps
// above and cut at its highest head candidate (the window the detector would search around).
// A pixel is on the silhouette when it holds data in a strict majority of the usable examples;
// its value is then the mean normalised depth over those that hold data there. Examples without
// a head candidate or with a zero median are skipped.
//
// The accumulator takes one example at a time, so a training run need not keep its images.
// Thread-compatible (one thread at a time).
class UpperBodyTemplateAccumulator {
 public:
  // Throws std::invalid_argument when `size` is out of range.
  explicit UpperBodyTemplateAccumulator(int size = kDefaultUpperBodyTemplateSize, UpperBodyCropOptions options = {});
  // False when the example is skipped (no extent, no head candidate, zero median). Throws
  // std::invalid_argument for an inconsistent image (check_depth_image).
  bool add(const DepthImage& image, const UpperBodyRegion& region);
  std::uint32_t used() const { return used_; }
  std::uint32_t skipped() const { return skipped_; }
  // Throws std::invalid_argument when no example was usable.
  UpperBodyTemplate build() const;

 private:
  int size_;
  UpperBodyCropOptions options_;
  std::vector<std::uint32_t> on_;
  std::vector<double> sum_;
  std::uint32_t used_ = 0, skipped_ = 0;
  UpperBodyCrop crop_;
  std::vector<float> scratch_;
};

// The same over a vector of examples. Throws std::invalid_argument when `size` is out of range
// or no example is usable.
UpperBodyTemplate build_upper_body_template(const std::vector<TemplateExample>& examples,
                                            int size = kDefaultUpperBodyTemplateSize,
                                            const UpperBodyCropOptions& options = {});

// Every reason a template file is refused; what() says which.
class UpperBodyTemplateFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws std::invalid_argument for a template check_upper_body_template() refuses.
std::vector<std::uint8_t> encode_upper_body_template(const UpperBodyTemplate& t);
// Checks length, magic, header checksum, version, size, payload length and checksum, then the
// values; throws UpperBodyTemplateFormatError naming the first failure.
UpperBodyTemplate decode_upper_body_template(const std::vector<std::uint8_t>& bytes);

namespace test_only {
// FOR TESTS ONLY: a drawn head-and-shoulders silhouette (values 1 on, 0 off) with the proportions
// of an adult in the window of step 5 (the window spans a third of the body height): head
// ellipse from row 0.1·size, neck, shoulders from row 0.56·size, 0.86·size wide. The shipped
// template is built from labelled depth with build_upper_body_template().
UpperBodyTemplate analytic_upper_body_template(int size = kDefaultUpperBodyTemplateSize);
}  // namespace test_only

}  // namespace motl
