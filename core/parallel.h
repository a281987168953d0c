#pragma once
// Exceptions must not leave an OpenMP parallel region (the runtime would terminate). Loop bodies
// run inside ParallelErrors::run(), which keeps the first exception; rethrow() after the region
// raises it on the calling thread.
#include <exception>
#include <mutex>

namespace tagforge {

class ParallelErrors {
 public:
  template <class F>
  void run(F&& body) {
    if (failed_) return;  // skip remaining work after a failure
    try {
      body();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_ = true;
    }
  }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
  volatile bool failed_ = false;
};

}  // namespace tagforge
