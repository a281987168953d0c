#pragma once
// Progress of a long run on stderr (CONVENTIONS.md: progress bars only when stderr is a
// terminal). On a terminal: a bar redrawn in place. Elsewhere (a CI log, a pipe): one line per
// 5 % of the work or per 10 s, whichever comes first, with the elapsed time and an estimate of
// the time left, so a 4-minute run is not silent until its end. Nothing below log level Info
// (`--quiet`) or on MPI ranks other than 0.
//
// | parameter      | unit | default | meaning                                         |
// |----------------|------|---------|-------------------------------------------------|
// | line_fraction  | -    | 0.05    | a non-terminal line at least per this much work |
// | line_interval  | s    | 10      | ... or per this much time                       |
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace tagforge {

// "1 min 05 s", "12 s", "2 h 03 min".
std::string formatDuration(double seconds);

class ProgressReporter {
 public:
  // what: the run ("rcs"); unit: what is counted ("directions").
  ProgressReporter(std::string what, std::string unit);
  // Called with the work done so far (monotonic; thread-safe but meant for one thread).
  void operator()(size_t done, size_t total);

 private:
  std::string what_, unit_;
  bool enabled_ = false, tty_ = false;
  std::chrono::steady_clock::time_point start_, lastLine_;
  double lastFraction_ = 0.0;
  bool finished_ = false;
  std::mutex mu_;
};

// For runs whose work is not counted (a design, a rule check): on a non-terminal, a line every
// `interval_s` seconds saying the run is still going and for how long; nothing on a terminal or
// below log level Info. Stops when destroyed.
class Heartbeat {
 public:
  explicit Heartbeat(std::string what, double interval_s = 10.0);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

 private:
  std::string what_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace tagforge
