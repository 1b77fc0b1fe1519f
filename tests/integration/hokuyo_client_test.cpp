// hokuyo::Client against the simulated UTM-30LX over real TCP and a real pseudo-terminal:
// streaming, unplug and replug, a server restart, a stall, corrupt lines, a full queue, and
// every scan accounted for. Waits are bounded by generous deadlines, never asserted on.

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "motl/drivers/hokuyo_client.hpp"
#include "motl/sim/scip_server.hpp"
#include "motl/sim/scip_transport.hpp"

namespace motl {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using hokuyo::ClientState;
using hokuyo::Disconnect;

constexpr auto kDeadline = std::chrono::seconds(20);  // for things that take well under a second

std::uint64_t disconnects(const hokuyo::ClientStats& s, Disconnect reason) {
  return s.disconnects[static_cast<std::size_t>(reason)];
}

// The queue's consumer side, run by the test thread.
struct Consumer {
  explicit Consumer(std::size_t capacity = 256) : queue(capacity) {}
  std::size_t drain() {
    LaserScan scan;
    std::size_t n = 0;
    while (queue.try_pop(scan)) {
      previous = std::move(last);
      last = scan;
      ++popped;
      ++n;
    }
    return n;
  }
  SpscQueue<LaserScan> queue;
  LaserScan previous;
  LaserScan last;
  std::uint64_t popped = 0;
};

// Polls `done` (draining the queue meanwhile) until it holds or the deadline passes.
bool wait_until(Consumer& consumer, const std::function<bool()>& done, std::chrono::seconds deadline = kDeadline) {
  const auto end = Clock::now() + deadline;
  while (Clock::now() < end) {
    consumer.drain();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  consumer.drain();
  return done();
}

struct Log {
  void operator()(hokuyo::LogLevel, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    lines.push_back(text);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return lines.size();
  }
  std::mutex mutex;
  std::vector<std::string> lines;
};

hokuyo::ClientOptions fast_options(const std::string& address) {
  hokuyo::ClientOptions o;
  o.address = address;
  o.backoff_initial = std::chrono::milliseconds(20);
  o.backoff_max = std::chrono::milliseconds(200);
  // 40 scan periods: a loaded test machine (ctest -j beside other suites) can starve the
  // simulated sensor's thread for a few hundred ms; the stall test stalls for 2 s.
  o.scan_timeout = std::chrono::milliseconds(1000);
  return o;
}

struct TempDir {
  TempDir() {
    char pattern[] = "/tmp/motl-hokuyo-XXXXXX";
    path = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

std::unique_ptr<sim::ScipServer> tcp_server(sim::ScanSource& source, std::uint16_t port = 0, sim::ScipFaults faults = {}) {
  sim::ScipServerOptions options;
  options.address = "tcp:127.0.0.1:" + std::to_string(port);
  options.faults = faults;
  auto server = std::make_unique<sim::ScipServer>(source, options);
  server->start();
  return server;
}

// Every scan the stream decoded went into the queue or was dropped there, and the consumer got
// every one that went in.
void expect_accounted(const hokuyo::ClientStats& s, const Consumer& consumer) {
  EXPECT_EQ(s.scans, s.pushed + s.queue_drops);
  EXPECT_EQ(s.scans, s.stream.scans);
  EXPECT_EQ(consumer.popped, s.pushed);
}

TEST(HokuyoClientTest, StreamsScansOverTcpAndAccountsForEveryOne) {
  sim::SyntheticScanSource source(1000);
  auto server = tcp_server(source);
  Consumer consumer;
  Log log;
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(server->port())), consumer.queue,
                        std::ref(log));
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 40; })) << client.stats().last_error;

  const hokuyo::ClientStats s = client.stats();
  EXPECT_EQ(s.state, ClientState::kStreaming);
  EXPECT_EQ(s.connects, 1u);
  ASSERT_TRUE(s.version);
  EXPECT_EQ(s.version->serial, "H0902680");
  EXPECT_EQ(s.stream.drops(), 0u);
  // The synthetic room: 2 m + 10 mm·((step + sweep) mod 100), with error codes at known steps.
  const LaserScan& scan = consumer.last;
  ASSERT_EQ(scan.range_m.size(), 1081u);
  EXPECT_TRUE(std::isnan(scan.range_m[5]));
  EXPECT_TRUE(std::isnan(scan.range_m[3]));
  ASSERT_EQ(scan.error_code.size(), 1081u);
  EXPECT_EQ(scan.error_code[3], 22u);
  EXPECT_GE(scan.range_m[100], 2.0f);
  EXPECT_LE(scan.range_m[100], 3.0f);
  EXPECT_NEAR(scan.first_angle_rad, -0.75 * 3.14159265358979, 1e-9);
  EXPECT_GE(log.count(), 2u);  // connecting, streaming

  // The server goes first: TCP delivers everything it sent before the EOF.
  server->stop();
  ASSERT_TRUE(wait_until(consumer, [&] { return disconnects(client.stats(), Disconnect::kEof) >= 1; }));
  const std::uint64_t sent = server->counters().responder.scans_sent;
  client.stop();
  consumer.drain();
  const hokuyo::ClientStats end = client.stats();
  EXPECT_EQ(end.state, ClientState::kStopped);
  EXPECT_EQ(end.scans, sent);
  expect_accounted(end, consumer);
}

TEST(HokuyoClientTest, IntensitiesClusterAndIntervalFromTheOptions) {
  sim::SyntheticScanSource source(0);
  auto server = tcp_server(source);
  Consumer consumer;
  hokuyo::ClientOptions options = fast_options("tcp:127.0.0.1:" + std::to_string(server->port()));
  options.intensity = true;
  options.start_step = 180;
  options.end_step = 900;
  options.cluster_count = 2;
  options.scan_interval = 1;
  hokuyo::Client client(options, consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 10; }));
  const LaserScan& scan = consumer.last;
  EXPECT_EQ(scan.range_m.size(), 361u);
  // Every other sweep: scans 50 ms apart in sensor time, whatever the arrival pace.
  EXPECT_NEAR(static_cast<double>(scan.first_step_ns - consumer.previous.first_step_ns), 50e6, 1e6);
  EXPECT_EQ(scan.sequence, consumer.previous.sequence + 1);
  ASSERT_EQ(scan.intensity.size(), 361u);
  EXPECT_GE(scan.intensity[0], 1000.0f);
  EXPECT_NEAR(scan.angle_increment_rad, 2 * 2 * 3.14159265358979 / 1440, 1e-12);
  client.stop();
}

TEST(HokuyoClientTest, FullQueueDropsAreCounted) {
  sim::SyntheticScanSource source(0);
  auto server = tcp_server(source);
  Consumer consumer(4);
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(server->port())), consumer.queue);
  client.start();
  // Nobody reads for a while: the queue fills and the rest are dropped, not blocked on.
  const auto end = Clock::now() + kDeadline;
  while (client.stats().queue_drops < 5 && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GE(client.stats().queue_drops, 5u);
  client.stop();
  consumer.drain();
  const hokuyo::ClientStats s = client.stats();
  EXPECT_EQ(s.pushed, 4u);  // the 4 that fit; nothing was read before the stop
  expect_accounted(s, consumer);
}

TEST(HokuyoClientTest, CorruptLinesAreCountedByReasonAndEveryScanAccounted) {
  sim::SyntheticScanSource source(0);
  sim::ScipFaults faults;
  faults.garble_every_scans = 5;
  faults.bad_sum_every_scans = 7;
  auto server = tcp_server(source, 0, faults);
  Consumer consumer;
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(server->port())), consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 60; }));
  server->stop();
  ASSERT_TRUE(wait_until(consumer, [&] { return disconnects(client.stats(), Disconnect::kEof) >= 1; }));
  client.stop();
  consumer.drain();
  const hokuyo::ClientStats s = client.stats();
  const sim::ScipServerCounters sc = server->counters();
  const auto& errors = s.stream.parser_errors;
  EXPECT_EQ(errors[static_cast<std::size_t>(scip::DecodeError::kBadCharacter)], sc.responder.scans_garbled);
  EXPECT_GT(sc.responder.scans_garbled, 0u);
  // Scans with only a wrong sum (both faults on one scan count as garbled).
  EXPECT_EQ(errors[static_cast<std::size_t>(scip::DecodeError::kBadSum)],
            sc.responder.scans_bad_sum - sc.responder.scans_sent / 35);
  EXPECT_EQ(s.scans + s.stream.parser_drops(), sc.responder.scans_sent);
  EXPECT_EQ(s.connects, 1u);  // isolated errors do not reconnect
  expect_accounted(s, consumer);
}

TEST(HokuyoClientTest, StreamsOverAPtyAndReconnectsAfterAnUnplug) {
  TempDir dir;
  const std::string device = (dir.path / "ttyACM0").string();
  sim::SyntheticScanSource source(100'000);  // powered up 100 s ago
  sim::ScipServerOptions options;
  options.address = "pty:" + device;
  sim::ScipServer server(source, options);
  server.start();
  ASSERT_TRUE(fs::is_symlink(device));
  Consumer consumer;
  hokuyo::Client client(fast_options("serial:" + device), consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 20; })) << client.stats().last_error;
  EXPECT_EQ(client.stats().connects, 1u);

  server.unplug();
  ASSERT_TRUE(wait_until(consumer, [&] {
    const hokuyo::ClientStats s = client.stats();
    return disconnects(s, Disconnect::kEof) + disconnects(s, Disconnect::kIoError) >= 1 &&
           disconnects(s, Disconnect::kOpenFailed) >= 2;  // the device is gone: opening fails
  })) << client.stats().last_error;
  EXPECT_FALSE(fs::exists(device));
  EXPECT_NE(client.stats().state, ClientState::kStreaming);

  server.replug();
  const std::uint64_t before = consumer.popped;
  ASSERT_TRUE(wait_until(consumer, [&] { return client.stats().connects >= 2 && consumer.popped >= before + 30; }))
      << client.stats().last_error;
  // The replugged sensor powered up again: its clock restarted, and the stream followed it.
  EXPECT_EQ(client.stats().stream.clock_resets, 1u);
  EXPECT_GE(client.stats().reconnects, 2u);
  client.stop();
  server.stop();
  EXPECT_FALSE(fs::exists(device));  // the symlink is gone with the server
  consumer.drain();
  expect_accounted(client.stats(), consumer);
}

TEST(HokuyoClientTest, ReconnectsToARestartedTcpServer) {
  sim::SyntheticScanSource first(10'000);
  auto server = tcp_server(first);
  const std::uint16_t port = server->port();
  Consumer consumer;
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(port)), consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 10; }));
  server.reset();  // the sensor goes away
  ASSERT_TRUE(wait_until(consumer, [&] { return disconnects(client.stats(), Disconnect::kOpenFailed) >= 1; }));

  sim::SyntheticScanSource second(0);  // a sensor just powered up
  server = tcp_server(second, port);
  const std::uint64_t before = consumer.popped;
  ASSERT_TRUE(wait_until(consumer, [&] { return client.stats().connects >= 2 && consumer.popped >= before + 30; }))
      << client.stats().last_error;
  const hokuyo::ClientStats s = client.stats();
  EXPECT_EQ(disconnects(s, Disconnect::kEof), 1u);
  EXPECT_EQ(s.stream.clock_resets, 1u);
  EXPECT_GT(s.stream.off_timeline, 0u);  // counted while the new timeline was confirmed
  client.stop();
  consumer.drain();
  expect_accounted(client.stats(), consumer);
}

TEST(HokuyoClientTest, AStallTimesOutAndReconnects) {
  sim::SyntheticScanSource source(0);
  auto server = tcp_server(source);
  Consumer consumer;
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(server->port())), consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 10; }));
  server->stall_for(2 * kNsPerS);
  ASSERT_TRUE(wait_until(consumer, [&] { return disconnects(client.stats(), Disconnect::kScanTimeout) >= 1; }));
  const std::uint64_t before = consumer.popped;
  ASSERT_TRUE(wait_until(consumer, [&] { return client.stats().connects >= 2 && consumer.popped >= before + 20; }));
  EXPECT_EQ(client.stats().state, ClientState::kStreaming);
  client.stop();
  consumer.drain();
  expect_accounted(client.stats(), consumer);
}

TEST(HokuyoClientTest, LaserMalfunctionIsReportedAndRetried) {
  sim::SyntheticScanSource source(0);
  auto server = tcp_server(source);
  Consumer consumer;
  hokuyo::Client client(fast_options("tcp:127.0.0.1:" + std::to_string(server->port())), consumer.queue);
  client.start();
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= 5; }));
  server->set_malfunction(true);
  ASSERT_TRUE(wait_until(consumer, [&] {
    const hokuyo::ClientStats s = client.stats();
    return disconnects(s, Disconnect::kSensorError) >= 1 && disconnects(s, Disconnect::kHandshake) >= 1;
  }));
  EXPECT_NE(client.stats().last_error.find("BM"), std::string::npos) << client.stats().last_error;
  server->set_malfunction(false);
  const std::uint64_t before = consumer.popped;
  ASSERT_TRUE(wait_until(consumer, [&] { return consumer.popped >= before + 10; }));
  client.stop();
}

TEST(HokuyoClientTest, StopReturnsWhileTheSensorIsSilent) {
  sim::SyntheticScanSource source(0);
  auto server = tcp_server(source);
  server->stall_for(600 * kNsPerS);  // answers nothing at all
  Consumer consumer;
  hokuyo::ClientOptions options = fast_options("tcp:127.0.0.1:" + std::to_string(server->port()));
  options.reply_timeout = std::chrono::milliseconds(600'000);
  auto client = std::make_unique<hokuyo::Client>(options, consumer.queue);
  client->start();
  ASSERT_TRUE(wait_until(consumer, [&] { return client->stats().state == ClientState::kHandshaking; }));
  auto stopped = std::async(std::launch::async, [&] { client->stop(); });
  EXPECT_EQ(stopped.wait_for(kDeadline), std::future_status::ready);  // not the 600 s timeout
  stopped.wait();
  EXPECT_EQ(client->stats().state, ClientState::kStopped);
}

TEST(HokuyoClientTest, RefusesBadAddresses) {
  SpscQueue<LaserScan> queue(4);
  for (const char* address : {"", "udp:1.2.3.4:5", "tcp:host", "tcp:host:0", "tcp:host:70000", "serial:"}) {
    hokuyo::ClientOptions options;
    options.address = address;
    EXPECT_THROW({ hokuyo::Client client(options, queue); }, std::invalid_argument) << address;
  }
  hokuyo::ClientOptions options;
  options.scan_interval = 10;
  EXPECT_THROW({ hokuyo::Client client(options, queue); }, std::invalid_argument);
}

}  // namespace
}  // namespace motl
