#include "motl/sim/utm30lx_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace motl::sim {
namespace {

// mix_seed streams (1, 2: people; 3: VLP-16; 4: odometry).
constexpr std::uint64_t kNoiseStream = 5;
constexpr std::uint64_t kTransportStream = 6;

// Intensity model (plausible, not a calibration): proportional to the reflectivity, constant up
// to kIntensityNearM and falling as 1/range beyond, where the spot fills the receiver less.
constexpr double kIntensityPerReflectivity = 60.0;
constexpr double kIntensityNearM = 2.0;

// UTM-30LX repeatability: σ < 10 mm to 10 m, σ < 30 mm to 30 m; the spec's sigma holds to 10 m
// and grows linearly to 3x at 30 m.
double range_sigma_m(double sigma_m, double range_m) {
  return sigma_m * (1.0 + 2.0 * std::clamp((range_m - 10.0) / 20.0, 0.0, 1.0));
}

}  // namespace

Utm30lxRenderer::Utm30lxRenderer(const World& world, const HokuyoSpec& spec, TimeNs start_utc_ns,
                                 std::uint64_t seed)
    : world_(world),
      spec_(spec),
      start_ns_(start_utc_ns),
      rng_(mix_seed(seed, kNoiseStream)),
      transport_(mix_seed(seed, kTransportStream)),
      caster_(world) {
  const double dmin_m = scip::utm30lx::kMinDistanceMm * 1e-3;
  const double dmax_m = scip::utm30lx::kMaxDistanceMm * 1e-3;
  if (!(spec.max_range_m > dmin_m && spec.max_range_m <= dmax_m)) {
    throw std::invalid_argument("hokuyo max_range_m must be within 0.023..60 m");
  }
  if (!(spec.range_noise_m >= 0.0) || !(spec.intensity_noise >= 0.0) ||
      !(spec.transport_delay_ms >= 0.0) || !(spec.transport_jitter_ms >= 0.0) ||
      !(spec.dropout_probability >= 0.0 && spec.dropout_probability <= 1.0)) {
    throw std::invalid_argument("hokuyo noise, dropout and transport parameters must be >= 0 (dropout <= 1)");
  }
  // The mirror's phase against sim time 0 and the counter's value at sim time 0: the sensor was
  // switched on at some earlier moment. Both are always drawn, so a fixed uptime_s does not
  // shift the jitter stream.
  phase_ns_ = static_cast<TimeNs>(transport_.uniform() * static_cast<double>(kScanPeriodNs));
  const double drawn_ms = transport_.uniform() * static_cast<double>(scip::kTimestampModulusMs);
  counter_at_start_ms_ = spec.uptime_s >= 0.0 ? spec.uptime_s * 1e3 : drawn_ms;
}

std::uint32_t Utm30lxRenderer::counter_ms(TimeNs utc_ns) const {
  const double elapsed_ms =
      static_cast<double>(utc_ns - start_ns_) * 1e-6 * (1.0 + spec_.clock_drift_ppm * 1e-6);
  const auto ms = static_cast<std::int64_t>(std::floor(counter_at_start_ms_ + elapsed_ms));
  const std::int64_t m = scip::kTimestampModulusMs;
  return static_cast<std::uint32_t>(((ms % m) + m) % m);
}

Pose3 Utm30lxRenderer::sensor_pose(TimeNs utc_ns) const {
  return mounted_pose(world_.robot_pose(sim_time_s(utc_ns)), spec_.mount);
}

void Utm30lxRenderer::measure(RenderedScan& out, std::size_t step, const Hit& hit) {
  out.distance_mm[step] = kErrorNoObject;
  out.intensity[step] = 0;
  out.hits[step] = StepHit{};
  if (hit.object_id == kNoObject) return;
  const double range_m = hit.range_m + range_sigma_m(spec_.range_noise_m, hit.range_m) * rng_.normal();
  // Dark, far targets drop out more often (the echo falls under the detection threshold).
  const double darkness = 1.0 - std::min(100.0f, hit.reflectivity) / 100.0;
  const double far = range_m / spec_.max_range_m;
  const double p_drop = spec_.dropout_probability + 0.1 * darkness * far * far;
  if (rng_.bernoulli(p_drop) || range_m > spec_.max_range_m) return;
  const long mm = std::lround(range_m * 1e3);
  if (mm < static_cast<long>(scip::utm30lx::kMinDistanceMm)) {
    out.distance_mm[step] = kErrorNearEnd;
    return;
  }
  const double falloff = std::min(1.0, kIntensityNearM / range_m);
  const double intensity = kIntensityPerReflectivity * hit.reflectivity * falloff +
                           spec_.intensity_noise * rng_.normal();
  out.distance_mm[step] = static_cast<std::uint32_t>(mm);
  out.intensity[step] = static_cast<std::uint32_t>(
      std::clamp(std::lround(intensity), 0L, static_cast<long>(kMaxIntensity)));
  out.hits[step] = StepHit{static_cast<std::uint16_t>(hit.object_id), hit.object_class, hit.part};
}

void Utm30lxRenderer::render(RenderedScan& out) {
  out.index = next_index_++;
  out.stamp_ns = stamp_of(out.index);
  out.first_step_ns = out.stamp_ns + kFirstStepDelayNs;
  out.timestamp_ms = counter_ms(out.stamp_ns);
  out.distance_mm.resize(kSteps);
  out.intensity.resize(kSteps);
  out.hits.resize(kSteps);
  out.sensor_pose = sensor_pose(out.stamp_ns + step_offset_ns(kSteps / 2));

  const double step_rad = scip::utm30lx::step_angle_rad(1.0) - scip::utm30lx::step_angle_rad(0.0);
  for (std::size_t first = 0; first < kSteps; first += kStepsPerBlock) {
    const std::size_t last = std::min(kSteps, first + kStepsPerBlock) - 1;
    const std::size_t mid = (first + last) / 2;
    // The world is held at the block's middle step; the wedge covers the block with a margin
    // for the sensor's own motion within it (< 0.05° at the robot's turn rates).
    const TimeNs mid_ns = out.stamp_ns + step_offset_ns(mid);
    const double half_rad = 0.5 * static_cast<double>(last - first) * step_rad + 1.0 * kDegToRad;
    caster_.prepare(sim_time_s(mid_ns), sensor_pose(mid_ns), step_angle_rad(mid), half_rad);
    for (std::size_t step = first; step <= last; ++step) {
      const Pose3 pose = sensor_pose(out.stamp_ns + step_offset_ns(step));
      const double a = step_angle_rad(step);
      const Vec3 direction = pose.rotation * Vec3(std::cos(a), std::sin(a), 0.0);
      measure(out, step, caster_.cast(pose.translation, direction, spec_.max_range_m + 0.5));
    }
  }

  // The reply leaves after the last step; USB polling adds a (half-normal) jitter.
  const TimeNs last_step_ns = out.stamp_ns + step_offset_ns(kSteps - 1);
  const double delay_ms = spec_.transport_delay_ms + spec_.transport_jitter_ms * std::abs(transport_.normal());
  const auto delay_ns = static_cast<TimeNs>(std::llround(delay_ms * static_cast<double>(kNsPerMs)));
  out.receive_ns = std::max(last_step_ns + delay_ns, last_receive_ns_ + 1);
  last_receive_ns_ = out.receive_ns;
}

LaserScan to_laser_scan(const RenderedScan& scan) {
  LaserScan s;
  s.first_step_ns = scan.first_step_ns;
  s.step_period_ns = (Utm30lxRenderer::kScanPeriodNs + scip::utm30lx::kStepsPerTurn / 2) /
                     scip::utm30lx::kStepsPerTurn;
  s.first_angle_rad = Utm30lxRenderer::step_angle_rad(0);
  s.angle_increment_rad = Utm30lxRenderer::step_angle_rad(1) - Utm30lxRenderer::step_angle_rad(0);
  s.min_range_m = static_cast<float>(scip::utm30lx::kMinDistanceMm * 1e-3);
  s.max_range_m = static_cast<float>(scip::utm30lx::kMaxDistanceMm * 1e-3);
  s.sequence = scan.index;
  const std::size_t n = scan.distance_mm.size();
  s.range_m.resize(n);
  s.intensity.resize(n);
  s.error_code.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t d = scan.distance_mm[i];
    if (scip::utm30lx::is_range(d)) {
      s.range_m[i] = static_cast<float>(d * 1e-3);
    } else {
      s.range_m[i] = std::numeric_limits<float>::quiet_NaN();
      s.error_code[i] = static_cast<std::uint16_t>(d);
    }
    s.intensity[i] = static_cast<float>(i < scan.intensity.size() ? scan.intensity[i] : 0);
  }
  return s;
}

}  // namespace motl::sim
