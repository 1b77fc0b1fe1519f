#pragma once
// Names the calling thread (at most 15 characters, Linux's limit), so that `top -H`, `ps -L`,
// /proc/PID/task/*/comm and debuggers tell motld's threads apart: one name per stage.

#include <pthread.h>

#include <cstring>

namespace motl {

inline void set_thread_name(const char* name) {
  char buffer[16];
  std::strncpy(buffer, name, sizeof buffer - 1);
  buffer[sizeof buffer - 1] = '\0';
  pthread_setname_np(pthread_self(), buffer);
}

}  // namespace motl
