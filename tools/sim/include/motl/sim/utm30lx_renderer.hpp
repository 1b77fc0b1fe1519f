#pragma once
// The Hokuyo UTM-30LX sensor model: renders a World into scans as the sensor measures them.
// One turn of the mirror takes 25 ms (2400 rpm, 40 Hz) and is divided into 1440 steps of 0.25°;
// the sensor measures 1081 of them, 270° from step 0 at −135° (right-rear) counter-clockwise
// through step 540 straight ahead to step 1080 at +135°. The turn starts at the rear, where the
// sensor latches its 24-bit millisecond counter (the scan's timestamp); step 0, 45° past the
// rear, is measured 180/1440 of a turn = 3.125 ms later and step i another i·25 ms/1440 after it.
// Every step's ray is cast from the sensor pose at its own time; the world (people, movers) is
// posed once per block of 47 steps (0.82 ms, a walker moves ~1 mm in it).
//
// Values are what the sensor reports: distances in mm with Gaussian noise, or an error code
// below DMIN (23 mm) for a step without a measurement (SCIP 2.0 spec, UTM-30LX error codes):
// kErrorNoObject for no echo (nothing within max_range_m, or a dropout), kErrorNearEnd for a
// target closer than DMIN. Intensities follow the surface reflectivity and fall with range.
//
// SCIP bytes are not produced here: recordings and the SCIP server encode a RenderedScan with
// motl::scip's encoder (drivers/). Alongside the values the renderer returns what every step
// hit, for ground truth (hokuyo_hits.bin, truth.jsonl).
//
// Owned by one thread. Deterministic: the same world, spec, start and seed give the same scans.
// Its random streams are its own (mix_seed streams 5 and 6), so turning the Hokuyo on or off
// changes nothing else a scene renders.

#include <cstdint>
#include <vector>

#include "motl/core/laser_scan.hpp"
#include "motl/core/time.hpp"
#include "motl/drivers/scip_codec.hpp"
#include "motl/sim/rng.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {

// What one step's ray hit; kNoObject for a step without a measurement.
struct StepHit {
  std::uint16_t object_id = kNoObject;
  ObjectClass object_class = ObjectClass::kNone;
  Part part = Part::kNone;
};

struct RenderedScan {
  std::uint64_t index = 0;       // scans since the start
  TimeNs stamp_ns = 0;           // sim clock (UTC ns) at the rear of the turn: the timestamp's instant
  TimeNs first_step_ns = 0;      // step 0 measured: stamp_ns + kFirstStepDelayNs
  std::uint32_t timestamp_ms = 0;  // the sensor's 24-bit counter at stamp_ns, as it sends it
  TimeNs receive_ns = 0;         // the host has read the whole reply (sim clock): last step +
                                 // transport delay + jitter; increases strictly scan to scan
  Pose3 sensor_pose;             // world_from_sensor at the middle step (step 540)
  std::vector<std::uint32_t> distance_mm;  // kSteps values: mm >= DMIN, or an error code
  std::vector<std::uint32_t> intensity;    // kSteps values
  std::vector<StepHit> hits;               // kSteps entries
};

class Utm30lxRenderer {
 public:
  static constexpr std::size_t kSteps = scip::utm30lx::kLastStep - scip::utm30lx::kFirstStep + 1;
  static constexpr TimeNs kScanPeriodNs = scip::utm30lx::kScanPeriodNs;
  // From the rear (the counter latch) to step 0 at −135°: 180 of the 1440 steps of a turn.
  static constexpr TimeNs kFirstStepDelayNs = kScanPeriodNs / 8;
  static constexpr std::size_t kStepsPerBlock = 47;  // 1081 = 23 blocks of 47 steps
  // UTM-30LX error codes (SCIP 2.0 spec, "error codes (UTM-30LX)").
  static constexpr std::uint32_t kErrorNoObject = 1;  // no object in the range
  static constexpr std::uint32_t kErrorNearEnd = 4;   // object out of range at the near end
  static constexpr std::uint32_t kMaxIntensity = (1u << 18) - 1;  // 3 characters

  // `start_utc_ns` is sim time 0. Throws std::invalid_argument for a spec out of range.
  Utm30lxRenderer(const World& world, const HokuyoSpec& spec, TimeNs start_utc_ns, std::uint64_t seed);

  // Renders the next scan into `out` (buffers are reused).
  void render(RenderedScan& out);

  const HokuyoSpec& spec() const { return spec_; }
  TimeNs start_utc_ns() const { return start_ns_; }
  TimeNs next_stamp_ns() const { return stamp_of(next_index_); }
  TimeNs stamp_of(std::uint64_t index) const {
    return start_ns_ + phase_ns_ + static_cast<TimeNs>(index) * kScanPeriodNs;
  }
  // Offset of step i (0..kSteps-1) from the scan's stamp_ns.
  static TimeNs step_offset_ns(std::size_t step) {
    return kFirstStepDelayNs +
           (static_cast<TimeNs>(step) * kScanPeriodNs + scip::utm30lx::kStepsPerTurn / 2) /
               scip::utm30lx::kStepsPerTurn;
  }
  // Angle of step i in the sensor frame (counter-clockwise from straight ahead).
  static double step_angle_rad(std::size_t step) {
    return scip::utm30lx::step_angle_rad(static_cast<double>(step + scip::utm30lx::kFirstStep));
  }
  // The sensor's counter (24 bit, ms) at a sim-clock time.
  std::uint32_t counter_ms(TimeNs utc_ns) const;
  double sim_time_s(TimeNs utc_ns) const { return static_cast<double>(utc_ns - start_ns_) * 1e-9; }
  Pose3 sensor_pose(TimeNs utc_ns) const;

 private:
  void measure(RenderedScan& out, std::size_t step, const Hit& hit);

  const World& world_;
  HokuyoSpec spec_;
  TimeNs start_ns_;
  TimeNs phase_ns_ = 0;          // first turn's stamp after sim time 0, in [0, 25 ms)
  double counter_at_start_ms_ = 0.0;
  std::uint64_t next_index_ = 0;
  TimeNs last_receive_ns_ = 0;
  Rng rng_;        // range, dropout and intensity noise
  Rng transport_;  // receive-time jitter
  RayCaster caster_;
};

// The scan as motl::LaserScan on the sim clock (ranges in m, NaN for error codes), as a driver
// would hand it to the leg detector with a perfect clock mapping. sequence = index.
LaserScan to_laser_scan(const RenderedScan& scan);

}  // namespace motl::sim
