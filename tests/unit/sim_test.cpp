// Simulator: scene parsing errors, determinism, articulated people, VLP-16 round trip through the
// driver's decoder, and truth/hits consistency.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "motl/drivers/vlp16_packet.hpp"
#include "motl/sim/hits_file.hpp"
#include "motl/sim/recording.hpp"
#include "motl/sim/scene.hpp"
#include "motl/sim/utm30lx_renderer.hpp"
#include "motl/sim/vlp16_renderer.hpp"
#include "motl/sim/world.hpp"

namespace motl::sim {
namespace {

const std::string kScenes = std::string(MOTL_SOURCE_DIR) + "/config/scenes/";
constexpr TimeNs kStartNs = 1767268800LL * kNsPerS;  // 2026-01-01T12:00:00Z

std::string error_of(const std::string& yaml) {
  try {
    parse_scene(yaml, "test.yaml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneParserTest, ShippedScenesParse) {
  const Scene atrium = load_scene_file(kScenes + "atrium.yaml");
  EXPECT_EQ(atrium.name, "atrium");
  EXPECT_GT(atrium.statics.size(), 20u);
  EXPECT_FALSE(atrium.movers.empty());
  const Scene empty = load_scene_file(kScenes + "empty.yaml");
  EXPECT_EQ(empty.statics.size(), 4u);
}

// Every scene in config/scenes/ parses, and a few seconds of it render with people in view of both
// sensors (the evaluation trains on one scene and tests on another, README "Evaluation").
TEST(SceneParserTest, EveryShippedSceneRendersPeopleForBothSensors) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  for (const char* required : {"atrium", "hall", "corridor", "empty"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Scene scene = load_scene_file(kScenes + name + ".yaml");
    EXPECT_EQ(scene.name, name);
    const World world(scene, 3, 30.0);
    Vlp16Renderer vlp16(world, scene.vlp16, kStartNs, 3);
    std::map<std::uint32_t, std::uint32_t> person_returns;
    RenderedPacket packet;
    for (int i = 0; i < 3 * 754; ++i) {  // 3 s
      vlp16.render(packet);
      for (const EmittedPoint& e : packet.points) {
        if (e.object_class == ObjectClass::kPerson) ++person_returns[e.object_id];
      }
    }
    std::size_t hokuyo_person_steps = 0;
    if (scene.hokuyo.enabled) {
      Utm30lxRenderer hokuyo(world, scene.hokuyo, kStartNs, 3);
      RenderedScan scan;
      for (int i = 0; i < 120; ++i) {  // 3 s
        hokuyo.render(scan);
        for (const StepHit& h : scan.hits) hokuyo_person_steps += h.object_class == ObjectClass::kPerson;
      }
    }
    if (world.people().empty()) continue;  // the test room
    std::size_t seen = 0;
    for (const auto& [id, n] : person_returns) seen += n >= 50;  // 50 returns in 30 revolutions
    EXPECT_GE(seen, 3u);
    EXPECT_TRUE(scene.hokuyo.enabled);
    EXPECT_GT(hokuyo_person_steps, 100u);
  }
  // The two scenes of other kinds than the atrium: seating rows, and a corridor with a bench.
  const Scene hall = load_scene_file(kScenes + "hall.yaml");
  EXPECT_GE(std::count_if(hall.statics.begin(), hall.statics.end(),
                          [](const StaticSpec& s) { return s.kind == StaticKind::kBench; }),
            12);
  const Scene corridor = load_scene_file(kScenes + "corridor.yaml");
  EXPECT_GE(std::count_if(corridor.statics.begin(), corridor.statics.end(),
                          [](const StaticSpec& s) { return s.kind == StaticKind::kBench; }),
            1);
  EXPECT_FALSE(corridor.movers.empty());
}

TEST(SceneParserTest, UnknownKeyNamesPathAndLine) {
  const std::string e = error_of(
      "name: t\nstatics:\n  - {type: pillar, at: [1, 2]}\n  - {type: pillar, at: [1, 2], raduis_m: 1}\n");
  EXPECT_NE(e.find("test.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("statics[1].raduis_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(SceneParserTest, BadValuesAreReportedNotCrashed) {
  EXPECT_NE(error_of("vlp16:\n  rpm: 2000\n").find("vlp16.rpm: value 2000 out of range"), std::string::npos);
  EXPECT_NE(error_of("vlp16:\n  rpm: fast\n").find("expected a number, got 'fast'"), std::string::npos);
  EXPECT_NE(error_of("statics:\n  - {type: sofa, at: [0, 0]}\n").find("statics[0].type"), std::string::npos);
  EXPECT_NE(error_of("robot:\n  path: [[0, 0], [1]]\n").find("robot.path[1]"), std::string::npos);
  EXPECT_NE(error_of("people:\n  - start: [0, 0]\n    plan:\n      - {stand: 3, walk: [[1, 1]]}\n")
                .find("people[0].plan[0]"),
            std::string::npos);
  EXPECT_NE(error_of("a: [1, 2\n").find("test.yaml:"), std::string::npos);
  EXPECT_NE(error_of("").find("empty scene"), std::string::npos);
  EXPECT_NE(error_of("- 1\n- 2\n").find("expected a map"), std::string::npos);
}

TEST(SceneParserTest, UnknownSeatIsAnError) {
  const Scene s = parse_scene("people:\n  - start: [0, 0]\n    plan:\n      - {sit: nowhere, for_s: 5}\n", "t");
  EXPECT_THROW(World(s, 1, 10.0), SceneError);
}

Scene walker_scene() {
  return parse_scene(
      "name: walker\n"
      "statics:\n"
      "  - {type: bench, name: b, at: [0, 6], yaw_deg: -90, seats: 3}\n"
      "people:\n"
      "  - start: [-5, 3]\n"
      "    body: {height_m: 1.8}\n"
      "    plan:\n"
      "      - walk: [[5, 3]]\n"
      "      - sit: b/1\n"
      "        for_s: 100\n",
      "walker.yaml");
}

TEST(PeopleTest, LegsSwingWithTheGait) {
  const World world(walker_scene(), 7, 100.0);
  ASSERT_EQ(world.people().size(), 1u);
  // Foot (end of the left shank) positions relative to the body along the walk.
  auto left_foot_x = [&](double t) {
    std::vector<Primitive> prims;
    world.pose_person(0, t, prims);
    const Placement pl = world.person_placement(0, t);
    EXPECT_EQ(pl.activity, Activity::kWalking);
    // Primitives 2..3 are the left thigh and shank (see body_model.cpp).
    return prims[3].b.x() - pl.position.x_m;
  };
  double lo = 1e9;
  double hi = -1e9;
  for (double t = 0.5; t < 5.0; t += 0.05) {
    lo = std::min(lo, left_foot_x(t));
    hi = std::max(hi, left_foot_x(t));
  }
  EXPECT_GT(hi - lo, 0.4) << "the foot swings back and forth by a stride";
  EXPECT_GT(hi, 0.15);
  EXPECT_LT(lo, -0.15);
}

TEST(PeopleTest, SitsOnTheNamedSeatWithBentLegs) {
  const World world(walker_scene(), 7, 200.0);
  const Placement pl = world.person_placement(0, 60.0);
  ASSERT_EQ(pl.activity, Activity::kSitting);
  const Seat& seat = world.seats()[static_cast<std::size_t>(pl.seat)];
  EXPECT_EQ(seat.owner, "b");
  EXPECT_NEAR(pl.position.x_m, seat.position.x_m, 1e-9);
  const OrientedBox sitting = world.person_box(0, 60.0);
  const OrientedBox walking = world.person_box(0, 1.0);
  EXPECT_LT(sitting.size.z(), walking.size.z() - 0.3);  // lower torso
  EXPECT_GT(sitting.size.x(), 0.5);                     // thighs forward
}

TEST(RayCasterTest, FloorWallAndPersonAreHit) {
  const World world(walker_scene(), 7, 100.0);
  RayCaster caster(world);
  Pose3 sensor;
  sensor.translation = Vec3(0, 0, 0.85);
  caster.prepare(0.0, sensor, 0.0, kPi);
  const Hit floor = caster.cast(sensor.translation, Vec3(std::cos(0.3), 0, -std::sin(0.3)), 100.0);
  EXPECT_EQ(floor.object_class, ObjectClass::kFloor);
  EXPECT_NEAR(floor.range_m, 0.85 / std::sin(0.3), 1e-9);
  const Hit bench = caster.cast(sensor.translation, Vec3(0, 1, 0) .normalized(), 100.0);
  EXPECT_EQ(bench.object_class, ObjectClass::kFurniture);
  // At t = 5 s the walker is near (1.5, 3): aim at the torso.
  caster.prepare(5.0, sensor, 0.0, kPi);
  const Placement pl = world.person_placement(0, 5.0);
  const Vec3 target(pl.position.x_m, pl.position.y_m, 1.2);
  const Hit person = caster.cast(sensor.translation, (target - sensor.translation).normalized(), 100.0);
  EXPECT_EQ(person.object_class, ObjectClass::kPerson);
  EXPECT_EQ(person.object_id, world.people()[0].id);
}

struct Rendered {
  std::vector<std::array<std::uint8_t, vlp16::kDataPacketBytes>> bytes;
  std::size_t points = 0;
};

Rendered render(const Scene& scene, std::uint64_t seed, int packets) {
  const World world(scene, seed, 60.0);
  Vlp16Renderer r(world, scene.vlp16, kStartNs, seed);
  Rendered out;
  RenderedPacket p;
  for (int i = 0; i < packets; ++i) {
    r.render(p);
    out.bytes.push_back(p.bytes);
    out.points += p.points.size();
  }
  return out;
}

TEST(Vlp16RendererTest, SameSeedSameBytesOtherSeedDiffers) {
  const Scene atrium = load_scene_file(kScenes + "atrium.yaml");
  const Rendered a = render(atrium, 3, 300);
  const Rendered b = render(atrium, 3, 300);
  const Rendered c = render(atrium, 4, 300);
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_NE(a.bytes, c.bytes);
  EXPECT_GT(a.points, 300u * 300u);
}

TEST(Vlp16RendererTest, TimingAndAzimuthFollowTheManual) {
  Scene s = load_scene_file(kScenes + "empty.yaml");
  const World world(s, 1, 10.0);
  Vlp16Renderer r(world, s.vlp16, kStartNs, 1);
  EXPECT_EQ(r.packet_period_ns(), 1327104);  // 24 sequences × 55.296 µs
  RenderedPacket p;
  r.render(p);
  r.render(p);
  EXPECT_EQ(p.stamp_ns, kStartNs + 1327104);
  EXPECT_EQ(p.packet.timestamp_us, 1327u);  // µs past the hour, truncated
  // 600 rpm: 0.0036°/µs, block gap 110.592 µs ≈ 0.398°.
  const double gap_cdeg = (p.packet.azimuth_cdeg[11] - p.packet.azimuth_cdeg[0]) / 11.0;
  EXPECT_NEAR(gap_cdeg, 39.81, 0.02);
  EXPECT_NEAR(p.packet.azimuth_cdeg[0], 0.36 * 1327.104 * 100 / 100, 1.0);
  // Every downward ray hits the floor or a wall; upper lasers pass over the 3 m walls at range.
  EXPECT_GT(p.points.size(), 300u);
  EXPECT_LT(p.points.size(), 384u);
}

// The lead's round trip: decode the bytes with the driver and compare with the emitted points.
void expect_round_trip(const Scene& scene, int packets) {
  const World world(scene, 5, 60.0);
  Vlp16Renderer r(world, scene.vlp16, kStartNs, 5);
  const vlp16::LaserTable& table = *vlp16::laser_table(vlp16::kProductVlp16);
  RenderedPacket p;
  vlp16::DataPacket decoded;
  vlp16::UnpackedPacket unpacked;
  std::size_t compared = 0;
  for (int i = 0; i < packets; ++i) {
    r.render(p);
    ASSERT_EQ(vlp16::decode_data_packet(p.bytes.data(), p.bytes.size(), decoded), vlp16::DecodeError::kNone);
    // The decoder stamps from the µs field; hand it the exact time to compare stamps.
    vlp16::unpack(decoded, table, p.stamp_ns - (p.stamp_ns % kNsPerUs), unpacked);
    ASSERT_EQ(unpacked.points.size(), p.points.size()) << "packet " << i;
    for (std::size_t k = 0; k < p.points.size(); ++k) {
      const LidarPoint& d = unpacked.points[k];
      const EmittedPoint& e = p.points[k];
      ASSERT_EQ(d.laser, e.laser);
      EXPECT_NEAR(d.distance_m, e.distance_m, 0.002);
      double daz = std::abs(d.azimuth_deg - e.azimuth_deg);
      daz = std::min(daz, 360.0 - daz);
      EXPECT_LT(daz, 0.01) << "packet " << i << " point " << k;
      // Position error: range quantisation plus the azimuth error at this range (float32 too).
      const double tol = 0.002 + e.distance_m * 0.01 * kDegToRad + 1e-5 * e.distance_m;
      EXPECT_NEAR(d.x_m, e.x_m, tol);
      EXPECT_NEAR(d.y_m, e.y_m, tol);
      EXPECT_NEAR(d.z_m, e.z_m, 0.002 + 1e-5 * e.distance_m);
      EXPECT_LE(std::llabs(d.stamp_ns - e.stamp_ns), 1000);
      EXPECT_EQ(d.intensity, e.reflectivity);
      ++compared;
    }
  }
  EXPECT_GT(compared, static_cast<std::size_t>(packets) * 150);  // dual packets hold 192 firings
}

TEST(Vlp16RendererTest, DecodedPointsEqualEmittedPoints) {
  expect_round_trip(load_scene_file(kScenes + "atrium.yaml"), 800);  // > one turn, across 0°
}

TEST(Vlp16RendererTest, RoundTripAtOtherSpeedsAndDualMode) {
  Scene s = load_scene_file(kScenes + "atrium.yaml");
  s.vlp16.rpm = 1200;
  expect_round_trip(s, 300);
  s.vlp16.rpm = 300;
  s.vlp16.dual_return = true;
  expect_round_trip(s, 300);
}

TEST(Vlp16RendererTest, PositionPacketsCarryGprmc) {
  const Scene s = load_scene_file(kScenes + "empty.yaml");
  const World world(s, 1, 10.0);
  Vlp16Renderer r(world, s.vlp16, kStartNs, 1);
  RenderedPacket p;
  int positions = 0;
  for (int i = 0; i < 28; ++i) {
    r.render(p);
    if (!p.has_position) continue;
    ++positions;
    vlp16::PositionPacket pos;
    ASSERT_EQ(vlp16::decode_position_packet(p.position_bytes.data(), p.position_bytes.size(), pos),
              vlp16::DecodeError::kNone);
    EXPECT_EQ(pos.pps_status, 2);
    EXPECT_EQ(pos.timestamp_us, p.packet.timestamp_us);
    ASSERT_TRUE(pos.gprmc.has_value());
    EXPECT_EQ(pos.gprmc->hour, 12);
  }
  EXPECT_EQ(positions, 2);
}

TEST(RecordingTest, TruthHitCountsEqualHitsFile) {
  const std::string dir = ::testing::TempDir() + "/motl_sim_recording";
  std::filesystem::remove_all(dir);
  const std::string path = kScenes + "atrium.yaml";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const Scene scene = parse_scene(text.str(), path);
  const World world(scene, 2, 70.0);
  Vlp16Renderer r(world, scene.vlp16, kStartNs, 2);
  std::uint64_t person_returns = 0;
  {
    RecordingWriter writer(dir, world, r, RecordingInfo{path, text.str(), 2, 2.0, kStartNs});
    RenderedPacket p;
    for (int i = 0; i < 1508; ++i) {  // 2 s
      r.render(p);
      for (const EmittedPoint& e : p.points) person_returns += e.object_class == ObjectClass::kPerson;
      writer.add(p);
    }
    writer.finish();
  }
  // Hits per person object from the hits file.
  std::map<std::uint16_t, std::uint64_t> hits;
  std::uint64_t records = 0;
  const auto packets = read_hits_file(dir + "/vlp16_hits.bin");
  ASSERT_EQ(packets.size(), 1508u);
  for (const HitsPacket& hp : packets) {
    for (const HitRecord& h : hp.records) {
      ++records;
      if (h.object_class == ObjectClass::kPerson) ++hits[h.object_id];
    }
  }
  EXPECT_GT(records, 1508u * 300u);
  // Sum the per-revolution "points" of people in truth.jsonl (a tiny scan, not a JSON parser:
  // every person entry is {"id":N,"class":"person",...,"points":M,...}).
  std::map<std::uint16_t, std::uint64_t> truth;
  std::ifstream tj(dir + "/truth.jsonl");
  std::string line;
  int revolutions = 0;
  while (std::getline(tj, line)) {
    if (line.rfind("{\"revolution\":", 0) != 0) continue;  // Hokuyo scan lines
    ++revolutions;
    std::size_t at = 0;
    while ((at = line.find("{\"id\":", at)) != std::string::npos) {
      const auto id = static_cast<std::uint16_t>(std::stoul(line.substr(at + 6)));
      const std::size_t cls = line.find("\"class\":\"", at) + 9;
      const std::size_t pts = line.find("\"points\":", at) + 9;
      if (line.compare(cls, 6, "person") == 0) truth[id] += std::stoul(line.substr(pts));
      at = pts;
    }
  }
  EXPECT_EQ(revolutions, 21);  // a half turn, 19 full turns and the rest
  EXPECT_EQ(truth, hits);
  std::uint64_t sum = 0;
  for (const auto& [id, n] : hits) sum += n;
  EXPECT_EQ(sum, person_returns);
  EXPECT_GT(sum, 1000u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/manifest.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/vlp16.pcap"));
}

TEST(RecordingTest, UtcParsing) {
  TimeNs t = 0;
  ASSERT_TRUE(parse_utc("2026-01-01T12:00:00Z", t));
  EXPECT_EQ(t, kStartNs);
  EXPECT_EQ(format_utc(t), "2026-01-01T12:00:00Z");
  EXPECT_FALSE(parse_utc("2026-01-01 12:00", t));
}

}  // namespace
}  // namespace motl::sim
