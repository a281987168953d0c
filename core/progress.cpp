#include "core/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "core/log.h"
#include "core/mpi.h"

namespace tagforge {

namespace {
constexpr double kLineFraction = 0.05;
constexpr double kLineInterval_s = 10.0;

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

std::string formatDuration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  char buf[48];
  const long t = std::lround(s);
  if (t < 60) std::snprintf(buf, sizeof buf, "%ld s", t);
  else if (t < 3600) std::snprintf(buf, sizeof buf, "%ld min %02ld s", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld h %02ld min", t / 3600, (t % 3600) / 60);
  return buf;
}

ProgressReporter::ProgressReporter(std::string what, std::string unit)
    : what_(std::move(what)), unit_(std::move(unit)) {
  enabled_ = log::level() <= log::Level::Info && mpi::isRoot();
  tty_ = ::isatty(2) != 0;
  start_ = lastLine_ = std::chrono::steady_clock::now();
}

void ProgressReporter::operator()(size_t done, size_t total) {
  if (!enabled_ || finished_) return;
  std::lock_guard<std::mutex> lock(mu_);
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const double elapsed = secondsSince(start_);
  if (tty_) {
    const int width = 40, filled = static_cast<int>(width * frac);
    std::fprintf(stderr, "\r  [%s%s] %zu/%zu %s", std::string(size_t(filled), '#').c_str(),
                 std::string(size_t(width - filled), ' ').c_str(), done, total, unit_.c_str());
    if (done >= total) std::fprintf(stderr, "\n");
  } else {
    const bool due = done >= total || frac - lastFraction_ >= kLineFraction || secondsSince(lastLine_) >= kLineInterval_s;
    if (!due) return;
    std::string line = what_ + ": " + std::to_string(done) + "/" + std::to_string(total) + " " + unit_ + " (" +
                       std::to_string(static_cast<int>(std::floor(100.0 * frac))) + " %), " + formatDuration(elapsed) +
                       " elapsed";
    if (done < total && frac > 0) line += ", about " + formatDuration(elapsed * (1.0 - frac) / frac) + " left";
    log::info(line);
    lastFraction_ = frac;
    lastLine_ = std::chrono::steady_clock::now();
  }
  finished_ = done >= total;
}

Heartbeat::Heartbeat(std::string what, double interval_s) : what_(std::move(what)) {
  start_ = std::chrono::steady_clock::now();
  if (::isatty(2) || log::level() > log::Level::Info || !mpi::isRoot()) return;
  thread_ = std::thread([this, interval_s] {
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_for(lock, std::chrono::duration<double>(interval_s), [this] { return stop_; }))
      log::info(what_ + ": still running, " + formatDuration(secondsSince(start_)) + " elapsed");
  });
}

Heartbeat::~Heartbeat() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace tagforge
