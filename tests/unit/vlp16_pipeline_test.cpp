#include "motl/daemon/vlp16_pipeline.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "motl/drivers/pcap_source.hpp"

namespace motl::daemon {
namespace {

using namespace std::chrono_literals;

std::vector<Datagram> load(const std::string& name) {
  PcapSourceOptions options;
  options.path = std::string(MOTL_TEST_DATA_DIR) + "/" + name;
  PcapSource source(options);
  std::vector<Datagram> all;
  Datagram d{};
  while (source.read(d, 0ms) == ReadResult::kDatagram) all.push_back(d);
  return all;
}

// Delivers a fixed list of datagrams, then times out (like a socket whose sensor went quiet).
// stats() is safe from any thread, as the DatagramSource contract asks.
class ListSource final : public DatagramSource {
 public:
  explicit ListSource(std::vector<Datagram> datagrams) : datagrams_(std::move(datagrams)) {}
  ReadResult read(Datagram& out, std::chrono::milliseconds timeout) override {
    const std::size_t i = next_.load();
    if (i == datagrams_.size()) {
      std::this_thread::sleep_for(std::min(timeout, std::chrono::milliseconds(5)));
      return ReadResult::kTimeout;
    }
    out = datagrams_[i];
    next_.store(i + 1);
    return ReadResult::kDatagram;
  }
  SourceStats stats() const override {
    SourceStats s;
    s.datagrams = next_.load();
    return s;
  }
  std::size_t delivered() const { return next_.load(); }

 private:
  std::vector<Datagram> datagrams_;
  std::atomic<std::size_t> next_{0};
};

bool poll_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

TEST(Vlp16PipelineTest, DecodesEveryDatagramLikeAnOfflineStream) {
  const std::vector<Datagram> datagrams = load("vlp16_real_84packets.pcap");
  ASSERT_EQ(datagrams.size(), 84u);
  vlp16::Stream offline;
  std::vector<Revolution> completed;
  for (const Datagram& d : datagrams) (void)offline.add(d, completed);

  std::atomic<int> revolutions{0};
  auto source = std::make_unique<ListSource>(datagrams);
  const ListSource* list = source.get();
  Vlp16Pipeline pipeline(std::move(source), Vlp16PipelineOptions{}, [&](Revolution&& r) {
    EXPECT_FALSE(r.points.empty());
    ++revolutions;
  });
  pipeline.start();
  ASSERT_TRUE(poll_until([&] { return pipeline.snapshot().stream.datagrams == 84; }, 5s));
  const Vlp16Snapshot s = pipeline.snapshot();
  EXPECT_EQ(list->delivered(), 84u);
  EXPECT_EQ(s.source.datagrams, 84u);
  EXPECT_EQ(s.queue_full, 0u);
  EXPECT_EQ(s.queue_depth, 0u);
  EXPECT_EQ(s.stream.data_packets, offline.counters().data_packets);
  EXPECT_EQ(s.stream.points, offline.counters().points);
  EXPECT_EQ(s.stream.assembler.revolutions, offline.counters().assembler.revolutions);
  EXPECT_EQ(revolutions.load(), static_cast<int>(offline.counters().assembler.revolutions));
  EXPECT_GT(s.last_completeness, 0.0);
  EXPECT_EQ(s.flushed_revolutions, 0u);

  // Stop drains and flushes the revolution in progress into the sink.
  pipeline.stop();
  EXPECT_TRUE(pipeline.finished());
  EXPECT_EQ(pipeline.snapshot().flushed_revolutions, 1u);
  EXPECT_EQ(revolutions.load(), static_cast<int>(offline.counters().assembler.revolutions) + 1);
}

TEST(Vlp16PipelineTest, AFullQueueDropsAndCountsInsteadOfBlockingTheReceiver) {
  // The capture, then four stale copies of it (decoded as reordered): far more than the queue holds
  // after the first revolution.
  const std::vector<Datagram> capture = load("vlp16_real_84packets.pcap");
  std::vector<Datagram> datagrams;
  for (int i = 0; i < 5; ++i) datagrams.insert(datagrams.end(), capture.begin(), capture.end());
  std::mutex mutex;
  std::condition_variable released;
  bool release = false;
  auto source = std::make_unique<ListSource>(datagrams);
  const ListSource* list = source.get();
  Vlp16PipelineOptions options;
  options.queue_capacity = 16;
  // The sink holds the assembly thread at the first revolution, so the queue fills up.
  Vlp16Pipeline pipeline(std::move(source), options, [&](Revolution&&) {
    std::unique_lock<std::mutex> lock(mutex);
    released.wait(lock, [&] { return release; });
  });
  pipeline.start();
  // The receiver is never blocked: it delivers everything while the assembly thread waits.
  ASSERT_TRUE(poll_until([&] { return list->delivered() == datagrams.size(); }, 5s));
  ASSERT_TRUE(poll_until([&] { return pipeline.snapshot().queue_full > 0; }, 5s));
  {
    const std::lock_guard<std::mutex> lock(mutex);
    release = true;
  }
  released.notify_all();
  ASSERT_TRUE(poll_until(
      [&] {
        const Vlp16Snapshot s = pipeline.snapshot();
        return s.queue_depth == 0 && s.stream.datagrams + s.queue_full == datagrams.size();
      },
      5s));
  const Vlp16Snapshot s = pipeline.snapshot();
  EXPECT_EQ(s.source.datagrams, datagrams.size());
  EXPECT_GE(s.queue_full, datagrams.size() - 84 - options.queue_capacity);
  pipeline.stop();
}

TEST(Vlp16PipelineTest, HeartbeatsAdvanceWhileTheSourceIsSilent) {
  Vlp16PipelineOptions options;
  options.read_timeout = 10ms;
  Vlp16Pipeline pipeline(std::make_unique<ListSource>(std::vector<Datagram>{}), options);
  pipeline.start();
  const std::int64_t receiver = pipeline.receiver_heartbeat_ns();
  const std::int64_t assembly = pipeline.assembly_heartbeat_ns();
  EXPECT_TRUE(poll_until(
      [&] { return pipeline.receiver_heartbeat_ns() > receiver && pipeline.assembly_heartbeat_ns() > assembly; }, 2s));
  pipeline.stop();
  EXPECT_TRUE(pipeline.finished());
  EXPECT_EQ(pipeline.snapshot().flushed_revolutions, 0u);
}

}  // namespace
}  // namespace motl::daemon
