#pragma once
// Merges the detection frames of several detectors into one stream in stamp order, for the
// tracker (ARCHITECTURE.md "Data flow": "the tracker thread merges detections of all sensors in
// timestamp order (a short reorder window)"), after Cartographer's OrderedMultiQueue.
//
// Each detector's frames arrive in stamp order from its own pipeline thread, but the threads run
// at different rates and latencies: the 3D frames (10 Hz) come out of clustering later than the
// leg frames (40 Hz) of the same instant. A frame is released when no frame of another detector
// can still arrive before it:
//  - every other *active* detector has a queued frame with a stamp >= it, or
//  - it is older than the newest stamp seen by more than `reorder_window_ns` (the window bounds
//    the wait for a detector that is slow or stalls).
// A detector is active while its newest frame is within `idle_after_ns` of the newest stamp
// seen; one that has gone quiet (Hokuyo unplugged, camera off) holds nothing back, so the others
// then pass without delay. An `expected` detector that has sent nothing yet counts as active
// from the first frame of any detector on (so the slower pipeline's first frames at startup are
// not late); one that is not expected and has never sent holds nothing back. A frame stamped
// before the last released one is late: it is refused and counted (the tracker would drop it
// anyway, and releasing it would break the order). That includes a frame of a detector whose
// own stamps stepped back, queued behind a predecessor that was released after it: it is
// counted as late when it reaches the front, never released.
//
// Time is the frames' own (data time), never a clock: the same input gives the same order.
// Thread-compatible: owned by the tracker thread.

#include <array>
#include <cstdint>
#include <deque>
#include <optional>

#include "motl/core/detection.hpp"

namespace motl {

struct FrameMergerOptions {
  // Longer than the 3D pipeline's latency behind the legs (a revolution, ~0.1 s, plus clustering)
  // in data time, also when a replay runs 10x faster than real time and the same wall-clock
  // latency spans ten times the data time. It costs nothing while both detectors deliver: a frame
  // goes as soon as the other detector has passed it.
  TimeNs reorder_window_ns = 1 * kNsPerS;
  TimeNs idle_after_ns = 2 * kNsPerS;         // a detector this far behind no longer holds back
  std::size_t max_queued_per_detector = 64;   // beyond: the oldest is released at once (counted)
  std::array<bool, kDetectorCount> expected{};  // detectors that will send (by DetectorId)
};

struct FrameMergerCounters {
  std::array<std::uint64_t, kDetectorCount> added{};
  std::array<std::uint64_t, kDetectorCount> late{};       // refused or discarded: before the last released
  std::array<std::uint64_t, kDetectorCount> overflow{};   // released early: queue bound
  std::uint64_t released = 0;
};

class FrameMerger {
 public:
  explicit FrameMerger(FrameMergerOptions options = {});

  // Queues a frame; false (counted as late) when it is older than the last frame released.
  // pop() and pop_any() never return a frame older than one they returned before.
  bool add(DetectionFrame frame);
  // The next frame in stamp order if one may be released now.
  std::optional<DetectionFrame> pop();
  // The next frame in stamp order regardless of the window (end of input, stop).
  std::optional<DetectionFrame> pop_any();

  // A new data timeline: forgets the stamps seen and released (queued frames are dropped:
  // release them first with pop_any()). The counters carry on.
  void restart_timeline();

  std::size_t queued() const;
  TimeNs last_released_ns() const { return last_released_ns_; }
  const FrameMergerCounters& counters() const { return counters_; }

 private:
  // Discards (and counts as late) queue fronts stamped before the last released frame.
  void drop_late_fronts();
  // The queue whose front is oldest (ties: lower detector id first), or -1 when all are empty.
  int oldest() const;
  DetectionFrame take(int detector);

  FrameMergerOptions options_;
  std::array<std::deque<DetectionFrame>, kDetectorCount> queues_;
  std::array<std::optional<TimeNs>, kDetectorCount> newest_{};  // newest stamp added, per detector
  std::optional<TimeNs> newest_any_;
  TimeNs last_released_ns_ = 0;
  bool released_any_ = false;
  FrameMergerCounters counters_;
};

}  // namespace motl
