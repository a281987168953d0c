#include "core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace tagforge::log {
namespace {
std::atomic<Level> g_level{Level::Info};
std::mutex g_mutex;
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
