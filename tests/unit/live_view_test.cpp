// The live view: frames built from the tracker and detections, their JSON, and the status
// server's /live stream on real TCP sockets: every viewer gets frames, a viewer that does not
// read loses frames for itself (counted) while the others get every one, a stuck viewer is cut
// at its write deadline, a viewer that leaves is noticed, and viewers beyond the cap get 503.

#include "motl/daemon/live_view.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "motl/daemon/status_server.hpp"
#include "loopback_client.hpp"

namespace motl::daemon {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

bool poll_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return condition();
}

Tracker tracker_with_track(const Odometry* odometry) {
  TrackerOptions options;
  Tracker tracker(options);
  // A person walking along x at 1 m/s, seen by the 3D detector at 10 Hz: a track is born. The
  // robot stands still at the odometry's pose.
  for (int i = 0; i < 20; ++i) {
    DetectionFrame frame;
    frame.detector = DetectorId::kLidar3d;
    frame.stamp_ns = 1'000'000'000 + i * 100'000'000LL;
    if (odometry != nullptr) {
      Odometry o = *odometry;
      o.stamp_ns = frame.stamp_ns + 50'000'000;
      if (i == 0) {
        Odometry first = *odometry;
        first.stamp_ns = frame.stamp_ns - 50'000'000;
        tracker.add_odometry(first);
      }
      tracker.add_odometry(o);
    }
    Detection d;
    d.detector = DetectorId::kLidar3d;
    d.stamp_ns = frame.stamp_ns;
    d.position_m = Eigen::Vector2d(2.0 + 0.1 * i, 1.0);
    d.cluster_id = static_cast<std::uint64_t>(i + 1);
    frame.detections.push_back(d);
    tracker.process(frame);
  }
  return tracker;
}

TEST(DecimatePointsTest, KeepsAtMostTheCapMovesIntoTheRobotFrameAndSkipsNonFinitePoints) {
  std::vector<LidarPoint> points(10000);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].x_m = static_cast<float>(i) * 0.001f;
    points[i].y_m = 1.0f;
    points[i].z_m = -0.5f;
  }
  points[0].x_m = std::numeric_limits<float>::quiet_NaN();
  Eigen::Isometry3f mount = Eigen::Isometry3f::Identity();
  mount.translate(Eigen::Vector3f(0.1f, 0.0f, 0.8f));
  const std::vector<ViewPoint> kept = decimate_points(points, 1000, mount);
  EXPECT_LE(kept.size(), 1000u);
  EXPECT_GE(kept.size(), 990u);  // evenly spaced, the first one (NaN) skipped
  for (const ViewPoint& p : kept) {
    EXPECT_NEAR(p.z_m, 0.3f, 1e-5f);  // 0.8 m mount - 0.5 m
    EXPECT_NEAR(p.y_m, 1.0f, 1e-5f);
    EXPECT_TRUE(std::isfinite(p.x_m));
  }
  EXPECT_TRUE(decimate_points(points, 0, mount).empty());
  EXPECT_TRUE(decimate_points({}, 100, mount).empty());
}

TEST(ViewFrameBuilderTest, MovesPointsAndDetectionsIntoTheOdomFrameAndDrawsTracksWithTrails) {
  Odometry odometry;
  odometry.stamp_ns = 500'000'000;
  odometry.x_m = 10.0;  // robot at (10, -5) facing +y
  odometry.y_m = -5.0;
  odometry.yaw_rad = 3.14159265358979323846 / 2;
  const Tracker tracker = tracker_with_track(&odometry);
  ASSERT_TRUE(tracker.uses_odometry());
  ASSERT_FALSE(tracker.tracks().empty());
  ViewFrameBuilderOptions options;
  options.trail_points = 5;
  options.trajectories_kept = 2;
  ViewFrameBuilder builder({{"vlp16", 0, 0, 0, 6.3f, 100}}, options);
  builder.set_points({{1.0f, 0.0f, 1.2f}});
  DetectionFrame legs;
  legs.detector = DetectorId::kLegs2d;
  Detection leg;
  leg.detector = DetectorId::kLegs2d;
  leg.position_m = Eigen::Vector2d(2.0, 0.0);
  legs.detections = {leg};
  builder.add_detections(legs);
  std::vector<TrajectoryDiagnostics> ended(3);
  for (std::size_t i = 0; i < ended.size(); ++i) ended[i].track_id = 100 + i;
  builder.add_trajectories(ended);

  const ViewFrame f = builder.build(tracker, 4);
  EXPECT_EQ(f.seq, 1u);
  EXPECT_EQ(f.model_iteration, 4);
  EXPECT_TRUE(f.odometry);
  ASSERT_EQ(f.points.size(), 1u);
  // (1, 0) in the robot frame is (10, -4) in odom with the robot facing +y.
  EXPECT_NEAR(f.points[0].x_m, 10.0f, 1e-4f);
  EXPECT_NEAR(f.points[0].y_m, -4.0f, 1e-4f);
  EXPECT_NEAR(f.points[0].z_m, 1.2f, 1e-6f);
  ASSERT_EQ(f.detections.size(), 1u);
  EXPECT_EQ(f.detections[0].detector, DetectorId::kLegs2d);
  EXPECT_NEAR(f.detections[0].x_m, 10.0f, 1e-4f);
  EXPECT_NEAR(f.detections[0].y_m, -3.0f, 1e-4f);
  ASSERT_EQ(f.tracks.size(), tracker.tracks().size());
  const Track& t = tracker.tracks().front();
  EXPECT_EQ(f.tracks[0].id, t.id);
  EXPECT_NEAR(f.tracks[0].x_m, t.state.x(0), 1e-4);
  EXPECT_NEAR(f.tracks[0].y_m, t.state.x(2), 1e-4);
  EXPECT_EQ(f.tracks[0].trail.size(), 2 * std::min<std::size_t>(5, t.history.size()));
  EXPECT_EQ(f.tracks[0].seen_by[0], t.updates_by_detector[0]);
  // The newest two decisions, oldest first.
  ASSERT_EQ(f.trajectories.size(), 2u);
  EXPECT_EQ(f.trajectories[0].track_id, 101u);
  EXPECT_EQ(f.trajectories[1].track_id, 102u);
  EXPECT_EQ(builder.build(tracker, 4).seq, 2u);
}

TEST(ViewFrameJsonTest, IsOneLineWithEveryPartAndNullForMissingProbabilities) {
  ViewFrame f;
  f.seq = 7;
  f.stamp_ns = 123;
  f.points = {{1.234f, -2.0f, 0.5f}};
  f.clusters = {{9, 1.0f, 2.0f, 0.5f, 0.4f, 1.7f, 0.8765}};
  f.detections = {{DetectorId::kUpperBodyRgbd, 3.0f, 4.0f, -1.0}};
  ViewTrack track;
  track.id = 3;
  track.trail = {1.0f, 2.0f, 1.5f, 2.5f};
  f.tracks = {track};
  ViewTrajectory trajectory;
  trajectory.track_id = 3;
  trajectory.decision = TrajectoryDecision::kHuman;
  trajectory.reason = DecisionReason::kProbability;
  trajectory.probability = std::numeric_limits<double>::quiet_NaN();
  f.trajectories = {trajectory};
  f.has_truth = true;
  f.truth = {{5, 1.0f, 1.0f}};
  const std::string text = view_frame_json(f);
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const json doc = json::parse(text);
  EXPECT_EQ(doc["type"], "view");
  EXPECT_EQ(doc["seq"], 7);
  EXPECT_EQ(doc["points_cm"], json({123, -200, 50}));
  EXPECT_DOUBLE_EQ(doc["clusters"][0]["p"].get<double>(), 0.877);
  EXPECT_DOUBLE_EQ(doc["clusters"][0]["h"].get<double>(), 1.7);
  EXPECT_EQ(doc["detections"][0]["detector"], "upper_body_rgbd");
  EXPECT_TRUE(doc["detections"][0]["p"].is_null());
  EXPECT_EQ(doc["tracks"][0]["trail"], json({100, 200, 150, 250}));
  EXPECT_EQ(doc["trajectories"][0]["decision"], "human");
  EXPECT_TRUE(doc["trajectories"][0]["probability"].is_null());
  EXPECT_EQ(doc["truth"][0]["id"], 5);
  f.has_truth = false;
  EXPECT_FALSE(json::parse(view_frame_json(f)).contains("truth"));
}

TEST(ViewPageTest, IsServedWholeAndNeedsNothingFromElsewhere) {
  const StatusServer::Endpoint page = view_page_endpoint();
  EXPECT_EQ(page.content_type.rfind("text/html", 0), 0u);
  const std::string html = page.handler();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_NE(html.find("EventSource(\"/live\")"), std::string::npos);
  // Offline robots: no script, style or font from another host.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\""), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// /live on real sockets.

int open_stream(std::uint16_t port, int rcvbuf = 0) {
  const int fd = test::connect_to(port, rcvbuf);
  if (fd < 0) return -1;
  const std::string request = "GET /live HTTP/1.1\r\nHost: x\r\nAccept: text/event-stream\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  return fd;
}

// Reads what has arrived (waiting up to the socket's timeout for the first bytes).
std::string read_some(int fd) {
  char buffer[65536];
  const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
  return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

ViewFrame frame_with_points(std::size_t points) {
  ViewFrame f;
  f.points.assign(points, ViewPoint{12.345f, -6.789f, 1.0f});
  return f;
}

class LiveStreamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusServerOptions options;
    options.port = 0;
    options.feed = &feed_;
    options.max_viewers = 3;
    options.max_connections = 8;
    options.stream_write_timeout = 1500ms;
    server_ = std::make_unique<StatusServer>(options, [] { return std::string("{}"); });
    server_->start();
  }
  void TearDown() override { server_->stop(); }

  LiveFeed feed_;
  std::unique_ptr<StatusServer> server_;
};

TEST_F(LiveStreamTest, EveryViewerGetsTheFramesAndLeavingIsNoticed) {
  EXPECT_FALSE(feed_.wanted());
  const int a = open_stream(server_->port()), b = open_stream(server_->port());
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_TRUE(poll_until([&] { return feed_.viewers() == 2; }));
  EXPECT_TRUE(feed_.wanted());
  std::string got_a = read_some(a);
  EXPECT_EQ(got_a.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << got_a;
  EXPECT_NE(got_a.find("Content-Type: text/event-stream"), std::string::npos);
  read_some(b);
  for (int i = 0; i < 5; ++i) {
    feed_.publish(frame_with_points(10));
    // One at a time: each is written before the next comes, so none waits or is replaced.
    ASSERT_TRUE(poll_until([&] { return server_->stats().frames_sent == 2u * (i + 1); }));
  }
  std::string rest_a, rest_b;
  ASSERT_TRUE(poll_until([&] {
    rest_a += read_some(a);
    return count_of(got_a + rest_a, "data: {") == 5;
  }));
  ASSERT_TRUE(poll_until([&] {
    rest_b += read_some(b);
    return count_of(rest_b, "data: {") == 5;
  }));
  // Each event is one line of the frame's JSON.
  const std::string all = got_a + rest_a;
  const std::size_t first = all.find("data: ") + 6;
  EXPECT_EQ(json::parse(all.substr(first, all.find('\n', first) - first))["type"], "view");
  EXPECT_EQ(server_->stats().frames_dropped, 0u);
  EXPECT_EQ(feed_.published(), 5u);

  ::close(a);
  ASSERT_TRUE(poll_until([&] { return feed_.viewers() == 1; }));  // noticed with no frame sent
  ::close(b);
  ASSERT_TRUE(poll_until([&] { return feed_.viewers() == 0; }));
  EXPECT_FALSE(feed_.wanted());
  EXPECT_EQ(server_->stats().viewers_total, 2u);
}

TEST_F(LiveStreamTest, ASlowViewerDropsFramesForItselfOnlyAndAStuckOneIsCut) {
  const int slow = open_stream(server_->port(), 4096), fast = open_stream(server_->port());
  ASSERT_GE(slow, 0);
  ASSERT_GE(fast, 0);
  ASSERT_TRUE(poll_until([&] { return feed_.viewers() == 2; }));
  // The fast viewer reads everything on its own thread; the slow one reads nothing.
  std::atomic<bool> reading{true};
  std::atomic<std::size_t> fast_events{0};
  std::thread reader([&] {
    std::string bytes;
    std::size_t scanned = 0, events = 0;
    while (reading) {
      bytes += read_some(fast);
      // A whole event: its end (the JSON has no newline; an event ends with a blank line).
      for (std::size_t at = bytes.find("}\n\n", scanned); at != std::string::npos; at = bytes.find("}\n\n", at + 1)) {
        ++events;
        scanned = at + 1;
      }
      if (bytes.size() > scanned + 8) {  // keep only what a split marker could need
        bytes.erase(0, bytes.size() - 8);
        scanned = 0;
      }
      fast_events = events;
    }
  });
  // 200 frames of ~280 KB JSON each, far more than the slow viewer's socket buffers hold, each
  // published once the fast viewer has the one before (as the pipeline's frames come at the
  // revolution rate): the fast viewer gets every one.
  const int frames = 200;
  for (int i = 0; i < frames; ++i) {
    feed_.publish(frame_with_points(20000));
    ASSERT_TRUE(poll_until([&] { return fast_events == static_cast<std::size_t>(i + 1); }, 30s))
        << fast_events << " events after " << i + 1 << " frames; offered " << server_->stats().frames_offered
        << " sent " << server_->stats().frames_sent << " dropped " << server_->stats().frames_dropped;
  }
  // It never reads: its write does not finish, and it is cut at the deadline.
  EXPECT_TRUE(poll_until([&] { return server_->stats().viewers_cut == 1; }, 20s));
  EXPECT_TRUE(poll_until([&] { return feed_.viewers() == 1; }));
  // The fast viewer's last write completes (its handler runs) a moment after its bytes arrive.
  const auto all = static_cast<std::uint64_t>(frames);
  EXPECT_TRUE(poll_until([&] {
    const StatusServerStats now = server_->stats();
    return now.frames_sent >= all && now.frames_sent + now.frames_dropped + 2 >= now.frames_offered;
  }));
  const StatusServerStats s = server_->stats();
  EXPECT_GT(s.frames_dropped, 0u);
  // Accounting for the slow viewer: every frame offered to it was written, replaced (dropped),
  // or was one of the at most two (being written, waiting) it held when it was cut.
  ASSERT_GE(s.frames_offered, all);
  ASSERT_GE(s.frames_sent, all);
  const std::uint64_t slow_offered = s.frames_offered - all, slow_sent = s.frames_sent - all;
  EXPECT_LE(slow_sent + s.frames_dropped, slow_offered);
  EXPECT_GE(slow_sent + s.frames_dropped + 2, slow_offered);
  reading = false;
  ::shutdown(fast, SHUT_RDWR);
  reader.join();
  ::close(fast);
  ::close(slow);
}

TEST_F(LiveStreamTest, ViewersBeyondTheCapAreAnswered503) {
  std::vector<int> fds;
  for (int i = 0; i < 3; ++i) fds.push_back(open_stream(server_->port()));
  ASSERT_TRUE(poll_until([&] { return feed_.viewers() == 3; }));
  const int extra = open_stream(server_->port());
  ASSERT_GE(extra, 0);
  const std::string answer = read_some(extra);
  EXPECT_EQ(answer.rfind("HTTP/1.1 503", 0), 0u) << answer;
  ::close(extra);
  for (int fd : fds) ::close(fd);
  EXPECT_TRUE(poll_until([&] { return feed_.viewers() == 0; }));
}

TEST(LiveFeedTest, PublishingWithoutAServerOrAfterItStoppedIsHarmless) {
  LiveFeed feed;
  feed.publish(ViewFrame{});
  EXPECT_EQ(feed.published(), 0u);
  StatusServerOptions options;
  options.feed = &feed;
  {
    StatusServer server(options, [] { return std::string("{}"); });
    server.start();
    feed.publish(ViewFrame{});
    EXPECT_EQ(feed.published(), 1u);
    server.stop();
  }
  feed.publish(ViewFrame{});
  EXPECT_EQ(feed.published(), 1u);
  EXPECT_FALSE(feed.wanted());
}

TEST(StatusServerQueryTest, AnEndpointSeesTheQueryAndCanAnswer404) {
  StatusServerOptions options;
  StatusServer::Endpoints endpoints;
  endpoints["/frame"] = {"application/json", nullptr, [](std::string_view query) -> std::string {
                           if (query != "i=1") throw std::out_of_range("no such frame");
                           return "{\"i\":1}";
                         }};
  StatusServer server(options, [] { return std::string("{}"); }, endpoints);
  server.start();
  auto get = [&](const std::string& target) {
    return test::exchange(server.port(), "GET " + target + " HTTP/1.1\r\nHost: x\r\n\r\n");
  };
  const std::string found = get("/frame?i=1");
  EXPECT_EQ(found.rfind("HTTP/1.1 200", 0), 0u) << found;
  EXPECT_NE(found.find("{\"i\":1}"), std::string::npos);
  EXPECT_EQ(get("/frame?i=2").rfind("HTTP/1.1 404", 0), 0u);
  // Without a feed there is no /live.
  EXPECT_EQ(get("/live").rfind("HTTP/1.1 404", 0), 0u);
  server.stop();
}

}  // namespace
}  // namespace motl::daemon
