// Simulated Hokuyo UTM-30LX: scene section, leg tags in the world, the renderer's geometry,
// timing, error codes and determinism, and the recording (hokuyo.scip decoded by the SCIP reply
// parser, hokuyo_hits.bin and the truth.jsonl scan lines read back by HokuyoTruthReader).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "motl/drivers/scip_codec.hpp"
#include "motl/drivers/scip_recording.hpp"
#include "motl/sim/hokuyo_truth.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {
namespace {

const std::string kScenes = std::string(MOTL_SOURCE_DIR) + "/config/scenes/";
constexpr TimeNs kStartNs = 1767268800LL * kNsPerS;  // 2026-01-01T12:00:00Z
constexpr double kStepRad = 2.0 * kPi / 1440.0;

// One person standing 3 m ahead of the robot (facing +x, away from it), a wall at x = 10 m.
// Without noise, dropouts or jitter, so ranges are exact up to the 1 mm quantisation.
const char* kStandingYaml =
    "name: legs\n"
    "statics:\n"
    "  - {type: wall, from: [10, -5], to: [10, 5], height_m: 3, reflectivity: 60}\n"
    "people:\n"
    "  - start: [3, 0]\n"
    "    body: {height_m: 1.8, width_scale: 1.0, bottom_reflectivity: 30}\n"
    "    plan:\n"
    "      - stand: 100\n"
    "robot:\n"
    "  path: [[0, 0]]\n"
    "hokuyo:\n"
    "  range_noise_m: 0\n"
    "  dropout_probability: 0\n"
    "  intensity_noise: 0\n";

// Someone walking across the sensor's view, 3 m ahead, from right to left.
const char* kCrossingYaml =
    "name: crossing\n"
    "people:\n"
    "  - start: [3, -4]\n"
    "    speed_mps: 1.2\n"
    "    body: {height_m: 1.75, width_scale: 1.0}\n"
    "    plan:\n"
    "      - walk: [[3, 4]]\n"
    "robot:\n"
    "  path: [[0, 0]]\n"
    "hokuyo:\n"
    "  dropout_probability: 0\n";

std::size_t step_of(double angle_rad) { return static_cast<std::size_t>(std::lround(angle_rad / kStepRad)) + 540; }

TEST(HokuyoSceneTest, SectionParsesWithDefaultsAndErrors) {
  const Scene empty = load_scene_file(kScenes + "empty.yaml");
  EXPECT_TRUE(empty.hokuyo.enabled);  // on by default
  EXPECT_DOUBLE_EQ(empty.hokuyo.mount.z_m, 0.30);
  const Scene atrium = load_scene_file(kScenes + "atrium.yaml");
  EXPECT_TRUE(atrium.hokuyo.enabled);
  EXPECT_DOUBLE_EQ(atrium.hokuyo.mount.x_m, 0.25);
  const Scene s = parse_scene(
      "hokuyo:\n  enabled: false\n  mount: {x_m: 0.3, z_m: 0.4, yaw_deg: 90}\n  range_noise_m: 0.02\n"
      "  dropout_probability: 0.01\n  intensity_noise: 10\n",
      "t.yaml");
  EXPECT_FALSE(s.hokuyo.enabled);
  EXPECT_DOUBLE_EQ(s.hokuyo.mount.z_m, 0.4);
  EXPECT_NEAR(s.hokuyo.mount.yaw_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.hokuyo.range_noise_m, 0.02);
  EXPECT_DOUBLE_EQ(s.hokuyo.intensity_noise, 10.0);
  try {
    parse_scene("hokuyo:\n  mount: {z: 0.3}\n", "t.yaml");
    FAIL() << "unknown key accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("hokuyo.mount.z"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_scene("hokuyo:\n  dropout_probability: 2\n", "t.yaml"), SceneError);
}

TEST(HokuyoWorldTest, LegPrimitivesAreTaggedLeftAndRight) {
  const World world(parse_scene(kStandingYaml, "legs.yaml"), 1, 10.0);
  std::vector<Primitive> prims;
  world.pose_person(0, 1.0, prims);
  int left = 0;
  int right = 0;
  for (const Primitive& p : prims) {
    if (leg_side(p.part) == Side::kLeft) {
      ++left;
      EXPECT_GT(p.a.y(), 0.0);  // facing +x: the left leg is at +y
    }
    if (leg_side(p.part) == Side::kRight) {
      ++right;
      EXPECT_LT(p.a.y(), 0.0);
    }
  }
  EXPECT_EQ(left, 2);  // thigh and shin
  EXPECT_EQ(right, 2);
  // A ray at shin height through the left leg reports the part.
  RayCaster caster(world);
  Pose3 sensor;
  sensor.translation = Vec3(0, 0, 0.3);
  caster.prepare(1.0, sensor, 0.0, kPi);
  const Hit hit = caster.cast(sensor.translation, (Vec3(3.0, 0.085, 0.3) - sensor.translation).normalized(), 30.0);
  EXPECT_EQ(hit.object_class, ObjectClass::kPerson);
  EXPECT_EQ(hit.part, Part::kLeftShin);
}

TEST(Utm30lxRendererTest, StandingPersonGivesTwoShinsAtTheExpectedStepsAndRange) {
  const Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  const World world(scene, 1, 10.0);
  Utm30lxRenderer r(world, scene.hokuyo, kStartNs, 1);
  RenderedScan scan;
  r.render(scan);
  ASSERT_EQ(scan.distance_mm.size(), 1081u);
  ASSERT_EQ(scan.intensity.size(), 1081u);
  ASSERT_EQ(scan.hits.size(), 1081u);
  const std::uint32_t person = world.people()[0].id;
  // Shin axes at y = ±hip_half (0.085 m), radius 0.05 m; the sensor is 0.25 m ahead of the base.
  for (const double side : {1.0, -1.0}) {
    const double dx = 3.0 - 0.25;
    const double dy = side * 0.085;
    const std::size_t centre = step_of(std::atan2(dy, dx));
    const Part expected = side > 0 ? Part::kLeftShin : Part::kRightShin;
    EXPECT_EQ(scan.hits[centre].object_id, person);
    EXPECT_EQ(scan.hits[centre].part, expected) << "step " << centre;
    // The front of the shin along the central ray (the shin leans 0.03 rad: ±1 cm).
    EXPECT_NEAR(scan.distance_mm[centre] * 1e-3, std::hypot(dx, dy) - 0.05, 0.012);
    EXPECT_GT(scan.intensity[centre], 0u);
    int steps = 0;
    for (std::size_t i = 0; i < 1081; ++i) steps += scan.hits[i].part == expected;
    EXPECT_GE(steps, 6);  // 0.1 m at 2.7 m: ~2.1°, 8 steps
    EXPECT_LE(steps, 10);
  }
  // The legs are two segments with a gap of wall returns between them.
  const std::size_t mid = 540;
  EXPECT_EQ(scan.hits[mid].object_class, ObjectClass::kWall);
  EXPECT_NEAR(scan.distance_mm[mid] * 1e-3, 10.0 - 0.1 - 0.25, 0.002);  // wall face at x = 9.9
  // Behind the robot there is nothing: "no object in range", no intensity, no hit.
  EXPECT_EQ(scan.distance_mm[0], Utm30lxRenderer::kErrorNoObject);
  EXPECT_EQ(scan.intensity[0], 0u);
  EXPECT_EQ(scan.hits[0].object_id, kNoObject);
  EXPECT_EQ(scan.distance_mm[1080], Utm30lxRenderer::kErrorNoObject);
  EXPECT_FALSE(scip::utm30lx::is_range(Utm30lxRenderer::kErrorNoObject));
}

TEST(Utm30lxRendererTest, NearTargetsAndMaxRangeGiveErrorCodes) {
  Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  scene.hokuyo.max_range_m = 5.0;  // the wall at 9.65 m is now out of range
  const World world(scene, 1, 10.0);
  Utm30lxRenderer r(world, scene.hokuyo, kStartNs, 1);
  RenderedScan scan;
  r.render(scan);
  EXPECT_EQ(scan.distance_mm[540], Utm30lxRenderer::kErrorNoObject);
  EXPECT_EQ(scan.hits[540].object_id, kNoObject);
  EXPECT_TRUE(scip::utm30lx::is_range(scan.distance_mm[step_of(std::atan2(0.085, 2.75))]));
  // A box 10 mm in front of the sensor: closer than DMIN (23 mm).
  Scene inside = parse_scene(
      "statics:\n  - {type: box, at: [0.38, 0], length_m: 0.24, width_m: 0.4, height_m: 1}\n"
      "robot:\n  path: [[0, 0]]\n"
      "hokuyo: {range_noise_m: 0, dropout_probability: 0}\n",
      "t.yaml");
  const World w2(inside, 1, 10.0);
  Utm30lxRenderer r2(w2, inside.hokuyo, kStartNs, 1);
  r2.render(scan);
  EXPECT_EQ(scan.distance_mm[540], Utm30lxRenderer::kErrorNearEnd);
  EXPECT_EQ(scan.hits[540].object_id, kNoObject);
}

TEST(Utm30lxRendererTest, TimingFollowsTheSweep) {
  Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  scene.hokuyo.uptime_s = 16777.1875;  // the 24-bit counter wraps 28.5 ms later
  const World world(scene, 1, 10.0);
  Utm30lxRenderer r(world, scene.hokuyo, kStartNs, 9);
  EXPECT_EQ(Utm30lxRenderer::step_offset_ns(0), 3'125'000);
  EXPECT_EQ(Utm30lxRenderer::step_offset_ns(540), 12'500'000);
  EXPECT_EQ(Utm30lxRenderer::step_offset_ns(1080), 21'875'000);
  EXPECT_NEAR(Utm30lxRenderer::step_angle_rad(0), -135.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(Utm30lxRenderer::step_angle_rad(1080), 135.0 * kDegToRad, 1e-12);
  RenderedScan a;
  RenderedScan b;
  r.render(a);
  r.render(b);
  EXPECT_GE(a.stamp_ns, kStartNs);
  EXPECT_LT(a.stamp_ns, kStartNs + 25 * kNsPerMs);
  EXPECT_EQ(b.stamp_ns - a.stamp_ns, 25 * kNsPerMs);
  EXPECT_EQ(a.first_step_ns, a.stamp_ns + 3'125'000);
  EXPECT_GE(a.receive_ns, a.stamp_ns + 21'875'000 + 5 * kNsPerMs);  // default transport delay
  EXPECT_GT(b.receive_ns, a.receive_ns);
  // The counter: 16777187.5 ms at sim time 0, wrapping at 2^24.
  const auto expected_ms = [&](TimeNs t) {
    return static_cast<std::uint32_t>(((t - kStartNs + 16777187'500'000LL) / kNsPerMs) % (1 << 24));
  };
  EXPECT_EQ(a.timestamp_ms, expected_ms(a.stamp_ns));
  EXPECT_EQ(b.timestamp_ms, expected_ms(b.stamp_ns));
  RenderedScan c;
  r.render(c);
  EXPECT_LT(c.timestamp_ms, 100u);  // wrapped
}

TEST(Utm30lxRendererTest, SameSeedSameScansOtherSeedDiffers) {
  const Scene atrium = load_scene_file(kScenes + "atrium.yaml");
  auto render = [&](std::uint64_t seed) {
    const World world(atrium, seed, 30.0);
    Utm30lxRenderer r(world, atrium.hokuyo, kStartNs, seed);
    std::vector<std::uint32_t> all;
    RenderedScan s;
    for (int i = 0; i < 40; ++i) {
      r.render(s);
      all.insert(all.end(), s.distance_mm.begin(), s.distance_mm.end());
      all.insert(all.end(), s.intensity.begin(), s.intensity.end());
      all.push_back(s.timestamp_ms);
      all.push_back(static_cast<std::uint32_t>(s.receive_ns % 1000000007));
    }
    return all;
  };
  const auto a = render(3);
  EXPECT_EQ(a, render(3));
  EXPECT_NE(a, render(4));
}

TEST(Utm30lxRendererTest, WalkingPersonShowsTwoSwingingLegs) {
  const Scene scene = parse_scene(kCrossingYaml, "crossing.yaml");
  const World world(scene, 1, 20.0);
  Utm30lxRenderer r(world, scene.hokuyo, kStartNs, 1);
  RenderedScan scan;
  int in_view = 0;
  int both_legs = 0;
  double min_gap = 1e9;
  double max_gap = 0.0;
  for (int i = 0; i < 200; ++i) {  // 5 s: y from -4 to 2
    r.render(scan);
    const auto legs = leg_truth(world, r, scan);
    if (legs.empty()) continue;
    ASSERT_EQ(legs.size(), 2u);
    ++in_view;
    both_legs += legs[0].returns > 0 && legs[1].returns > 0;
    // Walking along +y: the stride separates the legs along y.
    const double gap = std::abs(legs[0].world.y_m - legs[1].world.y_m);
    min_gap = std::min(min_gap, gap);
    max_gap = std::max(max_gap, gap);
    for (const LegTruth& leg : legs) {
      EXPECT_NEAR(leg.world.x_m, 3.0, 0.12);  // hip half-width and the swing
      for (const auto& run : leg.steps) {
        for (std::size_t k = run[0]; k <= run[1]; ++k) {
          ASSERT_EQ(leg_side(scan.hits[k].part), leg.side);
          // Every return on the leg lies within a shin radius (plus noise) of its axis.
          const double a = Utm30lxRenderer::step_angle_rad(k);
          const double range = scan.distance_mm[k] * 1e-3;
          const double px = range * std::cos(a);
          const double py = range * std::sin(a);
          EXPECT_LT(std::hypot(px - leg.sensor.x_m, py - leg.sensor.y_m), 0.05 + 0.05);
        }
      }
    }
  }
  EXPECT_GT(in_view, 150);
  EXPECT_GT(both_legs, in_view / 2);  // legs cross in front of each other only briefly
  EXPECT_GT(max_gap, 0.3);            // a stride apart
  EXPECT_LT(min_gap, 0.1);            // and passing each other
}

TEST(Utm30lxRendererTest, LaserScanHasRangesInMetresAndNanForErrors) {
  const Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  const World world(scene, 1, 10.0);
  Utm30lxRenderer r(world, scene.hokuyo, kStartNs, 1);
  RenderedScan scan;
  r.render(scan);
  const LaserScan s = to_laser_scan(scan);
  ASSERT_EQ(s.range_m.size(), 1081u);
  EXPECT_FLOAT_EQ(s.range_m[540], static_cast<float>(scan.distance_mm[540] * 1e-3));
  EXPECT_TRUE(std::isnan(s.range_m[0]));
  EXPECT_EQ(s.error_code[0], 1);
  EXPECT_NEAR(s.angle_rad(540), 0.0, 1e-12);
  EXPECT_NEAR(static_cast<double>(s.stamp_ns() - scan.stamp_ns), 12'500'000.0, 100.0);  // 17361 ns a step
}

// --- Recording ------------------------------------------------------------------------------

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RecordingResult {
  std::uint64_t scans = 0;
  std::uint64_t packets = 0;
};

RecordingResult record(const std::string& dir, const Scene& scene, const std::string& text, std::uint64_t seed,
                       int packets) {
  std::filesystem::remove_all(dir);
  const World world(scene, seed, 70.0);
  Vlp16Renderer r(world, scene.vlp16, kStartNs, seed);
  RecordingWriter writer(dir, world, r, RecordingInfo{"scene.yaml", text, seed, 1.0, kStartNs});
  RenderedPacket p;
  for (int i = 0; i < packets; ++i) {
    r.render(p);
    writer.add(p);
  }
  writer.finish();
  return {writer.hokuyo_scans(), writer.data_packets()};
}

TEST(HokuyoRecordingTest, VlpBytesDoNotDependOnTheHokuyo) {
  const std::string text = read_text(kScenes + "atrium.yaml");
  Scene scene = parse_scene(text, "atrium.yaml");
  const std::string on = ::testing::TempDir() + "/motl_hokuyo_on";
  const std::string off = ::testing::TempDir() + "/motl_hokuyo_off";
  EXPECT_GT(record(on, scene, text, 2, 377).scans, 15u);
  scene.hokuyo.enabled = false;
  EXPECT_EQ(record(off, scene, text, 2, 377).scans, 0u);
  EXPECT_EQ(read_text(on + "/vlp16.pcap"), read_text(off + "/vlp16.pcap"));
  EXPECT_EQ(read_text(on + "/vlp16_hits.bin"), read_text(off + "/vlp16_hits.bin"));
  EXPECT_EQ(read_text(on + "/odom.csv"), read_text(off + "/odom.csv"));
  EXPECT_TRUE(std::filesystem::exists(on + "/hokuyo.scip"));
  EXPECT_FALSE(std::filesystem::exists(off + "/hokuyo.scip"));
  // truth.jsonl: the revolution lines are the same, the scan lines come on top.
  std::istringstream a(read_text(on + "/truth.jsonl"));
  std::string revolutions_on;
  std::string line;
  int scan_lines = 0;
  while (std::getline(a, line)) {
    if (line.rfind("{\"revolution\":", 0) == 0) {
      revolutions_on += line + "\n";
    } else {
      ASSERT_EQ(line.rfind("{\"hokuyo_scan\":", 0), 0u) << line;
      ++scan_lines;
    }
  }
  EXPECT_EQ(revolutions_on, read_text(off + "/truth.jsonl"));
  EXPECT_GT(scan_lines, 15);
  EXPECT_NE(read_text(on + "/manifest.yaml").find("hokuyo_scans:"), std::string::npos);
}

TEST(HokuyoRecordingTest, ScipBytesDecodeIntoTheRenderedScans) {
  const Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  const std::string dir = ::testing::TempDir() + "/motl_hokuyo_rec";
  const RecordingResult result = record(dir, scene, kStandingYaml, 5, 754);  // 1 s
  ASSERT_GE(result.scans, 39u);
  ASSERT_LE(result.scans, 41u);

  // The same scans again, from a renderer of the same world and seed.
  const World world(scene, 5, 70.0);
  Utm30lxRenderer again(world, scene.hokuyo, kStartNs, 5);

  ScipRecordingReader reader(dir + "/hokuyo.scip");
  scip::ReplyParser parser;
  scip::Reply reply;
  std::vector<scip::ReplyKind> kinds;
  std::uint64_t scans = 0;
  TimeNs host_ns = 0;
  TimeNs last_host_ns = 0;
  std::string bytes;
  RenderedScan expected;
  while (reader.next(host_ns, bytes)) {
    EXPECT_GE(host_ns, last_host_ns);
    last_host_ns = host_ns;
    std::string_view in(bytes);
    while (parser.parse(in, reply)) {
      kinds.push_back(reply.kind);
      if (reply.kind != scip::ReplyKind::kScan) continue;
      again.render(expected);
      ++scans;
      EXPECT_EQ(reply.echo, "ME0000108001000");
      EXPECT_EQ(reply.status, "99");
      EXPECT_EQ(reply.timestamp_ms, expected.timestamp_ms);
      ASSERT_EQ(reply.scan.distance_mm.size(), 1081u);
      ASSERT_EQ(reply.scan.intensity.size(), 1081u);
      EXPECT_EQ(reply.scan.distance_mm, expected.distance_mm);
      EXPECT_EQ(reply.scan.intensity, expected.intensity);
      EXPECT_EQ(host_ns, expected.receive_ns);
    }
  }
  EXPECT_TRUE(reader.error().empty()) << reader.error();
  EXPECT_EQ(parser.counters().drops(), 0u);
  EXPECT_EQ(scans, result.scans);
  ASSERT_GE(kinds.size(), 3u);  // the handshake's answers come first
  EXPECT_EQ(kinds[0], scip::ReplyKind::kVersion);
  EXPECT_EQ(kinds[1], scip::ReplyKind::kParameters);
  EXPECT_EQ(kinds[2], scip::ReplyKind::kStatus);

  // Ground truth, scan by scan, aligned with the replies.
  HokuyoTruthReader truth(dir);
  EXPECT_EQ(truth.scans(), result.scans);
  EXPECT_EQ(truth.steps_per_scan(), 1081u);
  Utm30lxRenderer third(world, scene.hokuyo, kStartNs, 5);
  HokuyoScanTruth t;
  std::uint64_t n = 0;
  const std::uint32_t person = world.people()[0].id;
  while (truth.next(t)) {
    third.render(expected);
    EXPECT_EQ(t.index, n);
    EXPECT_EQ(t.timestamp_ms, expected.timestamp_ms);
    EXPECT_EQ(t.stamp_ns, expected.stamp_ns);
    ASSERT_EQ(t.steps.size(), 1081u);
    for (std::size_t k = 0; k < 1081; ++k) {
      ASSERT_EQ(t.steps[k].object_id, expected.hits[k].object_id);
      ASSERT_EQ(t.steps[k].part, expected.hits[k].part);
    }
    ASSERT_EQ(t.legs.size(), 2u) << "scan " << n;
    for (const LegTruth& leg : t.legs) {
      EXPECT_EQ(leg.person, person);
      EXPECT_EQ(leg.activity, Activity::kStanding);
      EXPECT_GE(leg.returns, 6u);
      // One segment per leg (a rare dropout of a dark target may split it).
      ASSERT_FALSE(leg.steps.empty());
      EXPECT_LE(leg.steps.back()[1] - leg.steps.front()[0], 10);
      EXPECT_EQ(leg.side == Side::kLeft, leg.steps.front()[0] > 540);
      EXPECT_NEAR(leg.world.x_m, 3.0, 0.02);
      EXPECT_NEAR(leg.world.y_m, leg.side == Side::kLeft ? 0.085 : -0.085, 0.005);
      EXPECT_NEAR(leg.sensor.x_m, 2.75, 0.02);
    }
    ++n;
  }
  EXPECT_TRUE(truth.error().empty()) << truth.error();
  EXPECT_EQ(n, result.scans);
}

TEST(HokuyoRecordingTest, TruncatedHitsFileIsAClearError) {
  const Scene scene = parse_scene(kStandingYaml, "legs.yaml");
  const std::string dir = ::testing::TempDir() + "/motl_hokuyo_trunc";
  const RecordingResult result = record(dir, scene, kStandingYaml, 5, 100);
  ASSERT_GE(result.scans, 3u);
  const std::string hits = dir + "/hokuyo_hits.bin";
  std::filesystem::resize_file(hits, std::filesystem::file_size(hits) - 10);
  HokuyoTruthReader truth(dir);
  HokuyoScanTruth t;
  std::uint64_t n = 0;
  while (truth.next(t)) ++n;
  EXPECT_EQ(n, result.scans - 1);
  EXPECT_NE(truth.error().find("truncated"), std::string::npos) << truth.error();
  std::ofstream(dir + "/hokuyo_hits.bin", std::ios::binary | std::ios::trunc) << "MOTLHITS";
  EXPECT_THROW(HokuyoTruthReader{dir}, std::runtime_error);
}

}  // namespace
}  // namespace motl::sim
