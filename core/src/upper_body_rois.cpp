#include "motl/core/upper_body_rois.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace motl {
namespace {

constexpr std::size_t kMaxBins = 4'000'000;

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("upper-body ROIs: ") + what);
}

bool finite(const CameraMount& m) {
  return std::isfinite(m.x_m) && std::isfinite(m.y_m) && std::isfinite(m.z_m) && std::isfinite(m.roll_rad) &&
         std::isfinite(m.pitch_rad) && std::isfinite(m.yaw_rad);
}

int bin_count(double min_m, double max_m, double bins_per_m) {
  return static_cast<int>(std::lround((max_m - min_m) * bins_per_m)) + 1;
}

}  // namespace

CameraGround::CameraGround(const CameraMount& m) {
  using Eigen::AngleAxisd;
  const Eigen::Matrix3d mount = (AngleAxisd(m.yaw_rad, Eigen::Vector3d::UnitZ()) *
                                 AngleAxisd(m.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 AngleAxisd(m.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  // Optical (x right, y down, z forward) → camera body (x forward, y left, z up).
  Eigen::Matrix3d body_optical;
  body_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  robot_optical_ = mount * body_optical;
  position_ = Eigen::Vector3d(m.x_m, m.y_m, m.z_m);
  // Ground axes in the robot frame: right of the heading, up, along the heading.
  Eigen::Matrix3d axes;
  axes.row(0) = Eigen::Vector3d(std::sin(m.yaw_rad), -std::cos(m.yaw_rad), 0.0);
  axes.row(1) = Eigen::Vector3d::UnitZ();
  axes.row(2) = Eigen::Vector3d(std::cos(m.yaw_rad), std::sin(m.yaw_rad), 0.0);
  g_ = axes * robot_optical_;
  offset_ = Eigen::Vector3d(0.0, m.z_m, 0.0);
}

UpperBodyRoiFinder::UpperBodyRoiFinder(CameraMount mount, UpperBodyRoiOptions options)
    : ground_((check(finite(mount), "mount not finite"), mount)), options_(options) {
  const UpperBodyRoiOptions& o = options_;
  check(o.bins_per_m_x > 0.0 && o.bins_per_m_z > 0.0, "bins per metre must be positive");
  check(o.max_x_m > o.min_x_m && o.max_z_m > o.min_z_m, "empty histogram extent");
  check(o.min_depth_m >= 0.0 && o.max_depth_m > o.min_depth_m, "depth limits out of order");
  check(o.max_point_height_m > o.min_point_height_m, "point height limits out of order");
  check(o.smoothing_sigma_bins >= 0.0 && o.smoothing_precision > 0.0, "smoothing sigma or precision");
  check(std::isfinite(o.freespace_threshold) && o.freespace_threshold > 0.0 && std::isfinite(o.freespace_threshold_focal_px) &&
            o.freespace_threshold_focal_px > 0.0,
        "freespace threshold and its focal length must be positive");
  check(o.region_size_threshold >= 1, "region size threshold below 1");
  check(o.max_height_m > o.min_height_m, "ROI height limits out of order");
  check(o.distance_range_accepted_detections_m > 0.0, "accepted range must be positive");
  check(o.inc_width_ratio > -1.0 && o.inc_height_ratio > -1.0, "box increments");
  x_bins_ = bin_count(o.min_x_m, o.max_x_m, o.bins_per_m_x);
  z_bins_ = bin_count(o.min_z_m, o.max_z_m, o.bins_per_m_z);
  check(x_bins_ >= 2 && z_bins_ >= 2, "fewer than two bins a side");
  check(static_cast<std::size_t>(x_bins_) * static_cast<std::size_t>(z_bins_) <= kMaxBins, "too many bins");
  step_x_ = (o.max_x_m - o.min_x_m) / (x_bins_ - 1);
  step_z_ = (o.max_z_m - o.min_z_m) / (z_bins_ - 1);
  // getGaussian1D(sigma, precision): 1 + 2·ceil(precision·sigma) normalised taps.
  const double sigma = o.smoothing_sigma_bins;
  const int radius = sigma > 0.0 ? static_cast<int>(std::ceil(o.smoothing_precision * sigma)) : 0;
  check(radius <= 1000, "smoothing kernel too wide");
  taps_.assign(static_cast<std::size_t>(2 * radius + 1), 1.0f);
  if (radius > 0) {
    double sum = 0.0;
    for (int k = -radius; k <= radius; ++k) sum += std::exp(-0.5 * k * k / (sigma * sigma));
    for (int k = -radius; k <= radius; ++k) {
      taps_[static_cast<std::size_t>(k + radius)] = static_cast<float>(std::exp(-0.5 * k * k / (sigma * sigma)) / sum);
    }
  }
  const std::size_t n = static_cast<std::size_t>(x_bins_) * static_cast<std::size_t>(z_bins_);
  occupancy_.assign(n, 0.0f);
  smoothed_.assign(n, 0.0f);
  labels_.assign(n, 0);
}

void UpperBodyRoiFinder::prepare_rays(const DepthImage& image) {
  const CameraIntrinsics& k = image.intrinsics;
  if (image.width == ray_width_ && image.height == ray_height_ && k.fx == ray_k_.fx && k.fy == ray_k_.fy &&
      k.cx == ray_k_.cx && k.cy == ray_k_.cy) {
    return;
  }
  const Eigen::Matrix3d& g = ground_.rotation();
  col_x_.resize(static_cast<std::size_t>(image.width));
  col_y_.resize(static_cast<std::size_t>(image.width));
  col_z_.resize(static_cast<std::size_t>(image.width));
  row_.resize(static_cast<std::size_t>(image.height));
  for (int u = 0; u < image.width; ++u) {
    const Eigen::Vector3d c = g.col(0) * ((u - k.cx) / k.fx);
    col_x_[static_cast<std::size_t>(u)] = static_cast<float>(c.x());
    col_y_[static_cast<std::size_t>(u)] = static_cast<float>(c.y());
    col_z_[static_cast<std::size_t>(u)] = static_cast<float>(c.z());
  }
  for (int v = 0; v < image.height; ++v) {
    row_[static_cast<std::size_t>(v)] = (g.col(1) * ((v - k.cy) / k.fy) + g.col(2)).cast<float>();
  }
  ray_width_ = image.width;
  ray_height_ = image.height;
  ray_k_ = k;
}

// Steps 1-2: points and their weighted histogram; remembers each pixel's bin for step 3. The bin
// of every pixel is computed first without branches (the loop vectorises), then added up.
void UpperBodyRoiFinder::histogram(const DepthImage& image) {
  const UpperBodyRoiOptions& o = options_;
  std::fill(occupancy_.begin(), occupancy_.end(), 0.0f);
  bin_of_pixel_.resize(image.depth_mm.size());
  const float z_lo = static_cast<float>(o.min_depth_m), z_hi = static_cast<float>(o.max_depth_m);
  const float h_lo = static_cast<float>(o.min_point_height_m - ground_.offset_m());
  const float h_hi = static_cast<float>(o.max_point_height_m - ground_.offset_m());
  const float x0 = static_cast<float>(o.min_x_m), z0 = static_cast<float>(o.min_z_m);
  const float sx = static_cast<float>(1.0 / step_x_), sz = static_cast<float>(1.0 / step_z_);
  const float nx = static_cast<float>(x_bins_), nz = static_cast<float>(z_bins_);
  const std::int32_t x_bins = x_bins_;
  const float* cx = col_x_.data();
  const float* cy = col_y_.data();
  const float* cz = col_z_.data();
  const std::size_t w = static_cast<std::size_t>(image.width);
  for (int v = 0; v < image.height; ++v) {
    const Eigen::Vector3f r = row_[static_cast<std::size_t>(v)];
    const std::uint16_t* mm = image.depth_mm.data() + static_cast<std::size_t>(v) * w;
    std::int32_t* bins = bin_of_pixel_.data() + static_cast<std::size_t>(v) * w;
    for (std::size_t u = 0; u < w; ++u) {
      const float z = 0.001f * static_cast<float>(mm[u]);
      const float h = z * (cy[u] + r.y());  // height less the camera's
      const float gx = (z * (cx[u] + r.x()) - x0) * sx + 0.5f;
      const float gz = (z * (cz[u] + r.z()) - z0) * sz + 0.5f;
      const bool in = (z > z_lo) & (z < z_hi) & (h > h_lo) & (h < h_hi) & (gx >= 0.0f) & (gx < nx) & (gz >= 0.0f) &
                      (gz < nz);
      const std::int32_t bin = static_cast<std::int32_t>(in ? gz : 0.0f) * x_bins + static_cast<std::int32_t>(in ? gx : 0.0f);
      bins[u] = in ? bin : -1;
    }
    // Neighbouring pixels mostly share a bin: add runs, not pixels, to the map.
    std::int32_t run_bin = -1;
    float run = 0.0f;
    for (std::size_t u = 0; u < w; ++u) {
      if (bins[u] != run_bin) {
        if (run_bin >= 0) occupancy_[static_cast<std::size_t>(run_bin)] += run;
        run_bin = bins[u];
        run = 0.0f;
      }
      run += 0.001f * static_cast<float>(mm[u]);
    }
    if (run_bin >= 0) occupancy_[static_cast<std::size_t>(run_bin)] += run;
  }
}

// Step 2: separable Gaussian, zero outside the map (the reference's conv1D).
void UpperBodyRoiFinder::smooth() {
  const int radius = static_cast<int>(taps_.size() / 2);
  const int nx = x_bins_, nz = z_bins_;
  for (int z = 0; z < nz; ++z) {
    const float* in = occupancy_.data() + static_cast<std::size_t>(z) * static_cast<std::size_t>(nx);
    float* out = smoothed_.data() + static_cast<std::size_t>(z) * static_cast<std::size_t>(nx);
    for (int x = 0; x < nx; ++x) {
      float s = 0.0f;
      const int k0 = std::max(-radius, -x), k1 = std::min(radius, nx - 1 - x);
      for (int k = k0; k <= k1; ++k) s += taps_[static_cast<std::size_t>(k + radius)] * in[x + k];
      out[x] = s;
    }
  }
  std::fill(occupancy_.begin(), occupancy_.end(), 0.0f);
  for (int z = 0; z < nz; ++z) {
    const int k0 = std::max(-radius, -z), k1 = std::min(radius, nz - 1 - z);
    float* out = occupancy_.data() + static_cast<std::size_t>(z) * static_cast<std::size_t>(nx);
    for (int k = k0; k <= k1; ++k) {
      const float t = taps_[static_cast<std::size_t>(k + radius)];
      const float* in = smoothed_.data() + static_cast<std::size_t>(z + k) * static_cast<std::size_t>(nx);
      for (int x = 0; x < nx; ++x) out[x] += t * in[x];
    }
  }
  std::swap(occupancy_, smoothed_);
}

// Step 3: 8-connected components of the occupied bins, flood fill in scan order.
void UpperBodyRoiFinder::label(std::vector<UpperBodyRoi>& rois) {
  const int nx = x_bins_, nz = z_bins_;
  const std::size_t n = smoothed_.size();
  const float threshold = static_cast<float>(threshold_used_);
  for (std::size_t b = 0; b < n; ++b) labels_[b] = smoothed_[b] >= threshold ? -1 : 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (labels_[seed] != -1) continue;
    const auto id = static_cast<std::int32_t>(rois.size() + 1);
    UpperBodyRoi roi;
    roi.min_x_bin = roi.max_x_bin = static_cast<int>(seed % static_cast<std::size_t>(nx));
    roi.min_z_bin = roi.max_z_bin = static_cast<int>(seed / static_cast<std::size_t>(nx));
    const std::size_t first = stack_.size();  // members stay on the stack below `top`
    stack_.push_back(static_cast<std::int32_t>(seed));
    labels_[seed] = id;
    for (std::size_t top = first; top < stack_.size(); ++top) {
      const int b = stack_[top];
      const int bx = b % nx, bz = b / nx;
      roi.min_x_bin = std::min(roi.min_x_bin, bx);
      roi.max_x_bin = std::max(roi.max_x_bin, bx);
      roi.min_z_bin = std::min(roi.min_z_bin, bz);
      roi.max_z_bin = std::max(roi.max_z_bin, bz);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = bx + dx, z = bz + dz;
          if (x < 0 || z < 0 || x >= nx || z >= nz) continue;
          const std::size_t nb = static_cast<std::size_t>(z) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x);
          if (labels_[nb] != -1) continue;
          labels_[nb] = id;
          stack_.push_back(static_cast<std::int32_t>(nb));
        }
      }
    }
    roi.area_bins = static_cast<int>(stack_.size() - first);
    if (roi.area_bins < options_.region_size_threshold) {
      for (std::size_t k = first; k < stack_.size(); ++k) labels_[static_cast<std::size_t>(stack_[k])] = 0;
    } else {
      rois.push_back(roi);
    }
    stack_.resize(first);
  }
}

// Step 3: what the points of each ROI span.
void UpperBodyRoiFinder::measure(const DepthImage& image) {
  const float cam_h = static_cast<float>(ground_.offset_m());
  std::size_t i = 0;
  for (int v = 0; v < image.height; ++v) {
    const Eigen::Vector3f r = row_[static_cast<std::size_t>(v)];
    for (int u = 0; u < image.width; ++u, ++i) {
      const std::int32_t bin = bin_of_pixel_[i];
      if (bin < 0) continue;
      const std::int32_t id = labels_[static_cast<std::size_t>(bin)];
      if (id <= 0) continue;
      const float z = 0.001f * static_cast<float>(image.depth_mm[i]);
      const std::size_t c = static_cast<std::size_t>(u);
      const Eigen::Vector3f g = z * (Eigen::Vector3f(col_x_[c], col_y_[c], col_z_[c]) + r);
      const float h = g.y() + cam_h;
      Extent& e = extents_[static_cast<std::size_t>(id - 1)];
      if (e.count++ == 0) {
        e.min_u = e.max_u = u;
        e.top_v = v;
        e.top_h = e.low_h = h;
        e.low_lateral = e.min_lateral = e.max_lateral = g.x();
        e.low_forward = e.min_forward = e.max_forward = g.z();
        e.min_z = e.max_z = z;
        continue;
      }
      e.min_u = std::min(e.min_u, u);
      e.max_u = std::max(e.max_u, u);
      if (h > e.top_h) {
        e.top_h = h;
        e.top_v = v;
      }
      if (h < e.low_h) {
        e.low_h = h;
        e.low_lateral = g.x();
        e.low_forward = g.z();
      }
      e.min_lateral = std::min(e.min_lateral, g.x());
      e.max_lateral = std::max(e.max_lateral, g.x());
      e.min_forward = std::min(e.min_forward, g.z());
      e.max_forward = std::max(e.max_forward, g.z());
      e.min_z = std::min(e.min_z, z);
      e.max_z = std::max(e.max_z, z);
    }
  }
}

// Steps 4-5.
void UpperBodyRoiFinder::accept(const DepthImage& image, UpperBodyRoi& roi, const Extent& e) const {
  const UpperBodyRoiOptions& o = options_;
  roi.point_count = e.count;
  if (e.count == 0) {  // occupied by its neighbours' smoothing alone
    roi.status = UpperBodyRoiStatus::kTooLow;
    return;
  }
  roi.top_height_m = e.top_h;
  roi.near_m = e.min_forward;
  // The extent in the robot frame: the ground rectangle's corners, turned by the heading.
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const float lateral : {e.min_lateral, e.max_lateral}) {
    for (const float forward : {e.min_forward, e.max_forward}) {
      const Eigen::Vector3f p = ground_.robot_from_ground(Eigen::Vector3d(lateral, 0.0, forward)).cast<float>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  lo.z() = e.low_h;
  hi.z() = e.top_h;
  roi.box_m.min_m = lo;
  roi.box_m.max_m = hi;
  roi.region.depth_m = 0.5 * (static_cast<double>(e.min_z) + e.max_z);
  roi.region.depth_extent_m = static_cast<double>(e.max_z) - e.min_z;

  if (!(roi.top_height_m > o.min_height_m)) {
    roi.status = UpperBodyRoiStatus::kTooLow;
    return;
  }
  if (!(roi.top_height_m < o.max_height_m)) {
    roi.status = UpperBodyRoiStatus::kTooHigh;
    return;
  }
  if (!(roi.near_m < o.distance_range_accepted_detections_m)) {
    roi.status = UpperBodyRoiStatus::kTooFar;
    return;
  }
  // Step 5, in pixel-edge coordinates (pixel u spans [u, u + 1)). The bottom is the image of the
  // lowest point's foot on the floor.
  const Eigen::Vector3d foot = ground_.optical_from_ground(Eigen::Vector3d(e.low_lateral, 0.0, e.low_forward));
  roi.status = UpperBodyRoiStatus::kOutsideImage;
  if (!(foot.z() > 1e-3)) return;
  const CameraIntrinsics& k = image.intrinsics;
  const double bottom = k.cy + k.fy * foot.y() / foot.z() + 0.5;
  double left = e.min_u, width = e.max_u + 1.0 - e.min_u;
  double top = e.top_v, height = bottom - top;
  const double inc_h = height * o.inc_height_ratio;
  height += inc_h;
  top -= inc_h / 2.0;
  const double inc_w = width * o.inc_width_ratio;
  width += inc_w;
  left -= inc_w / 2.0;
  // Clipped to the image across; not vertically, so that the scale stays that of the whole body.
  const double right = std::min(left + width, static_cast<double>(image.width));
  left = std::max(left, 0.0);
  width = right - left;
  if (!(width > 0.0) || !(height > 0.0) || !(top < image.height)) return;
  roi.region.left_px = left;
  roi.region.top_px = top;
  roi.region.width_px = width;
  roi.region.height_px = height;
  roi.status = UpperBodyRoiStatus::kAccepted;
}

void UpperBodyRoiFinder::find(const DepthImage& image, std::vector<UpperBodyRoi>& rois) {
  rois.clear();
  check_depth_image(image);
  const double focal = options_.freespace_threshold_focal_px;
  threshold_used_ = options_.freespace_threshold * image.intrinsics.fx * image.intrinsics.fy / (focal * focal);
  if (image.depth_mm.empty()) {
    std::fill(smoothed_.begin(), smoothed_.end(), 0.0f);
    return;
  }
  prepare_rays(image);
  histogram(image);                          // steps 1-2
  smooth();                                  // step 2
  label(rois);                               // step 3
  extents_.assign(rois.size(), Extent{});
  measure(image);                            // step 3
  for (std::size_t k = 0; k < rois.size(); ++k) accept(image, rois[k], extents_[k]);  // steps 4-5
}

}  // namespace motl
