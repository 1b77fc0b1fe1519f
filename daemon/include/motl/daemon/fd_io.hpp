#pragma once
// Writing a whole buffer to a descriptor, shared by motld's training process client
// (training_process.cpp) and motl-train (motl_train_main.cpp). Header-only: motl-train links
// only motl_core.

#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>

namespace motl::daemon {

// Writes all `size` bytes, retrying on EINTR; false on an error or a closed reader.
inline bool write_all(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace motl::daemon
