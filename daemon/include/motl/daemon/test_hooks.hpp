#pragma once
// Test hooks that make a fault happen at a chosen point (README "Tests"); without the environment
// variable they cost a string compare. MOTL_TEST_STALL=POINT:FILE holds the code at POINT while
// FILE exists:
//   a pipeline thread's name (motl-detect3d, motl-tracker, motl-odometry, motl-legs,
//     motl-upperbody)  the thread stops iterating, as one stuck in a call would (the watchdog)
//   save               a state file's save, written and synced as its temp file but not yet
//                      renamed into place (SIGKILL during a save)
// Thread-safe (read once from the environment).

#include <atomic>

namespace motl::daemon {

// Returns at once unless MOTL_TEST_STALL names `point`; then waits while its file exists, and
// not past `stop` being set (when given).
void stall_while_asked(const char* point, const std::atomic<bool>* stop = nullptr);

}  // namespace motl::daemon
