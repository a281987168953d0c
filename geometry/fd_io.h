#pragma once
// Whole-buffer write to a pipe or file descriptor, shared by the two child-process helpers
// (mesh_io.cpp: the isolated assimp import; solid_process.cpp: the spawned CGAL union).
#include <unistd.h>

#include <cerrno>
#include <string>

namespace tagforge::geometry {

// Writes all of `bytes` to fd, retrying short writes and EINTR; false on any other failure
// (errno says why).
inline bool writeAllFd(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace tagforge::geometry
