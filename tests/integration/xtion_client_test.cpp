// xtion::Client, OniWriter and OniReader against the real libOpenNI2 with MOTL's driver plugin
// (the build tree's OpenNI2 runtime, motl_use_openni2) and the simulated Xtion's server:
// enumeration, streaming, unplug and replug, malformed frames, .oni round trips. Waits are bounded
// by generous deadlines and poll the state; nothing asserts on wall-clock durations.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <OpenNI.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "motl/drivers/oni_file.hpp"
#include "motl/drivers/xtion_client.hpp"
#include "motl/sim/xtion_oni_writer.hpp"
#include "motl/sim/xtion_server.hpp"

namespace motl {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using sim::XtionFault;
using sim::XtionServer;
using sim::XtionServerOptions;
using xtion::ClientState;
using xtion::Disconnect;
using xtion::Refusal;

constexpr auto kDeadline = std::chrono::seconds(30);  // for things that take well under a second
constexpr auto kFramePeriod = std::chrono::milliseconds(33);

// A private directory for the sockets; the enumerated one is named in the environment before
// the first test initialises OpenNI (the plugin reads it at every initialisation).
struct SocketDir {
  SocketDir() {
    char name[] = "/tmp/motl-xtion-test-XXXXXX";
    path = ::mkdtemp(name);
    ::setenv("MOTL_SIM_XTION_SOCKET", enumerated().c_str(), 1);
  }
  ~SocketDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  std::string enumerated() const { return path + "/enumerated.sock"; }
  std::string socket(const std::string& name) const { return path + "/" + name + ".sock"; }
  std::string path;
};
const SocketDir& dirs() {
  static const SocketDir d;
  return d;
}
[[maybe_unused]] const SocketDir& g_dirs_at_start = dirs();

XtionServerOptions server_options(const std::string& path, sim::XtionPacing pacing = sim::XtionPacing::kLive) {
  XtionServerOptions o;
  o.socket_path = path;
  o.pacing = pacing;
  o.hello.serial = "SIM-TEST-1";
  return o;
}

// Frame `k` of a test sequence: every pixel is derived from k, so a frame identifies itself.
DepthImage test_image(std::uint32_t k, int width = 640, int height = 480) {
  DepthImage image;
  image.width = width;
  image.height = height;
  image.depth_mm.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      image.depth_mm[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)] =
          static_cast<std::uint16_t>((u * 7 + v * 13 + k * 101) % 9000 + 500);
    }
  }
  image.depth_mm[0] = static_cast<std::uint16_t>(k % 9000);  // 0 = no data is a depth too
  return image;
}

// The k test_image() made `image` from, or -1 if it is none of them.
std::int64_t test_image_index(const DepthImage& image, std::uint32_t max_k) {
  for (std::uint32_t k = image.depth_mm.empty() ? max_k : image.depth_mm[0]; k < max_k; k += 9000) {
    if (test_image(k, image.width, image.height).depth_mm == image.depth_mm) return k;
  }
  return -1;
}

bool wait_until(const std::function<bool()>& done, std::chrono::seconds deadline = kDeadline) {
  const auto end = Clock::now() + deadline;
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Sends test frames at the camera's pace on its own thread until destroyed.
struct Producer {
  explicit Producer(XtionServer& server) : thread([this, &server] {
    std::uint32_t k = 0;
    while (!stop) {
      server.send(test_image(k), 1'000'000ull + static_cast<std::uint64_t>(k) * 33'333ull);
      ++k;
      sent = k;
      std::this_thread::sleep_for(kFramePeriod);
    }
  }) {}
  ~Producer() {
    stop = true;
    thread.join();
  }
  std::atomic<bool> stop{false};
  std::atomic<std::uint32_t> sent{0};
  std::thread thread;
};

// The consumer side, run by the test thread.
struct Consumer {
  explicit Consumer(xtion::Client& c) : client(c) {}
  std::size_t drain() {
    std::size_t n = 0;
    while (client.try_pop(frame)) {
      if (popped > 0) {
        EXPECT_GT(frame.stamp_ns, last_stamp_ns) << "host stamps must increase";
        EXPECT_GT(frame.sequence, last_sequence);
      }
      last_stamp_ns = frame.stamp_ns;
      last_sequence = frame.sequence;
      ++popped;
      ++n;
    }
    return n;
  }
  bool wait_for_frames(std::uint64_t n) {
    return wait_until([&] {
      drain();
      return popped >= n;
    });
  }
  xtion::Client& client;
  DepthImage frame;
  std::uint64_t popped = 0;
  TimeNs last_stamp_ns = 0;
  std::uint64_t last_sequence = 0;
};

xtion::ClientOptions client_options(const std::string& uri) {
  xtion::ClientOptions o;
  o.uri = uri;
  o.backoff_initial = std::chrono::milliseconds(50);
  o.backoff_max = std::chrono::milliseconds(400);
  o.queue_capacity = 8;
  return o;
}

TEST(XtionCheckFrameTest, AcceptsExactlyTheOpenedDepthMode) {
  std::vector<std::uint16_t> pixels(640 * 480);
  xtion::FrameView f{xtion::kPixelFormatDepth1Mm, 640, 480, 1280, 1280 * 480, pixels.data()};
  Refusal why;
  EXPECT_TRUE(xtion::check_frame(f, 640, 480, why));
  auto refused = [&](xtion::FrameView g) {
    EXPECT_FALSE(xtion::check_frame(g, 640, 480, why));
    return why;
  };
  xtion::FrameView g = f;
  g.pixel_format = 101;  // DEPTH_100_UM
  EXPECT_EQ(refused(g), Refusal::kPixelFormat);
  g = f;
  g.width = 320;
  EXPECT_EQ(refused(g), Refusal::kResolution);
  g = f;
  g.stride_bytes = 0;
  EXPECT_EQ(refused(g), Refusal::kStride);
  g = f;
  g.stride_bytes = 1279;
  EXPECT_EQ(refused(g), Refusal::kStride);
  g = f;
  g.data_bytes = 1280 * 480 - 1;
  EXPECT_EQ(refused(g), Refusal::kDataSize);
  g = f;
  g.data = nullptr;
  EXPECT_EQ(refused(g), Refusal::kDataSize);
}

TEST(XtionCheckFrameTest, CopyDropsStridePadding) {
  const int w = 4, h = 2, stride = 12;  // 2 bytes of padding a row
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(stride * h), 0xee);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto d = static_cast<std::uint16_t>(100 * v + u);
      std::memcpy(bytes.data() + v * stride + u * 2, &d, 2);
    }
  }
  xtion::FrameView f{xtion::kPixelFormatDepth1Mm, w, h, stride, stride * h, bytes.data()};
  Refusal why;
  ASSERT_TRUE(xtion::check_frame(f, w, h, why));
  DepthImage out;
  out.width = w;
  out.height = h;
  out.depth_mm.resize(8);
  xtion::copy_depth(f, out);
  EXPECT_EQ(out.depth_mm, (std::vector<std::uint16_t>{0, 1, 2, 3, 100, 101, 102, 103}));
}

TEST(XtionClientTest, RefusesModesTheXtionDoesNotHave) {
  xtion::ClientOptions o;
  o.width = 1280;
  o.height = 1024;
  EXPECT_THROW(xtion::Client{o}, std::invalid_argument);
  o = xtion::ClientOptions{};
  o.fps = 60;
  EXPECT_THROW(xtion::Client{o}, std::invalid_argument);
  o = xtion::ClientOptions{};
  o.queue_capacity = 0;
  EXPECT_THROW(xtion::Client{o}, std::invalid_argument);
}

TEST(XtionClientTest, EnumerationListsTheSimulatedXtion) {
  XtionServer server(server_options(dirs().enumerated()));
  xtion::OpenNiSession session;
  openni::DeviceInfo found;
  bool listed = false;
  ASSERT_TRUE(wait_until([&] {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    for (int i = 0; i < devices.getSize(); ++i) {
      if (server.uri() == devices[i].getUri()) {
        found = devices[i];
        listed = true;
      }
    }
    return listed;
  }));
  EXPECT_EQ(found.getUsbVendorId(), 0x1d27);
  EXPECT_EQ(found.getUsbProductId(), 0x0601);
  EXPECT_STREQ(found.getName(), "Xtion PRO LIVE (MOTL simulator)");

  // The first device, as an empty URI opens it, streams.
  Producer producer(server);
  xtion::Client client(client_options(""));
  client.start();
  Consumer consumer(client);
  EXPECT_TRUE(consumer.wait_for_frames(5));
  client.stop();
  EXPECT_EQ(client.stats().state, ClientState::kStopped);
}

TEST(XtionClientTest, StreamsTheModeWithIntrinsicsAndIncreasingHostStamps) {
  XtionServer server(server_options(dirs().socket("stream")));
  Producer producer(server);
  std::vector<std::string> log;
  xtion::Client client(client_options(server.uri()),
                       [&](xtion::LogLevel, const std::string& message) { log.push_back(message); });
  client.start();
  Consumer consumer(client);
  ASSERT_TRUE(consumer.wait_for_frames(20)) << "popped " << consumer.popped;
  const DepthImage& f = consumer.frame;
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 480);
  ASSERT_EQ(f.depth_mm.size(), 640u * 480u);
  EXPECT_GE(test_image_index(f, producer.sent + 1), 0) << "pixels are not a frame that was sent";
  const double hfov = static_cast<double>(sim::xtion_wire::Hello{}.hfov_rad);
  const double vfov = static_cast<double>(sim::xtion_wire::Hello{}.vfov_rad);
  EXPECT_NEAR(f.intrinsics.fx, 640.0 / (2.0 * std::tan(hfov / 2.0)), 1e-6);
  EXPECT_NEAR(f.intrinsics.fy, 480.0 / (2.0 * std::tan(vfov / 2.0)), 1e-6);
  EXPECT_NEAR(f.intrinsics.cx, 319.5, 1e-9);
  EXPECT_NEAR(f.intrinsics.cy, 239.5, 1e-9);
  const xtion::ClientStats s = client.stats();
  EXPECT_EQ(s.state, ClientState::kStreaming);
  EXPECT_EQ(s.connects, 1u);
  EXPECT_EQ(s.refused_total(), 0u);
  EXPECT_EQ(s.frames, s.pushed + s.dropped_queue_full);
  client.stop();
  EXPECT_EQ(client.stats().state, ClientState::kStopped);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("xtion: streaming depth 640x480@30 from " + server.uri()), std::string::npos) << log.front();
}

// The data timeline the frames join (a replay at 10x runs it ahead of the host clock) restarts
// when the same recording is replayed again: its lead falls from 30 s to 0. The frames follow at
// once (a new mapping, counted), not at the slewing estimator's 200 ppm.
TEST(XtionClientTest, FramesFollowAJumpOfTheTimelineLead) {
  XtionServer server(server_options(dirs().socket("lead")));
  Producer producer(server);
  std::atomic<TimeNs> lead{30 * kNsPerS};
  xtion::ClientOptions options = client_options(server.uri());
  options.timeline_lead = [&lead] { return lead.load(); };
  xtion::Client client(options);
  client.start();
  const auto host_now = [] {
    timespec t{};
    ::clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<TimeNs>(t.tv_sec) * kNsPerS + t.tv_nsec;
  };
  DepthImage frame;
  // Ahead of the host by the lead (within the transport's delay).
  auto ahead_s = [&](std::uint64_t frames) {
    std::uint64_t n = 0;
    double last = 0.0;
    wait_until([&] {
      while (client.try_pop(frame)) {
        last = static_cast<double>(frame.stamp_ns - host_now()) / 1e9;
        ++n;
      }
      return n >= frames;
    });
    return last;
  };
  // (Within 2 s: a frame waits in the queue, longer under a sanitizer; the fault is 30 s.)
  EXPECT_NEAR(ahead_s(10), 30.0, 2.0);
  const std::uint64_t resets = client.stats().clock_resets;
  lead = 0;
  ahead_s(3);  // frames queued before the jump
  EXPECT_NEAR(ahead_s(10), 0.0, 2.0);
  EXPECT_EQ(client.stats().clock_resets, resets + 1);
  client.stop();
}

TEST(XtionClientTest, UnplugMakesItAbsentThenItBacksOffAndStreamsAgain) {
  XtionServer server(server_options(dirs().socket("unplug")));
  Producer producer(server);
  xtion::Client client(client_options(server.uri()));
  client.start();
  Consumer consumer(client);
  ASSERT_TRUE(consumer.wait_for_frames(5));

  server.unplug(kNsPerS);  // the socket is gone for a second
  ASSERT_TRUE(wait_until([&] {
    consumer.drain();
    return client.stats().disconnects_total() >= 1;
  })) << "state " << to_string(client.stats().state);
  const std::uint64_t before = consumer.popped;
  ASSERT_TRUE(wait_until([&] {
    consumer.drain();
    return consumer.popped >= before + 10 && client.stats().state == ClientState::kStreaming;
  })) << "popped " << consumer.popped - before << " after the unplug";

  const xtion::ClientStats s = client.stats();
  EXPECT_GE(s.disconnects_total(), 1u);
  EXPECT_GE(s.disconnects[static_cast<std::size_t>(Disconnect::kDeviceLost)], 1u) << "the plugin reported the unplug";
  EXPECT_GE(s.reconnects, 1u);
  EXPECT_GE(s.connects, 2u);
  EXPECT_GE(s.clock_resets, 1u);  // a new connection is a new device clock
  EXPECT_EQ(server.counters().unplugs, 1u);
  EXPECT_GE(server.counters().connections, 2u);
  client.stop();
}

TEST(XtionClientTest, DroppedConnectionIsNoticedAndReopened) {
  XtionServer server(server_options(dirs().socket("drop")));
  Producer producer(server);
  xtion::Client client(client_options(server.uri()));
  client.start();
  Consumer consumer(client);
  ASSERT_TRUE(consumer.wait_for_frames(5));
  server.drop_client();  // the socket stays: the device comes back at once
  ASSERT_TRUE(wait_until([&] {
    consumer.drain();
    return client.stats().connects >= 2 && client.stats().state == ClientState::kStreaming;
  }));
  const std::uint64_t before = consumer.popped;
  EXPECT_TRUE(consumer.wait_for_frames(before + 5));
  EXPECT_GE(client.stats().disconnects[static_cast<std::size_t>(Disconnect::kDeviceLost)], 1u);
}

TEST(XtionClientTest, MalformedFramesAreRefusedByReasonAndTheGoodOnesAroundThemPass) {
  XtionServer server(server_options(dirs().socket("malformed")));
  xtion::Client client(client_options(server.uri()));
  client.start();
  ASSERT_TRUE(wait_until([&] { return client.stats().state == ClientState::kStreaming; }));
  ASSERT_TRUE(server.wait_for_client(kDeadline));
  Consumer consumer(client);

  // One frame at a time, each waited for, so that OpenNI (which keeps only a stream's newest
  // frame) passes every one of them to the client.
  std::uint64_t raised = 0;
  std::uint32_t k = 0;
  auto offer = [&](const XtionFault* fault) {
    const DepthImage image = test_image(k);
    const std::uint64_t ts = 5'000'000ull + k * 33'333ull;
    ++k;
    const bool sent = fault ? server.send_malformed(image, ts, *fault) : server.send(image, ts);
    ASSERT_TRUE(sent);
    ++raised;
    ASSERT_TRUE(wait_until([&] { return client.stats().frames >= raised; })) << "frame " << k - 1 << " not raised";
  };
  const XtionFault faults[] = {XtionFault::kShortPayload, XtionFault::kWrongResolution,
                               XtionFault::kWrongPixelFormat, XtionFault::kZeroStride};
  offer(nullptr);
  for (const XtionFault fault : faults) {
    offer(&fault);
    offer(nullptr);
  }
  ASSERT_TRUE(consumer.wait_for_frames(5));
  consumer.drain();

  const xtion::ClientStats s = client.stats();
  EXPECT_EQ(s.frames, 9u);
  EXPECT_EQ(s.pushed, 5u);
  EXPECT_EQ(s.refused[static_cast<std::size_t>(Refusal::kDataSize)], 1u);
  EXPECT_EQ(s.refused[static_cast<std::size_t>(Refusal::kResolution)], 1u);
  EXPECT_EQ(s.refused[static_cast<std::size_t>(Refusal::kPixelFormat)], 1u);
  EXPECT_EQ(s.refused[static_cast<std::size_t>(Refusal::kStride)], 1u);
  EXPECT_EQ(consumer.popped, 5u);
  EXPECT_EQ(test_image_index(consumer.frame, k), 8) << "the last good frame, pixels intact";
  EXPECT_EQ(consumer.frame.sequence, 8u) << "refused frames leave gaps in the sequence";
  EXPECT_EQ(s.state, ClientState::kStreaming) << "malformed frames do not end the connection";
  EXPECT_EQ(server.counters().malformed_sent, 4u);
}

// A server that speaks the hello and then `after_hello` bytes, then keeps the connection open.
struct RawServer {
  RawServer(const std::string& socket_path, std::vector<std::uint8_t> after_hello) : path(socket_path) {
    fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    ::unlink(path.c_str());
    EXPECT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    EXPECT_EQ(::listen(fd, 4), 0);
    // Every connection (the client reconnects after each) gets the same bytes.
    thread = std::thread([this, bytes = std::move(after_hello)] {
      std::vector<int> clients;
      while (!stop) {
        const int client = ::accept(fd, nullptr, nullptr);
        if (client < 0) break;
        std::vector<std::uint8_t> out(sim::xtion_wire::kHelloBytes);
        sim::xtion_wire::encode_hello(sim::xtion_wire::Hello{}, out.data());
        out.insert(out.end(), bytes.begin(), bytes.end());
        [[maybe_unused]] const ssize_t n = ::send(client, out.data(), out.size(), MSG_NOSIGNAL);
        clients.push_back(client);
      }
      for (const int client : clients) ::close(client);
    });
  }
  ~RawServer() {
    stop = true;
    ::shutdown(fd, SHUT_RDWR);
    thread.join();
    ::close(fd);
    ::unlink(path.c_str());
  }
  std::string path;
  int fd = -1;
  std::atomic<bool> stop{false};
  std::thread thread;
};

TEST(XtionClientTest, AHeaderThatCannotBeFramedEndsTheConnectionWithoutACrash) {
  namespace wire = sim::xtion_wire;
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Case> cases;
  std::vector<std::uint8_t> header(wire::kFrameHeaderBytes);
  wire::FrameHeader h = wire::depth_frame_header(0, 0, 640, 480);
  h.payload_bytes = wire::kMaxPayloadBytes + 1;  // more than any buffer
  wire::encode_frame_header(h, header.data());
  cases.push_back({"oversized", header});
  std::vector<std::uint8_t> garbage(4096, 0xa5);
  cases.push_back({"garbage", garbage});
  for (const Case& c : cases) {
    RawServer server(dirs().socket(std::string("raw_") + c.name), c.bytes);
    xtion::Client client(client_options("motl-sim://xtion" + server.path));
    client.start();
    // The plugin drops the connection (device lost) or, when the loss beat the device's report,
    // the stream stays silent (frame timeout): either way the client lets it go.
    EXPECT_TRUE(wait_until([&] {
      const xtion::ClientStats st = client.stats();
      return st.disconnects[static_cast<std::size_t>(Disconnect::kDeviceLost)] +
                 st.disconnects[static_cast<std::size_t>(Disconnect::kFrameTimeout)] >=
             1;
    })) << c.name;
    EXPECT_EQ(client.stats().frames, 0u) << c.name;
    client.stop();
  }
}

TEST(XtionClientTest, FramesOfAnotherModeAreRefused) {
  XtionServer server(server_options(dirs().socket("qvga")));  // sends VGA frames
  Producer producer(server);
  xtion::ClientOptions options = client_options(server.uri());
  options.width = 320;
  options.height = 240;
  options.fps = 60;
  xtion::Client client(options);
  client.start();
  ASSERT_TRUE(wait_until([&] { return client.stats().refused_total() >= 5; }));
  const xtion::ClientStats s = client.stats();
  EXPECT_EQ(s.refused_total(), s.refused[static_cast<std::size_t>(Refusal::kResolution)]);
  EXPECT_EQ(s.pushed, 0u);
}

TEST(XtionClientTest, RepeatedStartAndStopNeitherHangsNorCrashes) {
  XtionServer server(server_options(dirs().socket("restart")));
  Producer producer(server);
  for (int i = 0; i < 3; ++i) {
    xtion::Client client(client_options(server.uri()));  // OpenNI initialised and shut down each time
    client.start();
    Consumer consumer(client);
    EXPECT_TRUE(consumer.wait_for_frames(3)) << "round " << i;
    client.stop();
    client.stop();
  }
  // Stopped while there is no device at all.
  xtion::Client absent(client_options("motl-sim://xtion" + dirs().socket("nobody")));
  absent.start();
  ASSERT_TRUE(wait_until([&] { return absent.stats().disconnects[0] >= 2; }));
  EXPECT_EQ(absent.stats().state == ClientState::kAbsent || absent.stats().state == ClientState::kConnecting, true);
  absent.stop();
  EXPECT_EQ(absent.stats().state, ClientState::kStopped);
}

// Writes `n` frames with jittered timestamps; returns them.
std::vector<std::uint64_t> write_oni(const std::string& path, std::uint32_t n) {
  std::vector<std::uint64_t> stamps;
  sim::OniWriter writer(path);
  for (std::uint32_t k = 0; k < n; ++k) {
    stamps.push_back(7'000'000ull + k * 33'333ull + (k % 3) * 1'000ull);
    writer.write(test_image(k), stamps.back());
  }
  EXPECT_EQ(writer.frames_written(), n);
  writer.close();
  return stamps;
}

TEST(OniFileTest, EveryFrameWrittenIsReadBackInOrderWithItsPixelsAndIntervals) {
  const std::string path = dirs().path + "/round_trip.oni";
  constexpr std::uint32_t kFrames = 40;
  const std::vector<std::uint64_t> stamps = write_oni(path, kFrames);
  ASSERT_TRUE(fs::exists(path));

  xtion::OniReader reader(path);
  ASSERT_EQ(reader.frame_count(), kFrames);
  EXPECT_EQ(reader.width(), 640);
  EXPECT_EQ(reader.height(), 480);
  EXPECT_EQ(reader.fps(), 30);
  const double hfov = static_cast<double>(sim::xtion_wire::Hello{}.hfov_rad);
  EXPECT_NEAR(reader.intrinsics().fx, 640.0 / (2.0 * std::tan(hfov / 2.0)), 1e-3);
  DepthImage frame;
  std::uint64_t ts = 0;
  for (std::uint32_t k = 0; k < kFrames; ++k) {
    ASSERT_TRUE(reader.next(frame, &ts)) << "frame " << k;
    EXPECT_EQ(frame.sequence, k);
    EXPECT_EQ(frame.depth_mm, test_image(k).depth_mm) << "frame " << k << " pixels";
    // The recorder rebases to the first frame and keeps the intervals.
    EXPECT_EQ(ts, stamps[k] - stamps[0]) << "frame " << k;
    EXPECT_EQ(frame.stamp_ns, static_cast<TimeNs>(ts) * kNsPerUs);
  }
  EXPECT_FALSE(reader.next(frame, &ts));
}

TEST(OniFileTest, ClientOpensARecordingByItsPath) {
  const std::string path = dirs().path + "/client.oni";
  constexpr std::uint32_t kFrames = 15;
  write_oni(path, kFrames);
  xtion::Client client(client_options(path));
  client.start();
  Consumer consumer(client);
  ASSERT_TRUE(consumer.wait_for_frames(5));
  EXPECT_EQ(consumer.frame.width, 640);
  EXPECT_GE(test_image_index(consumer.frame, kFrames), 0);
  EXPECT_EQ(client.stats().refused_total(), 0u);
  // The file loops (OpenNI's default); its clock restarts each time, and the host stamps go on.
  ASSERT_TRUE(wait_until([&] {
    consumer.drain();
    return client.stats().clock_resets >= 1 && consumer.popped >= kFrames + 3;
  })) << "popped " << consumer.popped;
  client.stop();
}

TEST(OniFileTest, ReaderRefusesWhatIsNotARecording) {
  const std::string path = dirs().path + "/not.oni";
  { std::ofstream(path) << "not a recording"; }
  EXPECT_THROW(xtion::OniReader reader(path), std::runtime_error);
  EXPECT_THROW(xtion::OniReader reader(dirs().path + "/missing.oni"), std::runtime_error);
}

TEST(OniFileTest, WriterRefusesFramesItCannotRecord) {
  sim::OniWriter writer(dirs().path + "/refused.oni");
  EXPECT_THROW(writer.write(test_image(0, 320, 240), 0), std::invalid_argument);
  DepthImage far = test_image(1);
  far.depth_mm[5] = sim::kMaxRecordableDepthMm;
  EXPECT_THROW(writer.write(far, 0), std::invalid_argument);
  writer.write(test_image(2), 0);
  EXPECT_EQ(writer.frames_written(), 1u);
}

}  // namespace
}  // namespace motl
