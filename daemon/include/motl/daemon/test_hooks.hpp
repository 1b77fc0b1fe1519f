#pragma once
// Test hooks that make a fault happen at a chosen point (README "Tests"). motld sets them from
// MOTL_TEST_STALL=POINT:FILE in its environment at start (set_test_stall), before any thread
// runs; unset, stall_while_asked costs a string compare. POINT is held while FILE exists:
//   a pipeline thread's name (motl-detect3d, motl-tracker, motl-odometry, motl-legs,
//     motl-upperbody)  the thread stops iterating, as one stuck in a call would (the watchdog)
//   save               the model's or the sample store's save, written and synced as its temp
//                      file but not yet renamed into place (SIGKILL during a save)

#include <atomic>
#include <string>

namespace motl::daemon {

// "POINT:FILE" (anything else, or empty, sets no hook). Call before starting any thread.
void set_test_stall(const std::string& spec);

// Returns at once unless the hook names `point`; then waits while its file exists, and not past
// `stop` being set (when given). Thread-safe once set.
void stall_while_asked(const char* point, const std::atomic<bool>* stop = nullptr);

}  // namespace motl::daemon
