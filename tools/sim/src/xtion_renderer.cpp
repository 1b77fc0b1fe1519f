#include "motl/sim/xtion_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace motl::sim {
namespace {

// mix_seed streams (1, 2: people; 3: VLP-16; 4: odometry; 5, 6: UTM-30LX).
constexpr std::uint64_t kNoiseStream = 7;
constexpr std::uint64_t kTransportStream = 8;

// The camera was switched on up to an hour before sim time 0 (unless uptime_s fixes it).
constexpr double kMaxDrawnUptimeUs = 3600.0e6;
// Rays are cast this far beyond max_range_m (in depth), so that noise can carry a surface just
// beyond the range into it and out again as it does on the real sensor (5 σ at max range).
constexpr double kNoiseMarginSigmas = 5.0;
// A ray_step block is interpolated only when its centre, cast too, lies within this of the
// interpolated depth: the interpolation error stays under the 1 mm quantisation.
constexpr double kInterpolationToleranceM = 0.001;
// Rays are cast strip by strip of image columns, each strip with the RayCaster prepared for its
// own narrow wedge (32 px, ~3°): a ray then tests only the objects in it instead of all in the
// 58° FOV (a third less time in the atrium). The wedge test is conservative, so the strips change
// no pixel.
constexpr int kStripColumns = 32;
constexpr double kWedgeMarginRad = 0.5 * kDegToRad;

// Φ⁻¹(p) for 0 < p < 1: Acklam's rational approximation (relative error < 1.2e-9) and one Halley
// step on erfc, which brings it to double precision.
double normal_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  double x = 0.0;
  if (p < 0.02425 || p > 1.0 - 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p < 0.5 ? p : 1.0 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    if (p > 0.5) x = -x;
  } else {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * kPi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

// Standard normal draws for every pixel of every frame (300 000 a frame): the polar method's log
// per pair would take about as long as casting the rays, so four draws come from one uniform,
// each the quantile of a 12-bit slice of it, read from a table that stays in the L1 cache (the
// midpoints of 4096 equal-probability bins: |z| <= 3.66, steps of 6e-4 near 0, invisible after
// scaling by σ_z and rounding to mm).
class PixelNoise {
 public:
  explicit PixelNoise(Rng& rng) : rng_(rng) {}
  double next() {
    if (left_ == 0) {
      bits_ = static_cast<std::uint64_t>(rng_.uniform() * 0x1.0p53);
      left_ = 4;
    }
    --left_;
    const auto index = static_cast<std::size_t>(bits_ & (kBins - 1));
    bits_ >>= 12;
    return table_[index];
  }

 private:
  static constexpr std::size_t kBins = 4096;
  static const std::vector<float>& table() {
    static const std::vector<float> t = [] {
      std::vector<float> q(kBins);
      for (std::size_t i = 0; i < q.size(); ++i) {
        q[i] = static_cast<float>(normal_quantile((static_cast<double>(i) + 0.5) / static_cast<double>(kBins)));
      }
      return q;
    }();
    return t;
  }

  Rng& rng_;
  const std::vector<float>& table_ = table();
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

}  // namespace

Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d m;
  // Columns: the optical x (right), y (down) and z (forward) axes in the body frame.
  m << 0.0, 0.0, 1.0,
      -1.0, 0.0, 0.0,
      0.0, -1.0, 0.0;
  return m;
}

XtionRenderer::XtionRenderer(const World& world, const XtionSpec& spec, TimeNs start_utc_ns,
                             std::uint64_t seed)
    : world_(world),
      spec_(spec),
      start_ns_(start_utc_ns),
      rng_(mix_seed(seed, kNoiseStream)),
      transport_(mix_seed(seed, kTransportStream)),
      caster_(world) {
  if (spec.width < 16 || spec.width > 1280 || spec.height < 16 || spec.height > 1024) {
    throw std::invalid_argument("xtion width and height must be within 16..1280 x 16..1024");
  }
  if (spec.fps < 1 || spec.fps > 60) throw std::invalid_argument("xtion fps must be within 1..60");
  if (!(spec.hfov_rad > 0.0 && spec.hfov_rad < kPi && spec.vfov_rad > 0.0 && spec.vfov_rad < kPi)) {
    throw std::invalid_argument("xtion hfov and vfov must be within (0, 180) degrees");
  }
  // Depth values are uint16 millimetres.
  if (!(spec.min_range_m > 0.0 && spec.max_range_m > spec.min_range_m && spec.max_range_m <= 65.0)) {
    throw std::invalid_argument("xtion ranges must satisfy 0 < min_range_m < max_range_m <= 65 m");
  }
  if (!(spec.depth_noise_per_m >= 0.0) || !(spec.edge_threshold_m > 0.0) ||
      !(spec.edge_hole_probability >= 0.0 && spec.edge_hole_probability <= 1.0) ||
      !(spec.transport_delay_ms >= 0.0) || !(spec.transport_jitter_ms >= 0.0)) {
    throw std::invalid_argument(
        "xtion noise, edge and transport parameters must be >= 0 (edge_threshold_m > 0, probability <= 1)");
  }
  if (spec.ray_step < 1 || spec.ray_step > 16) throw std::invalid_argument("xtion ray_step must be within 1..16");
  intrinsics_ = intrinsics_from_fov(spec.width, spec.height, spec.hfov_rad, spec.vfov_rad);
  for (int u = 0; u < spec.width; ++u) column_slope_.push_back(-(u - intrinsics_.cx) / intrinsics_.fx);
  for (int v = 0; v < spec.height; ++v) row_slope_.push_back(-(v - intrinsics_.cy) / intrinsics_.fy);
  cast_depth_m_ = spec.max_range_m + kNoiseMarginSigmas * spec.depth_noise_per_m * spec.max_range_m * spec.max_range_m;
  // Both are always drawn, so a fixed uptime_s does not shift the jitter stream.
  phase_ns_ = static_cast<TimeNs>(transport_.uniform() * static_cast<double>(kNsPerS / spec.fps));
  const double drawn_us = transport_.uniform() * kMaxDrawnUptimeUs;
  counter_at_start_us_ = spec.uptime_s >= 0.0 ? spec.uptime_s * 1e6 : drawn_us;
}

std::uint64_t XtionRenderer::device_timestamp_us(TimeNs utc_ns) const {
  const double elapsed_us =
      static_cast<double>(utc_ns - start_ns_) * 1e-3 * (1.0 + spec_.clock_drift_ppm * 1e-6);
  return static_cast<std::uint64_t>(std::max(0.0, std::floor(counter_at_start_us_ + elapsed_us)));
}

Pose3 XtionRenderer::camera_pose(TimeNs utc_ns) const {
  return mounted_pose(world_.robot_pose(sim_time_s(utc_ns)), spec_.mount);
}

Vec3 XtionRenderer::pixel_ray(double u, double v) const {
  // Optical ((u − cx)/fx, (v − cy)/fy, 1) in body axes.
  return Vec3(1.0, -(u - intrinsics_.cx) / intrinsics_.fx, -(v - intrinsics_.cy) / intrinsics_.fy).normalized();
}

XtionRenderer::Sample XtionRenderer::cast(const Pose3& pose, int u, int v) const {
  // pixel_ray() from the tables: one square root and one division a ray.
  const double a = column_slope_[static_cast<std::size_t>(u)];
  const double b = row_slope_[static_cast<std::size_t>(v)];
  const double norm = std::sqrt(1.0 + a * a + b * b);
  const double cos_axis = 1.0 / norm;
  const Vec3 ray(cos_axis, a * cos_axis, b * cos_axis);
  const Hit hit = caster_.cast(pose.translation, pose.rotation * ray, cast_depth_m_ * norm);
  Sample s;
  if (hit.object_id == kNoObject) {
    s.z_m = std::numeric_limits<float>::infinity();
    return s;
  }
  s.z_m = static_cast<float>(hit.range_m * cos_axis);
  s.id = static_cast<std::uint16_t>(hit.object_id);
  s.part = hit.part;
  return s;
}

void XtionRenderer::prepare_columns(double t_s, const Pose3& pose, int u_first, int u_last) {
  // A pixel's ray (1, −(u − cx)/fx, −(v − cy)/fy) in the body frame has the azimuth
  // −atan((u − cx)/fx) whatever its row and the camera's pitch or roll: a column strip is a wedge.
  const double a_first = -std::atan((u_first - intrinsics_.cx) / intrinsics_.fx);
  const double a_last = -std::atan((u_last - intrinsics_.cx) / intrinsics_.fx);
  caster_.prepare(t_s, pose, 0.5 * (a_first + a_last), 0.5 * std::abs(a_first - a_last) + kWedgeMarginRad);
}

void XtionRenderer::cast_geometry(double t_s, const Pose3& pose) {
  const int w = spec_.width;
  const int h = spec_.height;
  const auto at = [w](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
  };
  geometry_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  const int k = spec_.ray_step;
  if (k == 1) {
    for (int first = 0; first < w; first += kStripColumns) {
      const int last = std::min(w, first + kStripColumns) - 1;
      prepare_columns(t_s, pose, first, last);
      for (int v = 0; v < h; ++v) {
        for (int u = first; u <= last; ++u) geometry_[at(u, v)] = cast(pose, u, v);
      }
    }
    rays_ += geometry_.size();
    return;
  }
  // Grid nodes every k pixels, the last row and column on the image border.
  const int nu = (w - 1 + k - 1) / k + 1;
  const int nv = (h - 1 + k - 1) / k + 1;
  const auto node_u = [&](int i) { return std::min(i * k, w - 1); };
  const auto node_v = [&](int j) { return std::min(j * k, h - 1); };
  nodes_.resize(static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv));
  const auto node = [&](int i, int j) -> Sample& {
    return nodes_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu) + static_cast<std::size_t>(i)];
  };
  // Strip by strip of block columns: blocks i0..i1−1 between node columns i0..i1 (column i0 was
  // cast with the strip before, except in the first).
  const int blocks_per_strip = std::max(1, kStripColumns / k);
  for (int i0 = 0; i0 + 1 < nu; i0 += blocks_per_strip) {
    const int i1 = std::min(nu - 1, i0 + blocks_per_strip);
    prepare_columns(t_s, pose, node_u(i0), node_u(i1));
    for (int j = 0; j < nv; ++j) {
      for (int i = i0 == 0 ? 0 : i0 + 1; i <= i1; ++i) node(i, j) = cast(pose, node_u(i), node_v(j));
    }
    rays_ += static_cast<std::size_t>(i1 - (i0 == 0 ? -1 : i0)) * static_cast<std::size_t>(nv);
    for (int j = 0; j + 1 < nv; ++j) {
      for (int i = i0; i < i1; ++i) fill_block(pose, node(i, j), node(i + 1, j), node(i, j + 1), node(i + 1, j + 1),
                                               node_u(i), node_u(i + 1), node_v(j), node_v(j + 1), i + 2 == nu,
                                               j + 2 == nv);
    }
  }
}

void XtionRenderer::fill_block(const Pose3& pose, const Sample& s00, const Sample& s10, const Sample& s01,
                               const Sample& s11, int u0, int u1, int v0, int v1, bool last_column, bool last_row) {
  const auto w = static_cast<std::size_t>(spec_.width);
  // A block owns its top and left borders; the last column and row of blocks also the image's.
  const int u_end = last_column ? u1 : u1 - 1;
  const int v_end = last_row ? v1 : v1 - 1;
  const double du = 1.0 / static_cast<double>(u1 - u0);
  const double dv = 1.0 / static_cast<double>(v1 - v0);
  const double inv00 = 1.0 / s00.z_m;
  const double inv10 = 1.0 / s10.z_m;
  const double inv01 = 1.0 / s01.z_m;
  const double inv11 = 1.0 / s11.z_m;
  // 1/z is bilinear in (u, v) on a plane: exact there, and checked at the block's centre.
  const auto interpolated = [&](int u, int v) {
    const double a = static_cast<double>(u - u0) * du;
    const double b = static_cast<double>(v - v0) * dv;
    return 1.0 / ((1.0 - b) * ((1.0 - a) * inv00 + a * inv10) + b * ((1.0 - a) * inv01 + a * inv11));
  };
  // One part of one object at all four corners, or nothing at all (out of range).
  const bool empty = s00.id == kNoObject;
  bool smooth = true;
  for (const Sample* s : {&s10, &s01, &s11}) smooth = smooth && s->id == s00.id && s->part == s00.part;
  const int uc = (u0 + u1) / 2;
  const int vc = (v0 + v1) / 2;
  Sample centre;
  bool centre_cast = false;
  if (smooth) {
    centre = cast(pose, uc, vc);
    centre_cast = true;
    ++rays_;
    smooth = centre.id == s00.id && centre.part == s00.part &&
             (empty || std::abs(centre.z_m - interpolated(uc, vc)) <= kInterpolationToleranceM);
  }
  for (int v = v0; v <= v_end; ++v) {
    Sample* row = geometry_.data() + static_cast<std::size_t>(v) * w;
    for (int u = u0; u <= u_end; ++u) {
      Sample& out = row[u];
      if (u == u0 && v == v0) {
        out = s00;
      } else if (u == u1 && v == v0) {
        out = s10;
      } else if (u == u0 && v == v1) {
        out = s01;
      } else if (u == u1 && v == v1) {
        out = s11;
      } else if (centre_cast && u == uc && v == vc) {
        out = centre;
      } else if (smooth) {
        out = empty ? s00 : Sample{static_cast<float>(interpolated(u, v)), s00.id, s00.part};
      } else {
        out = cast(pose, u, v);
        ++rays_;
      }
    }
  }
}

void XtionRenderer::measure(RenderedDepthFrame& out) {
  const int w = spec_.width;
  const int h = spec_.height;
  const long min_mm = std::lround(spec_.min_range_m * 1e3);
  const long max_mm = std::lround(spec_.max_range_m * 1e3);
  const double threshold = spec_.edge_threshold_m;
  PixelNoise noise(rng_);
  std::size_t p = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u, ++p) {
      out.image.depth_mm[p] = 0;
      out.object_id[p] = kNoObject;
      out.part[p] = Part::kNone;
      const Sample& s = geometry_[p];
      if (s.id == kNoObject) continue;
      const double z = s.z_m;
      const double noisy_mm = (z + spec_.depth_noise_per_m * z * z * noise.next()) * 1e3;
      if (!(noisy_mm >= 0.0)) continue;
      const auto mm = static_cast<long>(noisy_mm + 0.5);  // round half up (lround, for >= 0)
      if (mm < min_mm || mm > max_mm) continue;
      // A depth edge: a 4-neighbour farther or nearer than the threshold (misses count as far).
      const auto differs = [&](std::size_t q) { return std::abs(static_cast<double>(geometry_[q].z_m) - z) > threshold; };
      const bool edge = (u > 0 && differs(p - 1)) || (u + 1 < w && differs(p + 1)) ||
                        (v > 0 && differs(p - static_cast<std::size_t>(w))) ||
                        (v + 1 < h && differs(p + static_cast<std::size_t>(w)));
      if (edge && rng_.bernoulli(spec_.edge_hole_probability)) continue;
      out.image.depth_mm[p] = static_cast<std::uint16_t>(mm);
      out.object_id[p] = s.id;
      out.part[p] = s.part;
    }
  }
}

void XtionRenderer::render(RenderedDepthFrame& out) {
  out.index = next_index_++;
  out.stamp_ns = stamp_of(out.index);
  out.device_timestamp_us = device_timestamp_us(out.stamp_ns);
  out.camera_pose = camera_pose(out.stamp_ns);
  const auto pixels = static_cast<std::size_t>(spec_.width) * static_cast<std::size_t>(spec_.height);
  out.image.stamp_ns = out.stamp_ns;
  out.image.sequence = out.index;
  out.image.width = spec_.width;
  out.image.height = spec_.height;
  out.image.intrinsics = intrinsics_;
  out.image.depth_mm.resize(pixels);
  out.object_id.resize(pixels);
  out.part.resize(pixels);

  // Global shutter: the world and the camera are posed at the exposure.
  rays_ = 0;
  cast_geometry(sim_time_s(out.stamp_ns), out.camera_pose);
  out.rays = rays_;
  measure(out);

  // Readout, depth computation and USB transfer; the host's scheduling adds a half-normal jitter.
  const double delay_ms = spec_.transport_delay_ms + spec_.transport_jitter_ms * std::abs(transport_.normal());
  const auto delay_ns = static_cast<TimeNs>(std::llround(delay_ms * static_cast<double>(kNsPerMs)));
  out.receive_ns = std::max(out.stamp_ns + delay_ns, last_receive_ns_ + 1);
  last_receive_ns_ = out.receive_ns;
}

}  // namespace motl::sim
