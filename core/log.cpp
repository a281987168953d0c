#include "core/log.h"

#include <pthread.h>

#include <atomic>
#include <cstdio>
#include <mutex>

namespace tagforge::log {
namespace {
std::atomic<Level> g_level{Level::Info};
std::mutex g_mutex;
// The mesh-import child is forked (geometry/mesh_io.cpp) while other threads (a progress
// heartbeat, OpenMP workers) may be logging: hold the lock across fork() so the child never
// inherits it locked.
const int g_atfork = ::pthread_atfork([] { g_mutex.lock(); }, [] { g_mutex.unlock(); }, [] { g_mutex.unlock(); });
}  // namespace
void setLevel(Level l) { g_level = l; }
Level level() { return g_level; }
void write(Level l, const std::string& message) {
  if (l < g_level.load()) return;
  static const char* kTags[] = {"debug: ", "", "warning: ", "error: "};
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s%s\n", kTags[static_cast<int>(l)], message.c_str());
}
}  // namespace tagforge::log
